"""PyBullet scenes shared by the synthetic datasets and the grasp trials.

A scene is a ground plane ("table") at z = 0, objects dropped onto it and left to
settle, and an overhead RGB-D camera. Objects are primitives of six kinds with random
dimensions, pybullet_data's random_urdfs and a few named meshes at a random
``globalScaling``, each in a random colour or a procedural two-colour texture (PNG
files written once per process in a temporary folder), all graspable by a 10 cm
parallel-jaw gripper. Everything runs in DIRECT mode with
TinyRenderer, so it is headless and deterministic for a given seed.

Camera frame (OpenCV convention): x right, y down, z forward along the optical
axis. The depth returned by :func:`render` is metric z-depth along that axis.
"""

from __future__ import annotations

import hashlib
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as pb
import pybullet_data

from grasprepro import GraspReproError

#: Named meshes shipped in pybullet_data, with the globalScaling range that keeps each graspable by a 10 cm gripper.
NAMED_MESH_SCALES = {
    "duck_vhacd.urdf": (0.6, 1.0),
    "teddy_vhacd.urdf": (0.55, 0.9),
    "objects/mug.urdf": (0.5, 0.75),
    "jenga/jenga.urdf": (0.7, 1.1),
    "lego/lego.urdf": (1.0, 2.0),
}
NAMED_MESHES = tuple(NAMED_MESH_SCALES)
#: Meshes whose visual has texture coordinates (the others show a texture as one flat colour).
TEXTURED_MESHES = ("duck_vhacd.urdf", "jenga/jenga.urdf")
PRIMITIVES = ("box", "cylinder", "capsule", "sphere", "plate", "bar")
N_RANDOM_URDFS = 1000
#: globalScaling of pybullet_data's random_urdfs (at scale 1 their middle extent is 4-13 cm, median 10 cm).
RANDOM_URDF_SCALE = (0.45, 0.85)
#: How often each source is drawn: the named meshes are few, so they are drawn rarely.
SOURCE_WEIGHTS = {"primitive": 0.45, "random_urdf": 0.45, "named": 0.10}
TEXTURE_PATTERNS = ("stripes", "checker", "noise")
#: Side (pixels) of the procedural texture images.
TEXTURE_SIZE = 64


@dataclass(frozen=True)
class Texture:
    """A procedural two-colour texture: the object's colour and `color`, laid out by `pattern`."""

    pattern: str  # "stripes" | "checker" | "noise"
    period: float  # stripe or checker period, or noise blob size, in texture pixels
    angle_deg: float  # stripe direction
    color: tuple[float, float, float]
    seed: int  # noise


@dataclass(frozen=True)
class ObjectSpec:
    """What to spawn: a primitive with its dimensions (metres) or a scaled URDF from pybullet_data, with its look."""

    kind: str  # "box" | "plate" | "bar" (boxes: half extents) | "cylinder" | "capsule" (radius, length) | "sphere" (radius) | "urdf"
    dims: tuple[float, ...] = ()
    urdf: str = ""
    color: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)
    mass: float = 0.1
    scale: float = 1.0  # globalScaling of a URDF
    texture: Texture | None = None

    @property
    def name(self) -> str:
        if self.kind == "urdf":
            return Path(self.urdf).stem + ("" if self.scale == 1.0 else f"-s{self.scale:.2f}")
        return f"{self.kind}-" + "x".join(f"{d * 100:.1f}" for d in self.dims)

    @property
    def shape(self) -> str:
        """One token naming the shape or mesh, without sizes (e.g. ``box``, ``duck_vhacd``, ``random_urdf_042``)."""
        if self.kind != "urdf":
            return self.kind
        if self.urdf.startswith("random_urdfs/"):
            return f"random_urdf_{Path(self.urdf).stem}"
        return Path(self.urdf).stem


def _primitive_dims(kind: str, rng: np.random.Generator) -> tuple[float, ...]:
    """Random dimensions (metres) of a primitive whose narrowest side fits a 10 cm gripper with room to spare."""
    if kind == "box":
        dims = (rng.uniform(0.012, 0.035), rng.uniform(0.02, 0.07), rng.uniform(0.01, 0.03))  # half extents
    elif kind == "plate":
        dims = (rng.uniform(0.02, 0.035), rng.uniform(0.03, 0.06), rng.uniform(0.005, 0.009))
    elif kind == "bar":
        dims = (rng.uniform(0.008, 0.015), rng.uniform(0.05, 0.08), rng.uniform(0.008, 0.015))
    elif kind == "cylinder":
        dims = (rng.uniform(0.012, 0.035), rng.uniform(0.03, 0.12))  # radius, length
    elif kind == "capsule":
        dims = (rng.uniform(0.01, 0.025), rng.uniform(0.02, 0.09))  # radius, length
    else:
        dims = (rng.uniform(0.015, 0.035),)  # sphere radius
    return tuple(round(float(d), 4) for d in dims)


