"""Safe archive extraction: good zip/tar archives extract; escaping members are refused first."""

from __future__ import annotations

import io
import os
import stat
import tarfile
import zipfile
from pathlib import Path
from unittest import mock

import pytest

from grasprepro import GraspReproError
from grasprepro.data.archives import archive_kind, extract

FILES = {"top/a.txt": b"alpha\n", "top/sub/b.bin": bytes(range(256)) * 10, "c.txt": b"gamma"}


def _tar(path: Path, mode: str, members: list[tuple[tarfile.TarInfo, bytes | None]]) -> Path:
    with tarfile.open(path, mode) as handle:
        for info, data in members:
            if data is not None:
                info.size = len(data)
            handle.addfile(info, io.BytesIO(data) if data is not None else None)
    return path


def _file(name: str, data: bytes) -> tuple[tarfile.TarInfo, bytes]:
    return tarfile.TarInfo(name), data


def _link(name: str, target: str, kind: bytes = tarfile.SYMTYPE) -> tuple[tarfile.TarInfo, None]:
    info = tarfile.TarInfo(name)
    info.type = kind
    info.linkname = target
    return info, None


def _good_tar_members() -> list[tuple[tarfile.TarInfo, bytes]]:
    return [_file(name, data) for name, data in FILES.items()]


def _zip(path: Path, entries: dict[str, bytes], symlinks: dict[str, str] | None = None) -> Path:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as handle:
        for name, data in entries.items():
            handle.writestr(name, data)
        for name, target in (symlinks or {}).items():
            info = zipfile.ZipInfo(name)
            info.external_attr = (stat.S_IFLNK | 0o777) << 16
            handle.writestr(info, target)
    return path


