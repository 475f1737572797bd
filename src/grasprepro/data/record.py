"""A dataset as a preset uses it: its config, what was found on disk, checked against what is expected.

``grasprepro dataset-record`` writes one JSON record per dataset of a preset
(``results/<preset>/datasets/<name>.json``). Every command that reads images (splits,
train, evaluate, bench) takes this record instead of loose options, so the dataset's
settings — format, crop, Jacquard depth kind, metric scale — reach every command from one
place, and its provenance (source, image count) travels with every number.

The record is written only when the images found match what the preset expects:
``expected_images`` (exact), or ``min_images`` (a documented lower bound); a synthetic
dataset expects its ``synthetic.n_images``. A shortfall is an error unless the preset says
``subset: true``; more images than an exact count is always an error. ``expected_rectangles``
(optional) checks the positive rectangles too (the multi-object set's 2,904).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.provenance import SOURCES, DatasetRef, file_sha256

DEPTH_KINDS = ("perfect", "stereo")
BLOCK_KEYS = ("format", "source", "manifest_name", "crop_size", "jacquard_depth", "expected_images", "min_images",
              "expected_rectangles", "subset", "metres_per_pixel", "synthetic", "folder", "rehearsal")
SYNTHETIC_DESCRIPTION = "synthetic.yaml"


@dataclass(frozen=True)
class DatasetRecord:
    """A dataset's record: identity, settings every command applies, and what was found."""

    name: str
    format: str
    source: str
    root: str
    crop_size: int
    jacquard_depth: str | None
    images: int
    objects: int | None
    object_source: str
    rectangles: int | None
    metres_per_pixel: float | None
    scale_source: str
    rehearsal: bool  # a rehearsal's synthetic stand-in of a real dataset (grasprepro rehearsal)
    path: str = ""
    sha256: str = ""

    @property
    def synthetic(self) -> bool:
        return self.source == "synthetic"

    def open(self):
        """The dataset's index (``grasprepro.data.formats.open_dataset``) with this record's settings."""
        from grasprepro.data.formats import open_dataset

        return open_dataset(self.format, self.root, jacquard_depth=self.jacquard_depth or "perfect")

    def ref(self, role: str, split: str | None = None, split_mode: str | None = None,
            manifest: str | os.PathLike | None = None) -> DatasetRef:
        """This dataset as a provenance entry (with the sha256 of the split manifest used, if any)."""
        return DatasetRef(role, self.name, self.format, self.source, self.images, split, split_mode,
                          file_sha256(manifest) if manifest is not None else None, self.rehearsal)

    def crop_metres(self) -> float | None:
        """The side of the crop on the table plane in metres, when the metric scale is known."""
        return None if self.metres_per_pixel is None else self.crop_size * self.metres_per_pixel


def check_block(name: str, block: Mapping[str, Any]) -> None:
    """The config block of one dataset: known keys, consistent with its format and source (errors name the key)."""
    from grasprepro.data.formats import FORMATS

    where = f"config: datasets.{name}"
    unknown = sorted(set(block) - set(BLOCK_KEYS))
    if unknown:
        raise GraspReproError(f"{where}: unknown key(s) {unknown}")
    for key in ("format", "source", "crop_size"):
        if key not in block:
            raise GraspReproError(f"{where}.{key}: missing")
    if block["format"] not in FORMATS:
        raise GraspReproError(f"{where}.format: {block['format']!r} is not one of {FORMATS}")
    if block["source"] not in SOURCES:
        raise GraspReproError(f"{where}.source: {block['source']!r} is not one of {SOURCES}")
    if block["format"] == "jacquard" and block.get("jacquard_depth") not in DEPTH_KINDS:
        raise GraspReproError(f"{where}.jacquard_depth: a Jacquard-format dataset must say perfect or stereo")
    if block["format"] != "jacquard" and "jacquard_depth" in block:
        raise GraspReproError(f"{where}.jacquard_depth: applies to Jacquard-format datasets only")
    if block["source"] == "synthetic":
        if "synthetic" not in block:
            raise GraspReproError(f"{where}.synthetic: a synthetic dataset needs its generator settings")
        for key in ("expected_images", "min_images", "subset", "manifest_name", "metres_per_pixel"):
            if key in block:
                raise GraspReproError(f"{where}.{key}: not for a synthetic dataset (its synthetic block says what it holds)")
    else:
        if "synthetic" in block:
            raise GraspReproError(f"{where}.synthetic: only for source: synthetic")
        if "folder" in block:
            raise GraspReproError(f"{where}.folder: only for source: synthetic (a real set lives in its manifest entry's folder)")
        if "rehearsal" in block:
            raise GraspReproError(f"{where}.rehearsal: only for source: synthetic (a rehearsal's stand-in)")
        if ("expected_images" in block) == ("min_images" in block):
            raise GraspReproError(f"{where}: state the images expected: expected_images (exact) or min_images (lower bound)")
    if "rehearsal" in block and not isinstance(block["rehearsal"], bool):
        raise GraspReproError(f"{where}.rehearsal: expected true or false, got {block['rehearsal']!r}")


def _synthetic_description(root: Path) -> dict:
    path = root / SYNTHETIC_DESCRIPTION
    if not path.exists():
        raise GraspReproError(f"{path}: missing (the synthetic generator writes it; rerun `grasprepro synth`)")
    from grasprepro.yamlfile import read_yaml

    values = read_yaml(path, "synthetic dataset description")
    if not isinstance(values, dict) or values.get("synthetic") is not True:
        raise GraspReproError(f"{path}: not a synthetic dataset description")
    return values


