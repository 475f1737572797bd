"""Job times of a workflow run: every job's benchmark file, per job and summed per stage.

Snakemake writes one TSV per job under ``benchmarks/<preset>/<stage>/`` (the preset's jobs) and
``benchmarks/data/`` (the datasets, shared by presets), with columns ``s``, ``h:m:s``, ``max_rss``,
``cpu_time``, .... :func:`job_times` reads them all; :func:`stage_times` sums them per stage
folder (jobs, job wall seconds summed, the longest job, CPU seconds summed, peak memory). Wall seconds grow with whatever else the machine runs; CPU seconds much less so, which
makes them the figure to compare between a loaded and a quiet run. The README's tables of
time per rule are copies of what ``grasprepro job-times`` writes.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import pandas as pd

from grasprepro import GraspReproError

JOB_COLUMNS = ("stage", "job", "s", "cpu_s", "max_rss_mb")
STAGE_COLUMNS = ("stage", "jobs", "job_s_sum", "longest_job_s", "cpu_s_sum", "max_rss_mb")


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


def stage_times(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per stage: number of jobs, their wall seconds summed, the longest job, CPU seconds summed and the peak memory."""
    grouped = jobs.groupby("stage", sort=True)
    out = pd.DataFrame({"jobs": grouped.size(), "job_s_sum": grouped["s"].sum(), "longest_job_s": grouped["s"].max(),
                        "cpu_s_sum": grouped["cpu_s"].sum(), "max_rss_mb": grouped["max_rss_mb"].max()}).reset_index()
    return out[list(STAGE_COLUMNS)]
