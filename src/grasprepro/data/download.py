"""Verified data acquisition: a dataset manifest, resumable checked downloads, layout checks.

The manifest (config/datasets.yaml) lists per dataset the files to fetch (url, size, md5,
archive kind, where to extract), whether the data must be placed by hand, and the
folder layout that proves an extracted or placed dataset is complete. Only the standard
library talks to the network (urllib.request).
"""

from __future__ import annotations

import hashlib
import http.client
import os
import re
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.data.archives import archive_kind, extract

_CHUNK = 1 << 20
_CONTENT_RANGE = re.compile(r"^bytes (\d+)-(\d+)/(\d+|\*)$")
_RETRYABLE_STATUS = {408, 425, 429, 500, 502, 503, 504}

DISCOVERY_KINDS = ("multi",)  # layout checks backed by a reader's own discovery function

_LAYOUT_ENTRY = {
    "type": "object",
    "required": ["count"],
    "additionalProperties": False,
    "properties": {
        "glob": {"type": "string", "minLength": 1},
        "discover": {"enum": list(DISCOVERY_KINDS)},
        "type": {"enum": ["file", "dir"]},
        "count": {"type": ["integer", "null"], "minimum": 0},
        "min_count": {"type": "integer", "minimum": 0},
        "rectangles": {"type": ["integer", "null"], "minimum": 0},
        "companions": {
            "type": "object",
            "required": ["regex", "paths"],
            "additionalProperties": False,
            "properties": {
                "regex": {"type": "string"},
                "paths": {"type": "array", "items": {"type": "string"}, "minItems": 1},
            },
        },
    },
}

_FILE_ENTRY = {
    "type": "object",
    "required": ["name", "url", "size", "md5", "archive", "extract_to"],
    "additionalProperties": False,
    "properties": {
        "name": {"type": "string", "pattern": r"^[^/\\]+$"},
        "url": {"type": ["string", "null"], "pattern": r"^https?://"},
        "size": {"type": ["integer", "null"], "minimum": 0},
        "md5": {"type": ["string", "null"], "pattern": r"^[0-9a-f]{32}$"},
        "sha256": {"type": "string", "pattern": r"^[0-9a-f]{64}$"},
        "archive": {"enum": ["zip", "tar", None]},
        "extract_to": {"type": "string", "minLength": 1},
        "manual": {"type": "boolean"},
        "instructions": {"type": "string", "minLength": 1},
    },
}

MANIFEST_SCHEMA = {
    "type": "object",
    "required": ["version", "datasets"],
    "additionalProperties": False,
    "properties": {
        "version": {"const": 1},
        "datasets": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {
                "type": "object",
                "required": ["description", "target", "manual", "instructions", "files", "layout"],
                "additionalProperties": False,
                "properties": {
                    "description": {"type": "string"},
                    "source": {"type": "string"},
                    "format": {"enum": ["cornell", "jacquard", "multi"]},
                    "target": {"type": "string", "minLength": 1},
                    "manual": {"type": "boolean"},
                    "instructions": {"type": "string", "minLength": 1},
                    "files": {"type": "array", "items": _FILE_ENTRY},
                    "layout": {"type": ["array", "null"], "items": _LAYOUT_ENTRY},
                },
            },
        },
    },
}


def _key_path(parts: Any) -> str:
    """'datasets.cornell.files[0].md5' from a jsonschema path."""
    text = ""
    for part in parts:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "(top level)"


def _relative_inside(value: str) -> bool:
    """True for a relative path without '..' components."""
    path = Path(value)
    return not path.is_absolute() and ".." not in path.parts


