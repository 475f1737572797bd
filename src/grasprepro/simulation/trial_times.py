"""Benchmark of the grasp trials: wall seconds per attempt and per trial for each number of objects.

Run as ``python -m grasprepro.simulation.trial_times [--objects 1 5 10 15] [--trials 3]``.
It prints the measured figures and the projected wall time of ``--projection-trials``
trials per N (default: the paper's number of trials, claim ``t5.sim.trials`` of
``paper_tables/claims.yaml``) on one core and split over ``--cores`` parallel jobs.
Timings live here, never in the trial CSVs, which must stay identical for a given seed.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from grasprepro.atomic import write_text_atomic
from grasprepro.simulation.policy import make_policy
from grasprepro.simulation.trials import TrialTimings, run_trials

TRIALS_CLAIM = "t5.sim.trials"


def claimed_trials(claims_path: str = "paper_tables/claims.yaml") -> int:
    """The paper's trials per number of objects, from its claim."""
    from grasprepro.report.claims import load_claims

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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m grasprepro.simulation.trial_times", description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, nargs="+", default=[1, 5, 10, 15])
    parser.add_argument("--trials", type=int, default=3, help="trials per number of objects")
    parser.add_argument("--policy", default="heuristic")
    parser.add_argument("--seed", type=int, default=2025)
    parser.add_argument("--cores", type=int, default=os.cpu_count() or 1, help="parallel jobs for the projection")
    parser.add_argument("--projection-trials", type=int, default=None,
                        help=f"trials per N to project the wall time of (default: claim {TRIALS_CLAIM} of paper_tables/claims.yaml)")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args(argv)
    trials = args.projection_trials or claimed_trials()
    load_before = os.getloadavg()
    rows = [bench_one(n, args.trials, args.policy, args.seed) for n in args.objects]
    print(f"grasp-trial benchmark, policy {args.policy}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, one trial at a time")
    print(f"load average before: {' '.join(f'{v:.2f}' for v in load_before)}, after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"{'N':>3} {'trials':>6} {'attempts':>8} {'succ':>5} {'s/attempt':>10} {'s/trial':>8} {'cpu s/trial':>11} "
          f"{'setup s':>8} {'max s/trial':>11}")
    for r in rows:
        print(f"{r['n_objects']:>3} {r['trials']:>6} {r['attempts']:>8} {r['successes']:>5} {r['s_per_attempt']:>10.3f} "
              f"{r['s_per_trial']:>8.2f} {r['cpu_s_per_trial']:>11.2f} {r['setup_s_per_trial']:>8.2f} {r['max_s_per_trial']:>11.2f}")
    one_core, parallel = projected_minutes(rows, args.cores, trials)
    cpu_one, cpu_parallel = projected_minutes(rows, args.cores, trials, "cpu_s_per_trial")
    print(f"projection ({trials} trials per N = {trials * len(rows)} trials): "
          f"wall {one_core:.1f} min on one core, {parallel:.1f} min on {args.cores} parallel jobs; "
          f"CPU {cpu_one:.1f} min, {cpu_parallel:.1f} min on {args.cores} cores")
    if args.json:
        record = {"policy": args.policy, "seed": args.seed, "cores": args.cores, "rows": rows, "projection_trials": trials,
                  "projected_minutes_one_core": one_core, "projected_minutes_parallel": parallel,
                  "projected_cpu_minutes": cpu_one, "load_average_before": load_before}
        write_text_atomic(args.json, json.dumps(record, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
