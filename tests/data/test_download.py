"""Verified downloads against a real HTTP server on 127.0.0.1; manifest and layout checks."""

from __future__ import annotations

import hashlib
import io
import os
import tarfile
import time
from pathlib import Path

import pytest
import yaml
from httpserver import LoopbackServer, unused_port

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data.download import acquire_dataset, fetch, load_manifest, md5sum, verify_layout

REPO = Path(__file__).resolve().parents[2]
DATA = os.urandom(300_000)
DATA_MD5 = hashlib.md5(DATA).hexdigest()
FAST = {"timeout": 5, "retries": 3, "backoff": 0.01}


@pytest.fixture
def server():
    with LoopbackServer({"/data.bin": DATA}) as running:
        yield running


def test_md5sum_matches_hashlib(tmp_path: Path) -> None:
    path = tmp_path / "x.bin"
    path.write_bytes(DATA * 5)  # several 1 MiB chunks
    assert md5sum(path) == hashlib.md5(DATA * 5).hexdigest()


def test_download_is_verified_and_placed(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "sub" / "data.bin"
    assert fetch(server.url("/data.bin"), dest, DATA_MD5, size=len(DATA), **FAST) == dest
    assert dest.read_bytes() == DATA
    assert not (tmp_path / "sub" / "data.bin.part").exists()
    assert server.count() == 1 and server.requests[0].range is None


def test_cut_transfer_is_resumed_with_range(server: LoopbackServer, tmp_path: Path) -> None:
    server.cut_once("/data.bin", after=100_000)
    dest = tmp_path / "data.bin"
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)
    assert dest.read_bytes() == DATA
    assert [r.status for r in server.requests] == [200, 206]
    assert server.requests[1].range == "bytes=100000-"


def test_existing_part_is_resumed(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    (tmp_path / "data.bin.part").write_bytes(DATA[:123_456])
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)
    assert dest.read_bytes() == DATA
    assert server.requests[0].range == "bytes=123456-" and server.requests[0].status == 206


def test_server_ignoring_range_restarts_from_zero(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    (tmp_path / "data.bin.part").write_bytes(b"stale bytes from elsewhere")
    server.ignore_range_once("/data.bin")
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)
    assert dest.read_bytes() == DATA
    assert [r.status for r in server.requests] == [200]


def test_complete_part_answered_416_is_verified(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    (tmp_path / "data.bin.part").write_bytes(DATA)
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)  # size unknown: the server is asked
    assert dest.read_bytes() == DATA
    assert [r.status for r in server.requests] == [416]


def test_stale_part_with_wrong_bytes_gets_one_fresh_try(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    (tmp_path / "data.bin.part").write_bytes(b"\0" * 1000)  # same length prefix, wrong content
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)
    assert dest.read_bytes() == DATA
    assert [r.status for r in server.requests] == [206, 200]