def _file_problem(dataset: dict, entry: dict) -> str | None:
    """What is wrong with one file entry beyond its schema, or None."""
    if not _relative_inside(entry["extract_to"]):
        return "extract_to: must be a relative path without '..'"
    if entry.get("manual"):
        if entry["archive"] is not None:
            return "archive: a file placed by hand (manual: true) must be a plain file (archive: null)"
        if not entry.get("instructions"):
            return "instructions: a file placed by hand (manual: true) needs instructions on how to get it"
    elif not dataset["manual"] and entry["url"] is None:
        return "url: null, but neither the dataset nor the file is manual"
    if "sha256" in entry and not entry.get("manual"):
        return "sha256: pinned for files placed by hand (manual: true) only; fetched files are verified by md5"
    return None


def _layout_problem(check: dict) -> str | None:
    """What is wrong with one layout entry beyond its schema, or None."""
    if ("glob" in check) == ("discover" in check):
        return "needs exactly one of 'glob' (a file pattern) and 'discover' (a reader's discovery)"
    if "discover" in check and ({"type", "companions"} & set(check)):
        return "'type' and 'companions' apply to 'glob' entries only"
    if "glob" in check and "rectangles" in check:
        return "'rectangles' applies to 'discover' entries only"
    if check["count"] is None and "min_count" not in check:
        return "count: null (not established) needs an explicit min_count, a documented lower bound"
    if check["count"] is not None and "min_count" in check:
        return "min_count: only for a count that is not established (count: null)"
    regex = (check.get("companions") or {}).get("regex")
    if regex is not None:
        try:
            re.compile(regex)
        except re.error as error:
            return f"companions.regex: {error}"
    return None


def _check_semantics(path: Path, manifest: dict) -> None:
    """Rules the schema cannot express; each error names the file and the key."""
    for name, dataset in manifest["datasets"].items():
        where = f"{path}: datasets.{name}"
        if not _relative_inside(dataset["target"]):
            raise GraspReproError(f"{where}.target: must be a relative path without '..'")
        for index, entry in enumerate(dataset["files"]):
            problem = _file_problem(dataset, entry)
            if problem:
                raise GraspReproError(f"{where}.files[{index}].{problem}")
        if not dataset["manual"] and not [e for e in dataset["files"] if not e.get("manual")]:
            raise GraspReproError(f"{where}.files: nothing to fetch, but the dataset is not manual")
        for index, check in enumerate(dataset["layout"] or []):
            problem = _layout_problem(check)
            if problem:
                raise GraspReproError(f"{where}.layout[{index}]: {problem}")


def load_manifest(path: str | os.PathLike) -> dict:
    """Read and validate a datasets manifest; GraspReproError names the file and the key."""
    path = Path(path)
    try:
        manifest = yaml.safe_load(path.read_text())
    except OSError as error:
        raise GraspReproError(f"{path}: cannot read manifest: {error.strerror}") from error
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        raise GraspReproError(f"{path}{line}: invalid YAML: {getattr(error, 'problem', error)}") from error
    validator = jsonschema.Draft202012Validator(MANIFEST_SCHEMA)
    errors = sorted(validator.iter_errors(manifest), key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    if errors:
        error = errors[0]
        raise GraspReproError(f"{path}: {_key_path(error.absolute_path)}: {error.message}")
    _check_semantics(path, manifest)
    return manifest


def md5sum(path: str | os.PathLike) -> str:
    """Hex md5 of a file, read in 1 MiB chunks."""
    digest = hashlib.md5()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(_CHUNK), b""):
            digest.update(chunk)
    return digest.hexdigest()


class _Transient(Exception):
    """A failure worth retrying (connection trouble, truncated body, 5xx)."""


class _Permanent(Exception):
    """A failure that retrying will not fix (404, wrong checksum, wrong size)."""


class _ChecksumMismatch(_Permanent):
    """The complete file has the wrong md5 (the .part has been deleted)."""


def _part_path(dest: Path) -> Path:
    return dest.with_suffix(dest.suffix + ".part")


