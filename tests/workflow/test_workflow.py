"""The Snakemake workflow on the tiny preset: config errors, determinism, and interrupted runs."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from grasprepro import layout
from grasprepro.plan.jobtimes import job_times, rule_times
from grasprepro.plan.plan import Plan

ROOT = Path(__file__).resolve().parents[2]
PARTS = ["Snakefile", "workflow", "config", "profiles", "paper_tables", "envs"]
# Outputs that must be byte-identical between runs (timing files aside: they hold wall times).
METRIC_FILES = [
    "results/tiny/train/tiny-cornell/image/grcnn/fold0/seed0/metrics.csv",
    "results/tiny/train/tiny-cornell/image/grattnet-3-7/fold0/seed0/metrics.csv",
    "results/tiny/train/tiny-cornell/image/grcnn/fold0/seed0/eval-tiny-cornell.csv",
    "results/tiny/train/tiny-cornell/image/grattnet-3-7/fold0/seed0/eval-tiny-cornell.json",
    "results/tiny/evaluate/accuracy.csv",
    "results/tiny/simulation/summary.csv",
    "results/tiny/simulation/heuristic/n1/chunk0.attempts.csv",
    "results/tiny/paper_tables/table2.csv",
    "results/tiny/paper_tables/table5.csv",
    "results/tiny/paper_tables/selection_bias.csv",
]


def workflow_copy(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    for part in PARTS:
        src = ROOT / part
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, dest / part)
    return dest


def env() -> dict:
    e = dict(os.environ)
    e["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{e.get('PATH', '')}"
    return e


def snakemake(workdir: Path, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=workdir, env=env(), capture_output=True,
                          text=True, timeout=timeout)


def test_bad_config_value_names_the_key(tmp_path):
    work = workflow_copy(tmp_path / "w")
    config = yaml.safe_load((work / "config" / "tiny.yaml").read_text())
    config["training"]["epochs"] = 0
    (work / "config" / "bad.yaml").write_text(yaml.safe_dump(config))
    result = snakemake(work, "-n", "--configfile", "config/bad.yaml")
    assert result.returncode != 0
    assert "epochs" in result.stdout + result.stderr


def test_unknown_key_and_unknown_model_are_named(tmp_path):
    work = workflow_copy(tmp_path / "w")
    config = yaml.safe_load((work / "config" / "tiny.yaml").read_text())
    config["training"]["epoch"] = 3
    (work / "config" / "bad.yaml").write_text(yaml.safe_dump(config))
    out = snakemake(work, "-n", "--configfile", "config/bad.yaml")
    assert out.returncode != 0 and "epoch" in out.stdout + out.stderr
    config = yaml.safe_load((work / "config" / "tiny.yaml").read_text())
    config["experiments"][0]["models"].append("resnet")
    (work / "config" / "bad.yaml").write_text(yaml.safe_dump(config))
    out = snakemake(work, "-n", "--configfile", "config/bad.yaml")
    assert out.returncode != 0 and "unknown model 'resnet'" in out.stdout + out.stderr


@pytest.fixture(scope="module")
def finished_tiny(tmp_path_factory) -> Path:
    """A copy of the workflow in which the tiny preset ran to the end, uninterrupted."""
    a = workflow_copy(tmp_path_factory.mktemp("tiny") / "a")
    done = snakemake(a, "--cores", "2", "--configfile", "config/tiny.yaml")
    assert done.returncode == 0, done.stderr[-3000:]
    for rel in METRIC_FILES:
        assert (a / rel).exists(), rel
    return a


@pytest.mark.slow
def test_the_html_report_of_a_finished_run_holds_every_table_figure_and_the_audit(finished_tiny):
    """`snakemake --report` (the README's command) renders, and embeds what the rules mark report(...)."""
    made = snakemake(finished_tiny, "--report", "report.html", "--configfile", "config/tiny.yaml")
    assert made.returncode == 0, made.stderr[-3000:]
    html = (finished_tiny / "report.html").read_text(errors="replace")
    for name in layout.TABLE_NAMES:
        assert f"{name}.csv" in html, name
    for name in layout.FIGURE_NAMES:
        assert f"{name}.{layout.FIGURE_FORMATS[0]}" in html, name
    for name in ("audit.md", "accuracy.csv", "summary.csv", "metrics.csv"):
        assert name in html, name
    # audit.md's caption is the audit's own summary (results/<preset>/audit_summary.rst), rendered
    assert "Summary: the findings that matter, ranked" in html and "Claims the paper" in html
    assert (finished_tiny / "results" / "tiny" / "audit.md").read_text().startswith("# Audit of the paper's claims\n\n## Summary")


@pytest.mark.slow
def test_every_benchmark_file_of_a_run_is_told_its_rule(finished_tiny):
    """`grasprepro job-times --rules-out` names each job's rule from its benchmark file: the rules of the tiny
    preset's DAG (Snakemake's own job table), each with as many jobs."""
    listed = snakemake(finished_tiny, "-n", "--forceall", "--configfile", "config/tiny.yaml")
    assert listed.returncode == 0, listed.stderr[-3000:]
    table = listed.stdout[listed.stdout.index("Job stats:"):].split("\n\n")[0].splitlines()[3:-1]
    expected = {row.split()[0]: int(row.split()[1]) for row in table if row.split()[0] != "all"}
    config = yaml.safe_load((finished_tiny / "config" / "tiny.yaml").read_text())
    rules = rule_times(job_times([finished_tiny / "benchmarks" / "tiny", finished_tiny / "benchmarks" / "data"]),
                       Plan.from_config(config))
    assert dict(zip(rules["rule"], rules["jobs"])) == expected


@pytest.mark.slow
def test_every_training_evaluation_and_simulation_job_kept_its_clock(finished_tiny):
    """Each such job of the tiny run wrote its clock (grasprepro --job-clock): a set-up, then as many images, trials or
    epochs as the plan's job table gives it, and `grasprepro overheads` derives every figure from them."""
    from grasprepro.plan.jobtimes import clock_times, with_clocks
    from grasprepro.plan.overheads import START_KINDS, derive_overheads

    plan = Plan.from_config(yaml.safe_load((finished_tiny / "config" / "tiny.yaml").read_text()))
    jobs = with_clocks(job_times([finished_tiny / "benchmarks" / "tiny"]), clock_times([finished_tiny / "logs" / "tiny"]))
    clocked = jobs.dropna(subset=["units"]).set_index(["stage", "job"])
    expected = {(job.stage, job.name): (job.units, job.unit) for job in plan.jobs if job.units is not None}
    assert {rule for rule in plan.rules if plan.rule(rule).jobs and plan.rule(rule).jobs[0].units is not None} == {
        "train", "evaluate", "baseline", "simulate_chunk"}
    assert {key: (int(row.units), row.unit) for key, row in clocked.iterrows()} == expected
    assert (clocked["set_up_cpu_s"] > 0).all() and (clocked["set_up_s"] >= clocked["set_up_cpu_s"] * 0.4).all()
    overheads = derive_overheads(jobs, plan)
    assert {"training", "evaluation", "centre baseline"} <= set(overheads.process_start) <= set(START_KINDS)


@pytest.mark.slow
def test_one_precision_decision_is_read_by_every_training_and_timing_and_shown_in_every_row(finished_tiny):
    """The run's precision.json (here the forced training.bf16: false) is what each checkpoint records; every accuracy
    row of a trained network carries it beside the evaluation's own dtype, and so do the tables and the timing."""
    import json

    import pandas as pd

    from grasprepro.evaluate.summary import BASELINE
    from grasprepro.models.checkpoints import load_checkpoint
    from grasprepro.train.precision_decision import load_decision

    results = finished_tiny / "results" / "tiny"
    decision = load_decision(results / layout.PRECISION.format())
    assert (decision.setting, decision.dtype, decision.figures) == ("false", "float32", None)
    line = decision.describe()
    for model in ("grcnn", "grattnet-3-7"):
        recorded = load_checkpoint(results / layout.BEST.format(dataset="tiny-cornell", split="image", model=model, fold=0,
                                                                seed=0))["provenance"]
        assert (recorded["dtype"], recorded["precision"], recorded["train_precision"]) == ("float32", line, line)
    accuracy = pd.read_csv(results / layout.ACCURACY.format(), keep_default_na=False)
    trained = accuracy[accuracy["model"] != BASELINE]
    assert set(trained["prov_train_precision"]) == {line} and set(trained["prov_train_dtype"]) == {"float32"}
    assert set(trained["prov_dtype"]) == {"float32"} and set(accuracy[accuracy["model"] == BASELINE]["prov_train_dtype"]) == {""}
    table = pd.read_csv(results / layout.TABLE_CSV.format(name="table2"), keep_default_na=False)
    assert "float32" in set(table["train_dtypes"])
    notes = (results / layout.TABLE_NOTES.format(name="table2")).read_text()
    assert "every network here trained in float32" in notes
    timing = json.loads((results / layout.TIMING.format(dataset="tiny-cornell", model="grcnn")).read_text())
    assert timing["provenance"]["train_precision"] == line and "the run's decision" in timing["provenance"]["precision"]


@pytest.mark.slow
def test_interrupted_run_resumes_and_matches_an_uninterrupted_one(tmp_path, finished_tiny):
    a = finished_tiny
    b = workflow_copy(tmp_path / "b")
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", "config/tiny.yaml"],
                            cwd=b, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    first_run = b / "results/tiny/train/tiny-cornell/image/grcnn/fold0/seed0/last.pt"
    deadline = time.monotonic() + 600
    while not first_run.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, "the run finished before it could be interrupted"
    os.killpg(proc.pid, signal.SIGKILL)  # a crash: no clean-up by Snakemake
    proc.wait(timeout=60)
    dataset_marker = b / "resources/datasets/tiny-cornell/synthetic.yaml"
    assert dataset_marker.exists()
    before = dataset_marker.stat().st_mtime_ns

    # after a crash Snakemake's lock is left behind: --unlock, then the same command again
    assert snakemake(b, "--unlock", "--configfile", "config/tiny.yaml").returncode == 0
    resumed = snakemake(b, "--cores", "2", "--configfile", "config/tiny.yaml")
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert dataset_marker.stat().st_mtime_ns == before, "finished jobs were run again"
    for rel in METRIC_FILES:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel


def rule_blocks() -> dict[str, str]:
    """Each ``rule <name>:`` block of workflow/rules/*.smk, by rule name."""
    blocks: dict[str, str] = {}
    for smk in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        name = None
        for line in smk.read_text().splitlines():
            if line.startswith("rule "):
                name = line.split()[1].rstrip(":")
                blocks[name] = ""
            elif name and line and not line[0].isspace():
                name = None
            elif name:
                blocks[name] += line + "\n"
    return blocks


def test_every_rule_declares_log_benchmark_env_threads_and_resources():
    """The per-rule time split of the README comes from benchmark files: every rule writes one."""
    blocks = rule_blocks()
    assert {"train", "evaluate", "time_inference", "simulate_chunk", "splits", "dataset_record"} <= set(blocks)
    for name, body in blocks.items():
        for directive in ("log:", "benchmark:", "conda:", "threads:", "resources:"):
            assert f"    {directive}" in body, f"rule {name} lacks {directive}"
