"""The readers on committed fixtures in the real datasets' layouts (tests/fixtures/real/)."""

from __future__ import annotations

import copy
import math
import shutil
import struct
from pathlib import Path

import cv2
import numpy as np
import pytest

from grasprepro import GraspReproError
from grasprepro.data.download import load_manifest, verify_layout
from grasprepro.data.formats import cornell, count_rectangles, jacquard, multi, open_dataset, pcd
from grasprepro.data.formats.convert import convert_all
from grasprepro.data.formats.images import read_depth_tiff
from grasprepro.data.splits import SplitSettings, make_folds

REPO = Path(__file__).resolve().parents[2]
REAL = Path(__file__).resolve().parents[1] / "fixtures" / "real"
OBJ = "3f1f0d2e7a9b4c5d6e8f00112233aabb"
JACQUARD_ID = f"{OBJ}/0_{OBJ}"


@pytest.fixture(scope="module")
def cornell_root(tmp_path_factory) -> Path:
    """A copy of the Cornell fixture with its depth converted (as the convert_cornell_depth rule does)."""
    root = tmp_path_factory.mktemp("real-cornell") / "cornell"
    shutil.copytree(REAL / "cornell", root)
    convert_all(root, root / "depth_manifest.csv")
    return root


@pytest.fixture
def cornell_copy(tmp_path) -> Path:
    root = tmp_path / "cornell"
    shutil.copytree(REAL / "cornell", root)
    return root


@pytest.fixture
def multi_copy(tmp_path) -> Path:
    root = tmp_path / "multi"
    shutil.copytree(REAL / "multi", root)
    return root


# --- Cornell: PCD, depth, rectangles --------------------------------------------------

def test_real_pcd_header_and_points_are_read():
    path = REAL / "cornell" / "01" / "pcd0100.txt"
    assert "VIEWPOINT 0 0 0 1 0 0 0" in path.read_text().splitlines()[:10]
    frame = pcd.read_pcd(path)
    assert list(frame.columns) == ["x", "y", "z", "rgb", "index"]
    assert 1000 < len(frame) < 5000
    distance = np.sqrt(frame.x**2 + frame.y**2 + frame.z**2) / 1000.0
    assert distance.between(1.8, 2.0).all()  # relative to the robot base, mm