def _open(url: str, offset: int, timeout: float):
    """urlopen with a Range header when resuming; HTTP errors become _Transient/_Permanent."""
    request = urllib.request.Request(url, headers={"User-Agent": "grasprepro", "Accept-Encoding": "identity"})
    if offset:
        request.add_header("Range", f"bytes={offset}-")
    try:
        return urllib.request.urlopen(request, timeout=timeout)
    except urllib.error.HTTPError as error:
        error.close()
        if error.code == 416:
            return None  # nothing left to send: verify what is there
        if error.code in _RETRYABLE_STATUS:
            raise _Transient(f"HTTP {error.code} {error.reason}") from error
        raise _Permanent(f"HTTP {error.code} {error.reason}") from error
    except urllib.error.URLError as error:
        raise _Transient(f"{error.reason}") from error
    except (OSError, http.client.HTTPException) as error:
        raise _Transient(f"{type(error).__name__}: {error}") from error


def _start_of(response, offset: int) -> int:
    """Where the body starts in the file: 0 for 200, the Content-Range start for 206."""
    if response.status != 206:
        return 0
    match = _CONTENT_RANGE.match(response.headers.get("Content-Range", ""))
    if not match or int(match.group(1)) != offset:
        raise _Transient(f"server answered Range bytes={offset}- with Content-Range {response.headers.get('Content-Range')!r}")
    return offset


def _stream(response, part: Path, start: int) -> None:
    """Write the body at `start` of part (truncating from there); raise _Transient if cut short."""
    expected = response.headers.get("Content-Length")
    received = 0
    with open(part, "r+b" if start and part.exists() else "wb") as sink:
        sink.seek(start)
        sink.truncate()
        while True:
            chunk = response.read1(_CHUNK)  # returns what has arrived: a timeout loses nothing
            if not chunk:
                break
            sink.write(chunk)
            received += len(chunk)
    if expected is not None and received < int(expected):
        raise _Transient(f"transfer cut short after {start + received} bytes")


def _transfer(url: str, part: Path, size: int | None, timeout: float) -> None:
    """One attempt: resume or start the download into part."""
    offset = part.stat().st_size if part.exists() else 0
    if size is not None and offset > size:
        part.unlink()
        offset = 0
    if size is not None and offset == size:
        return  # already complete: verify it
    response = _open(url, offset, timeout)
    if response is None:
        return
    with response:
        try:
            _stream(response, part, _start_of(response, offset))
        except (OSError, http.client.HTTPException) as error:
            raise _Transient(f"{type(error).__name__}: {error}") from error


def _verify(part: Path, md5: str | None, size: int | None) -> None:
    """Raise _Permanent (after deleting part) when size or md5 is wrong."""
    actual_size = part.stat().st_size
    if size is not None and actual_size != size:
        if actual_size < size:
            raise _Transient(f"got {actual_size} of {size} bytes")
        part.unlink()
        raise _Permanent(f"size {actual_size} bytes, expected {size}")
    if md5 is not None:
        actual = md5sum(part)
        if actual != md5:
            part.unlink()
            raise _ChecksumMismatch(f"md5 mismatch: got {actual}")


def _present(dest: Path, md5: str | None, size: int | None) -> bool:
    """True when dest already holds the expected file (checked without the network)."""
    if not dest.is_file():
        return False
    if size is not None and dest.stat().st_size != size:
        return False
    return md5 is None or md5sum(dest) == md5


