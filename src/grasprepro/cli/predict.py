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
    from grasprepro import GraspReproError
    from grasprepro.evaluate.prediction import draw_prediction, predict_image, prediction_json, write_prediction_json
    from grasprepro.evaluate.predictor import GraspPredictor

    if args.num_grasps < 1:
        raise GraspReproError(f"--num-grasps must be at least 1, got {args.num_grasps}")
    if args.crop_size is not None and args.crop_size < 8:
        raise GraspReproError(f"--crop-size must be at least 8 pixels, got {args.crop_size}")
    predictor = GraspPredictor.from_checkpoint(args.checkpoint)
    if args.rgb is None and predictor.spec.channels != "depth":
        raise GraspReproError(f"{args.checkpoint}: a {predictor.spec.label} model takes RGB-D: give --rgb")
    prediction = predict_image(predictor, args.rgb, args.depth, args.num_grasps, args.crop_size)
    prov = predictor.trained.provenance
    title = f"{predictor.spec.label} ({prov.weights_origin} weights)"
    draw_prediction(prediction, args.out, title)
    about = {"checkpoint": str(args.checkpoint), "rgb": args.rgb, "depth": str(args.depth),
             "model_spec": predictor.spec.as_dict(), "weights_origin": prov.weights_origin,
             "weights_source": prov.weights_source, "post": predictor.post.as_dict()}
    if args.json:
        write_prediction_json(args.json, prediction_json(prediction, about))
    for i, g in enumerate(prediction.grasps, 1):
        print(f"#{i}: x={g.x:.1f} y={g.y:.1f} angle={g.angle * 57.29577951308232:.1f} deg opening={g.length:.1f} px "
              f"quality={g.quality:.3f}")
    if not prediction.grasps:
        print("no grasp above the quality threshold")
    print(f"figure: {args.out}" + (f"; grasps: {args.json}" if args.json else ""))
    return 0
