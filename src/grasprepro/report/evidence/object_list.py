"""The Cornell object list (``cgd_objects.txt``): what it counts, and the object-wise folds computed on it.

:func:`object_list_record` reads the list (:func:`grasprepro.data.formats.cornell.parse_object_list`) and states,
for all its images and for the 885 Cornell distributes (by the index reading
:data:`grasprepro.data.formats.cornell.INDEX_READING`): images, distinct object ids and names, lines (one a rectangle),
lines per image and per object, images per object; then the folds of the paper preset's object-wise split and of
its ordered 90/10 cut on the 885, computed with :func:`grasprepro.data.splits.make_folds` (images and objects per part,
objects shared). ``grasprepro object-list`` writes it as JSON; the audit reads it (:func:`load_object_list_record`).
"""

from __future__ import annotations

import json
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.data.formats.cornell import INDEX_READING, ObjectListLine, distributed_ids
from grasprepro.data.splits import SplitSettings, fold_summary, make_folds
from grasprepro.report.evidence.log_record import Source

RECORD = "grasprepro object list"
VERSION = 1
RECORD_KEYS = ("record", "version", "source", "sha256", "bytes", "reading", "all", "distributed", "splits")
SUMMARY_KEYS = ("images", "first_index", "last_index", "missing_indices", "objects", "names", "lines",
                "lines_per_image", "images_per_object", "lines_per_object")


def _spread(values: Sequence[int]) -> dict:
    return {"min": min(values), "median": float(statistics.median(values)), "mean": round(statistics.fmean(values), 3),
            "max": max(values)}


def summary_of(lines: Sequence[ObjectListLine]) -> dict:
    """Images, objects, names and lines of a set of object-list lines, with their spreads."""
    per_image: dict[int, int] = {}
    images_of: dict[str, set[int]] = {}
    lines_of: dict[str, int] = {}
    for line in lines:
        per_image[line.index] = per_image.get(line.index, 0) + 1
        images_of.setdefault(line.object_id, set()).add(line.index)
        lines_of[line.object_id] = lines_of.get(line.object_id, 0) + 1
    indices = sorted(per_image)
    return {
        "images": len(indices), "first_index": indices[0], "last_index": indices[-1],
        "missing_indices": indices[-1] - indices[0] + 1 - len(indices),
        "objects": len(images_of), "names": len({line.name for line in lines}), "lines": len(lines),
        "lines_per_image": _spread(list(per_image.values())),
        "images_per_object": _spread([len(v) for v in images_of.values()]),
        "lines_per_object": _spread(list(lines_of.values())),
    }


def _folds(ids: list[str], objects: dict[str, str], settings: SplitSettings) -> dict:
    folds = make_folds(ids, objects, settings)
    return {"split": settings.as_dict(), "folds": [{"fold": i, **fold_summary(frame)} for i, frame in enumerate(folds)]}


def object_list_record(lines: Sequence[ObjectListLine], source: Source, sha256: str, size: int,
                       splits: Sequence[SplitSettings]) -> dict:
    """The record: the list's counts over all its images and over the distributed 885 (by the index reading), and
    each split of `splits` computed on the 885."""
    wanted = distributed_ids()
    by_image = {line.image_id: line.object_id for line in lines}
    missing = [i for i in wanted if i not in by_image]
    if missing:
        raise GraspReproError(f"{source.label}: the list has no line for the distributed image {missing[0]} "
                              f"({len(missing)} such images)")
    chosen = set(wanted)
    distributed = summary_of([line for line in lines if line.image_id in chosen])
    others = {line.object_id for line in lines if line.image_id not in chosen}
    distributed["objects_also_on_other_images"] = len(others & {by_image[i] for i in wanted})
    objects = {i: by_image[i] for i in wanted}
    return {
        "record": RECORD, "version": VERSION, "source": {"repository": source.repository, "commit": source.commit,
                                                         "path": source.path},
        "sha256": sha256, "bytes": size, "reading": INDEX_READING, "all": summary_of(lines), "distributed": distributed,
        "splits": {s.name: _folds(wanted, objects, s) for s in splits},
    }


def write_object_list_record(record: dict, out: str | Path) -> Path:
    out = Path(out)
    write_text_atomic(out, json.dumps(record, indent=1, ensure_ascii=False) + "\n")
    return out


