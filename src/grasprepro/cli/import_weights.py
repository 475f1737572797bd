"""`grasprepro import-weights`: a released weight file as a grasprepro checkpoint (no code from the file runs)."""

from __future__ import annotations

import argparse
import json


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.models.released import RELEASES

    p = subparsers.add_parser("import-weights", help="turn released GR-ConvNet / GG-CNN / GG-CNN2 weights into a checkpoint")
    p.add_argument("--from", dest="kind", required=True, choices=sorted(RELEASES), help="which public network the file is")
    p.add_argument("file", help="the released weight file (state dict or whole-module pickle)")
    p.add_argument("--out", required=True, help="checkpoint to write")
    p.add_argument("--source", default=None, help="where the file came from, e.g. skumra/robotic-grasping@183c6f6[:path]")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.models.released import import_release

    imported = import_release(args.kind, args.file, args.out, args.source)
    print(json.dumps(imported, indent=2))
    return 0
