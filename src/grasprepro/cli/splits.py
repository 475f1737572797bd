"""`grasprepro splits`: write one split's fold manifests and its summary."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("splits", help="write one manifest per fold and a summary (images, objects, leaks)")
    p.add_argument("--record", required=True, help="dataset record JSON (grasprepro dataset-record)")
    p.add_argument("--name", required=True, help="the split's name in the config")
    p.add_argument("--split-json", required=True, help="the split's config block as JSON: mode, k, seed, test_fraction "
                   "(or train_fraction for mode 'ordered')")
    p.add_argument("--out", required=True, help="folder for fold<i>.csv and summary.json")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.cli._options import json_block
    from grasprepro.data.record import load_record
    from grasprepro.data.splits import SplitSettings, make_folds, split_summary, write_split

    record = load_record(args.record)
    settings = SplitSettings.from_config(args.name, json_block(args.split_json, "--split-json"))
    index = record.open()
    objects = index.require_objects() if settings.mode == "object" else index.objects
    folds = make_folds(index.ids, objects, settings)
    summary = split_summary(folds, settings, record.name, index.object_source)
    write_split(folds, summary, args.out)
    for fold in summary["folds"]:
        images = " ".join(f"{k}={v}" for k, v in fold["images"].items())
        objects_text = "" if fold["objects"] is None else " objects " + " ".join(f"{k}={v}" for k, v in fold["objects"].items())
        print(f"fold{fold['fold']}: {images}{objects_text}")
    return 0