def _scale(name: str, block: Mapping[str, Any], root: Path) -> tuple[float | None, str]:
    """The metres per pixel at the table plane, and where it comes from."""
    if block["source"] == "synthetic":
        described = _synthetic_description(root)
        value = (described.get("camera") or {}).get("metres_per_pixel")
        if value is None:
            raise GraspReproError(f"{root / SYNTHETIC_DESCRIPTION}: no camera.metres_per_pixel (regenerate the dataset)")
        return float(value), f"{SYNTHETIC_DESCRIPTION} (camera.metres_per_pixel of the generator)"
    value = block.get("metres_per_pixel")
    if value is None:
        return None, f"not known: config datasets.{name}.metres_per_pixel is not set"
    return float(value), f"config datasets.{name}.metres_per_pixel"


def count_problems(name: str, block: Mapping[str, Any], images: int, rectangles: int | None) -> list[str]:
    """What is wrong with the counts found, against the preset's expectations (empty: fine)."""
    where = f"dataset {name}"
    subset = bool(block.get("subset", False))
    problems = []
    if block["source"] == "synthetic":
        expected = int(block["synthetic"]["n_images"])
        if images != expected:
            problems.append(f"{where}: found {images} images, the synthetic generator was asked for {expected}")
        return problems
    if "expected_images" in block:
        expected = int(block["expected_images"])
        if images > expected:
            problems.append(f"{where}: found {images} images, more than the {expected} expected "
                            f"(config datasets.{name}.expected_images)")
        elif images < expected and not subset:
            problems.append(f"{where}: found {images} images of the {expected} expected (incompletely unpacked?); "
                            f"set datasets.{name}.subset: true to run on a subset")
    else:
        minimum = int(block["min_images"])
        if images < minimum and not subset:
            problems.append(f"{where}: found {images} images, fewer than the documented lower bound {minimum} "
                            f"(config datasets.{name}.min_images); set datasets.{name}.subset: true to run on a subset")
    if "expected_rectangles" in block and rectangles is not None and not subset:
        if rectangles != int(block["expected_rectangles"]):
            problems.append(f"{where}: found {rectangles} positive rectangles, expected {block['expected_rectangles']}")
    return problems


def describe(name: str, block: Mapping[str, Any], root: str | os.PathLike) -> dict:
    """The record of one dataset (as JSON-ready values); raises when its counts fall short."""
    from grasprepro.data.formats import count_rectangles, open_dataset

    check_block(name, block)
    root = Path(root)
    index = open_dataset(block["format"], root, jacquard_depth=block.get("jacquard_depth", "perfect"))
    rectangles = count_rectangles(index) if "expected_rectangles" in block or block["format"] == "multi" else None
    problems = count_problems(name, block, len(index.ids), rectangles)
    if problems:
        raise GraspReproError("; ".join(problems))
    scale, scale_source = _scale(name, block, root)
    objects = None if index.objects is None else len(set(index.objects[i] for i in index.ids if i in index.objects))
    return {
        "name": name, "format": block["format"], "source": block["source"], "root": str(root),
        "crop_size": int(block["crop_size"]), "jacquard_depth": block.get("jacquard_depth"),
        "images": len(index.ids), "objects": objects, "object_source": index.object_source, "rectangles": rectangles,
        "metres_per_pixel": scale, "scale_source": scale_source, "rehearsal": block.get("rehearsal") is True,
        "expected": {k: block[k] for k in ("expected_images", "min_images", "expected_rectangles", "subset") if k in block},
        "config": dict(block),
    }


def write_record(record: dict, out: str | os.PathLike) -> None:
    write_text_atomic(out, json.dumps(record, indent=2, sort_keys=True) + "\n")


def load_record(path: str | os.PathLike) -> DatasetRecord:
    """Read a record written by :func:`write_record`; errors name the file."""
    path = Path(path)
    try:
        values = json.loads(path.read_text())
    except FileNotFoundError:
        raise GraspReproError(f"{path}: dataset record missing (made by `grasprepro dataset-record`)") from None
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{path}: not a dataset record ({error})") from None
    fields = [f for f in DatasetRecord.__dataclass_fields__ if f not in ("path", "sha256")]
    missing = [f for f in fields if f not in values]
    if missing:
        raise GraspReproError(f"{path}: dataset record lacks {missing}")
    return DatasetRecord(**{f: values[f] for f in fields}, path=str(path), sha256=file_sha256(path))


def record_dataset(name: str, block: Any, root: str | os.PathLike, out: str | os.PathLike) -> str:
    """``grasprepro dataset-record``: the dataset `name` in `root` counted and checked against its config `block`
    (:func:`describe`), its record written to `out`; the line to report."""
    if not isinstance(block, dict):
        raise GraspReproError("--config-json: expected the dataset's config block (a JSON object)")
    record = describe(name, block, root)
    write_record(record, out)
    objects = "unknown" if record["objects"] is None else record["objects"]
    return (f"{name}: {record['images']} images, {objects} objects ({record['object_source']}), "
            f"source {record['source']}, scale {record['metres_per_pixel']} m/px ({record['scale_source']})")
