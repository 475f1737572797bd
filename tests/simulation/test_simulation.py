"""PyBullet UR5 grasp trials: environment, IK, grasp execution, failure rules, determinism, summary, CLI."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pandas as pd
import pybullet as pb
import pytest
import torch
from probe import modules_after_main

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data import scene
from grasprepro.grasp import GraspRectangle
from grasprepro.metrics import wilson_interval
from grasprepro.simulation import environment as env
from grasprepro.simulation.execute import ExecutionConfig
from grasprepro.simulation.failures import AttemptEvidence, FailureType, classify_failure
from grasprepro.simulation.mapping import rectangle_to_world
from grasprepro.simulation.policy import HeuristicPolicy, describe_policy, make_policy, policy_provenance
from grasprepro.simulation.robot import GRIPPER_MAX_OPENING, READY_POSE, combined_urdf_text, ur5_urdf_path
from grasprepro.simulation.summary import SAME_RATE_CI_METHOD, attempt_interval, read_results, summarise
from grasprepro.simulation.trials import run_attempt, run_trials


@dataclass(frozen=True)
class FixedPolicy:
    """A policy that always proposes the same image grasp."""

    rect: GraspRectangle

    def predict(self, rgb, depth, camera):
        return [self.rect]


@pytest.fixture(autouse=True)
def robot_cache(tmp_path_factory, monkeypatch):
    """Generated robot files go to a temporary folder, not the user's cache."""
    monkeypatch.setenv("GRASPREPRO_CACHE", str(tmp_path_factory.getbasetemp() / "robot-cache"))


@pytest.fixture
def empty_world():
    world = env.build_world(0, np.random.default_rng(0))
    yield world
    world.close()


def add_box(world: env.TrialWorld, half_extents=(0.02, 0.045, 0.025), position=(0.03, 0.02)) -> int:
    spec = scene.ObjectSpec("box", dims=half_extents, color=(0.2, 0.5, 0.8, 1.0))
    body = scene.spawn_object(world.client, spec, [position[0], position[1], half_extents[2] + 0.002], [0, 0, 0, 1])
    world.objects[body] = spec.name
    env.park_and_settle(world)
    return body


def test_combined_urdf_uses_stl_visuals_and_carries_the_gripper():
    assert ur5_urdf_path().name == "ur5_robot.urdf"
    robot = ET.fromstring(combined_urdf_text())
    meshes = [m.get("filename") for m in robot.iter("mesh")]
    assert meshes and all(m.endswith(".stl") and not m.startswith("package://") for m in meshes)
    joints = {j.get("name"): j for j in robot.findall("joint")}
    assert joints["tool0_gripper_joint"].find("parent").get("link") == "tool0"
    assert joints["finger_left_joint"].get("type") == joints["finger_right_joint"].get("type") == "prismatic"


def test_environment_builds_with_the_arm_out_of_view():
    world = env.build_world(2, np.random.default_rng(5))
    try:
        assert len(world.robot.arm_joints) == 6 and len(world.objects) == 2
        frame = env.render_world(world)
        assert frame.depth.shape == (world.camera.height, world.camera.width)
        assert np.isfinite(frame.depth).all()
        assert not (frame.segmentation == world.robot.body).any()
        assert set(np.unique(frame.segmentation)) >= set(world.objects)
        for body in world.objects:
            (x, y, z), _ = pb.getBasePositionAndOrientation(body, physicsClientId=world.client)
            assert abs(x) <= env.WORKSPACE_HALF_SIDE and abs(y) <= env.WORKSPACE_HALF_SIDE and z > 0
    finally:
        world.close()


def test_ik_reaches_targets_within_5_mm(empty_world):
    robot = empty_world.robot
    rng = np.random.default_rng(1)
    for _ in range(10):
        target = np.array([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(0.005, 0.3)])
        yaw = rng.uniform(-math.pi / 2, math.pi / 2)
        robot.reset_arm(robot.solve_ik(target, yaw, seed=READY_POSE))
        position, orientation = robot.tcp_pose()
        assert np.linalg.norm(position - target) < 0.005
        z_axis = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:, 2]
        assert z_axis[2] < -0.999


