"""Synthetic grasp datasets rendered with PyBullet, written in the native formats.

Objects (primitives of random kind and size, scaled pybullet_data meshes, random
colours and procedural textures; see :func:`grasprepro.data.scene.sample_object_spec`) are
dropped on a table and seen by an overhead RGB-D camera at a fixed height per format.
Grasp labels are antipodal rectangles computed from the rendered object mask: at
several positions along the object's major axis, the jaw opening runs across the
object (the minor direction, and ±15° about it) from just outside one edge to just
outside the other, and is kept only where it fits the gripper and where the jaw ends
fall on the table.

Every object (Cornell, Jacquard) or scene (multi) is drawn from its own generator,
seeded with ``SeedSequence([seed, index])``, so the files do not depend on how many
worker processes render them. The same seed writes the same files.

Every number computed on these sets is synthetic and is labelled so downstream.
"""

from __future__ import annotations

import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from itertools import repeat
from pathlib import Path

import numpy as np
import pybullet as pb
import yaml

from grasprepro import GraspReproError, __version__
from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.data.formats import FORMATS, cornell, images, jacquard, multi, rectfiles
from grasprepro.data.scene import (
    N_RANDOM_URDFS,
    Camera,
    ObjectSpec,
    add_table,
    connect,
    drop_objects,
    render,
    sample_object_spec,
)
from grasprepro.grasp import GraspRectangle, wrap_angle

#: Written to ``synthetic.yaml``; bump it whenever the same settings would write different files.
GENERATOR_VERSION = "grasprepro-synth/2"
#: The largest jaw opening (metres) of the gripper the labels assume, as in the simulation.
MAX_OPENING_M = 0.10
#: Height (metres) of the overhead camera above the table, per format.
EYE_HEIGHT_M = {"cornell": 0.45, "jacquard": 0.25, "multi": 0.60}
#: Half side (metres) of the square in which the camera's eye is jittered about the scene centre.
EYE_JITTER_M = 0.02
#: Grey level range of the table under the synthetic images (drawn per image).
TABLE_GREY = (0.72, 0.92)
#: The settings that change what each format writes (recorded in ``synthetic.yaml``).
FORMAT_SETTINGS = {
    "cornell": ("views_per_object", "missing_fraction"),
    "jacquard": ("size", "views_per_object", "missing_fraction"),
    "multi": ("min_objects", "max_objects", "missing_fraction"),
}
#: Spawn key of the generator of :func:`mesh_order` (item generators have none, so the streams differ).
MESH_ORDER_KEY = 1
#: Cornell image ids are ``pcdXXXX`` starting at pcd0100, as in the real set.
CORNELL_FIRST_ID = 100


@dataclass(frozen=True)
class SynthSettings:
    """What to generate: format, number of images, image size and per-format scene parameters."""

    format: str
    n_images: int
    seed: int = 0
    size: int = 320  # square image side for jacquard; cornell and multi are 640x480
    views_per_object: int = 3  # cornell and jacquard: images of the same object in different poses
    min_objects: int = 3  # multi
    max_objects: int = 6  # multi
    missing_fraction: float = 0.005  # depth pixels dropped at random (Cornell PCD, stereo, multi depth)


def _line_extent(points: np.ndarray, origin: np.ndarray, direction: np.ndarray, half_band: float = 1.5) -> tuple[float, float] | None:
    """Extent along `direction` of the mask points within `half_band` px of the line through `origin`."""
    normal = np.array([-direction[1], direction[0]])
    rel = points - origin
    band = np.abs(rel @ normal) <= half_band
    if band.sum() < 2:
        return None
    along = rel[band] @ direction
    return float(along.min()), float(along.max())


def _on_mask(mask: np.ndarray, xy: np.ndarray) -> bool:
    x, y = int(round(xy[0])), int(round(xy[1]))
    return 0 <= y < mask.shape[0] and 0 <= x < mask.shape[1] and bool(mask[y, x])


