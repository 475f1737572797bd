"""`grasprepro object-list`: the Cornell object list's counts and a preset's splits on it, as a JSON record."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("object-list", help="read a Cornell object list (cgd_objects.txt) strictly: images, "
                              "objects, rectangles, and a preset's splits computed on it")
    p.add_argument("file", type=Path, help="the object list (cgd_objects.txt)")
    p.add_argument("--source", required=True, help="where the file is public: OWNER/REPO@COMMIT:PATH")
    p.add_argument("--manifest", type=Path, default=Path("config/datasets.yaml"),
                   help="datasets manifest that pins the file's sha256 (a file entry of the same name)")
    p.add_argument("--config", type=Path, required=True, help="the preset whose splits to compute (its 'splits' block)")
    p.add_argument("--split", action="append", required=True, help="a split of the preset, e.g. object-5fold (repeat)")
    p.add_argument("--out", type=Path, required=True, help="the JSON record to write")
    p.set_defaults(func=run)


def pinned_sha256(manifest: dict, name: str, where: Path) -> str:
    """The sha256 the manifest pins for the file `name` (exactly one entry of that name must pin one)."""
    from grasprepro import GraspReproError

    pins = [(dataset, entry["sha256"]) for dataset, block in manifest["datasets"].items() for entry in block["files"]
            if entry["name"] == name and entry.get("sha256")]
    if len(pins) != 1:
        raise GraspReproError(f"{where}: expected one file entry {name!r} with a sha256, found {len(pins)}")
    return pins[0][1]


def run(args: argparse.Namespace) -> int:
    from grasprepro import GraspReproError
    from grasprepro.data.download import load_manifest
    from grasprepro.data.formats.cornell import parse_object_list
    from grasprepro.data.splits import SplitSettings
    from grasprepro.report.evidence.log_record import Source
    from grasprepro.report.evidence.object_list import object_list_record, write_object_list_record
    from grasprepro.provenance import file_sha256
    from grasprepro.yamlfile import read_yaml

    source = Source.parse(args.source)
    digest = file_sha256(args.file)
    pinned = pinned_sha256(load_manifest(args.manifest), args.file.name, args.manifest)
    if digest != pinned:
        raise GraspReproError(f"{args.file}: sha256 {digest}, {args.manifest} pins {pinned}")
    config = read_yaml(args.config, "preset")
    splits = (config or {}).get("splits") or {}
    unknown = [s for s in args.split if s not in splits]
    if unknown:
        raise GraspReproError(f"{args.config}: key 'splits': no split {unknown[0]!r} (has {sorted(splits)})")
    settings = [SplitSettings.from_config(name, splits[name]) for name in args.split]
    lines = parse_object_list(args.file.read_text(encoding="utf-8"), str(args.file))
    record = object_list_record(lines, source, digest, args.file.stat().st_size, settings)
    write_object_list_record(record, args.out)
    every, shipped = record["all"], record["distributed"]
    print(f"object-list: {args.file}: {every['lines']} lines, {every['images']} images, {every['objects']} objects; "
          f"the 885 distributed: {shipped['lines']} lines, {shipped['objects']} objects -> {args.out}")
    for name, split in record["splits"].items():
        for fold in split["folds"]:
            parts = " ".join(f"{p}={fold['images'][p]}/{fold['objects'][p]}" for p in ("train", "val", "test"))
            print(f"  {name} fold{fold['fold']}: images/objects {parts}; shared {fold['shared_objects']}")
    return 0