def _sample_texture(rng: np.random.Generator) -> Texture:
    pattern = TEXTURE_PATTERNS[rng.integers(len(TEXTURE_PATTERNS))]
    color = tuple(float(c) for c in rng.uniform(0.05, 1.0, 3).round(3))
    return Texture(pattern, round(float(rng.uniform(6.0, 24.0)), 2), round(float(rng.uniform(0.0, 180.0)), 1), color,
                   int(rng.integers(2**31)))


def sample_object_spec(
    rng: np.random.Generator, sources: tuple[str, ...] = ("primitive", "random_urdf", "named"), random_urdf: int | None = None,
) -> ObjectSpec:
    """Draw one object: a primitive of random kind and size, a scaled random_urdf, or a scaled named mesh.

    Sources are drawn with :data:`SOURCE_WEIGHTS`; primitives and the meshes with texture
    coordinates get a procedural texture half of the time, every object a random colour.
    `random_urdf`, when given, is the random_urdf used if that source is drawn (the draws
    from `rng` are the same either way).
    """
    unknown = [s for s in sources if s not in SOURCE_WEIGHTS]
    if unknown or not sources:
        raise GraspReproError(f"unknown object sources {unknown or sources!r}; expected some of {', '.join(SOURCE_WEIGHTS)}")
    weights = np.array([SOURCE_WEIGHTS[s] for s in sources])
    source = sources[int(rng.choice(len(sources), p=weights / weights.sum()))]
    color = (*(float(c) for c in rng.uniform(0.15, 0.95, 3).round(3)), 1.0)
    texture = _sample_texture(rng) if rng.random() < 0.5 else None
    if source == "random_urdf":
        i = int(rng.integers(N_RANDOM_URDFS))
        i = i if random_urdf is None else int(random_urdf) % N_RANDOM_URDFS
        scale = round(float(rng.uniform(*RANDOM_URDF_SCALE)), 3)
        return ObjectSpec("urdf", urdf=f"random_urdfs/{i:03d}/{i:03d}.urdf", color=color, scale=scale)
    if source == "named":
        urdf = NAMED_MESHES[rng.integers(len(NAMED_MESHES))]
        scale = round(float(rng.uniform(*NAMED_MESH_SCALES[urdf])), 3)
        return ObjectSpec("urdf", urdf=urdf, color=color, scale=scale, texture=texture if urdf in TEXTURED_MESHES else None)
    kind = PRIMITIVES[rng.integers(len(PRIMITIVES))]
    return ObjectSpec(kind, dims=_primitive_dims(kind, rng), color=color, texture=texture)