def test_wrong_checksum_leaves_nothing(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    wrong = "0" * 32
    with pytest.raises(GraspReproError) as caught:
        fetch(server.url("/data.bin"), dest, wrong, **FAST)
    message = str(caught.value)
    assert "md5 mismatch" in message and wrong in message and str(dest) in message
    assert not dest.exists() and not (tmp_path / "data.bin.part").exists()
    assert server.count() == 1  # a fresh download with a wrong md5 is not retried


def test_wrong_size_is_refused(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    with pytest.raises(GraspReproError, match="expected 1000"):
        fetch(server.url("/data.bin"), dest, DATA_MD5, size=1000, **FAST)
    assert not dest.exists()


def test_present_file_with_right_md5_needs_no_request(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    dest.write_bytes(DATA)
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)
    assert server.count() == 0


def test_present_file_without_known_md5_is_kept_when_size_matches(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    dest.write_bytes(DATA)
    fetch(server.url("/data.bin"), dest, None, size=len(DATA), **FAST)
    assert server.count() == 0
    dest.write_bytes(DATA[:10])  # wrong size: fetched again
    fetch(server.url("/data.bin"), dest, None, size=len(DATA), **FAST)
    assert dest.read_bytes() == DATA and server.count() == 1


def test_present_file_with_wrong_md5_is_replaced(server: LoopbackServer, tmp_path: Path) -> None:
    dest = tmp_path / "data.bin"
    dest.write_bytes(b"corrupt")
    fetch(server.url("/data.bin"), dest, DATA_MD5, **FAST)
    assert dest.read_bytes() == DATA and server.count() == 1


def test_missing_file_on_server_is_not_retried(server: LoopbackServer, tmp_path: Path) -> None:
    with pytest.raises(GraspReproError, match="HTTP 404"):
        fetch(server.url("/absent.bin"), tmp_path / "absent.bin", DATA_MD5, **FAST)
    assert server.count() == 1


def test_stalled_transfer_times_out_and_resumes(server: LoopbackServer, tmp_path: Path) -> None:
    server.stall_once("/data.bin", after=50_000)
    dest = tmp_path / "data.bin"
    fetch(server.url("/data.bin"), dest, DATA_MD5, timeout=0.5, retries=2, backoff=0.01)
    assert dest.read_bytes() == DATA
    assert server.requests[1].range == "bytes=50000-"


def test_server_down_is_one_clear_line_within_the_timeout(tmp_path: Path) -> None:
    url = f"http://127.0.0.1:{unused_port()}/data.bin"
    dest = tmp_path / "data.bin"
    started = time.monotonic()
    with pytest.raises(GraspReproError) as caught:
        fetch(url, dest, DATA_MD5, timeout=2, retries=2, backoff=0.05)
    elapsed = time.monotonic() - started
    message = str(caught.value)
    assert elapsed < 30  # liveness bound, not a speed benchmark
    assert "\n" not in message
    assert url in message and DATA_MD5 in message and str(dest) in message
    assert not dest.exists()


# --- manifest -------------------------------------------------------------------------

def _manifest(files: list[dict], layout: list[dict] | None, manual: bool = False) -> dict:
    return {
        "version": 1,
        "datasets": {
            "toy": {
                "description": "a toy dataset served from 127.0.0.1",
                "target": "datasets/toy",
                "manual": manual,
                "instructions": "Put the toy archive contents in resources/datasets/toy/.",
                "files": files,
                "layout": layout,
            }
        },
    }


def test_project_manifest_is_valid() -> None:
    manifest = load_manifest(REPO / "config" / "datasets.yaml")
    assert {"zenodo-17356618", "cornell", "jacquard", "multi-cornell"} <= set(manifest["datasets"])
    assert manifest["datasets"]["jacquard"]["manual"] is True


def test_manifest_missing_key_is_named(tmp_path: Path) -> None:
    manifest = _manifest([{"name": "a.tar", "url": "http://127.0.0.1/a.tar", "size": None, "archive": "tar", "extract_to": "."}], [])
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(manifest))
    with pytest.raises(GraspReproError) as caught:
        load_manifest(path)
    message = str(caught.value)
    assert str(path) in message and "datasets.toy.files[0]" in message and "'md5'" in message


def test_manifest_bad_md5_and_bad_yaml_are_named(tmp_path: Path) -> None:
    manifest = _manifest([{"name": "a.tar", "url": "http://x/a.tar", "size": None, "md5": "xyz", "archive": "tar", "extract_to": "."}], [])
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(manifest))
    with pytest.raises(GraspReproError, match=r"datasets\.toy\.files\[0\]\.md5"):
        load_manifest(path)
    path.write_text("version: 1\ndatasets:\n  toy: [unclosed\n")
    with pytest.raises(GraspReproError, match=r"datasets\.yaml:\d+: invalid YAML"):
        load_manifest(path)


def test_manifest_escaping_target_is_refused(tmp_path: Path) -> None:
    manifest = _manifest([], [], manual=True)
    manifest["datasets"]["toy"]["target"] = "../elsewhere"
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(manifest))
    with pytest.raises(GraspReproError, match=r"datasets\.toy\.target"):
        load_manifest(path)


# --- layout ---------------------------------------------------------------------------

CORNELL_LIKE = [
    {"glob": "[0-9][0-9]", "type": "dir", "count": 2},
    {
        "glob": "[0-9][0-9]/pcd[0-9][0-9][0-9][0-9]r.png",
        "count": 3,
        "companions": {
            "regex": r"^(?P<dir>\d\d)/pcd(?P<id>\d{4})r\.png$",
            "paths": ["{dir}/pcd{id}.txt", "{dir}/pcd{id}cpos.txt", "{dir}/pcd{id}cneg.txt"],
        },
    },
]


