"""`grasprepro dataset-record`: check a dataset against its preset block and write its record."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("dataset-record", help="count a dataset's images, check them against the preset, write its record",
                              description=__doc__.splitlines()[0])
    p.add_argument("--name", required=True, help="the dataset's name in the config")
    p.add_argument("--config-json", required=True, help="the dataset's config block as JSON")
    p.add_argument("--root", required=True, help="the dataset folder")
    p.add_argument("--out", required=True, help="record JSON to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.cli._options import json_block
    from grasprepro.data.record import record_dataset

    print(record_dataset(args.name, json_block(args.config_json, "--config-json"), args.root, args.out))
    return 0