def texture_image(texture: Texture, base: tuple[float, ...], size: int = TEXTURE_SIZE) -> np.ndarray:
    """The RGB uint8 image (size x size) of a texture over the base colour `base`."""
    ys, xs = np.mgrid[0:size, 0:size].astype(np.float64)
    if texture.pattern == "stripes":
        a = math.radians(texture.angle_deg)
        second = (np.floor((xs * math.cos(a) + ys * math.sin(a)) / texture.period) % 2).astype(bool)
    elif texture.pattern == "checker":
        second = ((np.floor(xs / texture.period) + np.floor(ys / texture.period)) % 2).astype(bool)
    elif texture.pattern == "noise":
        cells = max(2, int(round(size / texture.period)))
        coarse = np.random.default_rng(texture.seed).random((cells + 1, cells + 1))
        idx = (np.arange(size) * cells // size)
        second = coarse[np.ix_(idx, idx)] > 0.5
    else:
        raise GraspReproError(f"unknown texture pattern {texture.pattern!r}; expected one of {', '.join(TEXTURE_PATTERNS)}")
    colors = np.array([base[:3], texture.color]) * 255.0
    return np.round(colors[second.astype(np.int64)]).astype(np.uint8)


_TEXTURE_DIR: tempfile.TemporaryDirectory | None = None


def texture_file(texture: Texture, base: tuple[float, ...]) -> Path:
    """A PNG of the texture in this process's temporary folder (written once, named by its content)."""
    global _TEXTURE_DIR
    import cv2

    if _TEXTURE_DIR is None:
        _TEXTURE_DIR = tempfile.TemporaryDirectory(prefix="grasprepro-textures-")
    image = texture_image(texture, base)
    path = Path(_TEXTURE_DIR.name) / f"{hashlib.md5(image.tobytes()).hexdigest()}.png"
    if not path.exists():
        if not cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
            raise GraspReproError(f"{path}: cannot write texture image")
    return path


def connect() -> int:
    """A new headless physics client with gravity and pybullet_data on the search path."""
    client = pb.connect(pb.DIRECT)
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    return client


#: The table's colour unless told otherwise (the grasp trials use it).
TABLE_COLOR = (0.55, 0.55, 0.52, 1.0)


def add_table(client: int, color: tuple[float, float, float, float] = TABLE_COLOR) -> int:
    """The ground plane at z = 0, untextured, in `color` (a neutral grey by default)."""
    plane = pb.loadURDF("plane.urdf", physicsClientId=client)
    pb.changeVisualShape(plane, -1, rgbaColor=color, textureUniqueId=-1, physicsClientId=client)
    return plane


def _primitive_shapes(client: int, spec: ObjectSpec, color) -> tuple[int, int]:
    """Collision and visual shape ids of a primitive spec."""
    if spec.kind in ("box", "plate", "bar"):
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=spec.dims, physicsClientId=client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=spec.dims, rgbaColor=color, physicsClientId=client)
    elif spec.kind in ("cylinder", "capsule"):
        geom = pb.GEOM_CYLINDER if spec.kind == "cylinder" else pb.GEOM_CAPSULE
        col = pb.createCollisionShape(geom, radius=spec.dims[0], height=spec.dims[1], physicsClientId=client)
        vis = pb.createVisualShape(geom, radius=spec.dims[0], length=spec.dims[1], rgbaColor=color, physicsClientId=client)
    elif spec.kind == "sphere":
        col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=spec.dims[0], physicsClientId=client)
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=spec.dims[0], rgbaColor=color, physicsClientId=client)
    else:
        raise GraspReproError(f"unknown object kind {spec.kind!r}")
    return col, vis


def spawn_object(client: int, spec: ObjectSpec, position, orientation) -> int:
    """Create the body of `spec` at a pose, with its colour or texture; returns its body id."""
    color = (1.0, 1.0, 1.0, 1.0) if spec.texture is not None else spec.color  # a texture carries the colour itself
    if spec.kind == "urdf":
        body = pb.loadURDF(spec.urdf, position, orientation, globalScaling=spec.scale, physicsClientId=client)
        pb.changeVisualShape(body, -1, rgbaColor=color, physicsClientId=client)
    else:
        col, vis = _primitive_shapes(client, spec, color)
        body = pb.createMultiBody(spec.mass, col, vis, position, orientation, physicsClientId=client)
    if spec.texture is not None:
        texture = pb.loadTexture(str(texture_file(spec.texture, spec.color)), physicsClientId=client)
        pb.changeVisualShape(body, -1, textureUniqueId=texture, physicsClientId=client)
    set_object_dynamics(client, body)
    return body


def set_object_dynamics(client: int, body: int) -> None:
    """Friction and damping so that round objects come to rest on the table instead of rolling away."""
    pb.changeDynamics(
        body, -1, lateralFriction=1.0, rollingFriction=0.002, spinningFriction=0.002,
        linearDamping=0.2, angularDamping=0.5, physicsClientId=client,
    )


def settle(client: int, bodies: list[int], max_steps: int = 1500, tol: float = 2e-3) -> int:
    """Step until every body is (nearly) at rest; returns the steps taken."""
    for step in range(1, max_steps + 1):
        pb.stepSimulation(physicsClientId=client)
        if step % 20 == 0:
            moving = False
            for body in bodies:
                lin, ang = pb.getBaseVelocity(body, physicsClientId=client)
                if np.linalg.norm(lin) > tol or np.linalg.norm(ang) > 10 * tol:
                    moving = True
                    break
            if not moving:
                return step
    return max_steps


def drop_objects(
    client: int,
    specs: list[ObjectSpec],
    rng: np.random.Generator,
    half_extent: float = 0.12,
    center: tuple[float, float] = (0.0, 0.0),
) -> list[int]:
    """Drop the objects one at a time at random xy in a square, each from above the pile, and let them settle."""
    bodies: list[int] = []
    for spec in specs:
        x, y = rng.uniform(-half_extent, half_extent, 2) + np.asarray(center)
        orientation = pb.getQuaternionFromEuler(rng.uniform(-math.pi, math.pi, 3).tolist())
        top = max((pb.getAABB(b, physicsClientId=client)[1][2] for b in bodies), default=0.0)
        bodies.append(spawn_object(client, spec, [float(x), float(y), top + 0.1], orientation))
        settle(client, bodies, max_steps=240)
    settle(client, bodies)
    return bodies