def test_gear_coupled_fingers_centre_an_off_centre_box(empty_world):
    box = add_box(empty_world, half_extents=(0.02, 0.02, 0.02), position=(0.0, 0.0))
    robot = empty_world.robot
    # yaw 0: the jaws open along world y; the TCP is 12 mm off the box centre along that axis
    robot.reset_arm(robot.solve_ik((0.0, 0.012, 0.015), 0.0, seed=READY_POSE))
    robot.reset_gripper(GRIPPER_MAX_OPENING)
    robot.command_gripper(0.0)
    for _ in range(240):
        pb.stepSimulation(physicsClientId=empty_world.client)
    left, right = robot.finger_positions()
    assert abs(left - right) < 1e-3
    assert left + right == pytest.approx(0.04, abs=3e-3)
    (_, y, _), _ = pb.getBasePositionAndOrientation(box, physicsClientId=empty_world.client)
    assert y == pytest.approx(0.012, abs=3e-3)


def test_heuristic_grasps_a_single_box(empty_world):
    box = add_box(empty_world)
    row = run_attempt(empty_world, HeuristicPolicy(), ExecutionConfig())
    assert row["success"], row
    assert row["failure_type"] == "" and row["held"] == row["target"] == "box-2.0x4.5x2.5"
    assert box not in empty_world.objects
    assert abs(row["requested_opening_m"] - (0.04 + 2 * HeuristicPolicy().margin)) < 0.008


def test_grasp_at_empty_table_is_a_recognition_failure(empty_world):
    box = add_box(empty_world)
    camera = empty_world.camera
    x, y, _ = camera.world_to_pixel((-0.15, -0.12, 0.0))
    row = run_attempt(empty_world, FixedPolicy(GraspRectangle(x, y, 0.0, 60.0, 25.0)), ExecutionConfig())
    assert not row["success"]
    assert (row["failure_type"], row["failure_rule"]) == ("recognition", "off_object")
    assert box in empty_world.objects


def test_rectangle_maps_to_the_world_point_and_opening():
    camera = scene.Camera()
    depth = np.full((camera.height, camera.width), 0.5, dtype=np.float32)
    x, y, _ = camera.world_to_pixel((0.05, -0.04, 0.05))
    metres_per_px = camera.metres_per_pixel(0.5)
    grasp = rectangle_to_world(GraspRectangle(x, y, math.pi / 6, 0.06 / metres_per_px, 20.0), depth, camera)
    assert np.allclose(grasp.position[:2], (0.05, -0.04), atol=2e-3)
    assert grasp.surface_height == pytest.approx(0.05, abs=1e-6)
    assert grasp.requested_opening == pytest.approx(0.06, rel=1e-6)
    assert grasp.axis_angle == pytest.approx(math.pi / 6, abs=1e-6)
    wide = rectangle_to_world(GraspRectangle(x, y, 0.0, 0.2 / metres_per_px, 20.0), depth, camera)
    assert wide.opening == GRIPPER_MAX_OPENING and wide.requested_opening == pytest.approx(0.2)


def _evidence(**changes) -> AttemptEvidence:
    base = dict(has_grasp=True, target=7, requested_opening=0.05, max_opening=0.1, target_under=False,
                approach_contacts=frozenset(), grasp_contacts=frozenset(), held=())
    return AttemptEvidence(**{**base, **changes})


@pytest.mark.parametrize("changes, expected", [
    (dict(held=(7,)), None),
    (dict(has_grasp=False), (FailureType.RECOGNITION, "no_grasp")),
    (dict(target=None, grasp_contacts=frozenset({3})), (FailureType.RECOGNITION, "off_object")),
    (dict(requested_opening=0.12, grasp_contacts=frozenset({7})), (FailureType.RECOGNITION, "too_wide")),
    (dict(target_under=True, grasp_contacts=frozenset({7})), (FailureType.OCCLUSION, "under_object")),
    (dict(approach_contacts=frozenset({7, 3})), (FailureType.OCCLUSION, "approach_collision")),
    (dict(approach_contacts=frozenset({7})), (FailureType.SLIPPAGE, "lost_grip")),
    (dict(grasp_contacts=frozenset({7, 3})), (FailureType.SLIPPAGE, "lost_grip")),
    (dict(grasp_contacts=frozenset({3})), (FailureType.SLIPPAGE, "touched_other")),
    (dict(), (FailureType.RECOGNITION, "missed")),
])
def test_failure_rules_in_order(changes, expected):
    assert classify_failure(_evidence(**changes)) == expected


