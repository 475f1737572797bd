"""The synthetic generator: its labels, its determinism, and at scale: workers, the PCD writer, z.txt, the metric
scale, object variety. (The PCD writer's speed is a benchmark, not a test: scripts/bench_pcd_writer.py.)"""

from __future__ import annotations

import hashlib
import math

import cv2
import numpy as np
import pybullet as pb
import pytest
import yaml

from grasprepro import GraspReproError
from grasprepro.data import scene
from grasprepro.data.formats import cornell, jacquard, open_dataset, pcd, rectfiles
from grasprepro.data.formats.images import read_gray
from grasprepro.data.synthetic import (
    GENERATOR_VERSION,
    SynthSettings,
    format_pcd_points,
    generate,
    item_rng,
    mesh_order,
    nominal_camera,
    pcd_header,
    work_items,
    write_cornell_pcd,
)

PCD_HEADER = [
    "# .PCD v.7 - Point Cloud Data file format", "FIELDS x y z rgb index", "SIZE 4 4 4 4 4", "TYPE F F F F U",
    "COUNT 1 1 1 1 1", "WIDTH 3", "HEIGHT 1", "VIEWPOINT 0 0 0 1 0 0 0", "POINTS 3", "DATA ascii",
]


def _digests(root):
    return {p.relative_to(root).as_posix(): hashlib.md5(p.read_bytes()).hexdigest() for p in sorted(root.rglob("*")) if p.is_file()}


def test_synthetic_labels_lie_on_their_object(jacquard_dir):
    index = open_dataset("jacquard", jacquard_dir)
    checked = 0
    for image_id in index.ids[:12]:
        mask = read_gray(jacquard.path_of(jacquard_dir, image_id, "mask.png")) > 0
        for g in index.load(image_id).grasps:
            assert mask[int(round(g.y)), int(round(g.x))], "grasp centre off the object"
            u = np.array([np.cos(g.angle), -np.sin(g.angle)])
            for end in (np.array([g.x, g.y]) + s * u * g.length / 2 for s in (-1, 1)):
                assert not mask[int(round(end[1])), int(round(end[0]))], "jaw end on the object"
            checked += 1
    assert checked > 30


def test_same_seed_same_files(tmp_path):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    for root, seed in ((a, 1), (b, 1), (c, 2)):
        generate(SynthSettings("multi", 2, seed=seed), root)
    assert _digests(a) == _digests(b)
    assert _digests(a) != _digests(c)


def test_bad_settings():
    with pytest.raises(GraspReproError, match="unknown synthetic format"):
        generate(SynthSettings("coco", 1), "/tmp/never")


@pytest.fixture(scope="module")
def cornell_pair(tmp_path_factory):
    """The same small Cornell-format set written by 1 and by 2 worker processes."""
    roots = {}
    for workers in (1, 2):
        roots[workers] = tmp_path_factory.mktemp(f"cornell-w{workers}")
        generate(SynthSettings("cornell", 5, seed=4, views_per_object=2), roots[workers], workers=workers)
    return roots


def test_one_and_two_workers_write_identical_files(cornell_pair):
    one, two = (_digests(cornell_pair[w]) for w in (1, 2))
    assert len(one) == 5 * 4 + 2  # per image rgb, pcd, cpos, cneg; z.txt and synthetic.yaml
    assert one == two


def test_objects_and_scenes_do_not_depend_on_the_dataset_size(tmp_path):
    small, large = tmp_path / "small", tmp_path / "large"
    generate(SynthSettings("jacquard", 2, seed=9, size=96, views_per_object=1), small)
    generate(SynthSettings("jacquard", 4, seed=9, size=96, views_per_object=1), large)
    a, b = _digests(small), _digests(large)
    shared = [k for k in a if k != "synthetic.yaml"]
    assert shared and all(a[k] == b[k] for k in shared)
    assert len(b) > len(a)


def test_z_file_has_one_row_per_rectangle_and_objects_share_ids(cornell_pair):
    root = cornell_pair[1]
    assert not (root / "objects.txt").exists()
    rows = [line.split() for line in (root / "z.txt").read_text().splitlines()]
    assert all(len(r) == 4 and len(r[0]) == 4 and r[3] == "0" for r in rows)
    ids = cornell.image_ids(root)
    assert ids == ["pcd0100", "pcd0101", "pcd0102", "pcd0103", "pcd0104"]
    for image_id in ids:
        n_rects = sum(len(rectfiles.read_rectangle_file(cornell.path_of(root, image_id, s))[0]) for s in ("cpos.txt", "cneg.txt"))
        mine = [r for r in rows if r[0] == image_id[3:]]
        assert len(mine) == n_rects and len({(r[1], r[2]) for r in mine}) == 1
    object_of = {r[0]: int(r[1]) for r in rows}
    assert object_of == {"0100": 0, "0101": 0, "0102": 1, "0103": 1, "0104": 2}  # 2 views per object, the last one short
    shapes = {r[1]: r[2] for r in rows}
    assert all(s.replace("_", "").isalnum() for s in shapes.values())