def fetch(
    url: str,
    dest: Path,
    md5: str | None,
    *,
    size: int | None = None,
    timeout: float = 30,
    retries: int = 4,
    backoff: float = 1.0,
) -> Path:
    """Download url to dest, verified; resume a partial download; return dest.

    A dest that already has the right md5 (and size) is returned without network access.
    The body goes to ``dest + '.part'``; an existing .part is resumed with a Range request
    (206: append; 200: restart from 0; 416: verify what is there). Connection errors,
    timeouts, truncated bodies and 5xx replies are retried up to `retries` times with
    exponential backoff (backoff, 2*backoff, ...). The finished .part is checked against
    size and md5 and renamed onto dest atomically. A wrong checksum deletes the .part and
    leaves nothing at dest. Any final failure raises GraspReproError in one line.
    """
    dest = Path(dest)
    if _present(dest, md5, size):
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    part = _part_path(dest)
    reason = "no attempt made"
    fresh_retry_done = False
    for attempt in range(retries + 1):
        if attempt:
            time.sleep(backoff * 2 ** (attempt - 1))
        resuming = part.exists() and part.stat().st_size > 0
        try:
            _transfer(url, part, size, timeout)
            if not part.exists():
                part.touch()  # an empty body (or a 416 with nothing on disk) is verified as such
            _verify(part, md5, size)
            os.replace(part, dest)
            return dest
        except _Transient as error:
            reason = str(error)
        except _ChecksumMismatch as error:
            reason = str(error)
            if not resuming or fresh_retry_done:
                break
            fresh_retry_done = True  # a stale .part may be the culprit: one try from scratch
        except _Permanent as error:
            reason = str(error)
            break
    raise GraspReproError(
        _one_line(
            f"download failed: {url} (expected md5 {md5 or 'unknown'}): {reason}; "
            f"download it by hand and place it at {dest}"
        )
    )


def _glob(root: Path, pattern: str, kind: str) -> list[Path]:
    matches = root.glob(pattern)
    return sorted(p for p in matches if (p.is_dir() if kind == "dir" else p.is_file()))


def _companion_problems(root: Path, matches: list[Path], companions: dict) -> list[str]:
    """For each match, every companion path built from the regex groups must exist."""
    regex = re.compile(companions["regex"])
    problems = []
    for match_path in matches:
        relative = match_path.relative_to(root).as_posix()
        found = regex.search(relative)
        if found is None:
            problems.append(f"{match_path}: does not match companions regex {companions['regex']!r}")
            continue
        for template in companions["paths"]:
            companion = root / template.format(**found.groupdict())
            if not companion.exists():
                problems.append(f"{companion}: missing (companion of {relative})")
    return problems


def _count_problem(where: str, what: str, found: int, check: dict) -> str | None:
    """The count check of one layout entry: exact ``count``, or ``min_count`` when the count is not established."""
    expected = check["count"]
    if expected is not None and found != expected:
        return f"{where}: expected {expected} {what}, found {found}"
    minimum = check.get("min_count")
    if expected is None and minimum is None:
        return f"{where}: layout entry states neither count nor min_count"
    if expected is None and found < minimum:
        return f"{where}: expected at least {minimum} {what}, found {found}"
    return None


def _glob_problems(root: Path, check: dict, counts: bool = True) -> list[str]:
    kind = check.get("type", "file")
    matches = _glob(root, check["glob"], kind)
    if counts:
        problems = [_count_problem(str(root / check["glob"]), f"{kind}s", len(matches), check)]
    elif not matches:
        return [f"{root / check['glob']}: no {kind}s at all"]
    else:
        problems = []
    if check.get("companions"):
        problems.extend(_companion_problems(root, matches, check["companions"]))
    return [p for p in problems if p]


def _multi_rectangles(found: dict) -> tuple[int, list[str]]:
    """Valid rectangles over the discovered multi-object images, and any file that cannot be read."""
    from grasprepro.data.formats import multi

    total, problems = 0, []
    for files in found.values():
        try:
            total += len(multi.read_rectangles(files.annotation)[0])
        except GraspReproError as error:
            problems.append(str(error))
    return total, problems


def _discover_problems(root: Path, check: dict, counts: bool = True) -> list[str]:
    """A layout check backed by the reader's own discovery (``discover: multi``): images, companions, rectangles."""
    from grasprepro.data.formats import multi

    found, problems = multi.scan(root)
    where = f"{root} (multi-object images, as the reader finds them)"
    if not counts:
        return problems + ([] if found else [f"{where}: no complete images at all"])
    problems = problems + [p for p in [_count_problem(where, "complete images", len(found), check)] if p]
    if check.get("rectangles") is not None:
        total, unreadable = _multi_rectangles(found)
        problems.extend(unreadable)
        if not unreadable and total != check["rectangles"]:
            problems.append(f"{where}: expected {check['rectangles']} valid rectangles, found {total}")
    return problems