def _cornell_like(root: Path) -> None:
    for folder, image in [("01", "0100"), ("01", "0101"), ("02", "0200")]:
        (root / folder).mkdir(parents=True, exist_ok=True)
        for suffix in ("r.png", ".txt", "cpos.txt", "cneg.txt"):
            (root / folder / f"pcd{image}{suffix}").write_text("x")


def test_layout_complete_has_no_problems(tmp_path: Path) -> None:
    _cornell_like(tmp_path)
    assert verify_layout(tmp_path, CORNELL_LIKE) == []


def test_layout_finds_a_missing_file(tmp_path: Path) -> None:
    _cornell_like(tmp_path)
    (tmp_path / "01" / "pcd0101cneg.txt").unlink()
    problems = verify_layout(tmp_path, CORNELL_LIKE)
    assert problems == [f"{tmp_path / '01' / 'pcd0101cneg.txt'}: missing (companion of 01/pcd0101r.png)"]


def test_layout_finds_a_wrong_count_and_a_missing_folder(tmp_path: Path) -> None:
    _cornell_like(tmp_path)
    (tmp_path / "02" / "pcd0200r.png").unlink()
    assert any("expected 3 files, found 2" in p for p in verify_layout(tmp_path, CORNELL_LIKE))
    assert verify_layout(tmp_path / "absent", CORNELL_LIKE) == [f"{tmp_path / 'absent'}: folder does not exist"]


def test_layout_with_unknown_count_needs_min_count(tmp_path: Path) -> None:
    layout = [{"glob": "*/*_grasps.txt", "count": None, "min_count": 1}]
    assert verify_layout(tmp_path, layout) == [f"{tmp_path / '*/*_grasps.txt'}: expected at least 1 files, found 0"]
    no_default = [{"glob": "*/*_grasps.txt", "count": None}]
    assert verify_layout(tmp_path, no_default) == [f"{tmp_path / '*/*_grasps.txt'}: layout entry states neither count nor min_count"]


@pytest.mark.parametrize("entry,fragment", [
    ({"glob": "*", "count": None}, "needs an explicit min_count"),
    ({"glob": "*", "count": 3, "min_count": 1}, "min_count: only for a count that is not established"),
    ({"count": 3}, "exactly one of 'glob'"),
    ({"glob": "*", "discover": "multi", "count": 3}, "exactly one of 'glob'"),
    ({"discover": "multi", "count": 3, "companions": {"regex": "x", "paths": ["y"]}}, "apply to 'glob' entries only"),
    ({"glob": "*", "count": 3, "rectangles": 4}, "'rectangles' applies to 'discover' entries only"),
])
def test_manifest_layout_entries_are_checked(tmp_path: Path, entry: dict, fragment: str) -> None:
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(_manifest([], [entry], manual=True)))
    with pytest.raises(GraspReproError, match=r"datasets\.toy\.layout\[0\]: .*" + fragment):
        load_manifest(path)


def test_manifest_discover_kind_is_validated(tmp_path: Path) -> None:
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(_manifest([], [{"discover": "coco", "count": 3}], manual=True)))
    with pytest.raises(GraspReproError, match=r"datasets\.toy\.layout\[0\]\.discover"):
        load_manifest(path)


def _hand_placed(**extra) -> dict:
    return {"name": "z.txt", "url": None, "size": None, "md5": None, "archive": None, "extract_to": ".", **extra}


def test_manifest_hand_placed_file_in_a_fetched_dataset(tmp_path: Path) -> None:
    fetched = {"name": "a.tar", "url": "http://127.0.0.1/a.tar", "size": None, "md5": None, "archive": "tar", "extract_to": "."}
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(_manifest([fetched, _hand_placed(manual=True, instructions="Put z.txt there.")], [])))
    assert load_manifest(path)["datasets"]["toy"]["files"][1]["manual"] is True
    for entry, fragment in [(_hand_placed(), r"files\[1\]\.url: null, but neither"),
                            (_hand_placed(manual=True), r"files\[1\]\.instructions"),
                            (_hand_placed(manual=True, instructions="x", archive="tar"), r"files\[1\]\.archive")]:
        path.write_text(yaml.safe_dump(_manifest([fetched, entry], [])))
        with pytest.raises(GraspReproError, match=fragment):
            load_manifest(path)
    path.write_text(yaml.safe_dump(_manifest([_hand_placed(manual=True, instructions="x")], [])))
    with pytest.raises(GraspReproError, match=r"files: nothing to fetch"):
        load_manifest(path)


