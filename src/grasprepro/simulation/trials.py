"""Grasp trials as the paper describes them (its Table 5).

A trial drops ``n_objects`` objects at random (seeded), then repeats an attempt
until the table is clear or the trial fails:

1. park the arm out of view, let the objects settle, take objects whose centre
   left the workspace off the table (counted as *lost*), render RGB-D;
2. the policy predicts grasps; the best one is mapped to the world;
3. the grasp is executed (pre-grasp, descend, close, lift, hold); if an object is
   held it is removed from the world, otherwise the failure is classified
   (:mod:`grasprepro.simulation.failures`) and the scene is left as it is.

A trial *fails* when five successive attempts fail (the paper's "the same object
could not be grasped within five successive attempts"; the policy may aim at a
different object on each re-render). Otherwise it ends when no object is left on
the table. Each trial runs in its own physics client seeded by
``SeedSequence([seed, trial_index])``, so a trial's outcome depends only on
``(n_objects, seed, trial_index, policy)`` and the same seed gives identical rows.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from grasprepro.data.scene import Camera
from grasprepro.grasp import GraspRectangle
from grasprepro.simulation import environment as env
from grasprepro.simulation.execute import ExecutionConfig, WorldGrasp, execute_grasp
from grasprepro.simulation.failures import AttemptEvidence, classify_failure, target_is_under
from grasprepro.simulation.mapping import centre_pixel, rectangle_to_world
from grasprepro.simulation.policy import Policy
from grasprepro.simulation.robot import GRIPPER_MAX_OPENING

#: Successive failed attempts after which a trial fails.
MAX_SUCCESSIVE_FAILURES = 5
#: Width (metres, across the jaw axis) of the footprint the open gripper sweeps: the finger size.
FINGER_SIZE = 0.022
#: Thickness of one finger (metres); the footprint is the opening plus both fingers long.
FINGER_THICKNESS = 0.012

ATTEMPT_COLUMNS = [
    "n_objects", "seed", "trial", "policy", "attempt", "successive_attempt", "objects_left",
    "grasp_x_px", "grasp_y_px", "grasp_angle_rad", "grasp_length_px", "grasp_width_px", "grasp_quality",
    "tcp_x", "tcp_y", "tcp_z", "jaw_axis_rad", "requested_opening_m", "opening_m",
    "target", "held", "success", "failure_type", "failure_rule",
    "approach_contacts", "grasp_contacts", "lost", "tcp_error_mm",
]
TRIAL_COLUMNS = [
    "n_objects", "seed", "trial", "policy", "success", "end", "attempts", "successes",
    "objects_grasped", "objects_lost", "slippage", "occlusion", "recognition",
]


@dataclass
class TrialTimings:
    """Wall seconds per attempt and per trial, gathered outside the result tables (which stay deterministic)."""

    attempt_seconds: list[float] = field(default_factory=list)
    trial_seconds: list[float] = field(default_factory=list)
    setup_seconds: list[float] = field(default_factory=list)


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """The generator that draws trial `trial`'s objects and drops."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(trial)]))


def _names(world: env.TrialWorld, bodies, extra: dict[int, str]) -> str:
    return ";".join(sorted(world.objects.get(b) or extra.get(b, str(b)) for b in bodies))


def _rect_columns(rect: GraspRectangle | None) -> dict:
    if rect is None:
        return dict.fromkeys(["grasp_x_px", "grasp_y_px", "grasp_angle_rad", "grasp_length_px", "grasp_width_px", "grasp_quality"], np.nan)
    return {
        "grasp_x_px": rect.x, "grasp_y_px": rect.y, "grasp_angle_rad": rect.angle,
        "grasp_length_px": rect.length, "grasp_width_px": rect.width, "grasp_quality": rect.quality,
    }


def _grasp_columns(grasp: WorldGrasp | None) -> dict:
    if grasp is None:
        return dict.fromkeys(["tcp_x", "tcp_y", "tcp_z", "jaw_axis_rad", "requested_opening_m", "opening_m"], np.nan)
    return {
        "tcp_x": grasp.position[0], "tcp_y": grasp.position[1], "tcp_z": grasp.position[2],
        "jaw_axis_rad": grasp.axis_angle, "requested_opening_m": grasp.requested_opening, "opening_m": grasp.opening,
    }


