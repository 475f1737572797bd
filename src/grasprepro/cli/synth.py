"""`grasprepro synth`: generate a synthetic dataset in a native format."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("synth", help="render a synthetic dataset (PyBullet) in a native format")
    p.add_argument("--format", required=True, help="a dataset format (grasprepro.data.formats.FORMATS: cornell, ...)")
    p.add_argument("--n", type=int, required=True, help="number of images")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--size", type=int, default=320, help="square image side (jacquard)")
    p.add_argument("--views-per-object", type=int, default=3, help="images per object (cornell, jacquard)")
    p.add_argument("--min-objects", type=int, default=3, help="objects per image, at least (multi)")
    p.add_argument("--max-objects", type=int, default=6, help="objects per image, at most (multi)")
    p.add_argument("--workers", type=int, default=1,
                   help="worker processes (the files do not depend on it; it is not recorded in synthetic.yaml)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.data.synthetic import SynthSettings, generate

    settings = SynthSettings(args.format, args.n, args.seed, args.size, args.views_per_object, args.min_objects, args.max_objects)
    summary = generate(settings, args.out, workers=args.workers)
    print(" ".join(f"{k}={summary[k]}" for k in ("format", "synthetic", "seed", "images", "objects", "grasps")))
    print(f"metres_per_pixel={summary['camera']['metres_per_pixel']} object_length_px={summary['object_length_px']}")
    return 0