def _inside(shape: tuple[int, int], xy: np.ndarray, border: int = 2) -> bool:
    return border <= xy[0] < shape[1] - border and border <= xy[1] < shape[0] - border


def label_grasps(
    mask: np.ndarray,
    blocked: np.ndarray,
    max_opening_px: float,
    n_positions: int = 5,
    angle_offsets_deg: tuple[float, ...] = (-15.0, 0.0, 15.0),
) -> list[GraspRectangle]:
    """Antipodal grasp rectangles for one object mask.

    `blocked` marks pixels where a jaw may not land (this object and any other).
    Returns rectangles whose centre lies on the mask and whose jaw ends lie off `blocked`.
    """
    ys, xs = np.nonzero(mask)
    if len(xs) < 30:
        return []
    points = np.column_stack([xs, ys]).astype(np.float64)
    mean = points.mean(axis=0)
    eigval, eigvec = np.linalg.eigh(np.cov((points - mean).T))
    major, minor = eigvec[:, 1], eigvec[:, 0]
    elongation = math.sqrt(max(eigval[1], 1e-9) / max(eigval[0], 1e-9))
    t = (points - mean) @ major
    span = t.max() - t.min()
    if elongation < 1.25:  # round: any direction through the centre
        positions = [0.0]
        offsets = tuple(np.arange(0.0, 180.0, 30.0))
    else:
        positions = list(np.linspace(t.min() + 0.25 * span, t.max() - 0.25 * span, n_positions))
        offsets = angle_offsets_deg
    grasps = []
    for position in positions:
        origin = mean + position * major
        for offset in offsets:
            a = math.radians(offset)
            direction = np.array([minor[0] * math.cos(a) - minor[1] * math.sin(a), minor[0] * math.sin(a) + minor[1] * math.cos(a)])
            extent = _line_extent(points, origin, direction)
            if extent is None:
                continue
            lo, hi = extent
            size = hi - lo
            margin = max(4.0, 0.2 * size)
            opening = size + 2 * margin
            if opening > max_opening_px:
                continue
            center = origin + 0.5 * (lo + hi) * direction
            ends = [center - 0.5 * opening * direction, center + 0.5 * opening * direction]
            if not _on_mask(mask, center) or any(not _inside(mask.shape, e) or _on_mask(blocked, e) for e in ends):
                continue
            jaw = float(np.clip(0.5 * opening, 8.0, max(8.0, 0.4 * span if elongation >= 1.25 else 0.5 * size)))
            angle = float(wrap_angle(math.atan2(-direction[1], direction[0])))
            grasps.append(GraspRectangle(float(center[0]), float(center[1]), angle, float(opening), jaw))
    return grasps


def bad_grasps(mask: np.ndarray) -> list[GraspRectangle]:
    """Negative examples: the jaw opening along the object's long axis, ends on the object."""
    ys, xs = np.nonzero(mask)
    points = np.column_stack([xs, ys]).astype(np.float64)
    mean = points.mean(axis=0)
    major = np.linalg.eigh(np.cov((points - mean).T))[1][:, 1]
    t = (points - mean) @ major
    angle = float(wrap_angle(math.atan2(-major[1], major[0])))
    return [GraspRectangle(float(mean[0]), float(mean[1]), angle, float(0.6 * (t.max() - t.min())), 15.0)]


def check_settings(settings: SynthSettings) -> None:
    """Refuse settings the generator cannot honour, naming the setting."""
    if settings.format not in FORMATS:
        raise GraspReproError(f"unknown synthetic format {settings.format!r}; expected one of {', '.join(FORMATS)}")
    if settings.n_images < 1:
        raise GraspReproError(f"synthetic dataset needs at least one image, got n={settings.n_images}")
    if settings.format == "cornell" and CORNELL_FIRST_ID + settings.n_images - 1 > 9999:
        raise GraspReproError(f"Cornell ids have 4 digits: at most {10000 - CORNELL_FIRST_ID} images, got n={settings.n_images}")
    if settings.views_per_object < 1:
        raise GraspReproError(f"views_per_object must be at least 1, got {settings.views_per_object}")
    if not 1 <= settings.min_objects <= settings.max_objects:
        raise GraspReproError(f"need 1 <= min_objects <= max_objects, got {settings.min_objects} and {settings.max_objects}")
    if settings.format == "jacquard" and settings.size < 32:
        raise GraspReproError(f"Jacquard image side must be at least 32 px, got size={settings.size}")


