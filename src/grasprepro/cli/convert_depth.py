"""`grasprepro convert-depth`: make ``pcdXXXXd.tiff`` from every Cornell PCD."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("convert-depth", help="convert Cornell point clouds to float32 depth TIFFs")
    p.add_argument("--root", required=True, help="Cornell dataset folder (NN/pcdXXXX.txt)")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--manifest", required=True, help="CSV listing each converted file and its md5")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.data.formats.convert import convert_all

    frame = convert_all(args.root, args.manifest, args.workers)
    print(f"converted {len(frame)} point clouds under {args.root}")
    return 0