def test_synthetic_yaml_records_the_metric_scale_and_the_generator(cornell_pair):
    text = (cornell_pair[1] / "synthetic.yaml").read_text()
    desc = yaml.safe_load(text)
    assert {k: desc[k] for k in ("format", "synthetic", "seed", "images", "objects")} == {
        "format": "cornell", "synthetic": True, "seed": 4, "images": 5, "objects": 3}
    assert desc["grasps"] == sum(len(rectfiles.read_rectangle_file(p)[0]) for p in cornell_pair[1].glob("*/*cpos.txt"))
    cam = desc["camera"]
    assert (cam["width"], cam["height"], cam["vertical_fov_deg"], cam["eye_height_m"]) == (640, 480, 45.0, 0.45)
    assert cam["metres_per_pixel"] == pytest.approx(0.45 / (240 / math.tan(math.radians(22.5))), rel=1e-6)
    assert desc["generator"]["version"] == GENERATOR_VERSION and desc["generator"]["views_per_object"] == 2
    assert "workers" not in text
    assert desc["generator"]["table_grey"] == [0.72, 0.92]
    corner = cv2.imread(str(cornell.path_of(cornell_pair[1], "pcd0100", "r.png")))[0, 0]
    assert corner.min() >= 0.69 * 255  # a light table, as under the real sets' objects
    lo, hi = desc["object_length_px"]["min"], desc["object_length_px"]["max"]
    assert 10 < lo <= hi < 300
    assert desc["object_length_m"]["max"] == pytest.approx(hi * cam["metres_per_pixel"], abs=1e-4)


@pytest.mark.parametrize("fmt,height", [("cornell", 0.45), ("jacquard", 0.25), ("multi", 0.60)])
def test_recorded_scale_matches_a_rendered_box(fmt, height):
    """A 6 cm box under the format's camera spans 0.06 m / metres_per_pixel pixels."""
    camera = nominal_camera(SynthSettings(fmt, 1, size=320))
    assert camera.eye[2] == height
    client = scene.connect()
    try:
        scene.add_table(client)
        scene.spawn_object(client, scene.ObjectSpec("box", dims=(0.03, 0.01, 0.002)), [0, 0, 0.002], [0, 0, 0, 1])
        columns = np.nonzero((scene.render(client, camera).segmentation > 0).any(axis=0))[0]
    finally:
        pb.disconnect(client)
    expected = 0.06 / camera.metres_per_pixel(height - 0.004)  # the box's top face, 4 mm above the table
    assert columns.max() - columns.min() + 1 == pytest.approx(expected, abs=1.5)


def test_pcd_writer_real_layout_and_reader_round_trip(tmp_path):
    points = np.array([[-0.0004, 12.3456, 500.0, 16777215, 0], [-1.5, 0.0006, 999.9996, 0, 641], [250.25, -310.125, 0.001, 4210752, 307199]])
    path = tmp_path / "pcd0100.txt"
    write_cornell_pcd(path, points)
    lines = path.read_text().splitlines()
    assert lines[:10] == PCD_HEADER and pcd_header(3).splitlines() == PCD_HEADER
    assert lines[10:] == ["0.000 12.346 500.000 16777215 0", "-1.500 0.001 1000.000 0 641", "250.250 -310.125 0.001 4210752 307199"]
    frame = pcd.read_pcd(path)
    assert frame.to_numpy() == pytest.approx(np.round(points, 3), abs=1e-9)


def test_pcd_points_format_like_printf():
    rng = np.random.default_rng(0)
    values = np.column_stack([rng.integers(-2_000_000, 2_000_000, (500, 3)) / 1000.0,
                              rng.integers(0, 1 << 24, 500), rng.integers(0, 10**6, 500)])
    expected = "".join("%.3f %.3f %.3f %d %d\n" % tuple(row) for row in values)
    assert format_pcd_points(values) == expected
    assert format_pcd_points(np.zeros((0, 5))) == ""
    noisy = values + np.column_stack([rng.uniform(-4e-4, 4e-4, (500, 3)), np.zeros((500, 2))])
    parsed = np.array([line.split() for line in format_pcd_points(noisy).splitlines()], dtype=float)
    assert np.abs(parsed - noisy).max() <= 5e-4 + 1e-9


@pytest.mark.parametrize("points,fragment", [
    (np.zeros((3, 4)), r"\(N, 5\) array"),
    (np.array([[0, 0, np.nan, 0, 0]]), "finite"),
    (np.array([[0, 0, 1, -1, 0]]), "non-negative integers"),
    (np.array([[0, 0, 1, 0, 2.5]]), "non-negative integers"),
])
def test_pcd_points_bad_input(points, fragment):
    with pytest.raises(GraspReproError, match=fragment):
        format_pcd_points(points)


def test_work_items_cover_every_image_once():
    items = work_items(SynthSettings("cornell", 10, views_per_object=4))
    assert items == [(0, 0, 4), (1, 4, 4), (2, 8, 2)]
    assert [i[2] for i in work_items(SynthSettings("multi", 3, views_per_object=4))] == [1, 1, 1]