def nominal_camera(settings: SynthSettings) -> Camera:
    """The format's overhead camera centred on the table origin (images are shot with its eye jittered)."""
    size = (settings.size, settings.size) if settings.format == "jacquard" else (cornell.WIDTH, cornell.HEIGHT)
    return Camera(width=size[0], height=size[1], eye=(0.0, 0.0, EYE_HEIGHT_M[settings.format]), target=(0.0, 0.0, 0.0))


def _camera(settings: SynthSettings, rng: np.random.Generator, center: np.ndarray) -> Camera:
    """The nominal camera moved over `center` with its eye a little off-centre, looking at `center` on the table."""
    base = nominal_camera(settings)
    jitter = rng.uniform(-EYE_JITTER_M, EYE_JITTER_M, 2)
    eye = (float(center[0] + jitter[0]), float(center[1] + jitter[1]), base.eye[2])
    return Camera(width=base.width, height=base.height, eye=eye, target=(float(center[0]), float(center[1]), 0.0))


def camera_record(settings: SynthSettings) -> dict:
    """The metric scale of a dataset, for ``synthetic.yaml``: image size, field of view, height, metres per pixel."""
    cam = nominal_camera(settings)
    return {
        "width": cam.width, "height": cam.height, "vertical_fov_deg": cam.fov_deg, "fx": round(cam.fx, 6),
        "eye_height_m": cam.eye[2], "eye_jitter_m": EYE_JITTER_M,
        "metres_per_pixel": round(cam.metres_per_pixel(cam.eye[2]), 9),
    }


def _drop_missing(depth_shape: tuple[int, int], edges: np.ndarray, fraction: float, rng: np.random.Generator) -> np.ndarray:
    """A mask of depth pixels a real sensor would miss: a few at random and many at depth edges."""
    return (rng.random(depth_shape) < fraction) | (edges & (rng.random(depth_shape) < 0.3))


def _depth_edges(depth: np.ndarray, jump: float = 0.01) -> np.ndarray:
    gy, gx = np.gradient(depth.astype(np.float64))
    return np.hypot(gx, gy) > jump


def table_color(rng: np.random.Generator) -> tuple[float, float, float, float]:
    """A light, slightly tinted table, as under the real sets' objects (white-ish tables and cloths)."""
    grey = rng.uniform(*TABLE_GREY)
    return (*(float(c) for c in np.clip(grey + rng.uniform(-0.03, 0.03, 3), 0.0, 1.0).round(3)), 1.0)


class _SceneMaker:
    """Drops objects and renders them, reusing one physics client."""

    def __init__(self) -> None:
        self.client = connect()

    def close(self) -> None:
        pb.disconnect(self.client)

    def shoot(self, settings: SynthSettings, specs: list[ObjectSpec], rng: np.random.Generator):
        """Reset, drop `specs`, render from above; returns (rendering, visible body ids) or None when out of view."""
        pb.resetSimulation(physicsClientId=self.client)
        pb.setGravity(0, 0, -9.81, physicsClientId=self.client)
        add_table(self.client, table_color(rng))
        spread = 0.02 if len(specs) == 1 else 0.07
        bodies = drop_objects(self.client, specs, rng, half_extent=spread)
        positions = np.array([pb.getBasePositionAndOrientation(b, physicsClientId=self.client)[0][:2] for b in bodies])
        frame = render(self.client, _camera(settings, rng, positions.mean(axis=0)))
        seg = frame.segmentation
        border = np.concatenate([seg[0], seg[-1], seg[:, 0], seg[:, -1]])
        visible = [b for b in bodies if (seg == b).sum() >= 200 and b not in border]
        if len(visible) < (len(bodies) if len(specs) == 1 else max(1, len(bodies) - 2)):
            return None
        return frame, visible


