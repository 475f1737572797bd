"""`grasprepro job-times`: benchmark files summed per rule, hand-checked."""

from __future__ import annotations

import pandas as pd
import pytest

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.timing.jobtimes import job_times, stage_times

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


def test_a_folder_without_benchmarks_is_a_clear_error(tmp_path):
    with pytest.raises(GraspReproError, match="no benchmark files"):
        job_times([tmp_path])
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "y.tsv").write_text("a\tb\n1\t2\n")
    with pytest.raises(GraspReproError, match="y.tsv: not a benchmark file"):
        job_times([tmp_path])
