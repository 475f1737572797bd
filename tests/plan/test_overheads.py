"""Per-job overheads from job times (grasprepro overheads) and the cost terms beside the FLOP estimate (grasprepro cost)."""

from __future__ import annotations

import io
import json
import shlex
from pathlib import Path

import pandas as pd
import pytest

from grasprepro.cli import main
from hand_made import plan_of

from grasprepro.plan.cost import CHECKPOINTS_REASON, PresetCost, cost_terms, loading_wait
from grasprepro.plan.overheads import ESTIMATE, MEASURED, START_KINDS, Figure, derive_overheads, read_overheads
from grasprepro.plan.plan import Plan
from grasprepro.yamlfile import read_yaml

ROOT = Path(__file__).resolve().parents[2]
REHEARSAL_DIR = ROOT / "docs" / "rehearsal"

#: A hand-made run: datasets c (10 images, 5 folds of 2) and m (4 images, a transfer target), one model g.
RUN = {
    "preset": "run",
    "datasets": {"c": {"format": "cornell", "synthetic": {"n_images": 10}},
                 "m": {"format": "multi", "synthetic": {"n_images": 4}}},
    "splits": {"k5": {"mode": "image", "k": 5, "seed": 0, "test_fraction": 0.0}},
    "experiments": [{"dataset": "c", "splits": ["k5"], "models": ["g"], "folds": [0, 1], "seeds": [0]}],
    "transfer": [{"train_dataset": "c", "split": "k5", "evaluate_dataset": "m", "models": ["g"], "folds": [0], "seeds": [0]}],
    "timing": {"cases": [{"dataset": "c", "models": ["g"]}]},
    "simulation": {"policies": ["heuristic", "g"], "objects": [1, 5], "trials": 2, "chunk": 1},
    "training": {"epochs": 1, "batches_per_epoch": 1, "batch_size": 4},
}

#: Its job times, with each job's clock (CPU seconds; wall seconds twice as much). Jobs without a clock (datasets,
#: splits, the gathering jobs) leave the clock's columns empty.
JOBS_CSV = """stage,job,s,cpu_s,max_rss_mb,set_up_s,set_up_cpu_s,work_s,work_cpu_s,units,unit
datasets,c,12,6,1,,,,,,
splits,c_k5,10,5,1,,,,,,
train,c_k5_g_fold0_seed0,200,100,1,8,4,190,95,1,epoch
train,c_k5_g_fold1_seed0,200,100,1,12,6,180,90,1,epoch
evaluate,c_k5_g_fold0_seed0_c,20,10,1,10,5,8,4,2,image
evaluate,c_k5_g_fold1_seed0_c,32,16,1,14,7,16,8,2,image
evaluate,c_k5_g_fold0_seed0_m,30,15,1,12,6,16,8,4,image
evaluate,baseline_c_k5_fold0_c,10,5,1,6,3,2,1,2,image
evaluate,baseline_c_k5_fold1_c,8,4,1,4,2,4,2,2,image
evaluate,baseline_c_k5_fold0_m,4,2,1,2,1,0,0,4,image
evaluate,collect,99,99,1,,,,,,
simulation,heuristic_n1_chunk0,8,4,1,4,2,2,1,1,trial
simulation,heuristic_n1_chunk1,12,6,1,4,2,6,3,1,trial
simulation,heuristic_n5_chunk0,16,8,1,6,3,8,4,1,trial
simulation,heuristic_n5_chunk1,16,8,1,6,3,8,4,1,trial
simulation,g_n1_chunk0,32,16,1,10,5,20,10,1,trial
simulation,g_n1_chunk1,52,26,1,10,5,40,20,1,trial
simulation,g_n5_chunk0,92,46,1,10,5,80,40,1,trial
simulation,summary,99,99,1,,,,,,
"""


def hand_made_overheads(column: str = "cpu_s"):
    return derive_overheads(pd.read_csv(io.StringIO(JOBS_CSV)), plan_of(RUN), column)


def test_jobs_of_the_hand_made_run_and_their_sizes():
    plan = plan_of(RUN)
    by_name = {job.name: job for job in plan.evaluation_jobs()}
    assert {name: (job.kind, job.images) for name, job in by_name.items()} == {
        "c_k5_g_fold0_seed0_c": ("model", 2), "c_k5_g_fold1_seed0_c": ("model", 2), "c_k5_g_fold0_seed0_m": ("model", 4),
        "baseline_c_k5_fold0_c": ("baseline", 2), "baseline_c_k5_fold1_c": ("baseline", 2),
        "baseline_c_k5_fold0_m": ("baseline", 4)}
    assert [(job.name, job.trials) for job in plan.simulation_jobs()][:2] == [("heuristic_n1_chunk0", 1), ("heuristic_n1_chunk1", 1)]
    assert len(plan.simulation_jobs()) == 8