def test_every_object_is_a_distinct_draw_of_many_kinds():
    specs = [scene.sample_object_spec(item_rng(11, k)) for k in range(300)]
    assert len(set(specs)) == len(specs)
    kinds = {s.kind if s.kind != "urdf" else s.shape.rstrip("0123456789") for s in specs}
    assert set(scene.PRIMITIVES) | {"random_urdf_"} <= kinds
    assert len({s.shape for s in specs}) > 100  # random_urdfs give many shapes
    assert any(s.texture is not None for s in specs) and any(s.texture is None for s in specs)
    assert {s.texture.pattern for s in specs if s.texture} == set(scene.TEXTURE_PATTERNS)
    for s in specs:
        assert s.shape and not any(c.isspace() for c in s.shape)
        if s.kind == "urdf":
            lo, hi = scene.NAMED_MESH_SCALES.get(s.urdf, scene.RANDOM_URDF_SCALE)
            assert lo <= s.scale <= hi and (s.texture is None or s.urdf in scene.TEXTURED_MESHES)


def test_objects_of_a_dataset_take_distinct_random_urdfs():
    order = mesh_order(11)
    assert sorted(order) == list(range(scene.N_RANDOM_URDFS))
    assert np.array_equal(order, mesh_order(11)) and not np.array_equal(order, mesh_order(12))
    free, forced = (scene.sample_object_spec(np.random.default_rng(7), sources=("random_urdf",), random_urdf=m) for m in (None, 42))
    assert forced.urdf == "random_urdfs/042/042.urdf" and (free.scale, free.color) == (forced.scale, forced.color)


def test_item_generators_are_independent_of_each_other():
    a = item_rng(3, 0).random(4)
    assert np.array_equal(a, item_rng(3, 0).random(4))
    assert not np.array_equal(a, item_rng(3, 1).random(4)) and not np.array_equal(a, item_rng(4, 0).random(4))


def test_sampled_objects_fit_the_gripper():
    """Dropped on the table, every sampled object seen from above is narrower than the 10 cm jaw opening."""
    rng = np.random.default_rng(2)
    camera = scene.Camera(width=320, height=320, eye=(0.0, 0.0, 0.6))
    metres_per_pixel = camera.metres_per_pixel(0.6)  # at the table: the top of an object looks up to ~20% larger
    client = scene.connect()
    try:
        scene.add_table(client)
        for _ in range(40):
            spec = scene.sample_object_spec(rng)
            body = scene.spawn_object(client, spec, [0, 0, 0.15], pb.getQuaternionFromEuler(rng.uniform(-3, 3, 3).tolist()))
            scene.settle(client, [body], max_steps=400)
            ys, xs = np.nonzero(scene.render(client, camera).segmentation == body)
            (_, _), (w, h), _ = cv2.minAreaRect(np.column_stack([xs, ys]).astype(np.float32))
            assert 0 < min(w, h) * metres_per_pixel < 0.10, spec
            pb.removeBody(body, physicsClientId=client)
    finally:
        pb.disconnect(client)


def test_textures_are_seeded_two_colour_images():
    texture = scene.Texture("noise", 8.0, 0.0, (0.1, 0.2, 0.9), seed=5)
    image = scene.texture_image(texture, (0.9, 0.5, 0.1, 1.0))
    assert image.shape == (scene.TEXTURE_SIZE, scene.TEXTURE_SIZE, 3)
    assert np.array_equal(image, scene.texture_image(texture, (0.9, 0.5, 0.1, 1.0)))
    assert {tuple(c) for c in image.reshape(-1, 3)} == {(230, 128, 26), (26, 51, 230)}
    assert scene.texture_file(texture, (0.9, 0.5, 0.1, 1.0)).exists()
    with pytest.raises(GraspReproError, match="unknown texture pattern 'dots'"):
        scene.texture_image(scene.Texture("dots", 8.0, 0.0, (0, 0, 0), 0), (1, 1, 1, 1))


@pytest.mark.parametrize("settings,workers,fragment", [
    (SynthSettings("cornell", 9901), 1, "at most 9900 images"),
    (SynthSettings("cornell", 2, views_per_object=0), 1, "views_per_object"),
    (SynthSettings("multi", 2, min_objects=4, max_objects=3), 1, "min_objects <= max_objects"),
    (SynthSettings("jacquard", 2, size=8), 1, "at least 32 px"),
    (SynthSettings("multi", 2), 0, "workers must be a positive integer"),
])
def test_bad_settings_are_named(settings, workers, fragment, tmp_path):
    with pytest.raises(GraspReproError, match=fragment):
        generate(settings, tmp_path, workers=workers)
    assert not any(tmp_path.iterdir())


def test_unknown_object_source_is_an_error():
    with pytest.raises(GraspReproError, match="unknown object sources"):
        scene.sample_object_spec(np.random.default_rng(0), sources=("lego-bricks",))