@dataclass(frozen=True)
class Camera:
    """A pinhole RGB-D camera: image size, vertical field of view, clip planes and pose."""

    width: int = 640
    height: int = 480
    fov_deg: float = 45.0
    near: float = 0.1
    far: float = 2.0
    eye: tuple[float, float, float] = (0.0, 0.0, 0.55)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)

    @property
    def fy(self) -> float:
        return (self.height / 2.0) / math.tan(math.radians(self.fov_deg) / 2.0)

    @property
    def fx(self) -> float:
        return self.fy

    @property
    def cx(self) -> float:
        return self.width / 2.0

    @property
    def cy(self) -> float:
        return self.height / 2.0

    def intrinsics(self) -> np.ndarray:
        """The 3x3 intrinsic matrix K."""
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    def camera_to_world(self) -> np.ndarray:
        """The 4x4 pose of the camera frame (x right, y down, z forward) in the world."""
        eye, target, up = (np.asarray(v, dtype=float) for v in (self.eye, self.target, self.up))
        forward = (target - eye) / np.linalg.norm(target - eye)
        right = np.cross(forward, up)
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        pose = np.eye(4)
        pose[:3, :3] = np.stack([right, down, forward], axis=1)
        pose[:3, 3] = eye
        return pose

    def view_matrix(self) -> list[float]:
        return pb.computeViewMatrix(self.eye, self.target, self.up)

    def projection_matrix(self) -> list[float]:
        return pb.computeProjectionMatrixFOV(self.fov_deg, self.width / self.height, self.near, self.far)

    def pixel_to_camera(self, x: float | np.ndarray, y: float | np.ndarray, depth: float | np.ndarray) -> np.ndarray:
        """Back-project pixel(s) with z-depth (metres) into camera-frame points, shape (..., 3)."""
        z = np.asarray(depth, dtype=float)
        return np.stack([(np.asarray(x) - self.cx) * z / self.fx, (np.asarray(y) - self.cy) * z / self.fy, z], axis=-1)

    def pixel_to_world(self, x: float, y: float, depth: float) -> np.ndarray:
        """Back-project one pixel with z-depth into a world point."""
        pose = self.camera_to_world()
        return pose[:3, :3] @ self.pixel_to_camera(x, y, depth) + pose[:3, 3]

    def world_to_pixel(self, point) -> tuple[float, float, float]:
        """Project a world point: pixel (x, y) and its z-depth."""
        pose = self.camera_to_world()
        p = pose[:3, :3].T @ (np.asarray(point, dtype=float) - pose[:3, 3])
        return self.fx * p[0] / p[2] + self.cx, self.fy * p[1] / p[2] + self.cy, float(p[2])

    def metres_per_pixel(self, depth: float) -> float:
        """Size on the table of one pixel at a given z-depth."""
        return depth / self.fx

    def as_dict(self) -> dict:
        """Intrinsics and extrinsics, for recording beside outputs."""
        return {
            "width": self.width, "height": self.height, "fov_deg": self.fov_deg, "near": self.near, "far": self.far,
            "fx": self.fx, "fy": self.fy, "cx": self.cx, "cy": self.cy,
            "camera_to_world": self.camera_to_world().round(9).tolist(),
        }


@dataclass
class Rendering:
    """One RGB-D frame: colour (uint8 HxWx3), z-depth in metres (float32 HxW), body ids (int32 HxW, -1 = none)."""

    rgb: np.ndarray
    depth: np.ndarray
    segmentation: np.ndarray
    camera: Camera = field(default_factory=Camera)


def render(client: int, camera: Camera) -> Rendering:
    """Render colour, metric depth and segmentation with TinyRenderer."""
    _, _, rgba, zbuf, seg = pb.getCameraImage(
        camera.width, camera.height, camera.view_matrix(), camera.projection_matrix(),
        renderer=pb.ER_TINY_RENDERER, physicsClientId=client,
    )
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)
    zbuf = np.asarray(zbuf, dtype=np.float64).reshape(camera.height, camera.width)
    depth = camera.far * camera.near / (camera.far - (camera.far - camera.near) * zbuf)
    seg = np.asarray(seg, dtype=np.int64).reshape(camera.height, camera.width)
    body = np.where(seg >= 0, seg & ((1 << 24) - 1), -1).astype(np.int32)
    return Rendering(rgba[:, :, :3].copy(), depth.astype(np.float32), body, camera)