def verify_layout(root: Path, layout: list[dict], counts: bool = True) -> list[str]:
    """Problems with the folder layout under root (empty list: the layout is complete).

    Each layout entry is either a ``glob`` (relative to root) with ``type`` (file or dir,
    default file) and optional ``companions`` (a ``regex`` applied to each match's path
    relative to root, and ``paths`` built from its named groups that must exist next to
    it), or ``discover: multi``: the multi-object reader's own discovery
    (:func:`grasprepro.data.formats.multi.scan`), with an optional total of valid
    ``rectangles``. Both state ``count`` (exact), or ``count: null`` (not established)
    with ``min_count``, a documented lower bound; there is no default.

    ``counts=False`` (a preset that runs on a subset, ``datasets.<name>.subset: true``) checks
    the structure only: every entry finds something, every match has its companions; the
    dataset record then checks the preset's own expected counts.
    """
    root = Path(root)
    if not root.is_dir():
        return [f"{root}: folder does not exist"]
    problems = []
    for check in layout:
        problems.extend(_discover_problems(root, check, counts) if "discover" in check
                        else _glob_problems(root, check, counts))
    return problems


def count_images(dataset: dict, target: Path) -> int | None:
    """How many images the dataset's reader finds in target (None when the manifest names no ``format``)."""
    if dataset.get("format") is None:
        return None
    from grasprepro.data.formats import open_dataset

    return len(open_dataset(dataset["format"], target).ids)


def manual_files(dataset: dict, target: Path) -> list[tuple[Path, bool, str]]:
    """The dataset's files placed by hand (``manual: true``): (where it goes, present?, instructions).

    A present file whose md5 or sha256 is recorded and differs is an error naming it.
    """
    from grasprepro.provenance import file_sha256

    found = []
    for entry in (e for e in dataset["files"] if e.get("manual")):
        place = target / entry["extract_to"] / entry["name"]
        present = place.is_file()
        if present and entry["md5"] is not None and md5sum(place) != entry["md5"]:
            raise GraspReproError(f"{place}: md5 {md5sum(place)}, expected {entry['md5']}; {_one_line(entry['instructions'])}")
        if present and entry.get("sha256") and file_sha256(place) != entry["sha256"]:
            raise GraspReproError(f"{place}: sha256 {file_sha256(place)}, expected {entry['sha256']}; "
                                  f"{_one_line(entry['instructions'])}")
        found.append((place, present, _one_line(entry["instructions"])))
    return found


def _summary(problems: list[str]) -> str:
    more = f" (and {len(problems) - 1} more problems)" if len(problems) > 1 else ""
    return problems[0] + more


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _extract_once(archive: Path, kind: str, target: Path, marker: Path) -> None:
    """Extract archive into target unless the marker says this very archive was extracted."""
    digest = md5sum(archive)
    if marker.is_file() and marker.read_text().strip() == digest:
        return
    actual = archive_kind(archive)
    if actual != kind:
        raise GraspReproError(f"{archive}: manifest says {kind} archive, content is {actual}")
    extract(archive, target)
    write_text_atomic(marker, digest + "\n")


