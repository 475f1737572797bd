"""Job times of a workflow run: every job's benchmark file, per job and summed per stage.

Snakemake writes one TSV per job under ``benchmarks/<preset>/<stage>/`` (the preset's jobs) and
``benchmarks/data/`` (the datasets, shared by presets), with columns ``s``, ``h:m:s``, ``max_rss``,
``cpu_time``, .... :func:`job_times` reads them all; :func:`stage_times` sums them per stage
folder (jobs, job wall seconds summed, the longest job, CPU seconds summed, peak memory), and
:func:`rule_times` the same per workflow rule, each job's rule read from the preset's job table
(:meth:`grasprepro.plan.plan.Plan.rule_of_benchmark`: the rule of the job that writes the file). Wall seconds grow with whatever else the machine runs; CPU seconds much less so, which
makes them the figure to compare between a loaded and a quiet run. The README's tables of
time per rule are copies of what ``grasprepro job-times`` writes.

With ``--clocks``, each job's row also gets what the job measured of itself (:mod:`grasprepro.machine.jobclock`,
``<stage>/<job>.clock.json`` under the run's log folders): its set-up (process start to its first unit of work) and
its work (the phases that counted units: images, trials, epochs), in wall and CPU seconds, with the units
(:data:`CLOCK_COLUMNS`); a job without a clock leaves them empty.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import pandas as pd

from grasprepro import GraspReproError
from grasprepro.layout import CLOCK_SUFFIX
from grasprepro.plan.plan import Plan

JOB_COLUMNS = ("stage", "job", "s", "cpu_s", "max_rss_mb")
CLOCK_COLUMNS = ("set_up_s", "set_up_cpu_s", "work_s", "work_cpu_s", "units", "unit")
STAGE_COLUMNS = ("stage", "jobs", "job_s_sum", "longest_job_s", "cpu_s_sum", "max_rss_mb")
RULE_COLUMNS = ("rule", "jobs", "job_s_sum", "cpu_s_sum", "cpu_s_mean", "longest_job_s", "max_rss_mb")


def job_times(folders: Sequence[str | os.PathLike]) -> pd.DataFrame:
    """One row per benchmark file (``<stage>/<job>.tsv`` or ``<job>.tsv``) under `folders`: stage, job, seconds, MB."""
    files = []
    for folder in map(Path, folders):
        found = sorted(folder.glob("*.tsv")) + sorted(folder.glob("*/*.tsv"))
        if not found:
            raise GraspReproError(f"{folder}: no benchmark files (<stage>/<job>.tsv) found")
        files += found
    rows = []
    for path in files:
        frame = pd.read_csv(path, sep="\t")
        if "s" not in frame.columns or frame.empty:
            raise GraspReproError(f"{path}: not a benchmark file (no 's' column or no row)")
        last = frame.iloc[-1]
        rows.append({"stage": path.parent.name, "job": path.stem, "s": float(last["s"]),
                     "cpu_s": pd.to_numeric(last.get("cpu_time", float("nan")), errors="coerce"),
                     "max_rss_mb": pd.to_numeric(last.get("max_rss", float("nan")), errors="coerce")})
    return pd.DataFrame(rows, columns=JOB_COLUMNS)


def clock_row(record: dict, source: str) -> dict:
    """A job clock's set-up and work (the phases that counted units, which must count one kind of unit)."""
    from grasprepro.machine.jobclock import SET_UP, phase

    set_up = phase(record, SET_UP)
    work = [p for p in record["phases"] if p["units"] is not None]
    units = {p["unit"] for p in work}
    if len(units) > 1:
        raise GraspReproError(f"{source}: its phases count units of {len(units)} kinds ({', '.join(sorted(units))})")
    nan = float("nan")
    return {"set_up_s": set_up["wall_s"] if set_up else nan, "set_up_cpu_s": set_up["cpu_s"] if set_up else nan,
            "work_s": sum(p["wall_s"] for p in work) if work else nan,
            "work_cpu_s": sum(p["cpu_s"] for p in work) if work else nan,
            "units": sum(p["units"] for p in work) if work else nan, "unit": units.pop() if units else ""}