@dataclass(frozen=True)
class ObjectListRecord:
    """An object-list record as the audit reads it."""

    source: Source
    sha256: str
    reading: str
    all: dict
    distributed: dict
    splits: dict

    @property
    def label(self) -> str:
        """The audit's data label: ``object list tnikolla/robot-grasp-detection@2de3eed cgd_objects.txt``."""
        return f"object list {self.source.label}"

    def parts(self, split: str, fold: int = 0) -> dict:
        """One fold of a split: {'images': {...}, 'objects': {...}, 'shared_objects': {...}}."""
        if split not in self.splits:
            raise GraspReproError(f"object list record: no split {split!r} (has {sorted(self.splits)})")
        return self.splits[split]["folds"][fold]


def load_object_list_record(path: str | Path) -> ObjectListRecord:
    """A record written by :func:`write_object_list_record`; anything else is an error naming the file and the key."""
    path = Path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise GraspReproError(f"{path}: cannot read the object list record ({error.strerror})") from None
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{path}:{error.lineno}: not JSON ({error.msg})") from None
    if not isinstance(document, dict) or set(document) != set(RECORD_KEYS):
        got = sorted(document) if isinstance(document, dict) else type(document).__name__
        raise GraspReproError(f"{path}: expected the keys {list(RECORD_KEYS)}, got {got}")
    if document["record"] != RECORD or document["version"] != VERSION:
        raise GraspReproError(f"{path}: key 'record'/'version': not a {RECORD} of version {VERSION}")
    for key in ("all", "distributed"):
        block: Any = document[key]
        if not isinstance(block, dict) or not set(SUMMARY_KEYS) <= set(block):
            raise GraspReproError(f"{path}: key {key!r}: expected the keys {list(SUMMARY_KEYS)}")
    source = document["source"]
    if not isinstance(source, dict) or set(source) != {"repository", "commit", "path"}:
        raise GraspReproError(f"{path}: key 'source': expected repository, commit, path")
    return ObjectListRecord(Source(**source), document["sha256"], document["reading"], document["all"],
                            document["distributed"], document["splits"])


def pinned_sha256(manifest: dict, name: str, where: Path) -> str:
    """The sha256 the manifest pins for the file `name` (exactly one entry of that name must pin one)."""
    pins = [(dataset, entry["sha256"]) for dataset, block in manifest["datasets"].items() for entry in block["files"]
            if entry["name"] == name and entry.get("sha256")]
    if len(pins) != 1:
        raise GraspReproError(f"{where}: expected one file entry {name!r} with a sha256, found {len(pins)}")
    return pins[0][1]


def import_object_list(file: Path, source_text: str, manifest_path: Path, config_path: Path, split_names: Sequence[str],
                       out: Path) -> list[str]:
    """``grasprepro object-list``: the Cornell object list `file` (its sha256 the one `manifest_path` pins) read
    strictly, and the named splits of the preset `config_path` computed on it, written as its record; the lines to
    report."""
    from grasprepro.data.download import load_manifest
    from grasprepro.data.formats.cornell import parse_object_list
    from grasprepro.provenance import file_sha256
    from grasprepro.yamlfile import read_yaml

    source = Source.parse(source_text)
    digest = file_sha256(file)
    pinned = pinned_sha256(load_manifest(manifest_path), file.name, manifest_path)
    if digest != pinned:
        raise GraspReproError(f"{file}: sha256 {digest}, {manifest_path} pins {pinned}")
    config = read_yaml(config_path, "preset")
    splits = (config or {}).get("splits") or {}
    unknown = [s for s in split_names if s not in splits]
    if unknown:
        raise GraspReproError(f"{config_path}: key 'splits': no split {unknown[0]!r} (has {sorted(splits)})")
    settings = [SplitSettings.from_config(name, splits[name]) for name in split_names]
    lines = parse_object_list(file.read_text(encoding="utf-8"), str(file))
    record = object_list_record(lines, source, digest, file.stat().st_size, settings)
    write_object_list_record(record, out)
    every, shipped = record["all"], record["distributed"]
    report = [f"object-list: {file}: {every['lines']} lines, {every['images']} images, {every['objects']} objects; "
              f"the 885 distributed: {shipped['lines']} lines, {shipped['objects']} objects -> {out}"]
    for name, split in record["splits"].items():
        for fold in split["folds"]:
            parts = " ".join(f"{p}={fold['images'][p]}/{fold['objects'][p]}" for p in ("train", "val", "test"))
            report.append(f"  {name} fold{fold['fold']}: images/objects {parts}; shared {fold['shared_objects']}")
    return report