def acquire_dataset(
    manifest: dict,
    name: str,
    resources_dir: Path,
    *,
    timeout: float = 30,
    retries: int = 4,
    backoff: float = 1.0,
    subset: bool = False,
) -> Path:
    """Fetch, extract and verify one dataset of the manifest; return its folder.

    A dataset whose layout already verifies is returned without network access. A manual
    dataset is only verified; when absent or incomplete the error carries its instructions.
    Archives are kept under ``<resources>/downloads/<name>/`` so reruns need no network.
    Files marked ``manual`` (placed by hand, e.g. Cornell's z.txt) are never fetched and
    are not part of the layout check (see :func:`manual_files`). timeout, retries and
    backoff are passed to fetch. ``subset``: verify the layout's structure, not its counts
    (see :func:`verify_layout`); downloaded archives are still verified by md5.
    """
    datasets = manifest["datasets"]
    if name not in datasets:
        raise GraspReproError(f"unknown dataset {name!r}; the manifest has: {', '.join(sorted(datasets))}")
    dataset = datasets[name]
    resources_dir = Path(resources_dir)
    target = resources_dir / dataset["target"]
    instructions = _one_line(dataset["instructions"])
    if dataset["layout"] is None:
        raise GraspReproError(f"dataset {name}: the manifest records no layout to verify (contents not established); {instructions}")
    problems = verify_layout(target, dataset["layout"], counts=not subset)
    if not problems:
        return target
    if dataset["manual"]:
        raise GraspReproError(f"dataset {name} is missing or incomplete: {_summary(problems)}; {instructions}")
    downloads = resources_dir / "downloads" / name
    options = {"timeout": timeout, "retries": retries, "backoff": backoff}
    for entry in dataset["files"]:
        if entry.get("manual"):
            continue  # placed by hand; not part of the layout check (see manual_files)
        try:
            if entry["archive"] is None:
                place = target / entry["extract_to"] / entry["name"]
                fetch(entry["url"], place, entry["md5"], size=entry["size"], **options)
                continue
            archive = fetch(entry["url"], downloads / entry["name"], entry["md5"], size=entry["size"], **options)
            _extract_once(archive, entry["archive"], target / entry["extract_to"], downloads / f"{entry['name']}.extracted")
        except GraspReproError as error:
            raise GraspReproError(f"dataset {name}: {error}; {instructions}") from error
    problems = verify_layout(target, dataset["layout"], counts=not subset)
    if problems:
        raise GraspReproError(f"dataset {name} is incomplete after download: {_summary(problems)}; {instructions}")
    return target


def _marker_text(name: str, target: Path, images: int | None, manual: list[tuple[Path, bool, str]],
                 subset: bool = False) -> str:
    """The marker written once a dataset's layout is verified: name, files and images found, files placed by hand."""
    files = sum(1 for p in Path(target).rglob("*") if p.is_file())
    counted = "not counted (the manifest names no format)" if images is None else str(images)
    verified = "verified (structure only: a subset, counts not checked)" if subset else "verified"
    lines = [f"dataset: {name}", f"layout: {verified}", f"files: {files}", f"images: {counted}"]
    lines += [f"manual file: {path} ({'present' if present else 'absent'})" for path, present, _ in manual]
    return "\n".join(lines) + "\n"


def acquire_with_marker(manifest_path: str | os.PathLike, name: str, resources: str | os.PathLike, timeout: float,
                        retries: int, marker: str | os.PathLike | None = None, subset: bool = False) -> Path:
    """``grasprepro download --dataset``: acquire one dataset of the manifest (:func:`acquire_dataset`), say on stderr
    the images found and the files placed by hand that are absent, and write `marker` once its layout is verified."""
    manifest = load_manifest(manifest_path)
    path = acquire_dataset(manifest, name, resources, timeout=timeout, retries=retries, subset=subset)
    dataset = manifest["datasets"][name]
    images = count_images(dataset, path)
    manual = manual_files(dataset, path)
    for where, present, instructions in manual:
        if not present:
            print(f"note: {where} is absent (placed by hand; only some steps need it): {instructions}", file=sys.stderr)
    if marker is not None:
        write_text_atomic(marker, _marker_text(name, path, images, manual, subset))
    print(f"images: {'not counted' if images is None else images}", file=sys.stderr)
    return path