def clock_times(folders: Sequence[str | os.PathLike]) -> pd.DataFrame:
    """One row per job clock (``<stage>/<job>.clock.json``) under `folders`: stage, job and :data:`CLOCK_COLUMNS`."""
    from grasprepro.machine.jobclock import read_clock

    rows = []
    for folder in map(Path, folders):
        found = sorted(folder.glob(f"*{CLOCK_SUFFIX}")) + sorted(folder.glob(f"*/*{CLOCK_SUFFIX}"))
        if not found:
            raise GraspReproError(f"{folder}: no job clocks (<stage>/<job>{CLOCK_SUFFIX}) found")
        for path in found:
            rows.append({"stage": path.parent.name, "job": path.name[: -len(CLOCK_SUFFIX)],
                         **clock_row(read_clock(path), str(path))})
    return pd.DataFrame(rows, columns=["stage", "job", *CLOCK_COLUMNS])


def with_clocks(jobs: pd.DataFrame, clocks: pd.DataFrame) -> pd.DataFrame:
    """The job rows with their clocks' columns; a clock of a job without a benchmark file is an error naming it."""
    keys = set(zip(jobs["stage"], jobs["job"]))
    orphans = [f"{stage}/{job}" for stage, job in zip(clocks["stage"], clocks["job"]) if (stage, job) not in keys]
    if orphans:
        raise GraspReproError(f"job clocks without a benchmark file: {', '.join(orphans[:5])}"
                              + (f" and {len(orphans) - 5} more" if len(orphans) > 5 else ""))
    return jobs.merge(clocks, on=["stage", "job"], how="left")[[*JOB_COLUMNS, *CLOCK_COLUMNS]]


def stage_times(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per stage: number of jobs, their wall seconds summed, the longest job, CPU seconds summed and the peak memory."""
    grouped = jobs.groupby("stage", sort=True)
    out = pd.DataFrame({"jobs": grouped.size(), "job_s_sum": grouped["s"].sum(), "longest_job_s": grouped["s"].max(),
                        "cpu_s_sum": grouped["cpu_s"].sum(), "max_rss_mb": grouped["max_rss_mb"].max()}).reset_index()
    return out[list(STAGE_COLUMNS)]


def rule_times(jobs: pd.DataFrame, plan: Plan) -> pd.DataFrame:
    """Per rule: number of jobs, their wall and CPU seconds summed, the mean CPU seconds, the longest job, the peak
    memory; each job's rule is that of the job of `plan` that writes its benchmark file (an error names a file no job
    of the plan writes)."""
    named = jobs.assign(rule=[plan.rule_of_benchmark(stage, job) for stage, job in zip(jobs["stage"], jobs["job"])])
    grouped = named.groupby("rule", sort=True)
    out = pd.DataFrame({"jobs": grouped.size(), "job_s_sum": grouped["s"].sum(), "cpu_s_sum": grouped["cpu_s"].sum(),
                        "cpu_s_mean": grouped["cpu_s"].mean(), "longest_job_s": grouped["s"].max(),
                        "max_rss_mb": grouped["max_rss_mb"].max()}).reset_index()
    return out[list(RULE_COLUMNS)]


def write_job_times(folders: Sequence[str | os.PathLike], clocks: Sequence[str | os.PathLike] | None,
                    jobs_out: str | os.PathLike, stages_out: str | os.PathLike, rules_out: str | os.PathLike | None = None,
                    preset: str | os.PathLike | None = None) -> str:
    """``grasprepro job-times``: the run's jobs (with their clocks, when `clocks` names the log folders), their sums
    per stage and, with `rules_out`, per rule of `preset`'s job table, as CSVs; returns the per-stage (or per-rule)
    table as text."""
    from grasprepro.atomic import atomic_path
    from grasprepro.plan.trace import validate_preset
    from grasprepro.yamlfile import read_yaml

    if rules_out is not None and preset is None:
        raise GraspReproError("--rules-out needs --preset: the preset's job table tells each benchmark file's rule")
    jobs = job_times(folders)
    if clocks:
        jobs = with_clocks(jobs, clock_times(clocks))
    stages = stage_times(jobs)
    outputs = [(jobs, jobs_out), (stages, stages_out)]
    rules = None
    if rules_out is not None:
        config = read_yaml(preset, "preset")
        validate_preset(config, str(preset))
        rules = rule_times(jobs, Plan.from_config(config))
        outputs.append((rules, rules_out))
    for frame, path in outputs:
        with atomic_path(path) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.2f")
    return (stages if rules is None else rules).to_string(index=False, float_format=lambda v: f"{v:.1f}")