def _max_opening_px(camera: Camera) -> float:
    return MAX_OPENING_M / camera.metres_per_pixel(camera.eye[2])


def _shoot_labelled(maker: _SceneMaker, settings: SynthSettings, specs: list[ObjectSpec], rng: np.random.Generator, tries: int = 20):
    """Render until the scene is in view and every kept object has at least one grasp label."""
    for _ in range(tries):
        shot = maker.shoot(settings, specs, rng)
        if shot is None:
            continue
        frame, visible = shot
        objects = frame.segmentation > 0
        labelled = {b: label_grasps(frame.segmentation == b, objects, _max_opening_px(frame.camera)) for b in visible}
        labelled = {b: g for b, g in labelled.items() if g}
        if labelled and (len(specs) > 1 or len(labelled) == 1):
            return frame, labelled
    raise GraspReproError(f"could not render a labelled scene of {[s.name for s in specs]} in {tries} tries")


def _shoot_single(maker: _SceneMaker, settings: SynthSettings, draw, rng: np.random.Generator, index: int, spec: ObjectSpec | None,
                  specs_to_try: int = 5):
    """One labelled single-object scene of `spec`, or, for an object's first view (`spec` None), of ``draw(r)``.

    A first draw that cannot be labelled (too big for the gripper) is replaced by the next
    one; later views keep their object, so that every view of an object id shows the same object.
    """
    for attempt in range(specs_to_try):
        candidate = draw(attempt) if spec is None else spec
        try:
            frame, labelled = _shoot_labelled(maker, settings, [candidate], rng, tries=6)
            return frame, labelled, candidate
        except GraspReproError:
            continue
    what = f"{specs_to_try} object draws" if spec is None else f"{specs_to_try * 6} poses of {spec.name}"
    raise GraspReproError(f"object {index}: no labelled single-object scene after {what} (seed {settings.seed})")


def _ray_depth(frame) -> np.ndarray:
    cam = frame.camera
    ys, xs = np.mgrid[0 : cam.height, 0 : cam.width]
    return frame.depth * np.sqrt(((xs - cam.cx) / cam.fx) ** 2 + ((ys - cam.cy) / cam.fy) ** 2 + 1.0)


def pcd_header(n_points: int) -> str:
    """The header of a Cornell PCD (v.7, ASCII) with `n_points` points, in the real files' layout."""
    return (
        "# .PCD v.7 - Point Cloud Data file format\n"
        "FIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\nCOUNT 1 1 1 1 1\n"
        f"WIDTH {n_points}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n_points}\nDATA ascii\n"
    )


def _decimal_rows(magnitude: np.ndarray, decimals: int) -> tuple[np.ndarray, np.ndarray]:
    """Non-negative integers ``magnitude`` printed as ``magnitude / 10**decimals``, one value per column.

    Returns ASCII bytes, one row per character position (right-aligned), and a mask of
    the bytes to keep: leading zeros are dropped, the digit before the point is kept.
    """
    n = len(magnitude)
    width = max(decimals + 1, len(str(int(magnitude.max(initial=0)))))
    digits = np.empty((width, n), np.uint8)
    rest = magnitude
    for k in range(width):  # the k-th digit from the right
        rest, digits[width - 1 - k] = np.divmod(rest, 10)
    digits += ord("0")
    keep = np.ones((width, n), bool)
    for k in range(decimals + 1, width):
        keep[width - 1 - k] = magnitude >= 10**k
    if decimals:
        digits = np.insert(digits, width - decimals, ord("."), axis=0)
        keep = np.insert(keep, width - decimals, True, axis=0)
    return digits, keep


