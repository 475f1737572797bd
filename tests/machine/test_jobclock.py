"""A job's own clock (grasprepro --job-clock): phases with their CPU and wall seconds, read back by job-times."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from grasprepro import GraspReproError
from grasprepro.cli import command_of, main
from grasprepro.machine import jobclock
from grasprepro.plan.jobtimes import CLOCK_COLUMNS, clock_row, clock_times, with_clocks

ROOT = Path(__file__).resolve().parents[2]


def busy(seconds: float) -> None:
    """Spin the CPU for `seconds` of process CPU time."""
    end = time.process_time() + seconds
    while time.process_time() < end:
        pass


def test_phases_hold_their_own_seconds_and_the_set_up_counts_from_the_process_start():
    jobclock.reset()
    try:
        busy(0.05)
        jobclock.mark(jobclock.SET_UP)
        busy(0.2)
        jobclock.mark("images", 4, "image")
        record = jobclock.clock_record("evaluate")
    finally:
        jobclock.reset()
    set_up, images = record["phases"]
    assert (set_up["phase"], images["phase"], images["units"], images["unit"]) == ("set-up", "images", 4, "image")
    assert set_up["cpu_s"] >= 0.05  # since the process started: the interpreter, the imports of this test run, the spin
    assert 0.2 <= images["cpu_s"] < 0.2 + 0.1 and images["wall_s"] >= images["cpu_s"] - 0.01
    assert record["cpu_s"] == pytest.approx(set_up["cpu_s"] + images["cpu_s"] + record["rest"]["cpu_s"], abs=1e-3)
    assert record["wall_from"] == jobclock.PROCESS_START and record["wall_s"] >= record["cpu_s"] / 4  # 4 threads at most
    assert record["max_rss_mb"] > 10


def test_units_without_their_name_are_refused():
    with pytest.raises(GraspReproError, match="counts 3 units but does not say of what"):
        jobclock.mark("images", 3)


def test_the_subcommand_is_found_after_the_clock_option():
    assert command_of(["--job-clock", "a.json", "train", "--x"]) == "train"
    assert command_of(["evaluate"]) == "evaluate" and command_of(["--version"]) is None


def test_a_fresh_command_writes_its_clock_only_when_it_succeeds(tmp_path):
    """`grasprepro --job-clock F cost ...` in its own interpreter: the clock counts from that process's start."""
    clock = tmp_path / "c.json"
    run = subprocess.run([sys.executable, "-c", "import sys; from grasprepro.cli import main; sys.exit(main())",
                          "--job-clock", str(clock), "splits", "--help"], capture_output=True, text=True)
    assert run.returncode == 0 and not clock.exists()  # --help exits before the command runs: no clock
    spec = tmp_path / "none.yaml"
    assert main(["--job-clock", str(clock), "cost", str(spec)]) == 2 and not clock.exists()  # a failed command
    ok = subprocess.run([sys.executable, "-c", "import sys; from grasprepro.cli import main; sys.exit(main())",
                         "--job-clock", str(clock), "cost", "config/tiny.yaml", "--overheads", "none"],
                        capture_output=True, text=True, cwd=ROOT)
    assert ok.returncode == 0, ok.stderr
    record = json.loads(clock.read_text())
    assert record["command"] == "cost" and record["phases"] == [] and record["wall_s"] >= record["cpu_s"] * 0.4 > 0


def record(phases, command="evaluate"):
    return {"format_version": jobclock.FORMAT_VERSION, "command": command, "cpu_s": 9.0, "wall_s": 10.0,
            "wall_from": jobclock.PROCESS_START, "max_rss_mb": 100.0, "phases": phases, "rest": {"cpu_s": 0, "wall_s": 0}}


def phase(name, cpu, wall, units=None, unit=None):
    return {"phase": name, "cpu_s": cpu, "wall_s": wall, "units": units, "unit": unit}


def test_a_clock_row_is_its_set_up_and_the_phases_that_counted_units():
    row = clock_row(record([phase("set-up", 3.0, 4.0), phase("images", 2.0, 2.5, 4, "image"), phase("x", 1, 1)]), "f")
    assert row == {"set_up_s": 4.0, "set_up_cpu_s": 3.0, "work_s": 2.5, "work_cpu_s": 2.0, "units": 4, "unit": "image"}
    with pytest.raises(GraspReproError, match="f: its phases count units of 2 kinds"):
        clock_row(record([phase("a", 1, 1, 1, "image"), phase("b", 1, 1, 1, "trial")]), "f")


def test_job_times_joins_each_jobs_clock_and_names_a_clock_without_a_benchmark(tmp_path):
    logs = tmp_path / "logs"
    (logs / "evaluate").mkdir(parents=True)
    (logs / "evaluate" / "a.clock.json").write_text(json.dumps(record([phase("set-up", 3.0, 4.0),
                                                                       phase("images", 2.0, 2.5, 4, "image")])))
    (logs / "evaluate" / "a.log").write_text("not a clock\n")
    clocks = clock_times([logs])
    jobs = pd.DataFrame({"stage": ["evaluate", "evaluate"], "job": ["a", "b"], "s": [7.0, 1.0], "cpu_s": [6.0, 1.0],
                         "max_rss_mb": [1.0, 1.0]})
    joined = with_clocks(jobs, clocks)
    assert list(joined.columns[-len(CLOCK_COLUMNS):]) == list(CLOCK_COLUMNS)
    assert joined.loc[0, "set_up_cpu_s"] == 3.0 and joined.loc[0, "units"] == 4 and pd.isna(joined.loc[1, "units"])
    with pytest.raises(GraspReproError, match="job clocks without a benchmark file: evaluate/a"):
        with_clocks(jobs.iloc[1:], clocks)
    (logs / "evaluate" / "b.clock.json").write_text("{}")
    with pytest.raises(GraspReproError, match="b.clock.json: not a job clock file"):
        clock_times([logs])
    with pytest.raises(GraspReproError, match="no job clocks"):
        clock_times([tmp_path / "empty"])