def test_overheads_from_hand_made_job_clocks():
    o = hand_made_overheads()
    # the median set-up per kind of job: training (4, 6), evaluation (5, 7, 6), baseline (3, 2, 1), chunks
    assert {k: f.seconds for k, f in o.process_start.items()} == {
        "training": 5.0, "evaluation": 6.0, "centre baseline": 2.0, "heuristic chunk": 2.5, "network chunk": 5.0}
    assert list(o.process_start) == list(START_KINDS)
    assert (o.process_start["evaluation"].jobs, o.process_start["evaluation"].low, o.process_start["evaluation"].high) == (3, 5, 7)
    # model evaluations: cornell 4 / 2 = 2 and 8 / 2 = 4, median 3; multi 8 / 4 = 2
    assert {k: f.seconds for k, f in o.evaluation_image.items()} == {"cornell": 3.0, "multi": 2.0}
    assert (o.evaluation_image["cornell"].jobs, o.evaluation_image["cornell"].low, o.evaluation_image["cornell"].high) == (2, 2, 4)
    # baselines: 1 / 2 = 0.5 and 2 / 2 = 1, median 0.75; multi 0 / 4 = 0
    assert {k: f.seconds for k, f in o.baseline_image.items()} == {"cornell": 0.75, "multi": 0.0}
    # trials: heuristic n1 median(1, 3) = 2, n5 4; g n1 median(10, 20) = 15, n5 40 (its second chunk missing)
    assert {p: {n: f.seconds for n, f in by_n.items()} for p, by_n in o.trial.items()} == {
        "g": {1: 15.0, 5: 40.0}, "heuristic": {1: 2.0, 5: 4.0}}
    assert o.trial["g"][5].jobs == 1
    assert all(f.source == MEASURED for f in [*o.process_start.values(), *o.evaluation_image.values()])


def test_wall_seconds_on_request():
    o = hand_made_overheads("s")
    assert o.process_start["evaluation"].seconds == 12 and o.evaluation_image["cornell"].seconds == 6.0  # 8 / 2, 16 / 2


def test_a_clock_that_counts_other_images_than_the_preset_is_refused():
    jobs = pd.read_csv(io.StringIO(JOBS_CSV.replace("14,7,16,8,2,image", "14,7,16,8,3,image")))
    with pytest.raises(Exception, match="c_k5_g_fold1_seed0_c: its clock counts 3 images, the preset 2"):
        derive_overheads(jobs, plan_of(RUN))


def test_job_times_without_clocks_are_refused_with_the_command_that_adds_them():
    jobs = pd.read_csv(io.StringIO(JOBS_CSV)).drop(columns=["set_up_cpu_s"])
    with pytest.raises(Exception, match="no set_up_cpu_s column: .*--clocks"):
        derive_overheads(jobs, plan_of(RUN))


def test_job_times_of_another_preset_are_refused():
    other = {**RUN, "experiments": [{**RUN["experiments"][0], "models": ["h"]}], "transfer": [],
             "timing": {"cases": [{"dataset": "c", "models": ["h"]}]},
             "simulation": {**RUN["simulation"], "policies": ["heuristic", "h"]}}
    with pytest.raises(Exception, match="none of its evaluation jobs"):
        derive_overheads(pd.read_csv(io.StringIO(JOBS_CSV)), plan_of(other))


#: The hand-made preset whose cost is counted: c of 100 images (5 folds of 20), m of 8, 4 trainings of 6 steps of 4
#: samples on one thread (so no loader workers).
PRESET = {
    **RUN,
    "datasets": {"c": {"format": "cornell", "expected_images": 100}, "m": {"format": "multi", "expected_images": 8}},
    "experiments": [{"dataset": "c", "splits": ["k5"], "models": ["g"], "folds": [0, 1], "seeds": [0, 1]}],
    "simulation": {"policies": ["heuristic", "g"], "objects": [1, 5, 10], "trials": 10, "chunk": 5},
    "training": {"epochs": 2, "batches_per_epoch": 3, "batch_size": 4, "resources": {"threads": 1}},
}
#: Its FLOP estimate, by hand: 2 GPU-hours for the 4 trainings of g (1,800 s a training, 300 s a step).
COST = PresetCost("p", 4, 1.0, 2.0, {"g": 4}, {"g": 2.0})