# --- whole datasets -------------------------------------------------------------------

def _toy_archive() -> bytes:
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as handle:
        for folder, image in [("01", "0100"), ("01", "0101"), ("02", "0200")]:
            for suffix in ("r.png", ".txt", "cpos.txt", "cneg.txt"):
                data = f"{folder}/{image}{suffix}".encode()
                info = tarfile.TarInfo(f"{folder}/pcd{image}{suffix}")
                info.size = len(data)
                handle.addfile(info, io.BytesIO(data))
    return buffer.getvalue()


def test_acquire_dataset_fetches_extracts_verifies_then_stays_offline(tmp_path: Path) -> None:
    archive = _toy_archive()
    with LoopbackServer({"/toy.tar.gz": archive}) as server:
        files = [{"name": "toy.tar.gz", "url": server.url("/toy.tar.gz"), "size": len(archive),
                  "md5": hashlib.md5(archive).hexdigest(), "archive": "tar", "extract_to": "."}]
        manifest = _manifest(files, CORNELL_LIKE)
        target = acquire_dataset(manifest, "toy", tmp_path / "resources", **FAST)
        assert target == tmp_path / "resources" / "datasets" / "toy"
        assert (target / "01" / "pcd0101cpos.txt").read_text() == "01/0101cpos.txt"
        assert acquire_dataset(manifest, "toy", tmp_path / "resources", **FAST) == target
        assert server.count() == 1  # the second call verified the layout and used no network


def test_acquire_dataset_reports_incomplete_archive(tmp_path: Path) -> None:
    archive = _toy_archive()
    with LoopbackServer({"/toy.tar.gz": archive}) as server:
        files = [{"name": "toy.tar.gz", "url": server.url("/toy.tar.gz"), "size": None, "md5": None,
                  "archive": "tar", "extract_to": "."}]
        layout = [dict(CORNELL_LIKE[1], count=4)]
        with pytest.raises(GraspReproError, match="incomplete after download: .*expected 4 files, found 3"):
            acquire_dataset(_manifest(files, layout), "toy", tmp_path / "resources", **FAST)


