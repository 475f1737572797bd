"""The Cornell object list (cgd_objects.txt's format, beside z.txt): read strictly, as a dataset's object ids, counted,
its folds computed; its sha256 pinned in the manifest. Lists here are hand-made."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data.download import load_manifest
from grasprepro.data.formats import cornell, open_dataset
from grasprepro.data.formats.cornell import distributed_ids, object_ids_path, parse_object_list, read_object_ids
from grasprepro.data.splits import SplitSettings
from grasprepro.report.evidence.log_record import Source
from grasprepro.report.evidence.object_list import load_object_list_record, object_list_record, summary_of, write_object_list_record
from grasprepro.provenance import file_sha256

ROOT = Path(__file__).resolve().parents[2]
TEXT = "0000 0 Aluminum_Can pcdb_0002\n0000 0 Aluminum_Can pcdb_0002\n0001 0 Aluminum_Can pcdb_0002\n0002 1 Headphones pcdb_0003\r\n"


def test_the_list_reads_line_by_line():
    lines = parse_object_list(TEXT, "list.txt")
    assert [(l.line, l.image_id, l.object_id, l.name, l.background) for l in lines] == [
        (1, "pcd0000", "0", "Aluminum_Can", "pcdb_0002"), (2, "pcd0000", "0", "Aluminum_Can", "pcdb_0002"),
        (3, "pcd0001", "0", "Aluminum_Can", "pcdb_0002"), (4, "pcd0002", "1", "Headphones", "pcdb_0003")]
    summary = summary_of(lines)
    assert (summary["images"], summary["objects"], summary["names"], summary["lines"]) == (3, 2, 2, 4)
    assert summary["lines_per_image"] == {"min": 1, "median": 1.0, "mean": 1.333, "max": 2}
    assert summary["images_per_object"]["max"] == 2 and summary["missing_indices"] == 0


@pytest.mark.parametrize("text, problem", [
    ("0000 0 Can\n", "list.txt:1: expected 4 fields"),
    ("000 0 Can pcdb_0002\n", "list.txt:1: image index must be 4 digits"),
    ("0000 x Can pcdb_0002\n", "list.txt:1: object id must be a non-negative integer"),
    ("0000 0 Can 2\n", "list.txt:1: background id must be pcdb_NNNN"),
    ("0000 0 Can pcdb_0002\n0000 1 Cup pcdb_0002\n", "list.txt:2: image index 0000 has object 1 on pcdb_0002, but line 1"),
    ("0000 0 Can pcdb_0002\n\n0001 0 Can pcdb_0002\n", "list.txt:2: a blank line"),
    ("", "list.txt: no object list lines"),
])
def test_a_bad_list_names_its_line(text, problem):
    with pytest.raises(GraspReproError, match=problem):
        parse_object_list(text, "list.txt")


def test_the_list_gives_a_cornell_folder_its_object_ids(tmp_path):
    (tmp_path / cornell.OBJECT_LIST_FILE).write_text(TEXT)
    assert read_object_ids(tmp_path) == {"pcd0000": "0", "pcd0001": "0", "pcd0002": "1"}
    assert object_ids_path(tmp_path).name == "cgd_objects.txt"
    (tmp_path / "z.txt").write_text("0000 0 can 2\n")
    with pytest.raises(GraspReproError, match="both z.txt and cgd_objects.txt give object ids; keep one"):
        read_object_ids(tmp_path)


def test_an_index_of_a_cornell_folder_says_its_ids_rest_on_the_reading(tmp_path):
    from grasprepro.data.formats.images import write_rgb
    import numpy as np

    write_rgb(cornell.path_of(tmp_path, "pcd0001", "r.png"), np.zeros((4, 4, 3), np.uint8))
    (tmp_path / cornell.OBJECT_LIST_FILE).write_text(TEXT)
    index = open_dataset("cornell", tmp_path)
    assert index.objects["pcd0001"] == "0" and "index i is image pcd{i:04d}" in index.object_source


def full_list() -> str:
    """Indices 0000-1034, three images an object, two lines an image."""
    return "".join(f"{i:04d} {i // 3} Thing_{i // 3 % 5} pcdb_0002\n" * 2 for i in range(1035))


def test_the_record_counts_all_images_and_the_distributed_ones_and_computes_the_folds(tmp_path):
    settings = [SplitSettings("object-5fold", "object", 5, 0, 0.0), SplitSettings("public-order", "ordered", train_fraction=0.9)]
    source = Source("tnikolla/robot-grasp-detection", "2de3eed", "cgd_objects.txt")
    record = object_list_record(parse_object_list(full_list()), source, "f" * 64, 123, settings)
    assert (record["all"]["images"], record["all"]["objects"], record["all"]["lines"]) == (1035, 345, 2070)
    shipped = record["distributed"]
    assert (shipped["images"], shipped["lines"]) == (885, 1770) and len(distributed_ids()) == 885
    # objects 33 (0099-0101), 316 (0948-0950) and 333 (0999-1001) straddle the ends of the distributed ranges
    assert shipped["objects_also_on_other_images"] == 3
    folds = record["splits"]["object-5fold"]["folds"]
    assert len(folds) == 5 and sum(f["images"]["val"] for f in folds) == 885
    assert all(f["shared_objects"]["train-val"] == 0 for f in folds)
    assert sum(f["objects"]["val"] for f in folds) == shipped["objects"]
    cut = record["splits"]["public-order"]["folds"][0]
    assert cut["images"] == {"train": 796, "val": 89, "test": 0}
    path = write_object_list_record(record, tmp_path / "objects.json")
    loaded = load_object_list_record(path)
    assert loaded.label == "object list tnikolla/robot-grasp-detection@2de3eed cgd_objects.txt"
    assert loaded.parts("public-order")["images"]["val"] == 89
    document = json.loads(path.read_text())
    del document["distributed"]["objects"]
    path.write_text(json.dumps(document))
    with pytest.raises(GraspReproError, match="objects.json: key 'distributed': expected the keys"):
        load_object_list_record(path)


def test_a_list_without_every_distributed_image_is_refused():
    with pytest.raises(GraspReproError, match="no line for the distributed image pcd0100"):
        object_list_record(parse_object_list(TEXT), Source("o/r", "2de3eed", "x.txt"), "0" * 64, 1, [])


def test_the_command_checks_the_pinned_sha256(tmp_path, capsys):
    listed = tmp_path / "cgd_objects.txt"
    listed.write_text(full_list())
    manifest = yaml.safe_load((ROOT / "config" / "datasets.yaml").read_text())
    entry = next(e for e in manifest["datasets"]["cornell"]["files"] if e["name"] == "cgd_objects.txt")
    args = ["object-list", str(listed), "--source", "tnikolla/robot-grasp-detection@2de3eed:cgd_objects.txt",
            "--config", str(ROOT / "config" / "paper.yaml"), "--split", "object-5fold", "--out", str(tmp_path / "o.json")]
    assert main(args + ["--manifest", str(ROOT / "config" / "datasets.yaml")]) == 2
    assert f"sha256 {file_sha256(listed)}" in capsys.readouterr().err and entry["sha256"] != file_sha256(listed)
    entry["sha256"] = file_sha256(listed)
    (tmp_path / "datasets.yaml").write_text(yaml.safe_dump(manifest))
    assert main(args + ["--manifest", str(tmp_path / "datasets.yaml")]) == 0, capsys.readouterr().err
    assert "1035 images, 345 objects" in capsys.readouterr().out
    assert main(args[:-4] + ["--split", "nope", "--out", str(tmp_path / "x.json"), "--manifest",
                             str(tmp_path / "datasets.yaml")]) == 2
    assert "no split 'nope'" in capsys.readouterr().err


def test_the_manifest_pins_sha256_on_hand_placed_files_only(tmp_path):
    manifest = yaml.safe_load((ROOT / "config" / "datasets.yaml").read_text())
    pinned = next(e for e in manifest["datasets"]["cornell"]["files"] if e["name"] == "cgd_objects.txt")
    assert pinned["manual"] and len(pinned["sha256"]) == 64
    manifest["datasets"]["cornell"]["files"][0]["sha256"] = "0" * 64
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(manifest))
    with pytest.raises(GraspReproError, match=r"datasets.cornell.files\[0\].sha256: pinned for files placed by hand"):
        load_manifest(path)


def test_a_placed_list_with_another_sha256_is_named(tmp_path):
    from grasprepro.data.download import manual_files

    manifest = load_manifest(ROOT / "config" / "datasets.yaml")
    (tmp_path / "cgd_objects.txt").write_text(TEXT)
    with pytest.raises(GraspReproError, match=r"cgd_objects.txt: sha256 [0-9a-f]{64}, expected 112d5748"):
        manual_files(manifest["datasets"]["cornell"], tmp_path)