def _constant_row(char: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.full((1, n), ord(char), np.uint8), np.ones((1, n), bool)


def format_pcd_points(points: np.ndarray) -> str:
    """PCD point lines ``x y z rgb index``: x, y, z in mm with 3 decimals (1 µm), rgb and index as integers.

    The lines read like ``"%.3f %.3f %.3f %d %d"`` (coordinates rounded to the nearest µm,
    exact halves to even; never ``-0.000``), but are built with numpy, 2-3x faster than
    that ``%`` and 5-10x faster than pandas: the text is a character matrix, one column
    per point, from which leading zeros are dropped. rgb is the packed 0xRRGGBB value.
    """
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 5:
        raise GraspReproError(f"PCD points must be an (N, 5) array of x y z rgb index, got shape {points.shape}")
    if not np.isfinite(points).all() or (points[:, 3:] < 0).any() or (points[:, 3:] != np.round(points[:, 3:])).any():
        raise GraspReproError("PCD points must be finite, with rgb and index non-negative integers")
    n = len(points)
    scaled = np.rint(points[:, :3] * 1000.0).astype(np.int64)
    parts = []
    for j in range(3):
        parts += [(np.full((1, n), ord("-"), np.uint8), (scaled[:, j] < 0)[None]), _decimal_rows(np.abs(scaled[:, j]), 3),
                  _constant_row(" ", n)]
    parts += [_decimal_rows(points[:, 3].astype(np.int64), 0), _constant_row(" ", n),
              _decimal_rows(points[:, 4].astype(np.int64), 0), _constant_row("\n", n)]
    chars = np.ascontiguousarray(np.concatenate([c for c, _ in parts]).T)
    keep = np.ascontiguousarray(np.concatenate([k for _, k in parts]).T)
    return chars[keep].tobytes().decode("ascii")


def write_cornell_pcd(path: str | Path, points: np.ndarray) -> None:
    """Write a Cornell ASCII PCD (header with VIEWPOINT, then one line per valid pixel), atomically."""
    body = format_pcd_points(points)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="ascii", newline="\n") as handle:
            handle.write(pcd_header(len(points)))
            handle.write(body)


def _mask_extent_px(mask: np.ndarray) -> float:
    """The length (pixels) of a mask along its major axis."""
    ys, xs = np.nonzero(mask)
    points = np.column_stack([xs, ys]).astype(np.float64)
    points -= points.mean(axis=0)
    t = points @ np.linalg.eigh(np.cov(points.T))[1][:, 1]
    return float(t.max() - t.min())


@dataclass
class _ItemResult:
    """What rendering one object (Cornell, Jacquard) or one scene (multi) wrote."""

    image_ids: list[str] = field(default_factory=list)
    grasps: list[int] = field(default_factory=list)
    z_rows: list[tuple[str, int, str, int]] = field(default_factory=list)
    specs: list[ObjectSpec] = field(default_factory=list)
    extents_px: list[float] = field(default_factory=list)
    labelled_objects: list[int] = field(default_factory=list)  # per image


def _write_cornell(root: Path, image_index: int, object_id: int, spec: ObjectSpec, frame, labelled, rng, settings, result: _ItemResult) -> None:
    image_id = f"pcd{CORNELL_FIRST_ID + image_index:04d}"
    body = next(iter(labelled))
    mask = frame.segmentation == body
    positives, negatives = labelled[body], bad_grasps(mask)
    keep = ~_drop_missing(frame.depth.shape, _depth_edges(frame.depth), settings.missing_fraction, rng)
    points = cornell.depth_to_points(_ray_depth(frame), frame.rgb, frame.camera, keep)
    images.write_rgb(cornell.path_of(root, image_id, "r.png"), frame.rgb)
    write_cornell_pcd(cornell.path_of(root, image_id, ".txt"), points)
    rectfiles.write_rectangle_file(cornell.path_of(root, image_id, "cpos.txt"), [g.corners() for g in positives])
    rectfiles.write_rectangle_file(cornell.path_of(root, image_id, "cneg.txt"), [g.corners() for g in negatives])
    result.image_ids.append(image_id)
    result.grasps.append(len(positives))
    result.z_rows.extend([(image_id, object_id, spec.shape, 0)] * (len(positives) + len(negatives)))
    result.extents_px.append(_mask_extent_px(mask))