def _snapshot(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _assert_refused(archive: Path, work: Path, member: str) -> None:
    """Extraction raises naming archive and member before writing anything at all."""
    before = _snapshot(work)
    target = work / "out" / "target"
    no_writes = mock.patch("grasprepro.data.archives.tempfile.mkdtemp", side_effect=AssertionError("wrote before checking"))
    with no_writes, pytest.raises(GraspReproError) as caught:
        extract(archive, target)
    message = str(caught.value)
    assert str(archive) in message and member in message
    assert _snapshot(work) == before  # no target, no temp folder, nothing outside
    assert not (work / "escaped.txt").exists()


@pytest.mark.parametrize("mode", ["w", "w:gz", "w:bz2", "w:xz"])
def test_good_tar_extracts_every_file(tmp_path: Path, mode: str) -> None:
    archive = _tar(tmp_path / "good.tar", mode, _good_tar_members())
    target = tmp_path / "target"
    paths = extract(archive, target)
    for name, data in FILES.items():
        assert (target / name).read_bytes() == data
        assert target / name in paths
    assert archive_kind(archive) == "tar"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_good_zip_extracts_every_file(tmp_path: Path) -> None:
    archive = _zip(tmp_path / "good.zip", FILES)
    target = tmp_path / "target"
    paths = extract(archive, target)
    for name, data in FILES.items():
        assert (target / name).read_bytes() == data
    assert sorted(paths) == sorted(target / name for name in FILES)
    assert archive_kind(archive) == "zip"


def test_inside_symlink_is_kept(tmp_path: Path) -> None:
    archive = _tar(tmp_path / "links.tar", "w", _good_tar_members() + [_link("top/link", "sub/b.bin")])
    target = tmp_path / "target"
    extract(archive, target)
    assert (target / "top" / "link").is_symlink()
    assert (target / "top" / "link").read_bytes() == FILES["top/sub/b.bin"]


def test_zip_inside_symlink_is_kept(tmp_path: Path) -> None:
    archive = _zip(tmp_path / "links.zip", FILES, symlinks={"top/link": "sub/b.bin"})
    target = tmp_path / "target"
    extract(archive, target)
    assert (target / "top" / "link").is_symlink()
    assert (target / "top" / "link").read_bytes() == FILES["top/sub/b.bin"]


def test_tar_dotdot_member_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    # The bad member comes last: the good ones before it must not be written either.
    archive = _tar(tmp_path / "bad.tar", "w:gz", _good_tar_members() + [_file("top/../../../escaped.txt", b"x")])
    _assert_refused(archive, tmp_path, "escaped.txt")


def test_tar_absolute_member_is_refused(tmp_path: Path) -> None:
    outside = tmp_path / "escaped.txt"
    archive = _tar(tmp_path / "abs.tar", "w", _good_tar_members() + [_file(str(outside), b"x")])
    _assert_refused(archive, tmp_path, "escaped.txt")


def test_tar_symlink_pointing_outside_is_refused(tmp_path: Path) -> None:
    archive = _tar(tmp_path / "sym.tar", "w", _good_tar_members() + [_link("top/evil", "../../escaped.txt")])
    _assert_refused(archive, tmp_path, "top/evil")


def test_tar_absolute_symlink_is_refused(tmp_path: Path) -> None:
    archive = _tar(tmp_path / "abssym.tar", "w", [_link("evil", "/etc/passwd")])
    _assert_refused(archive, tmp_path, "evil")


def test_tar_hardlink_pointing_outside_is_refused(tmp_path: Path) -> None:
    archive = _tar(tmp_path / "hard.tar", "w", _good_tar_members() + [_link("hard", "../escaped.txt", tarfile.LNKTYPE)])
    _assert_refused(archive, tmp_path, "hard")


def test_tar_member_below_a_symlink_is_refused(tmp_path: Path) -> None:
    # 'b' -> '.' is harmless alone, but 'b/x' -> '../escaped.txt' would resolve outside.
    archive = _tar(tmp_path / "chain.tar", "w", [_link("b", "."), _link("b/x", "../escaped.txt")])
    _assert_refused(archive, tmp_path, "b/x")


@pytest.mark.parametrize("kind", [tarfile.CHRTYPE, tarfile.BLKTYPE, tarfile.FIFOTYPE])
def test_tar_device_and_fifo_members_are_refused(tmp_path: Path, kind: bytes) -> None:
    info = tarfile.TarInfo("dev/thing")
    info.type = kind
    archive = _tar(tmp_path / "dev.tar", "w", _good_tar_members() + [(info, None)])
    _assert_refused(archive, tmp_path, "dev/thing")


def test_zip_dotdot_member_is_refused(tmp_path: Path) -> None:
    archive = _zip(tmp_path / "bad.zip", {**FILES, "../escaped.txt": b"x"})
    _assert_refused(archive, tmp_path, "../escaped.txt")


def test_zip_absolute_member_is_refused(tmp_path: Path) -> None:
    archive = tmp_path / "abs.zip"
    with zipfile.ZipFile(archive, "w") as handle:
        handle.writestr("ok.txt", b"fine")
        info = zipfile.ZipInfo("placeholder")
        info.filename = "/tmp/escaped.txt"  # ZipInfo() strips a leading '/'; set it as stored
        handle.writestr(info, b"x")
    _assert_refused(archive, tmp_path, "/tmp/escaped.txt")


def test_zip_symlink_pointing_outside_is_refused(tmp_path: Path) -> None:
    archive = _zip(tmp_path / "sym.zip", FILES, symlinks={"top/evil": "../../escaped.txt"})
    _assert_refused(archive, tmp_path, "top/evil")


def test_extract_into_existing_target_merges_and_refuses_clashes(tmp_path: Path) -> None:
    target = tmp_path / "target"
    (target / "other").mkdir(parents=True)
    extract(_tar(tmp_path / "one.tar", "w", [_file("01/a.txt", b"1")]), target)
    extract(_tar(tmp_path / "two.tar", "w", [_file("02/b.txt", b"2")]), target)
    assert sorted(p.name for p in target.iterdir()) == ["01", "02", "other"]
    clash = _tar(tmp_path / "three.tar", "w", [_file("03/c.txt", b"3"), _file("01/a.txt", b"changed")])
    with pytest.raises(GraspReproError, match="already exists"):
        extract(clash, target)
    assert sorted(p.name for p in target.iterdir()) == ["01", "02", "other"]  # 03 not moved in either
    assert (target / "01" / "a.txt").read_bytes() == b"1"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_not_an_archive_is_a_clear_error(tmp_path: Path) -> None:
    junk = tmp_path / "junk.tar.gz"
    junk.write_bytes(b"<html>not found</html>")
    with pytest.raises(GraspReproError, match="not a zip or tar archive"):
        extract(junk, tmp_path / "target")
    assert not (tmp_path / "target").exists()


def test_truncated_archive_leaves_nothing(tmp_path: Path) -> None:
    whole = _tar(tmp_path / "whole.tar.gz", "w:gz", [_file("big.bin", os.urandom(200_000))])
    cut = tmp_path / "cut.tar.gz"
    cut.write_bytes(whole.read_bytes()[:60_000])
    with pytest.raises(GraspReproError):
        extract(cut, tmp_path / "target")
    assert not (tmp_path / "target").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
