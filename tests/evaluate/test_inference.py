"""Tests for the production inference pipeline (grasprepro.evaluate.predictor) and the reference-style pipeline."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import torch
from torch import nn

from grasprepro import GraspReproError
from grasprepro.data.formats import images
from grasprepro.data.formats.images import load_image_pair, read_depth
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.crops import image_center, inference_view
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import WIDTH_SCALE, GraspRectangle, angle_difference
from grasprepro.metrics import grasp_correct
from grasprepro.models.checkpoints import CheckpointHeader, save_checkpoint
from grasprepro.models.fuse import FusedHeads, fold_batchnorm, fuse_heads
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance
from grasprepro.simulation.cnn_policy import GraspPolicy, load_policy
from grasprepro.timing.bench import calibrate_batchnorm, synthetic_scene
from grasprepro.timing.public_loop import crop_box, reference_predict_files

CUDA = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")


def spec_view(name, kernels=None, variant=None, gate=None, width_mult=1.0, crop_size=224, input_size=224):
    """A model spec and the view its images are cut with."""
    return ModelSpec(name, kernels, variant, gate, width_mult), ViewSettings(crop_size, input_size)


class PlantedMaps(nn.Module):
    """A stand-in network that ignores its input and returns the maps of one planted grasp.

    Quality is a Gaussian blob at input pixel (col, row); cos 2θ, sin 2θ and width are
    constant, so post-processing recovers exactly (col, row, θ, length).
    """

    def __init__(self, size: int, col: int, row: int, angle: float, length: float) -> None:
        super().__init__()
        rows, cols = np.mgrid[0:size, 0:size]
        blob = np.exp(-((cols - col) ** 2 + (rows - row) ** 2) / (2 * 4.0**2))
        maps = np.stack([blob, np.full_like(blob, math.cos(2 * angle)), np.full_like(blob, math.sin(2 * angle)),
                         np.full_like(blob, length / WIDTH_SCALE)])[:, None].astype(np.float32)
        self.register_buffer("maps", torch.from_numpy(maps))

    def forward(self, x: torch.Tensor):
        return tuple(m[None].expand(x.shape[0], 1, *m.shape[-2:]) for m in self.maps)


def rgbd(shape: tuple[int, int], seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    rgb = rng.integers(0, 256, (*shape, 3), dtype=np.uint8)
    depth = (0.7 + 0.01 * rng.random(shape)).astype(np.float32)
    return rgb, depth


def calibrated_model(spec: ModelSpec, view: ViewSettings, scenes: list, seed: int = 0) -> nn.Module:
    """A fixed-seed model whose batch-norm statistics are estimated on synthetic scenes (maps with real contrast)."""
    torch.manual_seed(seed)
    model = spec.build()
    predictor = GraspPredictor(model, spec, view)
    x = torch.from_numpy(np.stack([predictor.prepare(rgb, depth)[0] for rgb, depth, _ in scenes]))
    return calibrate_batchnorm(model, x).eval()


# ---------------------------------------------------------------------------- reading


def test_load_image_pair_reads_png_and_tiff(tmp_path) -> None:
    rgb, depth = rgbd((30, 40))
    images.write_rgb(tmp_path / "a.png", rgb)
    images.write_depth_tiff(tmp_path / "a.tiff", depth)
    got_rgb, got_depth = load_image_pair(tmp_path / "a.png", tmp_path / "a.tiff")
    assert np.array_equal(got_rgb, rgb)
    assert got_depth.dtype == np.float32 and np.array_equal(got_depth, depth)


def test_read_depth_png_millimetres_and_inpainting(tmp_path) -> None:
    raw = np.full((20, 30), 700, np.uint16)
    raw[5, 7] = 0  # a hole
    images.write_gray(tmp_path / "d.png", raw)
    depth = read_depth(tmp_path / "d.png")
    assert depth.dtype == np.float32
    assert depth[0, 0] == pytest.approx(0.7)
    assert depth[5, 7] == pytest.approx(0.7, abs=1e-3)  # filled from its neighbours
    assert read_depth(tmp_path / "d.png", inpaint=False)[5, 7] == 0.0


@pytest.mark.parametrize(("name", "words"), [("d.jpg", ["d.jpg", "unknown depth file type"]), ("missing.tiff", ["missing.tiff", "missing"])])
def test_read_depth_errors_name_the_file(tmp_path, name: str, words: list[str]) -> None:
    images.write_rgb(tmp_path / "d.jpg", np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(GraspReproError) as info:
        read_depth(tmp_path / name)
    for word in words:
        assert word in str(info.value)


def test_load_image_pair_rejects_mismatched_sizes(tmp_path) -> None:
    images.write_rgb(tmp_path / "a.png", rgbd((30, 40))[0])
    images.write_depth_tiff(tmp_path / "b.tiff", rgbd((30, 41))[1])
    with pytest.raises(GraspReproError, match="does not match"):
        load_image_pair(tmp_path / "a.png", tmp_path / "b.tiff")


# ---------------------------------------------------------------------------- views and coordinates


def test_inference_view_centre_and_clamping() -> None:
    spec, view = spec_view("grcnn", crop_size=100, input_size=50)
    view = inference_view(view, (200, 300))
    assert view.center == image_center((200, 300)) == (149.5, 99.5)
    assert inference_view(view, (200, 300), center=(5.0, 190.0)).center == (49.5, 149.5)
    small = inference_view(view, (80, 90))
    assert small.crop_size == 80 and small.center == (44.5, 39.5)


@pytest.mark.parametrize(("crop", "size", "center"), [(64, 64, None), (128, 64, (150.0, 90.0)), (128, 64, (3.0, 3.0))])
def test_predict_returns_planted_grasp_in_native_coordinates(crop: int, size: int, center) -> None:
    col, row, angle, length = 40, 25, 0.6, 18.0
    spec, view = spec_view("grcnn", crop_size=crop, input_size=size)
    predictor = GraspPredictor(PlantedMaps(size, col, row, angle, length), spec, view)
    rgb, depth = rgbd((200, 300))
    grasps = predictor.predict(rgb, depth, center=center, num_grasps=3)
    assert len(grasps) == 1
    cx, cy = inference_view(view, depth.shape, center).center
    scale = crop / size
    g = grasps[0]
    assert g.x == pytest.approx(cx + (col - (size - 1) / 2) * scale, abs=1e-6)
    assert g.y == pytest.approx(cy + (row - (size - 1) / 2) * scale, abs=1e-6)
    assert angle_difference(g.angle, angle) < 1e-5
    assert g.length == pytest.approx(length * scale, rel=1e-5)
    assert g.width == pytest.approx(length * scale / 2, rel=1e-5)


def test_predict_files_equals_predict_on_arrays(tmp_path) -> None:
    spec, view = spec_view("grattnet", (3, 7), "paper", "softmax", width_mult=0.25, crop_size=64, input_size=48)
    rgb, depth, _ = synthetic_scene(np.random.default_rng(3), (96, 128))
    predictor = GraspPredictor(calibrated_model(spec, view, [(rgb, depth, None)]), spec, view, post=PostSettings(min_distance=5))
    images.write_rgb(tmp_path / "r.png", rgb)
    images.write_depth_tiff(tmp_path / "d.tiff", depth)
    from_files = predictor.predict_files(tmp_path / "r.png", tmp_path / "d.tiff", num_grasps=3)
    assert from_files == predictor.predict(rgb, depth, num_grasps=3)
    assert from_files and [g.quality for g in from_files] == sorted((g.quality for g in from_files), reverse=True)


def test_predict_maps_batches_like_single_images() -> None:
    spec, view = spec_view("grcnn", width_mult=0.25, crop_size=40, input_size=40)
    torch.manual_seed(0)
    predictor = GraspPredictor(spec.build(), spec, view)
    x = np.random.default_rng(0).standard_normal((3, 4, 40, 40)).astype(np.float32)
    batch = predictor.predict_maps(x)
    assert len(batch) == 4 and all(m.shape == (3, 40, 40) and m.dtype == np.float32 for m in batch)
    single = predictor.predict_maps(x[1:2])
    for b, s in zip(batch, single):
        np.testing.assert_allclose(b[1], s[0], atol=1e-5)


def test_depth_only_model_needs_no_rgb_and_rgbd_model_does() -> None:
    _, depth = rgbd((60, 60))
    gg, gg_view = spec_view("ggcnn", width_mult=0.5, crop_size=48, input_size=48)
    torch.manual_seed(0)
    GraspPredictor(gg.build(), gg, gg_view).predict(None, depth)  # runs without an RGB image
    gr, gr_view = spec_view("grcnn", width_mult=0.25, crop_size=48, input_size=48)
    with pytest.raises(GraspReproError, match="needs an RGB image"):
        GraspPredictor(gr.build(), gr, gr_view).predict(None, depth)


# ---------------------------------------------------------------------------- model preparation


def randomise_batchnorm(model: nn.Module, seed: int = 0) -> nn.Module:
    generator = torch.Generator().manual_seed(seed)
    for m in model.modules():
        if isinstance(m, nn.BatchNorm2d):
            n = m.num_features
            m.running_mean.copy_(torch.randn(n, generator=generator) * 0.3)
            m.running_var.copy_(torch.rand(n, generator=generator) + 0.5)
            m.weight.data.copy_(torch.rand(n, generator=generator) + 0.5)
            m.bias.data.copy_(torch.randn(n, generator=generator) * 0.2)
    return model.eval()


@pytest.mark.parametrize("name", ["grcnn", "grattnet", "ggcnn"])
def test_fold_batchnorm_keeps_outputs_and_leaves_the_model_alone(name: str) -> None:
    torch.manual_seed(0)
    spec, view = spec_view(name, width_mult=0.25)
    model = randomise_batchnorm(spec.build())
    x = torch.randn(2, model.config.in_channels, 40, 40)
    with torch.no_grad():
        before = model(x)
        folded = fold_batchnorm(model)
        after, again = folded(x), model(x)
    assert not any(isinstance(m, nn.BatchNorm2d) for m in folded.modules())
    if name != "ggcnn":
        assert any(isinstance(m, nn.BatchNorm2d) for m in model.modules())
    for b, a, r in zip(before, after, again):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-4)
        assert torch.equal(r, b)


def test_channels_last_float32_matches_contiguous() -> None:
    torch.manual_seed(0)
    spec, view = spec_view("grattnet", (3, 7), "paper", "softmax", width_mult=0.25, crop_size=48, input_size=48)
    model = randomise_batchnorm(spec.build())
    x = np.random.default_rng(1).standard_normal((2, 4, 48, 48)).astype(np.float32)
    plain = GraspPredictor(model, spec, view).predict_maps(x)
    fast = GraspPredictor(model, spec, view, channels_last=True, fuse=True).predict_maps(x)
    for a, b in zip(plain, fast):
        np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-4)
    assert next(model.parameters()).is_contiguous()  # the caller's model is not converted


def boundary_truth(grasp: GraspRectangle, rng: np.random.Generator) -> GraspRectangle:
    """A ground-truth rectangle near the metric's decision boundary for `grasp`.

    Shifted along the jaw opening by U(0, 0.9) of its length (IoU (1 - s) / (1 + s) crosses 0.25
    at s = 0.6) and turned by U(-40°, 40°) (the angle limit is 30°): the float32 verdicts are a
    mix of correct and wrong, so comparing verdicts is not trivially "all wrong".
    """
    shift = rng.uniform(0.0, 0.9) * grasp.length
    turn = math.radians(rng.uniform(-40.0, 40.0))
    x = grasp.x + shift * math.cos(grasp.angle)
    y = grasp.y - shift * math.sin(grasp.angle)
    return GraspRectangle(x, y, grasp.angle + turn, grasp.length, grasp.width)


def test_bf16_fast_path_keeps_top_grasp_verdicts() -> None:
    """The optimised path (bf16 autocast, channels_last, folded BN) against float32 on 40 synthetic images.

    Model: GR-AttNet 3x3+7x7 (width 0.25, fixed seed) with batch-norm statistics estimated on
    synthetic scenes. For each image a ground truth is drawn near the decision boundary of the
    float32 top grasp; the bf16 top grasp must get the same grasp_correct verdict on >= 95%.
    """
    rng = np.random.default_rng(11)
    spec, view = spec_view("grattnet", (3, 7), "paper", "softmax", width_mult=0.25, crop_size=96, input_size=64)
    scenes = [synthetic_scene(rng, (120, 160), object_scale=0.3) for _ in range(56)]
    model = calibrated_model(spec, view, scenes[:16])
    post = PostSettings(min_distance=6)
    fp32 = GraspPredictor(model, spec, view, post=post)
    fast = GraspPredictor(model, spec, view, dtype="bfloat16", channels_last=True, fuse=True, post=post)
    verdicts, fast_verdicts, distances = [], [], []
    for rgb, depth, scene_truth in scenes[16:]:
        reference, optimised = fp32.predict(rgb, depth), fast.predict(rgb, depth)
        truth = [boundary_truth(reference[0], rng)] if reference else scene_truth
        verdicts.append(bool(reference) and grasp_correct(reference[0], truth))
        fast_verdicts.append(bool(optimised) and grasp_correct(optimised[0], truth))
        if reference and optimised:
            distances.append(math.hypot(reference[0].x - optimised[0].x, reference[0].y - optimised[0].y))
    assert len(verdicts) == 40 and len(distances) >= 30  # most maps have a peak above the threshold
    assert 0.2 <= np.mean(verdicts) <= 0.8  # a real mix of verdicts
    agreement = np.mean(np.array(verdicts) == np.array(fast_verdicts))
    assert agreement >= 0.95, f"bf16 verdict agreement {agreement:.2%}"
    assert np.mean(np.array(distances) <= 2.0) >= 0.9


def test_unknown_dtype_and_missing_cuda_are_clear_errors() -> None:
    spec, view = spec_view("grcnn", width_mult=0.25)
    with pytest.raises(GraspReproError, match="float16"):
        GraspPredictor(spec.build(), spec, view, dtype="float16")
    if not torch.cuda.is_available():
        with pytest.raises(GraspReproError, match="cuda"):
            GraspPredictor(spec.build(), spec, view, device="cuda")


# ---------------------------------------------------------------------------- checkpoints and policy


def test_from_checkpoint_and_policy(tmp_path) -> None:
    spec, view = spec_view("grattnet", (3, 7), "released", "softmax", width_mult=0.25, crop_size=128, input_size=112)
    scenes = [synthetic_scene(np.random.default_rng(i), (128, 128), object_scale=0.3) for i in range(4)]
    model = calibrated_model(spec, view, scenes)
    save_checkpoint(tmp_path / "m.pt", CheckpointHeader(spec, view, PostSettings(), "scale150", Provenance()), model)
    rgb, depth, _ = scenes[0]
    predictor = GraspPredictor.from_checkpoint(tmp_path / "m.pt")
    assert predictor.spec == spec and predictor.view == view
    assert predictor.predict(rgb, depth, num_grasps=4) == GraspPredictor(model, spec, view).predict(rgb, depth, num_grasps=4)
    policy = load_policy(tmp_path / "m.pt", scale="pixels")
    assert isinstance(policy, GraspPolicy)
    grasps = policy.predict(np.dstack([rgb, np.full(rgb.shape[:2], 255, np.uint8)]), depth.astype(np.float64), camera=None)
    assert 1 <= len(grasps) <= policy.num_grasps
    assert [g.quality for g in grasps] == sorted((g.quality for g in grasps), reverse=True)
    assert all(0 <= g.x < 128 and 0 <= g.y < 128 for g in grasps)


# ---------------------------------------------------------------------------- reference-style pipeline


def test_crop_box_matches_inference_view() -> None:
    spec, view = spec_view("grcnn", crop_size=224, input_size=224)
    for center in [None, (100.0, 100.0), (630.0, 470.0)]:
        view = inference_view(view, (480, 640), center)
        top, left, bottom, right = crop_box(view.center, 224, (480, 640))
        assert (left, top) == (view.center[0] - 111.5, view.center[1] - 111.5)
        assert (bottom - top, right - left) == (224, 224)


@pytest.mark.parametrize(("crop", "size"), [(64, 64), (128, 64)])
def test_reference_pipeline_recovers_the_planted_grasp_like_ours(tmp_path, crop: int, size: int) -> None:
    spec, view = spec_view("grcnn", crop_size=crop, input_size=size)
    model = PlantedMaps(size, 20, 41, -0.9, 24.0)
    rgb, depth = rgbd((150, 200))
    images.write_rgb(tmp_path / "r.png", rgb)
    images.write_depth_tiff(tmp_path / "d.tiff", depth)
    ours = GraspPredictor(model, spec, view).predict_files(tmp_path / "r.png", tmp_path / "d.tiff")
    reference = reference_predict_files(model, spec, view, tmp_path / "r.png", tmp_path / "d.tiff")
    assert len(ours) == len(reference) == 1
    assert reference[0].x == pytest.approx(ours[0].x, abs=1e-6) and reference[0].y == pytest.approx(ours[0].y, abs=1e-6)
    assert angle_difference(reference[0].angle, ours[0].angle) < 1e-5
    assert reference[0].length == pytest.approx(ours[0].length, rel=1e-5)


def test_reference_pipeline_agrees_with_ours_on_a_real_network(tmp_path) -> None:
    spec, view = spec_view("grattnet", (3, 7), "paper", "softmax", width_mult=0.25, crop_size=96, input_size=96)
    rng = np.random.default_rng(5)
    scenes = [synthetic_scene(rng, (120, 160), object_scale=0.3) for _ in range(12)]
    model = calibrated_model(spec, view, scenes)
    predictor = GraspPredictor(model, spec, view)
    agree, found = 0, 0
    for i, (rgb, depth, _) in enumerate(scenes):
        images.write_rgb(tmp_path / f"{i}r.png", rgb)
        images.write_depth_tiff(tmp_path / f"{i}d.tiff", depth)
        ours = predictor.predict_files(tmp_path / f"{i}r.png", tmp_path / f"{i}d.tiff")
        reference = reference_predict_files(model, spec, view, tmp_path / f"{i}r.png", tmp_path / f"{i}d.tiff")
        found += bool(ours)
        if ours and reference:
            agree += math.hypot(ours[0].x - reference[0].x, ours[0].y - reference[0].y) <= 1.5
        else:
            agree += not ours and not reference
    assert found >= 8
    assert agree >= 11


# ---------------------------------------------------------------------------- CUDA (skipped without a GPU)


@CUDA
def test_cuda_predictor_matches_cpu() -> None:
    spec, view = spec_view("grattnet", (3, 7), "paper", "softmax", width_mult=0.25, crop_size=64, input_size=64)
    scenes = [synthetic_scene(np.random.default_rng(i), (96, 96), object_scale=0.3) for i in range(4)]
    model = calibrated_model(spec, view, scenes)
    x = np.stack([GraspPredictor(model, spec, view).prepare(r, d)[0] for r, d, _ in scenes])
    cpu = GraspPredictor(model, spec, view).predict_maps(x)
    gpu = GraspPredictor(model, spec, view, device="cuda").predict_maps(x)
    for a, b in zip(cpu, gpu):
        np.testing.assert_allclose(a, b, rtol=1e-3, atol=1e-3)
    fast = GraspPredictor(model, spec, view, device="cuda", dtype="bfloat16", channels_last=True, fuse=True)
    assert all(m.shape == (4, 64, 64) for m in fast.predict_maps(x))


def test_fused_heads_give_the_same_maps() -> None:
    torch.manual_seed(0)
    model = ModelSpec("grattnet", width_mult=0.25).build().eval()
    x = torch.randn(2, 4, 32, 32)
    with torch.no_grad():
        before = model(x)
        fused = fuse_heads(copy.deepcopy(model))
        after = fused(x)
    assert isinstance(fused.heads, FusedHeads)
    for b, a in zip(before, after):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-5)
    gg = ModelSpec("ggcnn", width_mult=0.5).build()
    assert fuse_heads(gg) is gg and not isinstance(getattr(gg, "heads", None), FusedHeads)


# ---------------------------------------------------------------------------- post-processing (OpenCV filters)


@pytest.mark.parametrize("shape", [(224, 224), (7, 9), (300, 200)])
def test_opencv_filters_equal_scipy(shape: tuple[int, int]) -> None:
    from scipy import ndimage

    from grasprepro.models.postprocess import gaussian, maximum_filter

    image = np.random.default_rng(0).standard_normal(shape).astype(np.float32)
    for sigma in (1.0, 2.0):
        # skimage's gaussian border (what the public post-processing uses): nearest
        np.testing.assert_allclose(gaussian(image, sigma), ndimage.gaussian_filter(image, sigma, mode="nearest"), atol=1e-6)
    for dtype in (np.float32, np.float64, np.int32):
        values = (image * 10).astype(dtype)
        assert np.array_equal(maximum_filter(values, 41), ndimage.maximum_filter(values, size=41, mode="nearest"))


def test_decode_maps_recovers_planted_grasps() -> None:
    from grasprepro.grasp import grasp_target_maps
    from grasprepro.models.postprocess import decode_maps

    planted = [GraspRectangle(60.0, 70.0, 0.4, 45.0, 20.0), GraspRectangle(160.0, 150.0, -1.1, 60.0, 25.0)]
    maps = grasp_target_maps(planted, (224, 224))
    maps["quality"][150, 160] += 0.05  # the second grasp is the better one
    found = decode_maps(maps["quality"], maps["cos"], maps["sin"], maps["width"], num_grasps=5)
    assert len(found) == 2
    for got, want in zip(found, planted[::-1]):
        assert math.hypot(got.x - want.x, got.y - want.y) <= 2.0
        assert angle_difference(got.angle, want.angle) < math.radians(3)
        assert grasp_correct(got, [want])


def test_policy_crop_centres_on_what_stands_above_the_table():
    from grasprepro.data.foreground import objects_center

    depth = np.full((480, 640), 0.55, np.float32)
    assert objects_center(depth) is None
    depth[100:140, 400:460] = 0.50
    assert objects_center(depth) == pytest.approx((429.5, 119.5))


def test_policy_crops_one_region_per_object_above_the_table():
    from grasprepro.data.foreground import region_centers

    depth = np.full((480, 640), 0.55, np.float32)
    assert region_centers(depth) == []
    depth[100:140, 400:460] = 0.50  # 40 x 60 pixels
    depth[300:320, 100:120] = 0.52  # 20 x 20 pixels
    depth[10:13, 10:13] = 0.50  # 9 pixels: noise, ignored
    assert region_centers(depth) == [pytest.approx((429.5, 119.5)), pytest.approx((109.5, 309.5))]
