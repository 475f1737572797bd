"""One checkpoint on one RGB-D image: the maps, the top-k grasps, a figure and a JSON of the rectangles.

What GR-ConvNet's ``run_offline.py`` shows, through the harness's one inference path: the image is
read as the dataset readers read it (:func:`grasprepro.data.formats.images.load_image_pair`: Cornell/Jacquard
TIFF in metres or 16-bit PNG in millimetres), cropped around its centre at the checkpoint's crop
(or ``crop_size``), resized to its input size, and decoded with its decoder settings
(:class:`~grasprepro.evaluate.predictor.GraspPredictor`).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass

import numpy as np

from grasprepro.atomic import atomic_path, write_text_atomic
from grasprepro.data.formats.images import load_image_pair
from grasprepro.data.transforms import View, transform_grasps
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import GraspRectangle
from grasprepro.models.postprocess import smooth_maps


@dataclass
class Prediction:
    """The smoothed maps (input pixels), the grasps in input and in native pixels, the view, and the images."""

    quality: np.ndarray
    angle: np.ndarray
    width: np.ndarray
    grasps_input: list[GraspRectangle]
    grasps: list[GraspRectangle]
    view: View
    rgb: np.ndarray | None
    depth: np.ndarray


def predict_image(predictor: GraspPredictor, rgb_path: str | os.PathLike | None, depth_path: str | os.PathLike,
                  num_grasps: int = 3, crop_size: float | None = None) -> Prediction:
    """Run `predictor` on one image pair (crop centred on the image), best grasps first."""
    rgb, depth = load_image_pair(rgb_path, depth_path)
    x, view = predictor.prepare(rgb if predictor.spec.channels != "depth" else None, depth, None, crop_size)
    q, c, s, w = predictor.predict_maps(x[None])
    maps = (q[0], c[0], s[0], w[0])
    grasps_input = predictor.decode_input(maps, num_grasps)
    quality, angle, width = smooth_maps(*maps, post=predictor.post)
    grasps = transform_grasps(grasps_input, view.inverse()) if grasps_input else []
    return Prediction(quality, angle, width, grasps_input, grasps, view, rgb, depth)


def grasp_record(grasp: GraspRectangle) -> dict:
    """A grasp as plain values: centre, angle (degrees, counter-clockwise on screen), opening, jaw size, quality, corners."""
    return {"x": grasp.x, "y": grasp.y, "angle_deg": math.degrees(grasp.angle), "opening": grasp.length,
            "jaw_size": grasp.width, "quality": grasp.quality, "corners": grasp.corners().round(3).tolist()}


def prediction_json(prediction: Prediction, about: dict) -> dict:
    """The JSON document: the grasps in native image pixels (and in input pixels), the crop, and `about`."""
    return {
        **about,
        "crop": {"center": list(prediction.view.center), "crop_size": prediction.view.crop_size,
                 "input_size": prediction.view.input_size},
        "grasps": [grasp_record(g) for g in prediction.grasps],
        "grasps_input_pixels": [grasp_record(g) for g in prediction.grasps_input],
    }


def _draw_grasps(ax, grasps: list[GraspRectangle]) -> None:
    for rank, grasp in enumerate(grasps):
        corners = grasp.corners()
        closed = np.vstack([corners, corners[:1]])
        ax.plot(closed[:, 0], closed[:, 1], color="red" if rank == 0 else "orange", linewidth=1.5)
        ax.plot(corners[:2, 0], corners[:2, 1], color="lime", linewidth=1.0)  # the jaw opening's edge


def draw_prediction(prediction: Prediction, out: str | os.PathLike, title: str = "") -> None:
    """A figure: RGB and depth with the grasps (native pixels), then quality, angle and width maps (input pixels)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 8))
    panels = [
        ("RGB" if prediction.rgb is not None else "RGB (not used)", prediction.rgb, None, prediction.grasps),
        ("depth (m)", prediction.depth, "viridis", prediction.grasps),
        ("network input crop: quality", prediction.quality, "jet", prediction.grasps_input),
        ("angle (rad)", prediction.angle, "hsv", prediction.grasps_input),
        ("width (px)", prediction.width, "jet", prediction.grasps_input),
    ]
    for ax, (name, image, cmap, grasps) in zip(axes.flat, panels):
        ax.set_title(name)
        ax.axis("off")
        if image is None:
            continue
        shown = ax.imshow(image, cmap=cmap, vmin=-math.pi / 2 if name.startswith("angle") else None,
                          vmax=math.pi / 2 if name.startswith("angle") else None)
        if image.ndim == 2:
            fig.colorbar(shown, ax=ax, fraction=0.046)
        _draw_grasps(ax, grasps)
    crop = axes.flat[1]
    (x0, y0), side = prediction.view.center, prediction.view.crop_size
    half = (side - 1) / 2.0
    crop.plot([x0 - half, x0 + half, x0 + half, x0 - half, x0 - half], [y0 - half, y0 - half, y0 + half, y0 + half, y0 - half],
              color="white", linestyle="--", linewidth=1)
    last = axes.flat[5]
    last.axis("off")
    last.text(0, 1, "\n".join([title, ""] + [f"#{i + 1}: ({g.x:.0f}, {g.y:.0f}) {math.degrees(g.angle):.0f} deg, "
                                               f"opening {g.length:.0f} px, q {g.quality:.2f}"
                                               for i, g in enumerate(prediction.grasps)] or ["no grasp above threshold"]),
              va="top", family="monospace", fontsize=9)
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
    plt.close(fig)