def _write_jacquard(root: Path, object_id: int, view: int, frame, labelled, rng, settings, result: _ItemResult) -> None:
    name = f"obj{object_id:04d}"
    image_id = f"{name}/{view}_{name}"
    body = next(iter(labelled))
    perfect = frame.depth
    stereo = perfect + rng.normal(0.0, 0.001, perfect.shape).astype(np.float32)
    stereo[_drop_missing(perfect.shape, _depth_edges(perfect), settings.missing_fraction, rng)] = 0.0
    jacquard.write_sample(root, image_id, frame.rgb, perfect, stereo, frame.segmentation == body, labelled[body])
    result.image_ids.append(image_id)
    result.grasps.append(len(labelled[body]))
    result.extents_px.append(_mask_extent_px(frame.segmentation == body))


def _write_multi(root: Path, index: int, frame, labelled, rng, settings, result: _ItemResult) -> None:
    image_id = f"{index:04d}"
    depth = frame.depth.copy()
    depth[_drop_missing(depth.shape, _depth_edges(depth), settings.missing_fraction, rng)] = 0.0
    grasps = [g for gs in labelled.values() for g in gs]
    multi.write_sample(root, image_id, frame.rgb, depth, [g.corners() for g in grasps])
    result.image_ids.append(image_id)
    result.grasps.append(len(grasps))
    result.extents_px.extend(_mask_extent_px(frame.segmentation == b) for b in labelled)
    result.labelled_objects.append(len(labelled))


def item_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of object or scene `index`: independent of every other index and of the worker running it."""
    return np.random.default_rng(np.random.SeedSequence([seed, index]))


def mesh_order(seed: int) -> np.ndarray:
    """A seeded permutation of the random_urdfs: object k of a dataset takes the k-th (Cornell, Jacquard),
    so no two objects of a dataset of up to 1000 objects share a random_urdf mesh."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(MESH_ORDER_KEY,))).permutation(N_RANDOM_URDFS)


def work_items(settings: SynthSettings) -> list[tuple[int, int, int]]:
    """``(index, first image, images)`` per object (Cornell, Jacquard: `views_per_object` images each) or scene (multi)."""
    per_item = 1 if settings.format == "multi" else settings.views_per_object
    return [(k, first, min(per_item, settings.n_images - first)) for k, first in enumerate(range(0, settings.n_images, per_item))]


def _render_item(settings: SynthSettings, out: Path, item: tuple[int, int, int], maker: _SceneMaker) -> _ItemResult:
    """Render and write the images of one object or scene."""
    index, first, count = item
    rng = item_rng(settings.seed, index)
    result = _ItemResult()
    if settings.format == "multi":
        n_objects = int(rng.integers(settings.min_objects, settings.max_objects + 1))
        specs = [sample_object_spec(rng) for _ in range(n_objects)]
        frame, labelled = _shoot_labelled(maker, settings, specs, rng)
        _write_multi(out, index, frame, labelled, rng, settings, result)
        result.specs.extend(specs)
        return result
    order, n_objects = mesh_order(settings.seed), len(work_items(settings))

    def draw(attempt: int) -> ObjectSpec:  # attempt r of object k takes mesh order[k + r * n_objects]: no mesh twice
        return sample_object_spec(rng, random_urdf=int(order[(index + attempt * n_objects) % len(order)]))

    spec = None
    for view in range(count):
        frame, labelled, spec = _shoot_single(maker, settings, draw, rng, index, spec)
        if settings.format == "cornell":
            _write_cornell(out, first + view, index, spec, frame, labelled, rng, settings, result)
        else:
            _write_jacquard(out, index, view, frame, labelled, rng, settings, result)
    result.specs.append(spec)
    return result


