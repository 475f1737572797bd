"""What a preset's grasp trials cost: wall seconds per attempt and per trial for each number of objects, measured here.

``grasprepro trial-times [--objects 1 5 10 15] [--trials 3]`` (:func:`trial_times`) prints the measured figures and
the projected wall time of ``--projection-trials`` trials per N (default: the paper's number of trials, claim
``t5.sim.trials`` of ``paper_tables/claims.yaml``) on one core and split over ``--cores`` parallel jobs.
Timings live here, never in the trial CSVs, which must stay identical for a given seed.
"""

from __future__ import annotations

import json
import os
import platform
import time

import numpy as np

from grasprepro.atomic import write_text_atomic
from grasprepro.layout import CLAIMS_FILE
from grasprepro.paper.claims import load_claims
from grasprepro.simulation.policy import make_policy
from grasprepro.simulation.trials import TrialTimings, run_trials

TRIALS_CLAIM = "t5.sim.trials"


def claimed_trials(claims_path: str = CLAIMS_FILE) -> int:
    """The paper's trials per number of objects, from its claim."""
    claims = {c.id: c for c in load_claims(claims_path)}
    return int(claims[TRIALS_CLAIM].claimed)


def bench_one(n_objects: int, trials: int, policy_spec: str, seed: int) -> dict:
    """Run `trials` trials with `n_objects` objects and return their timing figures."""
    timings = TrialTimings()
    started, cpu_started = time.perf_counter(), time.process_time()
    attempts, trial_rows = run_trials(n_objects, trials, make_policy(policy_spec), seed, policy_name=policy_spec, timings=timings)
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu_started
    return {
        "n_objects": n_objects, "trials": trials, "attempts": len(attempts),
        "successes": int(attempts["success"].sum()), "trials_ok": int(trial_rows["success"].sum()),
        "wall_s": wall, "cpu_s_per_trial": cpu / trials,
        "s_per_attempt": float(np.mean(timings.attempt_seconds)) if timings.attempt_seconds else float("nan"),
        "s_per_trial": float(np.mean(timings.trial_seconds)),
        "setup_s_per_trial": float(np.mean(timings.setup_seconds)),
        "max_s_per_trial": float(np.max(timings.trial_seconds)),
    }


def projected_minutes(rows: list[dict], cores: int, trials: int, key: str = "s_per_trial") -> tuple[float, float]:
    """Minutes of `trials` trials per N on one core and on `cores` parallel jobs, from per-trial `key` seconds."""
    one_core = sum(trials * row[key] for row in rows) / 60
    return one_core, one_core / cores


def trial_times(objects: list[int], trials: int, policy: str, seed: int, cores: int, projection_trials: int | None,
                json_out: str | None = None) -> list[str]:
    """Time `trials` trials of `policy` at each number of `objects`; the report's lines (the figures, and the
    projection of `projection_trials` trials per N, default the paper's, on one core and on `cores` parallel jobs);
    with `json_out`, the figures as JSON too."""
    projected = projection_trials or claimed_trials()
    load_before = os.getloadavg()
    rows = [bench_one(n, trials, policy, seed) for n in objects]
    lines = [f"grasp-trial benchmark, policy {policy}, {platform.processor() or platform.machine()}, "
             f"{os.cpu_count()} cores, one trial at a time",
             f"load average before: {' '.join(f'{v:.2f}' for v in load_before)}, after: "
             f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}",
             f"{'N':>3} {'trials':>6} {'attempts':>8} {'succ':>5} {'s/attempt':>10} {'s/trial':>8} {'cpu s/trial':>11} "
             f"{'setup s':>8} {'max s/trial':>11}"]
    for r in rows:
        lines.append(f"{r['n_objects']:>3} {r['trials']:>6} {r['attempts']:>8} {r['successes']:>5} "
                     f"{r['s_per_attempt']:>10.3f} {r['s_per_trial']:>8.2f} {r['cpu_s_per_trial']:>11.2f} "
                     f"{r['setup_s_per_trial']:>8.2f} {r['max_s_per_trial']:>11.2f}")
    one_core, parallel = projected_minutes(rows, cores, projected)
    cpu_one, cpu_parallel = projected_minutes(rows, cores, projected, "cpu_s_per_trial")
    lines.append(f"projection ({projected} trials per N = {projected * len(rows)} trials): "
                 f"wall {one_core:.1f} min on one core, {parallel:.1f} min on {cores} parallel jobs; "
                 f"CPU {cpu_one:.1f} min, {cpu_parallel:.1f} min on {cores} cores")
    if json_out:
        record = {"policy": policy, "seed": seed, "cores": cores, "rows": rows, "projection_trials": projected,
                  "projected_minutes_one_core": one_core, "projected_minutes_parallel": parallel,
                  "projected_cpu_minutes": cpu_one, "load_average_before": load_before}
        write_text_atomic(json_out, json.dumps(record, indent=2) + "\n")
    return lines
