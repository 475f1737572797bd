"""Job times of a workflow run: every rule's benchmark file, per job and summed per rule.

Snakemake writes one TSV per job under ``benchmarks/<preset>/<rule>/`` (columns ``s``,
``h:m:s``, ``max_rss``, ...). :func:`job_times` reads them all; :func:`rule_times` sums them per
rule (jobs, job wall seconds summed, the longest job, peak memory). The README's tables of
time per rule are copies of what ``grasprepro job-times`` writes.
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from grasprepro import GraspReproError

JOB_COLUMNS = ("rule", "job", "s", "max_rss_mb")
RULE_COLUMNS = ("rule", "jobs", "job_s_sum", "longest_job_s", "max_rss_mb")


def job_times(folder: str | os.PathLike) -> pd.DataFrame:
    """One row per benchmark file under `folder` (``<rule>/<job>.tsv``): rule, job, wall seconds, peak MB."""
    folder = Path(folder)
    files = sorted(folder.glob("*/*.tsv"))
    if not files:
        raise GraspReproError(f"{folder}: no benchmark files (<rule>/<job>.tsv) found")
    rows = []
    for path in files:
        frame = pd.read_csv(path, sep="\t")
        if "s" not in frame.columns or frame.empty:
            raise GraspReproError(f"{path}: not a benchmark file (no 's' column or no row)")
        rss = frame["max_rss"].iloc[-1] if "max_rss" in frame.columns else float("nan")
        rows.append({"rule": path.parent.name, "job": path.stem, "s": float(frame["s"].iloc[-1]),
                     "max_rss_mb": pd.to_numeric(rss, errors="coerce")})
    return pd.DataFrame(rows, columns=JOB_COLUMNS)


def rule_times(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per rule: number of jobs, their wall seconds summed, the longest job and the peak memory."""
    grouped = jobs.groupby("rule", sort=True)
    out = pd.DataFrame({"jobs": grouped.size(), "job_s_sum": grouped["s"].sum(), "longest_job_s": grouped["s"].max(),
                        "max_rss_mb": grouped["max_rss_mb"].max()}).reset_index()
    return out[list(RULE_COLUMNS)]