_WORKER_MAKER: _SceneMaker | None = None


def _worker_item(settings: SynthSettings, out: Path, item: tuple[int, int, int]) -> _ItemResult:
    """One item in a worker process, which keeps its physics client between items."""
    global _WORKER_MAKER
    if _WORKER_MAKER is None:
        _WORKER_MAKER = _SceneMaker()
    return _render_item(settings, out, item, _WORKER_MAKER)


def _render_all(settings: SynthSettings, out: Path, workers: int) -> list[_ItemResult]:
    """Every item's result, in item order, rendered here (one worker) or by `workers` processes."""
    items = work_items(settings)
    if workers == 1 or len(items) == 1:
        maker = _SceneMaker()
        try:
            return [_render_item(settings, out, item, maker) for item in items]
        finally:
            maker.close()
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no physics client or threads inherited
    with ProcessPoolExecutor(min(workers, len(items)), mp_context=context) as pool:
        return list(pool.map(_worker_item, repeat(settings), repeat(out), items))


def _stats(values: list[float], scale: float = 1.0, digits: int = 1) -> dict:
    v = np.asarray(values, dtype=np.float64) * scale
    return {"min": round(float(v.min()), digits), "median": round(float(np.median(v)), digits), "max": round(float(v.max()), digits)}


def _source_counts(specs: list[ObjectSpec]) -> dict:
    counts: dict[str, int] = {}
    for spec in specs:
        key = spec.kind if spec.kind != "urdf" else ("random_urdf" if spec.shape.startswith("random_urdf_") else spec.shape)
        counts[key] = counts.get(key, 0) + 1
    return dict(sorted(counts.items()))


def describe(settings: SynthSettings, results: list[_ItemResult]) -> dict:
    """The dataset's description written as ``synthetic.yaml``: today's keys, the camera's metric scale, the generator."""
    camera = camera_record(settings)
    extents = [e for r in results for e in r.extents_px]
    generator = {k: v for k, v in asdict(settings).items() if k in FORMAT_SETTINGS[settings.format]}
    return {
        "format": settings.format, "synthetic": True, "seed": settings.seed, "images": settings.n_images,
        "objects": settings.n_images if settings.format == "multi" else len(results),
        "grasps": sum(n for r in results for n in r.grasps),
        "camera": camera,
        "object_length_px": _stats(extents),
        "object_length_m": _stats(extents, camera["metres_per_pixel"], 4),
        "object_kinds": _source_counts([s for r in results for s in r.specs]),
        **({"labelled_objects_per_image": _stats([n for r in results for n in r.labelled_objects], digits=1)}
           if settings.format == "multi" else {}),
        "generator": {"version": GENERATOR_VERSION, "grasprepro": __version__, "pybullet_api": pb.getAPIVersion(), **generator,
                      "table_grey": list(TABLE_GREY), "max_opening_m": MAX_OPENING_M},
    }


def generate(settings: SynthSettings, out: str | Path, workers: int = 1) -> dict:
    """Generate a synthetic dataset in `out` with `workers` processes; returns its description, also written as ``synthetic.yaml``.

    The files are the same whatever the number of workers. A Cornell-format set also gets
    ``z.txt`` (one row per positive and negative rectangle: image, object id, shape, background 0).
    """
    check_settings(settings)
    if not isinstance(workers, int) or workers < 1:
        raise GraspReproError(f"workers must be a positive integer, got {workers!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = _render_all(settings, out, workers)
    if settings.format == "cornell":
        cornell.write_z_file(out, [row for r in results for row in r.z_rows])
    summary = describe(settings, results)
    write_text_atomic(out / "synthetic.yaml", yaml.safe_dump(summary, sort_keys=False, default_flow_style=False))
    return summary