def test_cost_terms_of_a_preset_with_hand_derived_hours():
    from dataclasses import replace

    o = replace(hand_made_overheads(), loading_sample=Figure(0.01, 1, 0.01, 0.01, ESTIMATE, "by hand"))
    terms = {t.term: t for t in cost_terms(plan_of(PRESET), COST, o, "o.json", tflops=1.0)}
    assert list(terms) == ["training steps", "process start (training)", "process start (evaluation)",
                           "process start (centre baseline)", "process start (heuristic chunk)",
                           "process start (network chunk)", "process start (timing)", "data loading", "evaluation",
                           "centre baseline", "simulation (heuristic)", "simulation (g, network)"]
    assert (terms["training steps"].hours, terms["training steps"].seconds_each) == (2.0, 1800.0)
    assert terms["training steps"].source == "estimate (FLOPs at 1 TFLOP/s)"
    # 4 trainings x 5 s, 5 model evaluations x 6 s, 3 baselines x 2 s, 6 chunks each x 2.5 and 5 s (g a network
    # policy, as g), 1 timing job x 6 s (an evaluation's start: an estimate)
    starts = {kind: (terms[f"process start ({kind})"].count, terms[f"process start ({kind})"].hours * 3600)
              for kind in ("training", "evaluation", "centre baseline", "heuristic chunk", "network chunk", "timing")}
    assert starts == {"training": (4, pytest.approx(20)), "evaluation": (5, pytest.approx(30)),
                      "centre baseline": (3, pytest.approx(6)), "heuristic chunk": (6, pytest.approx(15)),
                      "network chunk": (6, pytest.approx(30)), "timing": (1, pytest.approx(6))}
    assert terms["process start (training)"].source == f"{MEASURED} (o.json)"
    assert terms["process start (timing)"].source == f"{ESTIMATE} (timing jobs' start as an evaluation's, o.json)"
    # no loader workers: each step waits for its whole batch, 4 samples x 0.01 s, 24 steps
    assert (terms["data loading"].count, terms["data loading"].hours * 3600) == (24, pytest.approx(0.96))
    assert terms["data loading"].source.startswith(f"{ESTIMATE} (a batch's 0.04 s a step, made between two steps")
    # (4 x 20 cornell images x 3 s + 8 multi images x 2 s) x 2 checkpoints; baselines 2 x 20 x 0.75 + 8 x 0
    assert (terms["evaluation"].count, terms["evaluation"].hours * 3600) == (88, pytest.approx(2 * 256))
    assert terms["evaluation"].source == f"{ESTIMATE} ({CHECKPOINTS_REASON}, o.json)"
    assert (terms["centre baseline"].count, terms["centre baseline"].hours * 3600) == (48, pytest.approx(30))
    # heuristic: 10 trials each at 1, 5 and 10 objects (10 as 5, measured only up to 5): 10 x (2 + 4 + 4)
    assert terms["simulation (heuristic)"].hours * 3600 == pytest.approx(100)
    assert terms["simulation (heuristic)"].source == f"{ESTIMATE} (10 objects as 5, o.json)"
    # g's trials: 10 x (15 + 40 + 40), 10 objects as 5
    assert terms["simulation (g, network)"].hours * 3600 == pytest.approx(950)
    assert terms["simulation (g, network)"].source == f"{ESTIMATE} (10 objects as 5, o.json)"


def test_with_loader_workers_a_step_waits_only_for_what_its_workers_cannot_make_meanwhile():
    from dataclasses import replace

    assert loading_wait(0.06, 0, 0.05) == 0.06  # no workers: the whole batch, between two steps
    assert loading_wait(0.06, 3, 0.05) == 0.0 and loading_wait(0.06, 1, 0.05) == pytest.approx(0.01)
    assert loading_wait(0.06, 2, 0.01) == pytest.approx(0.02)
    # 4 threads: auto gives 3 workers; batches of 4 x 0.01 s; g's steps 0.01 s (4 trainings x 6 steps), h's 0.001 s
    preset = {**PRESET, "experiments": [{**PRESET["experiments"][0], "models": ["g", "h"]}],
              "training": {**PRESET["training"], "resources": {"threads": 4}}}
    cost = PresetCost("p", 8, 1.0, 0.0, {"g": 4, "h": 4}, {"g": 4 * 6 * 0.01 / 3600, "h": 4 * 6 * 0.001 / 3600})
    o = replace(hand_made_overheads(), loading_sample=Figure(0.01, 1, 0.01, 0.01, ESTIMATE, "by hand"))
    loading = next(t for t in cost_terms(plan_of(preset), cost, o, "o.json") if t.term == "data loading")
    assert loading.count == 48 and loading.hours * 3600 == pytest.approx(24 * (0.04 / 3 - 0.01) + 24 * (0.04 / 3 - 0.001))
    assert loading.source.startswith(f"{ESTIMATE} (max(0, a batch's 0.04 s / 3 loader workers - a step's 0.001-0.01 s")
    explicit = {**preset, "training": {**preset["training"], "loader_workers": 0}}
    loading = next(t for t in cost_terms(plan_of(explicit), cost, o, "o.json") if t.term == "data loading")
    assert loading.hours * 3600 == pytest.approx(48 * 0.04)


