"""Deterministic splits of a dataset, one manifest per fold, with a summary that checks them.

A preset names its splits (``splits:`` in the config) and each experiment says which it
uses. Modes:

* ``image``: images shuffled with the seed, then cut into k folds;
* ``object``: objects shuffled with the seed and cut into k folds, so no object appears in
  two parts; needs the dataset's object ids (Cornell: ``z.txt``), an error without them;
* ``sequential``: images in sorted order cut into k contiguous folds (what the public
  GR-ConvNet code calls "object-wise");
* ``ordered``: the public GR-ConvNet ``train_network.py`` default: the images (its
  ``*_grasps.txt`` / ``*cpos.txt`` files) sorted, the first ``train_fraction`` (floor of
  fraction × count) train, the rest validate, no shuffle; one fold.

An optional held-out ``test`` part (``test_fraction`` of the images, or of the objects in
``object`` mode) is taken out first and is the same for every fold; no model selection ever
looks at it. A manifest is a CSV with columns ``image_id, object_id, split`` (:data:`MANIFEST_COLUMNS`),
the last holding each image's part (``train`` / ``val`` / ``test``); ``object_id`` is empty when the dataset has no object ids.
``summary.json`` beside the manifests records, per fold, the images and distinct objects of
each part and the objects shared between parts (none allowed in object mode).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path, write_text_atomic

SPLIT_MODES = ("image", "object", "sequential", "ordered")
PARTS = ("train", "val", "test")
#: The parts the evaluations score (training images are never scored).
EVALUATED_PARTS = PARTS[1:]
#: A manifest's columns; the last (:data:`PART_COLUMN`) holds each image's part, under the header ``split`` that
#: every manifest written so far has.
MANIFEST_COLUMNS = ("image_id", "object_id", "split")
PART_COLUMN = MANIFEST_COLUMNS[-1]
SUMMARY = "summary.json"


@dataclass(frozen=True)
class SplitSettings:
    """One named split of the config: mode, and k, seed and test_fraction (or train_fraction for ``ordered``)."""

    name: str
    mode: str
    k: int = 1
    seed: int = 0
    test_fraction: float = 0.0
    train_fraction: float | None = None

    def __post_init__(self) -> None:
        where = f"config: splits.{self.name}"
        if self.mode not in SPLIT_MODES:
            raise GraspReproError(f"{where}.mode: {self.mode!r} is not one of {', '.join(SPLIT_MODES)}")
        if self.mode == "ordered":
            if self.train_fraction is None or not 0.0 < self.train_fraction < 1.0:
                raise GraspReproError(f"{where}.train_fraction: mode 'ordered' needs a fraction in (0, 1)")
            if self.k != 1 or self.test_fraction:
                raise GraspReproError(f"{where}: mode 'ordered' has one fold and no test part (k: 1, test_fraction: 0)")
        else:
            if self.train_fraction is not None:
                raise GraspReproError(f"{where}.train_fraction: only for mode 'ordered'")
            if self.k < 2:
                raise GraspReproError(f"{where}.k: k-fold needs k >= 2, got {self.k}")
        if not 0.0 <= self.test_fraction < 1.0:
            raise GraspReproError(f"{where}.test_fraction: must be in [0, 1), got {self.test_fraction}")

    @classmethod
    def from_config(cls, name: str, block: Mapping[str, Any]) -> "SplitSettings":
        """Strictly: k-fold modes state k, seed and test_fraction; 'ordered' states train_fraction and nothing it
        would ignore (no seed: it does not shuffle). No key has a default."""
        known = {"mode", "k", "seed", "test_fraction", "train_fraction"}
        unknown = sorted(set(block) - known)
        if unknown or "mode" not in block:
            raise GraspReproError(f"config: splits.{name}: needs 'mode'; unknown key(s) {unknown}")
        if block["mode"] == "ordered":
            if "seed" in block:
                raise GraspReproError(f"config: splits.{name}.seed: mode 'ordered' does not shuffle; remove the seed")
            return cls(name, "ordered", int(block.get("k", 1)), 0, float(block.get("test_fraction", 0.0)),
                       None if block.get("train_fraction") is None else float(block["train_fraction"]))
        missing = [k for k in ("k", "seed", "test_fraction") if k not in block]
        if missing and block["mode"] in SPLIT_MODES:
            raise GraspReproError(f"config: splits.{name}: mode {block['mode']!r} needs {missing} (no defaults)")
        return cls(name, str(block["mode"]), int(block.get("k", 0)), int(block.get("seed", 0)),
                   float(block.get("test_fraction", 0.0)),
                   None if block.get("train_fraction") is None else float(block["train_fraction"]))

    @property
    def folds(self) -> int:
        return self.k

    @property
    def train_share(self) -> float:
        """The nominal share of the labelled images one run trains on: ``train_fraction`` for ``ordered``; for k-fold
        modes the k - 1 training folds of what the test part leaves, (1 - test_fraction) * (k - 1) / k."""
        if self.mode == "ordered":
            return float(self.train_fraction)
        return round((1.0 - self.test_fraction) * (self.k - 1) / self.k, 9)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "split settings") -> "SplitSettings":
        """Rebuild from :meth:`as_dict` output (a split summary's ``split`` block); every key is required."""
        keys = set(cls.__dataclass_fields__)
        if not isinstance(values, Mapping) or set(values) != keys:
            got = sorted(values) if isinstance(values, Mapping) else values
            raise GraspReproError(f"{where}: expected the keys {sorted(keys)}, got {got}")
        return cls(**dict(values))

    def as_dict(self) -> dict:
        return asdict(self)

    def as_config(self) -> dict:
        """The config block :meth:`from_config` reads back into these settings (``grasprepro splits --split-json``)."""
        if self.mode == "ordered":
            return {"mode": self.mode, "train_fraction": self.train_fraction}
        return {"mode": self.mode, "k": self.k, "seed": self.seed, "test_fraction": self.test_fraction}


def _chunks(items: list[str], k: int) -> list[list[str]]:
    return [list(part) for part in np.array_split(np.array(items, dtype=object), k)]


def _units(ids: list[str], objects: Mapping[str, str] | None, mode: str) -> tuple[list[str], dict[str, list[str]]]:
    """What is dealt into folds: objects (object mode) or images, and the images of each."""
    if mode != "object":
        return list(ids), {i: [i] for i in ids}
    if objects is None:
        raise GraspReproError("object-wise split without object ids")
    missing = [i for i in ids if i not in objects]
    if missing:
        raise GraspReproError(f"object-wise split: image {missing[0]} has no object id ({len(missing)} images lack one)")
    members: dict[str, list[str]] = {}
    for i in ids:
        members.setdefault(objects[i], []).append(i)
    return sorted(members), members


def make_folds(ids: list[str], objects: Mapping[str, str] | None, settings: SplitSettings) -> list[pd.DataFrame]:
    """One manifest frame per fold."""
    ids = sorted(ids)
    object_of = {i: (objects or {}).get(i, "") for i in ids}
    if settings.mode == "ordered":
        n_train = int(math.floor(settings.train_fraction * len(ids)))
        if n_train < 1 or n_train >= len(ids):
            raise GraspReproError(f"split {settings.name}: {len(ids)} images cannot be cut at {settings.train_fraction}")
        rows = [(i, object_of[i], "train" if j < n_train else "val") for j, i in enumerate(ids)]
        return [pd.DataFrame(rows, columns=list(MANIFEST_COLUMNS))]
    units, members = _units(ids, objects, settings.mode)
    if settings.mode != "sequential":
        rng = np.random.default_rng(settings.seed)
        units = [units[j] for j in rng.permutation(len(units))]
    n_test = int(round(settings.test_fraction * len(units)))
    test_units, rest = units[len(units) - n_test :] if n_test else [], units[: len(units) - n_test]
    if len(rest) < settings.k:
        what = "objects" if settings.mode == "object" else "images"
        raise GraspReproError(f"split {settings.name}: {len(rest)} {what} cannot make {settings.k} folds")
    test_ids = {i for u in test_units for i in members[u]}
    manifests = []
    for val_units in _chunks(rest, settings.k):
        val_ids = {i for u in val_units for i in members[u]}
        rows = [(i, object_of[i], "test" if i in test_ids else "val" if i in val_ids else "train") for i in ids]
        manifests.append(pd.DataFrame(rows, columns=list(MANIFEST_COLUMNS)))
    return manifests


def fold_summary(frame: pd.DataFrame) -> dict:
    """Images and distinct objects per part, and the objects shared between parts, of one manifest."""
    objects = {p: set(frame.loc[(frame[PART_COLUMN] == p) & (frame["object_id"] != ""), "object_id"]) for p in PARTS}
    shared = {f"{a}-{b}": len(objects[a] & objects[b]) for a, b in (("train", "val"), ("train", "test"), ("val", "test"))}
    return {
        "images": {p: int((frame[PART_COLUMN] == p).sum()) for p in PARTS},
        "objects": {p: len(objects[p]) for p in PARTS} if any(objects.values()) else None,
        "shared_objects": shared if any(objects.values()) else None,
    }


def check_no_object_leak(summary: dict, settings: SplitSettings) -> None:
    """In object mode, no object may appear in two parts of a fold."""
    if settings.mode != "object":
        return
    for fold in summary["folds"]:
        leaks = {k: v for k, v in (fold["shared_objects"] or {}).items() if v}
        if leaks:
            raise GraspReproError(f"split {settings.name} fold {fold['fold']}: objects shared between parts {leaks}")


def split_summary(folds: list[pd.DataFrame], settings: SplitSettings, dataset: str, object_source: str) -> dict:
    summary = {"dataset": dataset, "split": settings.as_dict(), "object_source": object_source,
               "folds": [{"fold": f, **fold_summary(frame)} for f, frame in enumerate(folds)]}
    check_no_object_leak(summary, settings)
    return summary


def write_split(folds: list[pd.DataFrame], summary: dict, out: str | Path) -> None:
    """Write ``fold<i>.csv`` per fold and ``summary.json`` into `out`."""
    out = Path(out)
    for i, frame in enumerate(folds):
        write_manifest(frame, out / f"fold{i}.csv")
    write_text_atomic(out / SUMMARY, json.dumps(summary, indent=2, sort_keys=True) + "\n")


def read_summary(split_dir: str | Path) -> dict:
    path = Path(split_dir) / SUMMARY
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise GraspReproError(f"{path}: split summary missing (made by `grasprepro splits`)") from None
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{path}: not a split summary ({error})") from None


def write_manifest(frame: pd.DataFrame, path: str | Path) -> None:
    """Write one fold's manifest CSV atomically."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False)


def load_fold(split_dir: str | Path, fold: int) -> tuple[SplitSettings, Path, pd.DataFrame]:
    """One fold of a split folder: the split's settings (from summary.json, every key required), the manifest's
    path and the manifest."""
    manifest_path = Path(split_dir) / f"fold{fold}.csv"
    settings = SplitSettings.from_dict(read_summary(split_dir)["split"], f"{Path(split_dir) / SUMMARY}: split")
    return settings, manifest_path, read_manifest(manifest_path)


def read_manifest(path: str | Path) -> pd.DataFrame:
    """Read a manifest and check its columns and part names."""
    path = Path(path)
    if not path.exists():
        raise GraspReproError(f"{path}: split manifest missing")
    frame = pd.read_csv(path, dtype=str, keep_default_na=False)
    if tuple(frame.columns) != MANIFEST_COLUMNS:
        raise GraspReproError(f"{path}: expected columns {','.join(MANIFEST_COLUMNS)}, got {','.join(frame.columns)}")
    bad = frame.loc[~frame[PART_COLUMN].isin(PARTS)]
    if len(bad):
        raise GraspReproError(f"{path}:{bad.index[0] + 2}: unknown part {bad[PART_COLUMN].iloc[0]!r} (expected one of {list(PARTS)})")
    return frame


def ids_of(frame: pd.DataFrame, part: str) -> list[str]:
    """The image ids of one part (train, val or test) of a manifest."""
    return frame.loc[frame[PART_COLUMN] == part, "image_id"].tolist()


def split_record(record_path: str | Path, name: str, block: Mapping[str, Any], out: str | Path) -> list[str]:
    """``grasprepro splits``: split `name` (its config `block`) of the dataset whose record is `record_path`, its fold
    manifests and summary written to `out`; a line per fold (its images and objects per part)."""
    from grasprepro.data.record import load_record

    record = load_record(record_path)
    settings = SplitSettings.from_config(name, block)
    index = record.open()
    objects = index.require_objects() if settings.mode == "object" else index.objects
    folds = make_folds(index.ids, objects, settings)
    summary = split_summary(folds, settings, record.name, index.object_source)
    write_split(folds, summary, out)
    lines = []
    for fold in summary["folds"]:
        images = " ".join(f"{k}={v}" for k, v in fold["images"].items())
        objects_text = "" if fold["objects"] is None else " objects " + " ".join(f"{k}={v}" for k, v in fold["objects"].items())
        lines.append(f"fold{fold['fold']}: {images}{objects_text}")
    return lines