def test_hand_placed_file_is_never_fetched_and_the_marker_counts_images(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    archive = _toy_archive()
    with LoopbackServer({"/toy.tar.gz": archive}) as server:
        files = [{"name": "toy.tar.gz", "url": server.url("/toy.tar.gz"), "size": None, "md5": None, "archive": "tar", "extract_to": "."},
                 _hand_placed(manual=True, instructions="Get z.txt from the processed-data files.")]
        manifest = _manifest(files, CORNELL_LIKE)
        manifest["datasets"]["toy"]["format"] = "cornell"
        path = tmp_path / "datasets.yaml"
        path.write_text(yaml.safe_dump(manifest))
        marker = tmp_path / "layout.ok"
        args = ["download", "--dataset", "toy", "--manifest", str(path), "--resources", str(tmp_path / "resources"), "--marker", str(marker)]
        assert main(args) == 0
        assert server.count() == 1 and [r.path for r in server.requests] == ["/toy.tar.gz"]
    target = tmp_path / "resources" / "datasets" / "toy"
    assert marker.read_text() == f"dataset: toy\nlayout: verified\nfiles: 12\nimages: 3\nmanual file: {target / 'z.txt'} (absent)\n"
    captured = capsys.readouterr()
    assert captured.out.strip() == str(target)
    assert "images: 3" in captured.err and "z.txt is absent" in captured.err and "processed-data files" in captured.err
    (target / "z.txt").write_text("0100 1 thing 1\n")
    assert main(args) == 0  # offline now: the layout verifies
    assert marker.read_text().endswith(f"manual file: {target / 'z.txt'} (present)\n")


def test_manual_dataset_absent_gives_instructions(tmp_path: Path) -> None:
    manifest = _manifest([], CORNELL_LIKE, manual=True)
    with pytest.raises(GraspReproError) as caught:
        acquire_dataset(manifest, "toy", tmp_path / "resources")
    message = str(caught.value)
    assert "folder does not exist" in message and "Put the toy archive contents" in message
    _cornell_like(tmp_path / "resources" / "datasets" / "toy")
    assert acquire_dataset(manifest, "toy", tmp_path / "resources") == tmp_path / "resources" / "datasets" / "toy"


def test_unknown_dataset_and_unknown_layout_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(GraspReproError, match="unknown dataset 'nope'.*toy"):
        acquire_dataset(_manifest([], [], manual=True), "nope", tmp_path)
    with pytest.raises(GraspReproError, match="no layout to verify"):
        acquire_dataset(_manifest([], None, manual=True), "toy", tmp_path)


# --- command line ---------------------------------------------------------------------

def test_cli_url_download(server: LoopbackServer, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "cli.bin"
    assert main(["download", "--url", server.url("/data.bin"), "--md5", DATA_MD5, "--out", str(out)]) == 0
    assert out.read_bytes() == DATA and capsys.readouterr().out.strip() == str(out)


def test_cli_wrong_md5_exits_2_with_one_line(server: LoopbackServer, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "cli.bin"
    assert main(["download", "--url", server.url("/data.bin"), "--md5", "f" * 32, "--out", str(out)]) == 2
    error = capsys.readouterr().err
    assert error.startswith("grasprepro download: error: download failed") and error.count("\n") == 1
    assert not out.exists()


def test_cli_manual_dataset_reports_instructions(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    code = main(["download", "--dataset", "jacquard", "--manifest", str(REPO / "config" / "datasets.yaml"),
                 "--resources", str(tmp_path)])
    assert code == 2
    assert "jacquard.liris.cnrs.fr" in capsys.readouterr().err


def test_hand_placed_file_with_a_recorded_md5_is_checked(tmp_path: Path) -> None:
    from grasprepro.data.download import manual_files

    (tmp_path / "z.txt").write_text("0100 1 thing 1\n")
    good = hashlib.md5(b"0100 1 thing 1\n").hexdigest()
    dataset = {"files": [_hand_placed(manual=True, instructions="Get it.", md5=good)]}
    assert manual_files(dataset, tmp_path) == [(tmp_path / "z.txt", True, "Get it.")]
    dataset["files"][0]["md5"] = "0" * 32
    with pytest.raises(GraspReproError, match=r"z.txt: md5 [0-9a-f]{32}, expected 0{32}; Get it."):
        manual_files(dataset, tmp_path)


def test_a_subset_checks_structure_not_counts(tmp_path: Path) -> None:
    """A preset with ``subset: true`` gets past the manifest's exact counts, never past a broken structure."""
    _cornell_like(tmp_path)
    (tmp_path / "02" / "pcd0200r.png").unlink()
    assert verify_layout(tmp_path, CORNELL_LIKE, counts=False) == []
    assert any("expected 3 files, found 2" in p for p in verify_layout(tmp_path, CORNELL_LIKE))
    (tmp_path / "01" / "pcd0101cneg.txt").unlink()
    assert verify_layout(tmp_path, CORNELL_LIKE, counts=False) == [
        f"{tmp_path / '01' / 'pcd0101cneg.txt'}: missing (companion of 01/pcd0101r.png)"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert verify_layout(empty, CORNELL_LIKE, counts=False)[0] == f"{empty / '[0-9][0-9]'}: no dirs at all"


def test_manual_subset_gets_a_marker_that_says_so(tmp_path: Path) -> None:
    manifest = _manifest([], CORNELL_LIKE, manual=True)
    path = tmp_path / "datasets.yaml"
    path.write_text(yaml.safe_dump(manifest))
    target = tmp_path / "resources" / "datasets" / "toy"
    _cornell_like(target)
    (target / "02" / "pcd0200r.png").unlink()
    args = ["download", "--dataset", "toy", "--manifest", str(path), "--resources", str(tmp_path / "resources")]
    assert main(args) == 2  # the manifest's counts: incomplete
    marker = tmp_path / "layout.ok"
    assert main([*args, "--subset", "--marker", str(marker)]) == 0
    assert "layout: verified (structure only: a subset, counts not checked)" in marker.read_text()