def run_attempt(world: env.TrialWorld, policy: Policy, config: ExecutionConfig) -> dict:
    """Render, predict, execute and classify one attempt; removes held objects. Returns the attempt's columns."""
    frame = env.render_world(world)
    grasps = policy.predict(frame.rgb, frame.depth, frame.camera)
    rect = grasps[0] if grasps else None
    grasp = target = None
    under = False
    approach: set[int] = set()
    contacts: set[int] = set()
    held: tuple[int, ...] = ()
    tcp_error = np.nan
    if rect is not None:
        grasp = rectangle_to_world(rect, frame.depth, frame.camera, env.TABLE_HEIGHT, config)
        px, py = centre_pixel(rect, frame.depth.shape)
        seen = int(frame.segmentation[py, px])
        target = seen if seen in world.objects else None
        if target is not None:
            under = target_is_under(
                world.client, target, world.objects, grasp.position[:2], grasp.axis_angle,
                grasp.opening + 2 * FINGER_THICKNESS, FINGER_SIZE,
            )
        record = execute_grasp(world.robot, grasp, set(world.objects), env.TABLE_HEIGHT, config)
        approach, contacts, held = record.approach_contacts, record.grasp_contacts, record.held_bodies
        tcp_error = record.reached_error * 1000
    evidence = AttemptEvidence(
        has_grasp=rect is not None, target=target,
        requested_opening=grasp.requested_opening if grasp else 0.0, max_opening=GRIPPER_MAX_OPENING,
        target_under=under, approach_contacts=frozenset(approach), grasp_contacts=frozenset(contacts), held=held,
    )
    failure = classify_failure(evidence)
    row = {
        **_rect_columns(rect), **_grasp_columns(grasp),
        "target": world.objects.get(target, "") if target is not None else "",
        "approach_contacts": _names(world, approach, {}),
        "grasp_contacts": _names(world, contacts, {}),
        "success": failure is None,
        "failure_type": failure[0].value if failure else "",
        "failure_rule": failure[1] if failure else "",
        "tcp_error_mm": tcp_error,
    }
    row["held"] = ";".join(sorted(env.remove_bodies(world, held)))
    env.park_and_settle(world)
    row["lost"] = ";".join(sorted(env.remove_bodies(world, env.lost_objects(world))))
    return row


def prepare_world(n_objects: int, seed: int, trial: int, camera: Camera | None = None) -> tuple[env.TrialWorld, list[str]]:
    """A trial's world after the drop: settled, objects outside the workspace removed (their names returned)."""
    world = env.build_world(n_objects, trial_rng(seed, trial), camera)
    try:
        env.park_and_settle(world)
        return world, env.remove_bodies(world, env.lost_objects(world))
    except BaseException:
        world.close()
        raise


def run_trial(n_objects: int, seed: int, trial: int, policy: Policy, policy_name: str,
              camera: Camera | None = None, config: ExecutionConfig = ExecutionConfig(),
              timings: TrialTimings | None = None) -> tuple[list[dict], dict]:
    """One trial: its attempt rows and its trial row."""
    started = time.perf_counter()
    world, lost = prepare_world(n_objects, seed, trial, camera)
    try:
        if timings is not None:
            timings.setup_seconds.append(time.perf_counter() - started)
        rows: list[dict] = []
        successive = 0
        while world.objects and successive < MAX_SUCCESSIVE_FAILURES:
            attempt_started = time.perf_counter()
            left = len(world.objects)
            row = run_attempt(world, policy, config)
            rows.append({
                "n_objects": n_objects, "seed": seed, "trial": trial, "policy": policy_name,
                "attempt": len(rows) + 1, "successive_attempt": successive + 1, "objects_left": left, **row,
            })
            successive = 0 if row["success"] else successive + 1
            lost.extend(filter(None, row["lost"].split(";")))
            if timings is not None:
                timings.attempt_seconds.append(time.perf_counter() - attempt_started)
    finally:
        world.close()
    if timings is not None:
        timings.trial_seconds.append(time.perf_counter() - started)
    failed = successive >= MAX_SUCCESSIVE_FAILURES
    types = [r["failure_type"] for r in rows]
    trial_row = {
        "n_objects": n_objects, "seed": seed, "trial": trial, "policy": policy_name,
        "success": not failed, "end": "five_failures" if failed else "cleared",
        "attempts": len(rows), "successes": sum(r["success"] for r in rows),
        "objects_grasped": sum(len(r["held"].split(";")) for r in rows if r["held"]),
        "objects_lost": len(lost),
        "slippage": types.count("slippage"), "occlusion": types.count("occlusion"), "recognition": types.count("recognition"),
    }
    return rows, trial_row


def run_trials(n_objects: int, trials: int, policy: Policy, seed: int, policy_name: str = "heuristic",
               first_trial: int = 0, camera: Camera | None = None, config: ExecutionConfig = ExecutionConfig(),
               timings: TrialTimings | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Run trials ``first_trial .. first_trial + trials - 1``; returns (attempts_df, trials_df)."""
    if n_objects < 1 or trials < 1:
        raise ValueError(f"need at least one object and one trial, got n_objects={n_objects}, trials={trials}")
    attempt_rows, trial_rows = [], []
    for trial in range(first_trial, first_trial + trials):
        rows, trial_row = run_trial(n_objects, seed, trial, policy, policy_name, camera, config, timings)
        attempt_rows.extend(rows)
        trial_rows.append(trial_row)
    return (pd.DataFrame(attempt_rows, columns=ATTEMPT_COLUMNS), pd.DataFrame(trial_rows, columns=TRIAL_COLUMNS))


def first_attempt_view(n_objects: int, seed: int, trial: int, policy: Policy, camera: Camera | None = None):
    """Rebuild a trial's scene and return what its first attempt saw: the rendering and the policy's grasps."""
    world, _ = prepare_world(n_objects, seed, trial, camera)
    try:
        frame = env.render_world(world)
    finally:
        world.close()
    return frame, policy.predict(frame.rgb, frame.depth, frame.camera)
