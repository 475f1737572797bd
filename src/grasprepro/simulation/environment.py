"""The grasp-trial world: table, UR5 + gripper, dropped objects and the overhead camera.

Objects, their dynamics, the drop-and-settle routine and the camera come from
:mod:`grasprepro.data.scene`. The UR5 stands on the table at ``ROBOT_BASE`` facing the
workspace; before every rendering it is parked with its shoulder turned away
(``PARK_POSE``), outside the camera's view.
"""

from __future__ import annotations

import importlib.metadata
import math
from dataclasses import dataclass, field

import numpy as np
import pybullet as pb

from grasprepro.data import scene
from grasprepro.simulation.robot import READY_POSE, Robot, load_robot

#: Base of the UR5 (metres) and its heading: it faces +y, towards the workspace centred on the origin.
ROBOT_BASE = (0.0, -0.45, 0.0)
ROBOT_YAW = math.pi / 2
#: The ready pose turned half a revolution about the shoulder: the arm points away from the table.
PARK_POSE = (READY_POSE[0] + math.pi, *READY_POSE[1:])
#: Objects whose centre leaves this square (half side, metres) are taken off the table as lost.
WORKSPACE_HALF_SIDE = 0.2
#: Objects are dropped at random in this square (half side, metres) around the origin.
DROP_HALF_SIDE = 0.12
TABLE_HEIGHT = 0.0
#: The table's colour: a light grey inside the range of the synthetic training images' tables (grey 0.72-0.92,
#: grasprepro.data.synthetic.TABLE_GREY), so a CNN trained on them sees the table it was trained on.
TABLE_COLOR = (0.82, 0.82, 0.80, 1.0)
#: Times an object that rolled out of the workspace during the drop is dropped again.
REDROP_ROUNDS = 3


@dataclass
class TrialWorld:
    """One physics client holding a trial: the robot, the table and the remaining objects (body id → name)."""

    client: int
    robot: Robot
    table: int
    camera: scene.Camera
    objects: dict[int, str] = field(default_factory=dict)

    def close(self) -> None:
        """Disconnect the physics client."""
        pb.disconnect(physicsClientId=self.client)


def build_world(n_objects: int, rng: np.random.Generator, camera: scene.Camera | None = None) -> TrialWorld:
    """A fresh client with the table, the parked robot and `n_objects` dropped from `rng`'s draws."""
    client = scene.connect()
    table = scene.add_table(client, TABLE_COLOR)
    robot = load_robot(client, ROBOT_BASE, ROBOT_YAW)
    robot.reset_arm(PARK_POSE)
    robot.reset_gripper(0.0)
    specs = [scene.sample_object_spec(rng) for _ in range(n_objects)]
    bodies = scene.drop_objects(client, specs, rng, half_extent=DROP_HALF_SIDE)
    world = TrialWorld(client, robot, table, camera or scene.Camera(), {b: s.name for b, s in zip(bodies, specs)})
    redrop_lost(world, dict(zip(bodies, specs)), rng)
    return world


def redrop_lost(world: TrialWorld, specs: dict[int, scene.ObjectSpec], rng: np.random.Generator, rounds: int = REDROP_ROUNDS) -> None:
    """Drop again, above the pile, objects that rolled out of the workspace while settling (at most `rounds` times)."""
    for _ in range(rounds):
        lost = lost_objects(world)
        if not lost:
            return
        for body in lost:
            spec = specs.pop(body)
            remove_bodies(world, [body])
            x, y = rng.uniform(-DROP_HALF_SIDE, DROP_HALF_SIDE, 2)
            orientation = pb.getQuaternionFromEuler(rng.uniform(-math.pi, math.pi, 3).tolist())
            top = max((pb.getAABB(b, physicsClientId=world.client)[1][2] for b in world.objects), default=0.0)
            new = scene.spawn_object(world.client, spec, [float(x), float(y), top + 0.1], orientation)
            world.objects[new] = spec.name
            specs[new] = spec
        scene.settle(world.client, sorted(world.objects))


def setup_record(camera: scene.Camera, config) -> dict:
    """The fixed parts of a trial world, for the JSON written beside the results."""
    from dataclasses import asdict

    from grasprepro.simulation.execute import TIME_STEP
    from grasprepro.simulation.robot import GRIPPER_MAX_OPENING, ur5_urdf_path

    return {
        "camera": camera.as_dict(),
        "robot": {
            "urdf": "example-robot-data " + importlib.metadata.version("example-robot-data") + ": " + ur5_urdf_path().name,
            "base_position": list(ROBOT_BASE), "base_yaw": ROBOT_YAW, "park_pose": list(PARK_POSE),
            "gripper_max_opening": GRIPPER_MAX_OPENING,
        },
        "execution": asdict(config),
        "time_step": TIME_STEP,
        "table_height": TABLE_HEIGHT,
        "table_color": list(TABLE_COLOR),
        "drop_half_side": DROP_HALF_SIDE,
        "workspace_half_side": WORKSPACE_HALF_SIDE,
        "pybullet_api_version": pb.getAPIVersion(),
    }


def park_and_settle(world: TrialWorld, max_steps: int = 240) -> None:
    """Park the arm out of view (releasing whatever it touched), close the jaws there, let the objects rest.

    The arm is teleported first, so an object still between the jaws is left where
    it was and falls, as if the gripper had opened.
    """
    world.robot.reset_arm(PARK_POSE)
    world.robot.reset_gripper(0.0)
    scene.settle(world.client, sorted(world.objects), max_steps=max_steps)


def remove_bodies(world: TrialWorld, bodies) -> list[str]:
    """Take bodies out of the world; returns their names."""
    names = []
    for body in bodies:
        names.append(world.objects.pop(body))
        pb.removeBody(body, physicsClientId=world.client)
    return names


def lost_objects(world: TrialWorld) -> list[int]:
    """Objects whose centre has left the workspace square or dropped below the table."""
    lost = []
    for body in sorted(world.objects):
        (x, y, z), _ = pb.getBasePositionAndOrientation(body, physicsClientId=world.client)
        if abs(x) > WORKSPACE_HALF_SIDE or abs(y) > WORKSPACE_HALF_SIDE or z < TABLE_HEIGHT - 0.05:
            lost.append(body)
    return lost


def render_world(world: TrialWorld) -> scene.Rendering:
    """Render the workspace (the arm must be parked first)."""
    return scene.render(world.client, world.camera)
