"""Native formats: writer → reader round trips, hand-written fixtures, and bad input."""

import math

import cv2
import numpy as np
import pandas as pd
import pytest

from grasprepro import GraspReproError
from grasprepro.data.formats import cornell, count_rectangles, jacquard, multi, open_dataset, pcd
from grasprepro.data.formats.images import inpaint_depth, read_rgb
from grasprepro.data.formats.rectfiles import parse_rectangle_text, read_rectangle_file
from grasprepro.grasp import GraspRectangle

CORNELL_FIXTURE = """253.0 319.7
309.0 324.0
307.0 350.0
251.0 345.7
NaN NaN
NaN NaN
1.0 1.0
2.0 2.0
"""


def test_cornell_rectangles_from_a_hand_written_file(tmp_path):
    path = tmp_path / "pcd0100cpos.txt"
    path.write_text(CORNELL_FIXTURE)
    rects, dropped = read_rectangle_file(path)
    assert dropped == 1
    assert len(rects) == 1
    g = GraspRectangle.from_corners(rects[0])
    assert g.length == pytest.approx(math.hypot(56.0, 4.3))
    assert g.width == pytest.approx(math.hypot(2.0, 26.0))
    assert math.degrees(g.angle) == pytest.approx(-math.degrees(math.atan2(4.3, 56.0)))


def test_crlf_and_blank_lines_are_accepted():
    rects, dropped = parse_rectangle_text("1 2\r\n3 4\r\n\r\n5 6\r\n7 8\r\n")
    assert dropped == 0 and rects[0].tolist() == [[1, 2], [3, 4], [5, 6], [7, 8]]


@pytest.mark.parametrize("text,fragment", [
    ("1 2\n3 4\n5 6\n", "not a multiple of 4"),
    ("1 2\n3 x\n5 6\n7 8\n", ":2: not a number"),
    ("1 2 3\n", ":1: expected 2 numbers"),
    ("1 2\n3 inf\n5 6\n7 8\n", ":2: infinite"),
])
def test_malformed_rectangle_text_names_the_line(text, fragment):
    with pytest.raises(GraspReproError, match=fragment):
        parse_rectangle_text(text, "f.txt")


def test_empty_positive_file_is_an_error_naming_it(cornell_dir, tmp_path):
    import shutil

    root = tmp_path / "c"
    shutil.copytree(cornell_dir, root)
    image_id = cornell.image_ids(root)[0]
    cornell.path_of(root, image_id, "cpos.txt").write_text("")
    with pytest.raises(GraspReproError, match="cpos.txt: no valid positive rectangle"):
        cornell.load_sample(root, image_id)


def test_unreadable_image_is_an_error_naming_it(tmp_path):
    bad = tmp_path / "x.png"
    bad.write_bytes(b"\x89PNG not really")
    with pytest.raises(GraspReproError, match="x.png: cannot decode"):
        read_rgb(bad)
    with pytest.raises(GraspReproError, match="missing"):
        read_rgb(tmp_path / "absent.png")


def test_pcd_round_trip_and_truncation(tmp_path):
    points = np.array([[10.0, 20.0, 500.0, 4210752.0, 0], [1.0, 2.0, 600.0, 255.0, 641]])
    path = tmp_path / "pcd0100.txt"
    pcd.write_pcd(path, points)
    frame = pcd.read_pcd(path)
    assert frame[["x", "y", "z", "index"]].to_numpy() == pytest.approx(points[:, [0, 1, 2, 4]])
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(GraspReproError, match="POINTS 2 but 1 points"):
        pcd.read_pcd(path)
    # without a POINTS line a truncated file could not be told from a whole one: an error, not a pass
    path.write_text("\n".join(line for line in lines if not line.startswith("POINTS")) + "\n")
    with pytest.raises(GraspReproError, match=r"pcd0100.txt: PCD header needs one POINTS count"):
        pcd.read_pcd(path)


def test_pcd_depth_layout_row_major_640():
    # one point at row 3, col 5 (index 3*640+5) at 1 m; everything else missing and inpainted
    frame = pd.DataFrame({"x": [0.0, 0.0], "y": [0.0, 0.0], "z": [1000.0, 2000.0], "rgb": [0.0, 0.0], "index": [3 * 640 + 5, 479 * 640 + 639]})
    depth = cornell.pcd_to_depth(frame)
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    assert depth[3, 5] == pytest.approx(1.0)
    assert depth[479, 639] == pytest.approx(2.0)


def test_cornell_writer_reader_round_trip(cornell_dir):
    index = open_dataset("cornell", cornell_dir)
    assert len(index.ids) == 4
    s = index.load(index.ids[0])
    assert s.rgb.shape == (480, 640, 3) and s.depth.shape == (480, 640)
    assert s.depth.dtype == np.float32 and np.isfinite(s.depth).all() and (s.depth > 0.2).all()
    rects, _ = read_rectangle_file(cornell.path_of(cornell_dir, s.image_id, "cpos.txt"))
    assert np.allclose(np.stack([g.corners() for g in s.grasps]), np.stack(rects), atol=1e-4)


def _depth_edges(depth):
    gy, gx = np.gradient(depth.astype(np.float64))
    return np.hypot(gx, gy) > 0.005  # a jump of 5 mm between neighbours


def _fraction_near(edges, reference, radius=2.0):
    """Fraction of `edges` pixels within `radius` px of a `reference` edge pixel."""
    distance = cv2.distanceTransform((~reference).astype(np.uint8), cv2.DIST_L2, 3)
    return float((distance[edges] <= radius).mean())


