"""`grasprepro predict`: one checkpoint on one RGB-D image: a figure of the maps and top-k grasps, and their rectangles as JSON."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("predict", help="draw a checkpoint's maps and top-k grasps on one RGB-D image",
                              description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", required=True, help="checkpoint (trained here or imported with import-weights)")
    p.add_argument("--rgb", help="RGB image (needed by RGB-D models; optional for GG-CNN)")
    p.add_argument("--depth", required=True, help="depth: TIFF in metres (Cornell, Jacquard) or 16-bit PNG in millimetres")
    p.add_argument("--out", required=True, help="PNG figure to write")
    p.add_argument("--json", help="JSON file for the grasp rectangles")
    p.add_argument("--num-grasps", type=int, default=3, help="top-k grasps to show (default 3)")
    p.add_argument("--crop-size", type=int, help="native pixels cropped around the image centre "
                                                 "(default: the checkpoint's training crop, at most the image)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.evaluate.prediction import predict_to_files

    print("\n".join(predict_to_files(args.checkpoint, args.rgb, args.depth, args.out, args.json, args.num_grasps,
                                      args.crop_size)))
    return 0