def test_same_seed_gives_identical_results():
    first = run_trials(2, 1, HeuristicPolicy(), seed=3)
    again = run_trials(2, 1, HeuristicPolicy(), seed=3)
    for a, b in zip(first, again):
        assert a.to_csv(index=False) == b.to_csv(index=False)
    attempts, trials = first
    assert len(trials) == 1 and trials.loc[0, "attempts"] == len(attempts) >= 2 - trials.loc[0, "objects_lost"]


def test_a_simulation_chunk_imports_matplotlib_only_for_its_figure(tmp_path):
    """A chunk without ``--figure`` (the workflow's every chunk but the first) does not pay matplotlib's import."""
    argv = ["simulate", "--objects", "1", "--trials", "1", "--policy", "heuristic", "--seed", "20"]
    assert modules_after_main([*argv, "--out", str(tmp_path / "a.csv")], ["matplotlib"]) == {"matplotlib": False}
    with_figure = [*argv, "--out", str(tmp_path / "b.csv"), "--figure", str(tmp_path / "b.png")]
    assert modules_after_main(with_figure, ["matplotlib"]) == {"matplotlib": True}
    assert (tmp_path / "b.png").stat().st_size > 1000


def test_cli_runs_chunks_and_summarises_them(tmp_path):
    for chunk in (0, 1):
        out = tmp_path / f"n1_c{chunk}.csv"
        assert main(["simulate", "--objects", "1", "--trials", "1", "--first-trial", str(chunk), "--policy", "heuristic",
                     "--seed", "20", "--out", str(out)]) == 0
        assert (tmp_path / f"n1_c{chunk}.attempts.csv").is_file() and (tmp_path / f"n1_c{chunk}.setup.json").is_file()
    inputs = [str(tmp_path / "n1_c0.csv"), str(tmp_path / "n1_c1.csv")]
    setups = [str(tmp_path / "n1_c0.setup.json"), str(tmp_path / "n1_c1.setup.json")]
    summary_csv = tmp_path / "summary.csv"
    assert main(["simulate-summary", "--inputs", *inputs, "--setups", *setups, "--out", str(summary_csv),
                 "--figure-dir", str(tmp_path / "fig")]) == 0
    summary = pd.read_csv(summary_csv)
    attempts, trials = read_results(inputs)
    assert summary.loc[0, "trials"] == 2 and summary.loc[0, "attempts"] == len(attempts)
    low, high = wilson_interval(int(attempts["success"].sum()), len(attempts))
    assert (summary.loc[0, "ci_low"], summary.loc[0, "ci_high"]) == pytest.approx((low, high))
    assert (tmp_path / "fig" / "heuristic_n1.png").stat().st_size > 1000
    # the policy's provenance: a heuristic, trained on nothing, not synthetic
    assert summary.loc[0, "policy_architecture"] == "heuristic" and not summary.loc[0, "prov_synthetic"]
    # where the trials ran: the simulation run's own provenance block, carried into the summary
    from grasprepro.provenance import Provenance, git_commit

    run = Provenance.from_dict(json.loads((tmp_path / "n1_c0.setup.json").read_text())["provenance"])
    assert run.device == "cpu" and run.torch_version == torch.__version__ and not run.datasets
    assert summary.loc[0, "prov_device"] == "cpu" and summary.loc[0, "prov_torch"] == torch.__version__
    assert summary.loc[0, "prov_commit"] == git_commit() == run.git_commit
    assert main(["simulate-summary", "--inputs", inputs[0], inputs[0], "--setups", *setups, "--out", str(summary_csv)]) == 2