def test_depth_lines_up_with_rgb(cornell_dir):
    """An object's edges coincide in the RGB image and in the depth made from the PCD."""
    for image_id in cornell.image_ids(cornell_dir):
        s = cornell.load_sample(cornell_dir, image_id)
        rgb_edges = cv2.Canny(cv2.cvtColor(s.rgb, cv2.COLOR_RGB2GRAY), 20, 60) > 0
        depth_edges = _depth_edges(s.depth)
        assert depth_edges.sum() > 50, image_id
        # 0.8: a non-convex mesh can have depth steps between faces of one shade, which grey-level Canny
        # cannot see; the scrambled layout this guards against stays far below (< 0.5)
        assert _fraction_near(depth_edges, rgb_edges) > 0.8, image_id
        # the layout of the released conversion script (shape taken as 640x480) does not line up
        scrambled = s.depth.reshape(-1).reshape(640, 480).T
        assert _fraction_near(_depth_edges(scrambled), rgb_edges) < 0.5, image_id


def test_jacquard_round_trip_and_conventions(tmp_path):
    g = GraspRectangle(40.0, 50.0, math.radians(30), 24.0, 10.0)
    rgb = np.full((64, 64, 3), 100, np.uint8)
    depth = np.full((64, 64), 0.7, np.float32)
    jacquard.write_sample(tmp_path, "abc/0_abc", rgb, depth, depth, depth < 1, [g])
    text = jacquard.path_of(tmp_path, "abc/0_abc", "grasps.txt").read_text()
    x, y, theta, w, h = (float(v) for v in text.strip().split(";"))
    assert (x, y, theta, w, h) == pytest.approx((40.0, 50.0, -30.0, 24.0, 10.0))  # file theta: clockwise on screen
    s = jacquard.load_sample(tmp_path, "abc/0_abc")
    back = s.grasps[0]
    assert (back.x, back.y, math.degrees(back.angle), back.length, back.width) == pytest.approx((40, 50, 30, 24, 10))
    assert open_dataset("jacquard", tmp_path).ids == ["abc/0_abc"]


def test_jacquard_bad_lines(tmp_path):
    grasps, dropped = jacquard.parse_grasps("1;2;3;4;5\r\nnan;2;3;4;5\n")
    assert len(grasps) == 1 and dropped == 1
    with pytest.raises(GraspReproError, match="g.txt:2: expected 'x;y;theta;w;h'"):
        jacquard.parse_grasps("1;2;3;4;5\n1;2;3\n", "g.txt")


def test_multi_round_trip(multi_dir):
    index = open_dataset("multi", multi_dir)
    s = index.load(index.ids[0])
    raw = cv2.imread(str(multi.paths_of(multi_dir, index.ids[0])[1]), cv2.IMREAD_UNCHANGED)
    assert raw.dtype == np.uint16 and 300 < np.median(raw) < 1500  # millimetres
    assert s.depth.dtype == np.float32 and (s.depth > 0).all()
    assert len(s.grasps) >= 2


def test_inpainting_fills_holes_smoothly():
    depth = np.full((40, 40), 0.8, np.float32)
    depth[10:14, 10:14] = 0.0
    filled = inpaint_depth(depth)
    assert filled[12, 12] == pytest.approx(0.8, abs=1e-3)


def test_unknown_format_and_missing_folder(tmp_path):
    with pytest.raises(GraspReproError, match="unknown dataset format"):
        open_dataset("coco", tmp_path)
    with pytest.raises(GraspReproError, match="dataset folder missing"):
        open_dataset("cornell", tmp_path / "nope")


def test_cornell_objects_come_from_z_txt_only(cornell_dir, tmp_path):
    import shutil

    root = tmp_path / "c"
    shutil.copytree(cornell_dir, root)
    (root / "z.txt").unlink(missing_ok=True)
    (root / "objects.txt").write_text("".join(f"{i} obj\n" for i in cornell.image_ids(root)))
    index = open_dataset("cornell", root)
    assert index.objects is None  # objects.txt is not a source of object ids
    assert index.load(index.ids[0]).object_id == index.ids[0]
    with pytest.raises(GraspReproError, match="z.txt is missing"):
        index.require_objects()
    ids = index.ids
    cornell.write_z_file(root, [(i, n // 2, "thing", 1) for n, i in enumerate(ids)] + [(ids[0], 0, "thing", 1)])
    index = open_dataset("cornell", root)
    assert index.require_objects() == {i: str(n // 2) for n, i in enumerate(ids)}
    assert index.load(ids[2]).object_id == "1"


def test_count_rectangles_sums_the_valid_positives(cornell_dir, multi_dir):
    for fmt, root in (("cornell", cornell_dir), ("multi", multi_dir)):
        index = open_dataset(fmt, root)
        assert count_rectangles(index) == sum(len(index.load(i).grasps) for i in index.ids) > 0


def test_inpainting_keeps_valid_pixels_exactly():
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.5, 1.5, (30, 30)).astype(np.float32)
    depth[5:9, 5:9] = -1.0
    depth[20, 20] = np.nan
    filled = inpaint_depth(depth)
    valid = np.isfinite(depth) & (depth > 0)
    np.testing.assert_array_equal(filled[valid], depth[valid])
    assert np.isfinite(filled).all() and (filled[~valid] > 0.4).all()