def write_prediction_json(path: str | os.PathLike, document: dict) -> None:
    write_text_atomic(path, json.dumps(document, indent=2) + "\n")


def predict_to_files(checkpoint: str | os.PathLike, rgb: str | os.PathLike | None, depth: str | os.PathLike,
                     out: str | os.PathLike, json_out: str | os.PathLike | None = None, num_grasps: int = 3,
                     crop_size: int | None = None) -> list[str]:
    """``grasprepro predict``: one checkpoint on one RGB-D image: the figure of its maps and top grasps at `out`, their
    rectangles as JSON at `json_out`; the lines to report (one per grasp)."""
    from grasprepro import GraspReproError

    if num_grasps < 1:
        raise GraspReproError(f"--num-grasps must be at least 1, got {num_grasps}")
    if crop_size is not None and crop_size < 8:
        raise GraspReproError(f"--crop-size must be at least 8 pixels, got {crop_size}")
    predictor = GraspPredictor.from_checkpoint(checkpoint)
    if rgb is None and predictor.spec.channels != "depth":
        raise GraspReproError(f"{checkpoint}: a {predictor.spec.label} model takes RGB-D: give --rgb")
    prediction = predict_image(predictor, rgb, depth, num_grasps, crop_size)
    prov = predictor.trained.provenance
    draw_prediction(prediction, out, f"{predictor.spec.label} ({prov.weights_origin} weights)")
    about = {"checkpoint": str(checkpoint), "rgb": rgb, "depth": str(depth), "model_spec": predictor.spec.as_dict(),
             "weights_origin": prov.weights_origin, "weights_source": prov.weights_source, "post": predictor.post.as_dict()}
    if json_out:
        write_prediction_json(json_out, prediction_json(prediction, about))
    lines = [f"#{i}: x={g.x:.1f} y={g.y:.1f} angle={g.angle * 57.29577951308232:.1f} deg opening={g.length:.1f} px "
             f"quality={g.quality:.3f}" for i, g in enumerate(prediction.grasps, 1)]
    if not prediction.grasps:
        lines.append("no grasp above the quality threshold")
    return lines + [f"figure: {out}" + (f"; grasps: {json_out}" if json_out else "")]
