"""One decode path: evaluation, training's validation and the simulation policy score the same grasp.

The same checkpoint and image give the same top grasp through evaluation (score_examples on a
prepared crop) and through the simulation policy (GraspPolicy.predict on the frame), at input 96
and at 224; the decoder settings come from the checkpoint.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from grasprepro import GraspReproError
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.scene import Camera
from grasprepro.data.transforms import ViewSettings, prepare_example
from grasprepro.evaluate.evaluation import score_examples
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import GraspRectangle, transform_corners
from grasprepro.models.checkpoints import CheckpointHeader, load_model, save_checkpoint
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance
from grasprepro.simulation.cnn_policy import GraspPolicy
from grasprepro.timing.bench import calibrate_batchnorm


def scene(seed: int = 0) -> GraspSample:
    """A 480x640 table with one box whose centre is the ground truth's centre (so the policy's crop,
    centred on what stands above the table, is the evaluation's crop, centred on the ground truth)."""
    rng = np.random.default_rng(seed)
    depth = np.full((480, 640), 0.55, np.float32) + rng.normal(0, 2e-4, (480, 640)).astype(np.float32)
    rgb = np.full((480, 640, 3), 120, np.uint8)
    depth[215:266, 290:371] = 0.50  # box centred at (330, 240)
    rgb[215:266, 290:371] = (200, 60, 40)
    truth = GraspRectangle(330.0, 240.0, 0.0, 60.0, 30.0)
    return GraspSample("s", "s", rgb, depth, [truth, GraspRectangle(330.0, 240.0, math.pi / 2, 90.0, 30.0)])


def checkpoint(tmp_path, input_size: int, crop_metres: float | None = None) -> str:
    spec = ModelSpec("grattnet", (3, 7), "paper", "softmax", 0.25)
    view = ViewSettings(224, input_size, crop_metres)
    torch.manual_seed(3)
    model = spec.build()
    sample = scene()
    examples = [prepare_example(sample, view, spec.channels, k, z) for k, z in ((0, 1.0), (1, 0.8), (2, 0.6), (3, 0.9))]
    calibrate_batchnorm(model, torch.from_numpy(np.stack([e.x for e in examples]))).eval()
    path = tmp_path / f"m{input_size}.pt"
    # an untrained network's quality peaks may be low: a threshold below them, so both paths find a grasp
    post = PostSettings(min_distance=PostSettings.for_input(input_size, "scaled").min_distance, threshold=-10.0,
                        peak_distance_rule="scaled")
    save_checkpoint(path, CheckpointHeader(spec, view, post, "scale150", Provenance()), model)
    return str(path)


@pytest.mark.parametrize("input_size", [96, 224])
def test_evaluation_and_policy_give_the_same_top_grasp(tmp_path, input_size):
    path = checkpoint(tmp_path, input_size)
    model, trained = load_model(path)
    sample = scene()
    # evaluation: the crop centred on the ground truth, decoded with the checkpoint's settings
    evaluator = GraspPredictor.from_trained(model, trained)
    example = prepare_example(sample, trained.view, trained.spec.channels)
    per_image, _ = score_examples(evaluator, [example], MetricSettings())
    row = per_image.iloc[0]
    top = GraspRectangle(row["pred_x"], row["pred_y"], math.radians(row["pred_angle_deg"]), row["pred_length"],
                         row["pred_length"] / 2)
    native = GraspRectangle.from_corners(transform_corners(top.corners(), example.view.inverse()))
    # the policy: the frame as the simulation renders it, cropped at the training crop
    policy = GraspPolicy(GraspPredictor.from_checkpoint(path), num_grasps=1, scale="pixels")
    grasp = policy.predict(sample.rgb, sample.depth, camera=None)[0]
    assert (grasp.x, grasp.y) == pytest.approx((native.x, native.y), abs=1e-4)
    assert grasp.length == pytest.approx(native.length, rel=1e-5)
    assert math.cos(2 * (grasp.angle - native.angle)) == pytest.approx(1.0, abs=1e-8)
    # and the policy's decoder is the checkpoint's, not a default
    assert policy.predictor.post == trained.post and trained.post.min_distance == round(20 * input_size / 224)


def test_metric_policy_crops_the_training_crop_in_metres(tmp_path):
    camera = Camera()  # 640x480, fov 45 degrees, eye 0.55 m above the table
    table = 0.55
    crop_metres = 224 * 0.0008  # a training set at 0.8 mm per pixel
    policy = GraspPolicy(GraspPredictor.from_checkpoint(checkpoint(tmp_path, 96, crop_metres)), scale="metric")
    depth = np.full((480, 640), table, np.float32)
    assert policy.crop_size(depth, camera) == pytest.approx(crop_metres / camera.metres_per_pixel(table))
    assert policy.crop_size(depth, camera) == pytest.approx(224 * 0.0008 * camera.fx / table)
    pixels = GraspPolicy(policy.predictor, scale="pixels")
    assert pixels.crop_size(depth, camera) == 224.0


def test_metric_policy_needs_a_known_scale(tmp_path):
    predictor = GraspPredictor.from_checkpoint(checkpoint(tmp_path, 96, None))
    with pytest.raises(GraspReproError, match="metres_per_pixel"):
        GraspPolicy(predictor, scale="metric")
    with pytest.raises(GraspReproError, match="unknown policy scale"):
        GraspPolicy(predictor, scale="inches")
