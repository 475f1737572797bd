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
    from grasprepro.data.splits import split_record

    print("\n".join(split_record(args.record, args.name, json_block(args.split_json, "--split-json"), args.out)))
    return 0