def test_pcd_to_depth_row_major_in_metres_with_holes_inpainted(cornell_root):
    frame = pcd.read_pcd(REAL / "cornell" / "01" / "pcd0100.txt")
    depth = read_depth_tiff(cornell.path_of(cornell_root, "pcd0100", "d.tiff"))
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    index = frame["index"].to_numpy().astype(int)
    expected = (np.sqrt(frame.x**2 + frame.y**2 + frame.z**2) / 1000.0).to_numpy()
    np.testing.assert_allclose(depth[index // 640, index % 640], expected, rtol=1e-6)
    listed = np.zeros(480 * 640, bool)
    listed[index] = True
    holes = ~listed.reshape(480, 640)
    assert holes.mean() > 0.9  # most pixels were not in the PCD
    assert np.isfinite(depth).all() and (depth[holes] > 1.8).all() and (depth[holes] < 2.0).all()
    # pixel (row 200, col 280) is on the object (1.845 m) and listed; row 214 crosses the hole band
    assert listed.reshape(480, 640)[200, 280] and depth[200, 280] == pytest.approx(1.845, abs=1e-5)
    assert holes[214, 300] and depth[214, 300] == pytest.approx(1.845, abs=0.01)


def test_real_rectangle_files_with_trailing_spaces_and_nan(cornell_root):
    index = open_dataset("cornell", cornell_root)
    sample = index.load("pcd0100")
    assert sample.rgb.shape == (480, 640, 3) and sample.depth.shape == (480, 640)
    assert len(sample.grasps) == 3 and sample.dropped_rectangles == 1 and len(sample.negatives) == 1
    assert sample.object_id == "7"
    g = sample.grasps[0]
    assert (g.x, g.y, g.length, g.width) == pytest.approx((330.0, 242.5, 60.0, 15.0))


def test_missing_negative_file_is_an_error(cornell_root, tmp_path):
    root = tmp_path / "c"
    shutil.copytree(cornell_root, root)
    cornell.path_of(root, "pcd0101", "cneg.txt").unlink()
    with pytest.raises(GraspReproError, match="pcd0101cneg.txt: annotation file missing"):
        open_dataset("cornell", root).load("pcd0101")


# --- Cornell: z.txt -------------------------------------------------------------------

def test_z_txt_gives_the_object_ids():
    assert cornell.read_object_ids(REAL / "cornell") == {"pcd0100": "7", "pcd0101": "7", "pcd0200": "31"}
    index = open_dataset("cornell", REAL / "cornell")
    assert index.ids == ["pcd0100", "pcd0101", "pcd0200"]
    assert index.object_source == str(REAL / "cornell" / "z.txt")
    assert index.require_objects() == {"pcd0100": "7", "pcd0101": "7", "pcd0200": "31"}


def test_z_writer_output_reads_back(tmp_path):
    rows = [("pcd0100", 7, "mug", 3), ("pcd0100", 7, "mug", 3), ("pcd1034", 281, "bowl", 10)]
    cornell.write_z_file(tmp_path, rows)
    assert cornell.read_object_ids(tmp_path) == {"pcd0100": "7", "pcd1034": "281"}


@pytest.mark.parametrize("text,fragment", [
    ("0100 7 mug 3\n0100 8 mug 3\n", r"z.txt:2: image 0100 has object 8, but line 1 gives object 7"),
    ("0100 7 mug 3\n0101 7 red mug 3\n", r"z.txt:2: expected 4 fields .*got 5"),
    ("0100 7 mug\n", r"z.txt:1: expected 4 fields .*got 3"),
    ("0100 7 mug 3\n\n0101 x mug 3\n", r"z.txt:3: object id must be a non-negative integer, got 'x'"),
    ("0100 7 mug 3.5\n", r"z.txt:1: background id must be a non-negative integer"),
    ("pcd0100 7 mug 3\n", r"z.txt:1: image id must be 4 digits"),
    ("\n\n", r"z.txt: no z.txt lines"),
])
def test_malformed_z_txt_names_the_file_and_line(tmp_path, text, fragment):
    (tmp_path / "z.txt").write_text(text)
    with pytest.raises(GraspReproError, match=fragment):
        cornell.read_object_ids(tmp_path)


def test_z_txt_with_crlf_and_blank_lines(tmp_path):
    (tmp_path / "z.txt").write_bytes(b"0100 7 mug 3\r\n\r\n0101 07 mug 3\r\n")
    assert cornell.read_object_ids(tmp_path) == {"pcd0100": "7", "pcd0101": "7"}


def test_without_z_txt_there_are_no_objects_and_objects_txt_is_ignored(cornell_copy):
    (cornell_copy / "z.txt").unlink()
    (cornell_copy / "objects.txt").write_text("pcd0100 a\npcd0101 a\npcd0200 b\n")
    assert cornell.read_object_ids(cornell_copy) is None
    index = open_dataset("cornell", cornell_copy)
    assert index.objects is None and "z.txt is missing" in index.object_source
    with pytest.raises(GraspReproError) as caught:
        index.require_objects()
    message = str(caught.value)
    assert str(cornell_copy / "z.txt") in message and "processed-data files" in message
    assert "resources/datasets/<name>/z.txt" in message


def test_require_objects_names_the_first_image_without_an_object(cornell_copy):
    (cornell_copy / "z.txt").write_text("0100 7 mug 3\n0999 4 cup 1\n")
    index = open_dataset("cornell", cornell_copy)
    with pytest.raises(GraspReproError, match=r"z.txt: no object id for image pcd0101 \(and 1 more images\)"):
        index.require_objects()


def test_loading_an_image_missing_from_z_txt_is_an_error(cornell_root, tmp_path):
    root = tmp_path / "c"
    shutil.copytree(cornell_root, root)
    (root / "z.txt").write_text("0100 7 mug 3\n")
    with pytest.raises(GraspReproError, match=r"z.txt: no object id for image pcd0200"):
        open_dataset("cornell", root).load("pcd0200")


def test_object_wise_folds_keep_one_object_together():
    index = open_dataset("cornell", REAL / "cornell")
    folds = make_folds(index.ids, index.require_objects(), SplitSettings("object", "object", k=2, seed=0))
    for fold in folds:
        part = dict(zip(fold.image_id, fold.split))
        assert part["pcd0100"] == part["pcd0101"] != part["pcd0200"]
        assert dict(zip(fold.image_id, fold.object_id)) == {"pcd0100": "7", "pcd0101": "7", "pcd0200": "31"}


def test_image_in_the_wrong_folder_is_an_error(cornell_copy):
    (cornell_copy / "01" / "pcd0200r.png").write_bytes((cornell_copy / "02" / "pcd0200r.png").read_bytes())
    with pytest.raises(GraspReproError, match=r"01/pcd0200r.png: image pcd0200 belongs in folder 02"):
        open_dataset("cornell", cornell_copy)


# --- Jacquard -------------------------------------------------------------------------

def _tiff_tags(path: Path) -> dict[int, int]:
    """Tag → first value of the first IFD of a TIFF (enough for compression and sample format)."""
    data = path.read_bytes()
    order = {b"II": "<", b"MM": ">"}[data[:2]]
    (offset,) = struct.unpack(order + "I", data[4:8])
    (count,) = struct.unpack(order + "H", data[offset : offset + 2])
    tags = {}
    for n in range(count):
        tag, kind, _, value = struct.unpack(order + "HHI4s", data[offset + 2 + 12 * n : offset + 14 + 12 * n])
        tags[tag] = struct.unpack(order + ("H" if kind == 3 else "I"), value[: 2 if kind == 3 else 4])[0]
    return tags


@pytest.mark.parametrize("kind", ["perfect", "stereo"])
def test_jacquard_depth_tiffs_are_float32_lzw(kind):
    path = jacquard.path_of(REAL / "jacquard", JACQUARD_ID, f"{kind}_depth.tiff")
    tags = _tiff_tags(path)
    assert tags[259] == 5 and tags[258] == 32 and tags[339] == 3  # LZW, 32 bits, IEEE float
    depth = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.float32 and depth.shape == (128, 128)


def test_jacquard_reader_on_the_real_layout():
    index = open_dataset("jacquard", REAL / "jacquard")
    assert index.ids == [JACQUARD_ID] and index.objects == {JACQUARD_ID: OBJ}
    assert "folder name" in index.object_source and index.require_objects() == {JACQUARD_ID: OBJ}
    sample = index.load(JACQUARD_ID)
    assert sample.object_id == OBJ and len(sample.grasps) == 4
    g = sample.grasps[2]
    assert (g.x, g.y, math.degrees(g.angle), g.length, g.width) == pytest.approx((50.5, 61.25, 12.5, 44.0, 10.0))
    assert count_rectangles(index) == 4


def test_jacquard_crlf_grasp_file_parses():
    raw = jacquard.path_of(REAL / "jacquard", JACQUARD_ID, "grasps.txt").read_bytes()
    assert raw.count(b"\r\n") == 4
    grasps, dropped = jacquard.parse_grasps(raw.decode(), "g.txt")
    assert len(grasps) == 4 and dropped == 0


def test_jacquard_stereo_minus_one_pixels_are_inpainted_and_valid_ones_kept():
    raw = cv2.imread(str(jacquard.path_of(REAL / "jacquard", JACQUARD_ID, "stereo_depth.tiff")), cv2.IMREAD_UNCHANGED)
    invalid = raw == -1.0
    assert invalid.sum() > 50
    sample = jacquard.load_sample(REAL / "jacquard", JACQUARD_ID, "stereo")
    assert (sample.depth[invalid] > 1.4).all() and (sample.depth[invalid] < 1.6).all()
    np.testing.assert_array_equal(sample.depth[~invalid], raw[~invalid])
    perfect = open_dataset("jacquard", REAL / "jacquard", jacquard_depth="perfect").load(JACQUARD_ID)
    assert not np.array_equal(perfect.depth, sample.depth)


def test_jacquard_unknown_depth_kind_and_misnamed_file(tmp_path):
    with pytest.raises(GraspReproError, match="unknown Jacquard depth kind 'raw'"):
        open_dataset("jacquard", REAL / "jacquard", jacquard_depth="raw")
    root = tmp_path / "j"
    shutil.copytree(REAL / "jacquard", root)
    (root / OBJ / f"0_{OBJ}_RGB.png").rename(root / OBJ / "0_other_RGB.png")
    with pytest.raises(GraspReproError, match=r"0_other_RGB.png: expected <obj>/<i>_<obj>_RGB.png"):
        open_dataset("jacquard", root)


# --- multi-object ---------------------------------------------------------------------

def test_multi_reader_ignores_editor_backups():
    files = multi.discover(REAL / "multi")
    assert list(files) == ["0000"]
    assert files["0000"].annotation.name == "rgb_0000_annotations.txt"
    index = open_dataset("multi", REAL / "multi")
    assert index.objects is None and "no object ids" in index.object_source
    sample = index.load("0000")
    assert sample.object_id == "0000" and len(sample.grasps) == 5
    assert sample.depth.dtype == np.float32 and (sample.depth > 0.7).all() and (sample.depth < 0.83).all()
    assert count_rectangles(index) == 5
    with pytest.raises(GraspReproError, match="no object ids"):
        index.require_objects()


def _repository_layout(root: Path) -> None:
    """Move the fixture into the archives' layout: rgbd/ and grasp_multiObject-<commit>/annotations/."""
    target = root / "grasp_multiObject-8a4fa5a" / "annotations"
    target.parent.mkdir()
    (root / "annotation").rename(target)


def test_multi_discovery_two_levels_down(multi_copy):
    _repository_layout(multi_copy)
    files = multi.discover(multi_copy)
    assert files["0000"].annotation == multi_copy / "grasp_multiObject-8a4fa5a" / "annotations" / "rgb_0000_annotations.txt"
    assert open_dataset("multi", multi_copy).ids == ["0000"]


def test_multi_duplicate_and_missing_companions(multi_copy):
    (multi_copy / "annotations").mkdir()
    shutil.copy(multi_copy / "annotation" / "rgb_0000_annotations.txt", multi_copy / "annotations")
    with pytest.raises(GraspReproError, match="duplicate annotation file for image 0000"):
        multi.discover(multi_copy)
    shutil.rmtree(multi_copy / "annotations")
    (multi_copy / "rgbd" / "depth_0000.png").unlink()
    with pytest.raises(GraspReproError, match=r"rgbd/depth_0000.png: missing \(companion of"):
        open_dataset("multi", multi_copy)


def test_multi_annotation_outside_an_annotation_folder_is_not_found(multi_copy):
    (multi_copy / "annotation" / "rgb_0000_annotations.txt").rename(multi_copy / "rgbd" / "rgb_0000_annotations.txt")
    with pytest.raises(GraspReproError, match="no rgb_0000_annotations.txt in an annotation/ or annotations/ folder"):
        multi.discover(multi_copy)


# --- the layout check of config/datasets.yaml, on the fixtures ------------------------

def _layout(name: str, **counts) -> list[dict]:
    """The project manifest's layout of one dataset, with counts adjusted to the fixture."""
    layout = copy.deepcopy(load_manifest(REPO / "config" / "datasets.yaml")["datasets"][name]["layout"])
    for entry in layout:
        key = entry.get("glob") or entry["discover"]
        for field, value in counts.get(key, {}).items():
            entry[field] = value
    return layout


CORNELL_COUNTS = {
    "[0-9][0-9]": {"count": 2},
    **{f"[0-9][0-9]/pcd[0-9][0-9][0-9][0-9]{s}": {"count": 3} for s in ("r.png", ".txt", "cpos.txt", "cneg.txt")},
}


def test_project_manifest_states_the_known_counts():
    manifest = load_manifest(REPO / "config" / "datasets.yaml")["datasets"]
    assert [e["count"] for e in manifest["cornell"]["layout"]] == [10, 885, 885, 885, 885]
    assert manifest["multi-cornell"]["layout"] == [{"discover": "multi", "count": 96, "rectangles": 2904}]
    assert all(e["count"] is None and e["min_count"] >= 53500 for e in manifest["jacquard"]["layout"])
    z = [f for f in manifest["cornell"]["files"] if f["name"] == "z.txt"]
    assert z and z[0]["manual"] is True and z[0]["url"] is None and z[0]["md5"] is None


def test_cornell_layout_passes_on_the_fixture_and_names_a_removed_file(cornell_copy):
    layout = _layout("cornell", **CORNELL_COUNTS)
    assert verify_layout(cornell_copy, layout) == []
    (cornell_copy / "z.txt").unlink()
    assert verify_layout(cornell_copy, layout) == []  # z.txt is not part of the image layout
    (cornell_copy / "02" / "pcd0200cneg.txt").unlink()
    problems = verify_layout(cornell_copy, layout)
    assert f"{cornell_copy / '02' / 'pcd0200cneg.txt'}: missing (companion of 02/pcd0200r.png)" in problems
    assert any("expected 3 files, found 2" in p for p in problems)


def test_cornell_layout_refuses_an_image_in_the_wrong_folder(cornell_copy):
    layout = _layout("cornell", **CORNELL_COUNTS)
    (cornell_copy / "02" / "pcd0200r.png").rename(cornell_copy / "01" / "pcd0200r.png")
    assert any("does not match companions regex" in p for p in verify_layout(cornell_copy, layout))


def test_jacquard_layout_passes_on_the_fixture_and_names_a_removed_file(tmp_path):
    counts = {g: {"min_count": 1} for g in ("*/*_RGB.png", "*/*_grasps.txt")}
    layout = _layout("jacquard", **counts)
    root = tmp_path / "j"
    shutil.copytree(REAL / "jacquard", root)
    assert verify_layout(root, layout) == []
    assert any("expected at least 53500 files, found 1" in p for p in verify_layout(root, _layout("jacquard")))
    jacquard.path_of(root, JACQUARD_ID, "stereo_depth.tiff").unlink()
    assert verify_layout(root, layout) == [f"{jacquard.path_of(root, JACQUARD_ID, 'stereo_depth.tiff')}: missing (companion of {JACQUARD_ID}_RGB.png)"]


def test_multi_layout_uses_the_readers_discovery(multi_copy):
    layout = _layout("multi-cornell", multi={"count": 1, "rectangles": 5})
    assert verify_layout(multi_copy, layout) == []
    _repository_layout(multi_copy)
    assert verify_layout(multi_copy, layout) == []
    wrong = _layout("multi-cornell", multi={"count": 1, "rectangles": 2904})
    assert verify_layout(multi_copy, wrong) == [f"{multi_copy} (multi-object images, as the reader finds them): expected 2904 valid rectangles, found 5"]
    (multi_copy / "rgbd" / "depth_0000.png").unlink()
    problems = verify_layout(multi_copy, layout)
    assert problems[0] == f"{multi_copy / 'rgbd' / 'depth_0000.png'}: missing (companion of {multi_copy / 'rgbd' / 'rgb_0000.jpg'})"
    assert "expected 1 complete images, found 0" in problems[1]


def test_multi_layout_too_deep_fails_in_the_check_as_in_the_reader(multi_copy, tmp_path):
    deep = tmp_path / "deep" / "a" / "b"
    deep.parent.mkdir(parents=True)
    shutil.move(multi_copy, deep)
    layout = _layout("multi-cornell", multi={"count": 1, "rectangles": 5})
    problems = verify_layout(tmp_path / "deep", layout)
    assert problems and "no multi-object images" in problems[0]
    with pytest.raises(GraspReproError, match="no multi-object images"):
        open_dataset("multi", tmp_path / "deep")


# ---------------------------------------------------------------------------- the dataset record and the split command


def test_dataset_record_counts_the_real_layout_and_states_shortfalls():
    from grasprepro.data.record import describe

    block = {"format": "cornell", "source": "manual", "crop_size": 224, "expected_images": 3}
    record = describe("cornell", block, REAL / "cornell")
    assert (record["images"], record["objects"], record["source"]) == (3, 2, "manual")
    assert record["object_source"].endswith("z.txt") and record["metres_per_pixel"] is None
    with pytest.raises(GraspReproError, match=r"found 3 images of the 885 expected .*subset: true"):
        describe("cornell", {**block, "expected_images": 885}, REAL / "cornell")
    assert describe("cornell", {**block, "expected_images": 885, "subset": True}, REAL / "cornell")["images"] == 3
    with pytest.raises(GraspReproError, match="more than the 2 expected"):
        describe("cornell", {**block, "expected_images": 2}, REAL / "cornell")


def test_dataset_record_checks_the_multi_object_rectangles():
    from grasprepro.data.record import describe

    block = {"format": "multi", "source": "download", "crop_size": 480, "expected_images": 1}
    found = describe("multi", block, REAL / "multi")["rectangles"]
    with pytest.raises(GraspReproError, match=f"found {found} positive rectangles, expected 2904"):
        describe("multi", {**block, "expected_rectangles": 2904}, REAL / "multi")


def test_dataset_record_carries_the_jacquard_depth_kind_to_every_reader(tmp_path):
    from grasprepro.data.record import describe, load_record, write_record

    block = {"format": "jacquard", "source": "manual", "crop_size": 128, "jacquard_depth": "stereo", "min_images": 1}
    with pytest.raises(GraspReproError, match="jacquard_depth"):
        describe("j", {k: v for k, v in block.items() if k != "jacquard_depth"}, REAL / "jacquard")
    write_record(describe("j", block, REAL / "jacquard"), tmp_path / "j.json")
    record = load_record(tmp_path / "j.json")
    assert record.jacquard_depth == "stereo"
    image_id = record.open().ids[0]
    stereo = record.open().load(image_id).depth
    perfect = open_dataset("jacquard", REAL / "jacquard", jacquard_depth="perfect").load(image_id).depth
    assert not np.array_equal(stereo, perfect) and (stereo > 0).all()  # the stereo file, its -1 pixels inpainted


def test_splits_command_makes_object_folds_from_z_txt(tmp_path):
    import json

    from grasprepro.cli import main
    from grasprepro.data.record import describe, write_record

    write_record(describe("cornell", {"format": "cornell", "source": "manual", "crop_size": 224, "expected_images": 3},
                          REAL / "cornell"), tmp_path / "cornell.json")
    split = json.dumps({"mode": "object", "k": 2, "seed": 0, "test_fraction": 0.0})
    assert main(["splits", "--record", str(tmp_path / "cornell.json"), "--name", "object", "--split-json", split,
                 "--out", str(tmp_path / "object")]) == 0
    summary = json.loads((tmp_path / "object" / "summary.json").read_text())
    assert [f["objects"]["val"] for f in summary["folds"]] == [1, 1]
    assert all(f["shared_objects"] == {"train-val": 0, "train-test": 0, "val-test": 0} for f in summary["folds"])