def test_a_format_never_measured_takes_the_largest_figure_as_an_estimate():
    preset = {**PRESET, "datasets": {**PRESET["datasets"], "m": {"format": "jacquard", "expected_images": 8}}}
    terms = {t.term: t for t in cost_terms(plan_of(preset), COST, hand_made_overheads(), "o.json")}
    assert terms["evaluation"].hours * 3600 == pytest.approx(2 * (4 * 20 * 3 + 8 * 3))
    assert terms["evaluation"].source == f"{ESTIMATE} ({CHECKPOINTS_REASON}, no jacquard-format job measured: as cornell, o.json)"
    assert "data loading" not in terms  # no time-training figure in these overheads


def test_an_evaluated_model_never_measured_makes_the_evaluation_an_estimate():
    preset = {**PRESET, "experiments": [{**PRESET["experiments"][0], "models": ["g", "h"]}],
              "simulation": {**PRESET["simulation"], "policies": ["heuristic", "h"]}}
    o = hand_made_overheads()
    assert o.evaluated_models == ("g",)
    terms = {t.term: t for t in cost_terms(plan_of(preset), PresetCost("p", 8, 1.0, 2.0, {"g": 4, "h": 4}, {"g": 1.0, "h": 1.0}), o,
                                           "o.json")}
    assert terms["evaluation"].hours * 3600 == pytest.approx(2 * (8 * 20 * 3 + 8 * 2))  # h at g's figures
    assert terms["evaluation"].source == f"{ESTIMATE} ({CHECKPOINTS_REASON}, models other than g as those, o.json)"
    assert terms["centre baseline"].source == f"{MEASURED} (o.json)"
    # h's trials were never measured: as g's, the network policy that was: 10 x (15 + 40 + 40)
    assert terms["simulation (h, network)"].hours * 3600 == pytest.approx(950)
    assert terms["simulation (h, network)"].source == f"{ESTIMATE} (h as g, 10 objects as 5, o.json)"


# --------------------------------------------------------------------------- the committed files


def test_every_evaluation_and_simulation_job_of_the_rehearsal_run_is_named_by_its_preset():
    config = read_yaml(REHEARSAL_DIR / "paper-core-rehearsal.yaml", "preset")
    jobs = pd.read_csv(REHEARSAL_DIR / "paper-core-rehearsal_jobs.csv")
    plan = Plan.from_config(config)
    names = {job.name for job in plan.evaluation_jobs()} | {job.name for job in plan.simulation_jobs()}
    ran = set(jobs.loc[jobs["stage"].isin(["evaluate", "simulation"]), "job"])
    assert ran - names == {"collect", "summary", "paired"}
    assert names <= ran


def test_the_committed_overheads_are_what_their_recorded_command_writes(tmp_path, capsys):
    committed = json.loads((ROOT / "docs" / "rehearsal" / "overheads.json").read_text())
    words = shlex.split(committed["written_by"])
    assert words[:2] == ["grasprepro", "overheads"] and words[-2:] == ["--out", "docs/rehearsal/overheads.json"]
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(ROOT)
        assert main(words[1:-1] + [str(tmp_path / "o.json")]) == 0
    again = json.loads((tmp_path / "o.json").read_text())
    assert {k: v for k, v in again.items() if k != "written_by"} == {k: v for k, v in committed.items() if k != "written_by"}
    assert again["written_by"].endswith(str(tmp_path / "o.json"))


def test_committed_cost_files_are_the_output_of_grasprepro_cost(capsys):
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(ROOT)
        assert main(["cost", "config/paper-core.yaml"]) == 0
        printed = capsys.readouterr().out
        assert main(["cost", "config/paper-core.yaml", "--overheads", "none"]) == 0
        flops_only = capsys.readouterr().out
    assert printed == (ROOT / "docs" / "paper-core-cost.txt").read_text()
    assert printed.startswith(flops_only)  # the FLOP estimate's columns come first, unchanged
    assert flops_only.splitlines()[0].split() == ["preset", "trainings", "PFLOP", "GPU-hours", "(est.)", "per", "model"]
    assert len(flops_only.splitlines()) == 3
    for term in ("process start (training)", "data loading", "evaluation", "simulation (heuristic)"):
        line = next(line for line in printed.splitlines() if line.startswith(f"paper-core   {term}"))
        assert line.endswith("docs/rehearsal/overheads.json)") and (f"{MEASURED} (" in line or f"{ESTIMATE} (" in line)


def test_a_missing_overheads_file_is_an_error_that_names_the_command(tmp_path):
    with pytest.raises(Exception, match="grasprepro overheads"):
        read_overheads(tmp_path / "none.json")
