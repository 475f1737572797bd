"""One chunk of seeded grasp trials (the workflow's ``simulate_chunk`` rule): a policy's trials at one number of
objects, written as one row per trial, one per attempt, and the chunk's setup (the camera, robot and motion settings,
the policy and its provenance). A chunk's trials are those of the whole run from `first_trial` on: every trial is
seeded by the run's seed and its own index, so chunks of one run add up to the run."""

from __future__ import annotations

import json
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.data.scene import Camera
from grasprepro.machine import jobclock
from grasprepro.simulation.environment import setup_record
from grasprepro.simulation.execute import ExecutionConfig
from grasprepro.simulation.policy import describe_policy, make_policy, policy_provenance
from grasprepro.simulation.summary import attempts_path_for
from grasprepro.simulation.trials import run_trials


def _positive(name: str, value: int) -> None:
    if value < 1:
        raise GraspReproError(f"{name} must be at least 1, got {value}")


def simulate_chunk(objects: int, trials: int, policy_spec: str, seed: int, out: str | Path, policy_scale: str = "metric",
                   policy_name: str | None = None, first_trial: int = 0, attempts_out: str | Path | None = None,
                   setup_out: str | Path | None = None, figure: str | Path | None = None) -> str:
    """``grasprepro simulate``: `trials` trials of `policy_spec` (``heuristic`` or a checkpoint) with `objects` objects
    from trial `first_trial` on, written to `out` (attempts and setup beside it unless given); returns the line to
    report."""
    _positive("--objects", objects)
    _positive("--trials", trials)
    if first_trial < 0:
        raise GraspReproError(f"--first-trial must be 0 or more, got {first_trial}")
    policy = make_policy(policy_spec, policy_scale)
    camera, config = Camera(), ExecutionConfig()
    name = policy_name or policy_spec
    jobclock.mark(jobclock.SET_UP)
    attempts, rows = run_trials(objects, trials, policy, seed, policy_name=name, first_trial=first_trial, camera=camera,
                                config=config)
    jobclock.mark("trials", trials, "trial")
    out = Path(out)
    attempts_out = Path(attempts_out) if attempts_out else attempts_path_for(out)
    setup_out = Path(setup_out) if setup_out else out.with_name(f"{out.stem}.setup.json")
    with atomic_path(attempts_out) as tmp:
        attempts.to_csv(tmp, index=False)
    setup = {"policy": name, "policy_source": policy_spec, **describe_policy(policy_spec, policy_scale),
             "provenance": policy_provenance(policy_spec).as_dict(),
             "objects": objects, "seed": seed, "first_trial": first_trial, "trials": trials,
             **setup_record(camera, config)}
    write_text_atomic(setup_out, json.dumps(setup, indent=2) + "\n")
    if figure:
        from grasprepro.simulation.figure import trial_scene_figure  # here: matplotlib costs a chunk 0.7 s to import

        trial_scene_figure(objects, seed, first_trial, policy, figure)
    with atomic_path(out) as tmp:
        rows.to_csv(tmp, index=False)
    return f"{len(rows)} trials, {len(attempts)} attempts, {int(attempts['success'].sum())} successful -> {out}"
