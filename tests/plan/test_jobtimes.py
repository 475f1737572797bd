"""`grasprepro job-times`: benchmark files summed per rule, hand-checked."""

from __future__ import annotations

import pandas as pd
import pytest
import yaml

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.plan.jobtimes import job_times, rule_times, stage_times, write_job_times

from hand_made import complete, plan_of

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def write(path, seconds: float, rss: float, cpu: float = 1.0) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{seconds}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t50\t{cpu}\n")


def test_jobs_are_summed_per_stage(tmp_path, capsys):
    write(tmp_path / "cpu" / "train" / "a.tsv", 100.0, 900.0, cpu=95.0)
    write(tmp_path / "cpu" / "train" / "b.tsv", 40.5, 1200.0, cpu=20.25)
    write(tmp_path / "cpu" / "bench" / "c.tsv", 7.25, 300.0)
    write(tmp_path / "data" / "synth_x.tsv", 3.0, 100.0)
    jobs = job_times([tmp_path / "cpu", tmp_path / "data"])
    assert list(jobs["stage"]) == ["bench", "train", "train", "data"]
    rules = stage_times(jobs).set_index("stage")
    assert rules.loc["train", "jobs"] == 2 and rules.loc["train", "job_s_sum"] == pytest.approx(140.5)
    assert rules.loc["train", "longest_job_s"] == 100.0 and rules.loc["train", "max_rss_mb"] == 1200.0
    assert rules.loc["train", "cpu_s_sum"] == pytest.approx(115.25)
    assert main(["job-times", str(tmp_path / "cpu"), str(tmp_path / "data"), "--jobs-out", str(tmp_path / "j.csv"),
                 "--stages-out", str(tmp_path / "r.csv")]) == 0
    assert pd.read_csv(tmp_path / "r.csv")["job_s_sum"].tolist() == [7.25, 3.0, 140.5]


#: The preset whose jobs the benchmark files below are: its job table tells each file's rule.
PRESET = {"preset": "p", "datasets": {"cornell": {"synthetic": {"n_images": 8}, "folder": "x"}},
          "experiments": [{"dataset": "cornell", "splits": ["image"], "models": ["grcnn"], "folds": [0, 1], "seeds": [0]}],
          "simulation": {"policies": ["heuristic"], "objects": [5], "trials": 1, "chunk": 1}}


def test_jobs_are_summed_per_rule_and_an_unknown_benchmark_file_is_named(tmp_path):
    write(tmp_path / "p" / "evaluate" / "baseline_cornell_image_fold0_cornell.tsv", 4.0, 300.0, cpu=3.0)
    write(tmp_path / "p" / "evaluate" / "cornell_image_grcnn_fold0_seed0_cornell.tsv", 9.0, 600.0, cpu=8.0)
    write(tmp_path / "p" / "evaluate" / "cornell_image_grcnn_fold1_seed0_cornell.tsv", 7.0, 500.0, cpu=6.0)
    write(tmp_path / "p" / "evaluate" / "collect.tsv", 1.0, 100.0, cpu=0.5)
    write(tmp_path / "p" / "simulation" / "heuristic_n5_chunk0.tsv", 5.0, 200.0, cpu=4.0)
    write(tmp_path / "p" / "simulation" / "summary.tsv", 2.0, 100.0, cpu=1.5)
    write(tmp_path / "p" / "paper_tables.tsv", 3.0, 400.0, cpu=2.5)
    write(tmp_path / "data" / "synth_x.tsv", 3.0, 100.0)
    plan = plan_of(PRESET)
    rules = rule_times(job_times([tmp_path / "p", tmp_path / "data"]), plan).set_index("rule")
    assert list(rules.index) == ["baseline", "collect_accuracy", "evaluate", "paper_tables", "simulate_chunk",
                                 "simulate_summary", "synth_dataset"]
    assert rules.loc["evaluate", "jobs"] == 2 and rules.loc["evaluate", "cpu_s_sum"] == pytest.approx(14.0)
    assert rules.loc["evaluate", "cpu_s_mean"] == pytest.approx(7.0) and rules.loc["evaluate", "longest_job_s"] == 9.0
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(complete(PRESET)))
    assert main(["job-times", str(tmp_path / "p"), "--jobs-out", str(tmp_path / "j.csv"), "--stages-out",
                 str(tmp_path / "s.csv"), "--rules-out", str(tmp_path / "r.csv"), "--preset", str(tmp_path / "p.yaml")]) == 0
    assert pd.read_csv(tmp_path / "r.csv")["rule"].tolist()[:2] == ["baseline", "collect_accuracy"]
    write(tmp_path / "p" / "mystery" / "x.tsv", 1.0, 1.0)
    with pytest.raises(GraspReproError, match="mystery/x.tsv: no job of preset 'p' writes this benchmark file"):
        rule_times(job_times([tmp_path / "p"]), plan)
    with pytest.raises(GraspReproError, match="--rules-out needs --preset"):
        write_job_times([tmp_path / "p"], None, tmp_path / "j.csv", tmp_path / "s.csv", tmp_path / "r.csv")


def test_a_folder_without_benchmarks_is_a_clear_error(tmp_path):
    with pytest.raises(GraspReproError, match="no benchmark files"):
        job_times([tmp_path])
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "y.tsv").write_text("a\tb\n1\t2\n")
    with pytest.raises(GraspReproError, match="y.tsv: not a benchmark file"):
        job_times([tmp_path])
