"""Safe extraction of zip and tar (gz/bz2/xz) archives.

Every member is checked before anything is written: a member whose path is absolute,
contains ``..``, passes through a symlink of the same archive, is a symlink or hard link
resolving outside the target, or is a device file, FIFO or socket is refused with a
GraspReproError naming the archive and the member. The archive is unpacked into a
temporary folder beside the target and moved into place only when complete, so a
failure leaves nothing half-written.
"""

from __future__ import annotations

import os
import posixpath
import shutil
import stat
import tarfile
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from grasprepro import GraspReproError

_COPY_CHUNK = 1 << 20


@dataclass(frozen=True)
class Member:
    """One archive entry reduced to what the safety checks need."""

    name: str  # normalised path inside the archive, '/'-separated, no leading './'
    kind: str  # 'file', 'dir', 'symlink', 'hardlink' or 'special'
    link: str = ""  # link target for symlinks and hard links, as stored


def archive_kind(archive: Path) -> str:
    """'zip' or 'tar' by content (not by name); GraspReproError if it is neither."""
    if not archive.is_file():
        raise GraspReproError(f"{archive}: archive not found")
    # Tar first: a plain tar whose last member is a zip can pass is_zipfile.
    if tarfile.is_tarfile(archive):
        return "tar"
    if zipfile.is_zipfile(archive):
        return "zip"
    raise GraspReproError(f"{archive}: not a zip or tar archive")


def _normalise(archive: Path, raw_name: str) -> str:
    """Member path as a clean relative POSIX path; refuses absolute paths and '..'."""
    name = raw_name.replace("\\", "/")
    if name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        raise GraspReproError(f"{archive}: member {raw_name!r} has an absolute path; refusing to extract")
    parts = [part for part in name.split("/") if part not in ("", ".")]
    if ".." in parts:
        raise GraspReproError(f"{archive}: member {raw_name!r} escapes the target with '..'; refusing to extract")
    return "/".join(parts)


def _inside(path: str) -> bool:
    """True when a normalised relative POSIX path stays inside the extraction root."""
    normal = posixpath.normpath(path)
    return not (normal == ".." or normal.startswith("../") or normal.startswith("/"))


def _zip_members(archive: Path, handle: zipfile.ZipFile) -> list[Member]:
    members = []
    for info in handle.infolist():
        name = _normalise(archive, info.filename)
        file_type = stat.S_IFMT(info.external_attr >> 16)  # 0 when the creator stored none
        if info.is_dir():
            kind, link = "dir", ""
        elif file_type == stat.S_IFLNK:
            kind, link = "symlink", handle.read(info).decode("utf-8", errors="replace")
        elif file_type not in (0, stat.S_IFREG, stat.S_IFDIR):
            kind, link = "special", ""
        else:
            kind, link = "file", ""
        members.append(Member(name, kind, link))
    return members


def _tar_members(archive: Path, handle: tarfile.TarFile) -> list[Member]:
    members = []
    for info in handle.getmembers():
        name = _normalise(archive, info.name)
        if info.isdir():
            kind = "dir"
        elif info.issym():
            kind = "symlink"
        elif info.islnk():
            kind = "hardlink"
        elif info.isfile():
            kind = "file"
        else:
            kind = "special"
        members.append(Member(name, kind, info.linkname if kind in ("symlink", "hardlink") else ""))
    return members


def check_members(archive: Path, members: list[Member]) -> None:
    """Raise GraspReproError for the first member that could write outside the target."""
    symlinks = {m.name for m in members if m.kind == "symlink"}
    for member in members:
        where = f"{archive}: member {member.name!r}"
        if member.kind == "special":
            raise GraspReproError(f"{where} is a device file, FIFO or socket; refusing to extract")
        parents = member.name.split("/")[:-1]
        for depth in range(1, len(parents) + 1):
            if "/".join(parents[:depth]) in symlinks:
                raise GraspReproError(f"{where} lies below a symlink of the same archive; refusing to extract")
        if member.kind == "symlink":
            if member.link.startswith("/") or not member.link:
                raise GraspReproError(f"{where} is a symlink to {member.link!r} outside the target; refusing to extract")
            if not _inside(posixpath.join(posixpath.dirname(member.name), member.link)):
                raise GraspReproError(f"{where} is a symlink to {member.link!r} outside the target; refusing to extract")
        if member.kind == "hardlink":
            link = member.link.replace("\\", "/")
            if link.startswith("/") or not _inside(link):
                raise GraspReproError(f"{where} is a hard link to {member.link!r} outside the target; refusing to extract")


def list_members(archive: Path) -> list[Member]:
    """The archive's members after the safety checks (nothing is written)."""
    kind = archive_kind(archive)
    try:
        if kind == "zip":
            with zipfile.ZipFile(archive) as handle:
                members = _zip_members(archive, handle)
        else:
            with tarfile.open(archive, "r:*") as handle:
                members = _tar_members(archive, handle)
    except (zipfile.BadZipFile, tarfile.TarError, EOFError, OSError) as error:
        raise GraspReproError(f"{archive}: cannot read archive: {error}") from error
    check_members(archive, members)
    return members


def _unpack_zip(archive: Path, members: list[Member], into: Path) -> None:
    with zipfile.ZipFile(archive) as handle:
        for info, member in zip(handle.infolist(), members):
            if not member.name:
                continue
            path = into / member.name
            if member.kind == "dir":
                path.mkdir(parents=True, exist_ok=True)
                continue
            path.parent.mkdir(parents=True, exist_ok=True)
            if member.kind == "symlink":
                os.symlink(member.link, path)
                continue
            with handle.open(info) as source, open(path, "wb") as sink:
                shutil.copyfileobj(source, sink, _COPY_CHUNK)


def _unpack_tar(archive: Path, into: Path) -> None:
    with tarfile.open(archive, "r:*") as handle:
        # The members were checked already; the 'data' filter is a second guard.
        handle.extractall(into, filter="data")


def _move_into(staging: Path, target: Path, archive: Path) -> None:
    """Move the staged top-level entries into target, refusing to overwrite anything."""
    if not target.exists():
        os.replace(staging, target)
        return
    if not target.is_dir():
        raise GraspReproError(f"{archive}: extraction target {target} exists and is not a folder")
    entries = sorted(staging.iterdir())
    clashes = [entry.name for entry in entries if os.path.lexists(target / entry.name)]
    if clashes:
        raise GraspReproError(
            f"{archive}: {target / clashes[0]} already exists ({len(clashes)} clashing entries); "
            "remove it to extract again"
        )
    for entry in entries:
        os.replace(entry, target / entry.name)


def extract(archive: Path, target: Path) -> list[Path]:
    """Extract a zip or tar archive into target; return the extracted paths (sorted).

    All members are checked first (see the module docstring). The archive is unpacked
    into a temporary folder beside target, then renamed onto target (or, when target
    already exists, its top-level entries are moved in after checking none clashes).
    """
    archive, target = Path(archive), Path(target)
    members = list_members(archive)
    kind = archive_kind(archive)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".extracting", dir=target.parent))
    try:
        try:
            if kind == "zip":
                _unpack_zip(archive, members, staging)
            else:
                _unpack_tar(archive, staging)
        except (zipfile.BadZipFile, tarfile.TarError, EOFError, OSError) as error:
            raise GraspReproError(f"{archive}: extraction failed: {error}") from error
        _move_into(staging, target, archive)
    finally:
        if staging.exists():
            shutil.rmtree(staging)
    names = sorted({member.name for member in members if member.name})
    return [target / name for name in names]