def test_summary_counts_failures_and_rates():
    trials = pd.DataFrame({
        "policy": ["heuristic"] * 3, "n_objects": [5, 5, 1], "seed": [1, 1, 1], "trial": [0, 1, 0],
        "success": [True, False, True], "objects_lost": [0, 1, 0], "attempts": [2, 2, 2], "successes": [1, 1, 1],
    })
    attempts = pd.DataFrame({
        "policy": ["heuristic"] * 6, "n_objects": [5, 5, 5, 5, 1, 1],
        "success": [True, False, False, True, False, True],
        "failure_type": ["", "slippage", "occlusion", "", "recognition", ""],
    })
    heuristic = {"policy_source": "heuristic", **describe_policy("heuristic", "metric"),
                 "provenance": policy_provenance("heuristic").as_dict(), "runs": []}
    summary = summarise(trials, attempts, {"heuristic": heuristic}).set_index("n_objects")
    assert summary.loc[5, ["trials", "trial_successes", "attempts", "successes", "slippage", "occlusion", "recognition",
                           "objects_lost"]].tolist() == [2, 1, 4, 2, 1, 1, 0, 1]
    assert summary.loc[1, "success_rate"] == 0.5
    # Wilson 95% for 2 of 4, by hand: centre (2 + z²/2)/(4 + z²) = 0.5, half-width z/(4 + z²)·sqrt(1 + z²/4)
    z = 1.959963984540054
    half = z / (4 + z * z) * (1 + z * z / 4) ** 0.5
    assert (summary.loc[5, "ci_low"], summary.loc[5, "ci_high"]) == pytest.approx((0.5 - half, 0.5 + half))
    assert (0.5 - half, 0.5 + half) == pytest.approx((0.1500, 0.8500), abs=1e-4)
    assert summary.loc[5, "ci_method"] == "Wilson 95% over attempts: assumes independent attempts (the paper's method)"
    # both 5-object trials succeeded once in two attempts, so every resample of whole trials has the rate 2 of 4 and a
    # bootstrap would give [0.5, 0.5]: the interval is instead Wilson's for a share of 0.5 of the 2 trials (1 of 2)
    one_of_two = (0.5 - z / (2 + z * z) * (0.5 + z * z / 4) ** 0.5, 0.5 + z / (2 + z * z) * (0.5 + z * z / 4) ** 0.5)
    assert one_of_two == pytest.approx(wilson_interval(1, 2))
    assert (summary.loc[5, "attempt_ci_lo"], summary.loc[5, "attempt_ci_hi"]) == pytest.approx(one_of_two)
    assert summary.loc[5, "attempt_ci_method"] == SAME_RATE_CI_METHOD
    # trials that differ: the bootstrap over trials, with its width
    low, high, method = attempt_interval([1, 2, 0, 3], [2, 2, 1, 3])
    assert method.startswith("bootstrap over trials (whole trials with their attempts), 10,000") and low < 6 / 8 < high
    bad = trials.assign(successes=[2, 1, 1])  # the trial rows must add up to the attempt rows
    with pytest.raises(GraspReproError, match="the trials count 4 attempts and 3 successes, the attempt rows 4 and 2"):
        summarise(bad, attempts, {"heuristic": heuristic})


def test_checkpoint_policy_errors_name_the_file(tmp_path):
    with pytest.raises(GraspReproError, match="missing.pt: no such checkpoint"):
        make_policy(str(tmp_path / "missing.pt"))
    garbage = tmp_path / "model.pt"
    garbage.write_bytes(b"not a checkpoint")
    with pytest.raises(GraspReproError, match="model.pt"):
        make_policy(str(garbage))


def test_a_cnn_policys_trials_carry_the_precision_its_checkpoint_trained_in(tmp_path):
    from grasprepro.data.transforms import ViewSettings
    from grasprepro.models.checkpoints import CheckpointHeader, save_checkpoint
    from grasprepro.models.postprocess import PostSettings
    from grasprepro.models.spec import ModelSpec
    from grasprepro.provenance import Provenance

    spec = ModelSpec("ggcnn", width_mult=0.25)
    trained = CheckpointHeader(spec, ViewSettings(224, 64), PostSettings(), "scale150",
                               Provenance(dtype="bfloat16", precision="auto: bfloat16 (mocked)", train_dtype="bfloat16",
                                          train_precision="auto: bfloat16 (mocked)"))
    save_checkpoint(tmp_path / "best.pt", trained, spec.build())
    provenance = policy_provenance(str(tmp_path / "best.pt"))
    assert (provenance.dtype, provenance.train_dtype, provenance.train_precision) == (
        "float32", "bfloat16", "auto: bfloat16 (mocked)")
    assert policy_provenance("heuristic").train_dtype == ""
