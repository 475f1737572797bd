"""The inference pipeline: image files or arrays in, grasp rectangles out.

One path is used everywhere: evaluation (and training's validation) call
:meth:`GraspPredictor.predict_maps` on their prepared crops and :meth:`GraspPredictor.decode_input`;
the simulation policy and timing call :meth:`GraspPredictor.predict`, which is

1. read the RGB and depth files (:func:`load_image_pair`; depth in metres, holes inpainted);
2. crop ``view.crop_size`` native pixels centred on a given point (the image centre when no
   ground truth is known), resized to ``view.input_size`` — the same :class:`~grasprepro.transforms.View`
   and :func:`~grasprepro.transforms.warp` as training, and the same normalisation;
3. one forward pass (optionally bf16 autocast, channels_last, fused layers: batch norm folded into
   the convolutions, one convolution for the four heads);
4. GR-ConvNet's post-processing (:func:`~grasprepro.postprocess.decode_maps`) with the checkpoint's
   :class:`~grasprepro.postprocess.PostSettings`;
5. the rectangles mapped back to native image coordinates with the view's inverse.

The optimised settings (``dtype="bfloat16"``, ``channels_last=True``, ``fuse=True``) change
the maps by bf16 rounding only; the test suite checks that the top grasp's grasp_correct verdict
agrees with float32 on >= 95% of 40 synthetic images (a fixed-seed GR-AttNet with batch-norm
statistics estimated on synthetic scenes, ground truth drawn near the decision boundary).
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import torch
from torch import nn

from grasprepro import GraspReproError
from grasprepro.checkpoints import CheckpointHeader, load_model
from grasprepro.datasets import images
from grasprepro.foreground import objects_center, region_centers, table_depth  # noqa: F401 (the policy's; re-exported)
from grasprepro.grasp import GraspRectangle
from grasprepro.models.spec import ModelSpec
from grasprepro.postprocess import PostSettings, decode_maps
from grasprepro.transforms import View, ViewSettings, network_input, transform_grasps, warp

DTYPES = {"float32": torch.float32, "bfloat16": torch.bfloat16}
DEPTH_MM_SUFFIXES = (".png",)
DEPTH_TIFF_SUFFIXES = (".tiff", ".tif")
DEPTH_PCD_SUFFIXES = (".txt", ".pcd")  # Cornell's ASCII point clouds (pcdXXXX.txt)


# ---------------------------------------------------------------------------- reading


def read_depth(path: str | os.PathLike, inpaint: bool = True) -> np.ndarray:
    """Depth in metres (float32): a float32 TIFF in metres, a 16-bit PNG in millimetres, or a Cornell PCD
    (``pcdXXXX.txt``, converted as the dataset's ``convert_cornell_depth`` rule does).

    With `inpaint`, missing pixels (zero, negative, NaN) are filled as the dataset loaders do;
    an image without holes is returned as read, without a copy.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in DEPTH_TIFF_SUFFIXES:
        depth = images.read_depth_tiff(path)
    elif suffix in DEPTH_MM_SUFFIXES:
        raw = images.read_gray(path)
        if raw.dtype != np.uint16:
            raise GraspReproError(f"{path}: expected 16-bit depth in millimetres, got {raw.dtype}")
        depth = raw.astype(np.float32) * np.float32(1e-3)
    elif suffix in DEPTH_PCD_SUFFIXES:
        from grasprepro.datasets.cornell import pcd_to_depth, read_pcd

        depth = pcd_to_depth(read_pcd(path), source=str(path))
    else:
        raise GraspReproError(f"{path}: unknown depth file type {suffix!r} (expected .tiff in metres, 16-bit .png in mm "
                              "or a Cornell PCD .txt)")
    if inpaint:
        missing = ~(depth > 0)  # also true for NaN
        if missing.any():
            depth = images.inpaint_depth(depth, missing)
    return depth


def load_image_pair(rgb_path: str | os.PathLike | None, depth_path: str | os.PathLike, inpaint: bool = True) -> tuple[np.ndarray | None, np.ndarray]:
    """Read one RGB image (uint8 HxWx3, RGB order; None when `rgb_path` is None) and its depth (metres)."""
    depth = read_depth(depth_path, inpaint)
    if rgb_path is None:
        return None, depth
    rgb = images.read_rgb(rgb_path)
    if rgb.shape[:2] != depth.shape:
        raise GraspReproError(f"{depth_path}: depth {depth.shape} does not match RGB {rgb.shape[:2]} of {rgb_path}")
    return rgb, depth


# ---------------------------------------------------------------------------- views


def image_center(shape: tuple[int, int]) -> tuple[float, float]:
    """The centre ``(x, y)`` of an image of `shape` (rows, cols), in pixel-centre coordinates."""
    height, width = shape[:2]
    return (width - 1) / 2.0, (height - 1) / 2.0


def inference_view(settings: ViewSettings, shape: tuple[int, int], center: tuple[float, float] | None = None,
                   crop_size: float | None = None) -> View:
    """The crop the network sees: `crop_size` (default ``settings.crop_size``) native px, at most the image,
    around `center`, kept inside the image; resized to ``settings.input_size``."""
    height, width = shape[:2]
    crop = float(min(settings.crop_size if crop_size is None else crop_size, height, width))
    cx, cy = image_center(shape) if center is None else (float(center[0]), float(center[1]))
    half = (crop - 1) / 2.0
    cx = float(np.clip(cx, half, width - 1 - half))
    cy = float(np.clip(cy, half, height - 1 - half))
    return View((cx, cy), crop, settings.input_size)


def prepare_input(spec: ModelSpec, settings: ViewSettings, rgb: np.ndarray | None, depth: np.ndarray,
                  center: tuple[float, float] | None = None, crop_size: float | None = None) -> tuple[np.ndarray, View]:
    """Crop, resize and normalise one RGB-D image as in training: the CxHxW input and its view."""
    if rgb is None and spec.channels != "depth":
        raise GraspReproError(f"a {spec.label} model (input {spec.channels!r}) needs an RGB image")
    view = inference_view(settings, depth.shape, center, crop_size)
    rgb_view = warp(rgb, view) if spec.channels != "depth" else None
    return network_input(rgb_view, warp(depth, view), spec.channels), view


# ---------------------------------------------------------------------------- model preparation


def _folded_conv(conv: nn.Conv2d | nn.ConvTranspose2d, bn: nn.BatchNorm2d) -> nn.Module:
    """A copy of `conv` whose weights include the (eval-mode) batch norm that follows it."""
    folded = copy.deepcopy(conv)
    scale = bn.weight.detach() / torch.sqrt(bn.running_var + bn.eps)
    shift = bn.bias.detach() - bn.running_mean * scale
    # Conv2d weights are (out, in, k, k); ConvTranspose2d weights are (in, out, k, k).
    shape = (1, -1, 1, 1) if isinstance(conv, nn.ConvTranspose2d) else (-1, 1, 1, 1)
    bias = conv.bias.detach() if conv.bias is not None else torch.zeros_like(bn.running_mean)
    with torch.no_grad():
        folded.weight.mul_(scale.reshape(shape))
        folded.bias = nn.Parameter(bias * scale + shift)
    return folded


def fold_batchnorm(model: nn.Module) -> nn.Module:
    """An eval-mode copy of `model` with every conv → BatchNorm2d pair merged into one conv.

    Pairs are found inside ``nn.Sequential`` containers (conv, then BN, as in ConvBnRelu and
    DeconvBnRelu) and as the ``conv1/bn1``, ``conv2/bn2`` attributes of residual blocks; each
    folded BN becomes ``nn.Identity``. The input model is not modified.
    """
    model = copy.deepcopy(model).eval()
    convs = (nn.Conv2d, nn.ConvTranspose2d)
    for module in model.modules():
        if isinstance(module, nn.Sequential):
            children = list(module._modules.items())
            for (name_a, a), (name_b, b) in zip(children, children[1:]):
                if isinstance(a, convs) and isinstance(b, nn.BatchNorm2d):
                    module._modules[name_a] = _folded_conv(a, b)
                    module._modules[name_b] = nn.Identity()
        for conv_name, bn_name in (("conv1", "bn1"), ("conv2", "bn2")):
            conv, bn = getattr(module, conv_name, None), getattr(module, bn_name, None)
            if isinstance(conv, convs) and isinstance(bn, nn.BatchNorm2d):
                setattr(module, conv_name, _folded_conv(conv, bn))
                setattr(module, bn_name, nn.Identity())
    return model


class FusedHeads(nn.Module):
    """The four 2x2 head convolutions of GR-CNN / GR-AttNet as one convolution with four outputs (eval only)."""

    def __init__(self, heads: nn.Module) -> None:
        super().__init__()
        parts = (heads.quality, heads.cos, heads.sin, heads.width)
        first = parts[0]
        self.conv = nn.Conv2d(first.in_channels, 4, first.kernel_size, stride=first.stride, padding=first.padding)
        with torch.no_grad():
            self.conv.weight.copy_(torch.cat([h.weight for h in parts], dim=0))
            self.conv.bias.copy_(torch.cat([h.bias for h in parts], dim=0))

    def forward(self, x: torch.Tensor):
        maps = self.conv(x)
        return maps[:, 0:1], maps[:, 1:2], maps[:, 2:3], maps[:, 3:4]


def fuse_heads(model: nn.Module) -> nn.Module:
    """`model` (changed in place, eval mode) with its ``heads`` replaced by :class:`FusedHeads`.

    Dropout before the heads is the identity in eval mode, so the maps are unchanged.
    Models without GR-ConvNet-style heads (GG-CNN) are returned as they are.
    """
    heads = getattr(model, "heads", None)
    if heads is not None and all(isinstance(getattr(heads, n, None), nn.Conv2d) for n in ("quality", "cos", "sin", "width")):
        model.eval()
        model.heads = FusedHeads(heads)
    return model


def cast_conv_weights(model: nn.Module, dtype: torch.dtype) -> nn.Module:
    """Store every convolution's weight and bias in `dtype` (in place), so autocast need not cast them per call."""
    for module in model.modules():
        if isinstance(module, (nn.Conv2d, nn.ConvTranspose2d)):
            module.to(dtype)
    return model


def resolve_device(device: str | torch.device) -> torch.device:
    """A torch device; asking for CUDA where there is none is a clear error."""
    device = torch.device(device)
    if device.type == "cuda" and not torch.cuda.is_available():
        raise GraspReproError("device 'cuda' requested but torch.cuda.is_available() is False (no GPU or a CPU-only torch)")
    if device.type not in ("cpu", "cuda"):
        raise GraspReproError(f"unsupported device {str(device)!r}; use cpu or cuda")
    return device


def resolve_dtype(dtype: str) -> torch.dtype:
    """``"float32"`` or ``"bfloat16"`` as a torch dtype."""
    if dtype not in DTYPES:
        raise GraspReproError(f"unknown dtype {dtype!r}; choose one of {', '.join(DTYPES)}")
    return DTYPES[dtype]


# ---------------------------------------------------------------------------- the predictor


class GraspPredictor:
    """A model ready for inference: device, compute dtype, memory format, input geometry and decoder.

    ``view`` is how images become inputs (a checkpoint's training view, or the evaluated
    dataset's crop at the network's input size); ``post`` the decoder settings (the checkpoint's).
    ``dtype="bfloat16"`` runs the forward pass under bf16 autocast (convolutions and matrix
    products in bf16, outputs returned as float32); ``channels_last`` stores activations NHWC;
    ``fuse`` merges batch norms into the preceding convolutions (:func:`fold_batchnorm`), fuses the
    four head convolutions into one (:func:`fuse_heads`) and, under bf16, stores the convolution
    weights in bf16 (:func:`cast_conv_weights`). ``copy=False`` (unfused only) uses the caller's
    model as it is (training's validation); otherwise the caller's model is never modified.
    ``trained`` is the checkpoint's record when the predictor was made from one.
    """

    trained: CheckpointHeader | None = None

    def __init__(self, model: nn.Module, spec: ModelSpec, view: ViewSettings, post: PostSettings = PostSettings(),
                 device: str | torch.device = "cpu", dtype: str = "float32", channels_last: bool = False,
                 fuse: bool = False, copy: bool = True) -> None:
        self.spec = spec
        self.view = view
        self.post = post
        self.device = resolve_device(device)
        self.dtype = dtype
        self.compute_dtype = resolve_dtype(dtype)
        self.channels_last = channels_last
        self.fuse = fuse
        if fuse:
            model = fuse_heads(fold_batchnorm(model))
            if self.compute_dtype != torch.float32:
                cast_conv_weights(model, self.compute_dtype)
        elif copy:
            model = copy_module(model)
        model = model.to(self.device).eval()
        self.memory_format = torch.channels_last if channels_last else torch.contiguous_format
        self.model = model.to(memory_format=self.memory_format)

    @classmethod
    def from_checkpoint(cls, path: str | os.PathLike, device: str | torch.device = "cpu", dtype: str = "float32",
                        channels_last: bool = False, fuse: bool = False) -> "GraspPredictor":
        """Load a checkpoint (safely) and wrap its model with its view and decoder settings."""
        model, trained = load_model(path, map_location="cpu")
        return cls.from_trained(model, trained, device=device, dtype=dtype, channels_last=channels_last, fuse=fuse)

    @classmethod
    def from_trained(cls, model: nn.Module, trained: CheckpointHeader, view: ViewSettings | None = None, **options) -> "GraspPredictor":
        """A predictor with a checkpoint's decoder; `view` (default: the training view) sets the input geometry."""
        predictor = cls(model, trained.spec, view or trained.view, trained.post, **options)
        predictor.trained = trained
        return predictor

    def describe(self) -> dict:
        """The settings, as plain values for a report."""
        return {"device": str(self.device), "dtype": self.dtype, "channels_last": self.channels_last,
                "fuse": self.fuse, **self.view.as_dict(), "post": self.post.as_dict()}

    # -- stages (predict = prepare → forward → decode) --

    def prepare(self, rgb: np.ndarray | None, depth: np.ndarray, center: tuple[float, float] | None = None,
                crop_size: float | None = None) -> tuple[np.ndarray, View]:
        """The float32 CxHxW network input and the view it was cut with."""
        return prepare_input(self.spec, self.view, rgb, depth, center, crop_size)

    def to_tensor(self, x_batch: np.ndarray) -> torch.Tensor:
        """A (B, C, H, W) float32 batch as a tensor on the device, in the predictor's memory format."""
        x = torch.from_numpy(np.ascontiguousarray(x_batch, dtype=np.float32))
        return x.to(self.device, non_blocking=True).contiguous(memory_format=self.memory_format)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The forward pass alone on a prepared tensor: the four maps stacked as (B, 4, H, W), float32, on the device."""
        with torch.inference_mode(), torch.autocast(self.device.type, dtype=self.compute_dtype,
                                                    enabled=self.compute_dtype != torch.float32):
            maps = self.model(x)
        return torch.cat(maps, dim=1).float()

    def predict_maps(self, x_batch: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Raw (quality, cos 2θ, sin 2θ, width) maps, each float32 (B, H, W), for a (B, C, H, W) input batch."""
        stacked = self.forward(self.to_tensor(x_batch)).cpu().numpy()
        return stacked[:, 0], stacked[:, 1], stacked[:, 2], stacked[:, 3]

    def decode_input(self, maps: Sequence[np.ndarray], num_grasps: int = 1) -> list[GraspRectangle]:
        """One image's raw maps (four HxW arrays) → grasps in input coordinates, best first."""
        return decode_maps(*maps, post=self.post, num_grasps=num_grasps)

    def decode(self, maps: Sequence[np.ndarray], view: View, num_grasps: int = 1) -> list[GraspRectangle]:
        """One image's raw maps → grasps in native image coordinates (through the view's inverse), best first."""
        grasps = self.decode_input(maps, num_grasps)
        return transform_grasps(grasps, view.inverse()) if grasps else []

    def predict(self, rgb: np.ndarray | None, depth: np.ndarray, center: tuple[float, float] | None = None,
                num_grasps: int = 1, crop_size: float | None = None) -> list[GraspRectangle]:
        """Grasps for one RGB-D image, in its native pixel coordinates, best first."""
        x, view = self.prepare(rgb, depth, center, crop_size)
        q, c, s, w = self.predict_maps(x[None])
        return self.decode((q[0], c[0], s[0], w[0]), view, num_grasps)

    def predict_files(self, rgb_path: str | os.PathLike | None, depth_path: str | os.PathLike,
                      center: tuple[float, float] | None = None, num_grasps: int = 1) -> list[GraspRectangle]:
        """The full pipeline: image files on disk → grasps in native image coordinates."""
        rgb, depth = load_image_pair(rgb_path if self.spec.channels != "depth" else None, depth_path)
        return self.predict(rgb, depth, center, num_grasps)


def copy_module(model: nn.Module) -> nn.Module:
    """A deep copy of a module (the predictor's own, so the caller's stays untouched)."""
    return copy.deepcopy(model)


# ---------------------------------------------------------------------------- simulation policy


POLICY_SCALES = ("metric", "pixels")


class GraspPolicy:
    """The simulation's Policy: ``predict(rgb, depth, camera)`` → grasps, best first, in the frame's pixels.

    One crop per region standing above the table (connected in the depth image), centred on its
    centroid (the image centre when nothing stands above the table); the crops go through the
    network as one batch, each is decoded with the checkpoint's settings, and the grasps of all
    crops are ranked by quality. With one object this is one crop centred on it. The crop's size: ``scale="metric"`` cuts the square the network was trained on
    in metres (``view.crop_metres``, from the training dataset's camera) out of the frame, using
    the camera's metres per pixel at the table's depth, so objects appear at their training scale;
    ``scale="pixels"`` cuts the training crop's native pixel count (no metric scale needed; the
    scale then depends on how the two cameras compare). Decoding is the checkpoint's, as in evaluation.
    """

    def __init__(self, predictor: GraspPredictor, num_grasps: int = 5, scale: str = "metric") -> None:
        if scale not in POLICY_SCALES:
            raise GraspReproError(f"unknown policy scale {scale!r}; choose one of {', '.join(POLICY_SCALES)}")
        if scale == "metric" and predictor.view.crop_metres is None:
            raise GraspReproError(
                "policy scale 'metric' needs the training dataset's metric scale (its checkpoint has no crop_metres: "
                "set datasets.<name>.metres_per_pixel for a real dataset) or use scale 'pixels'")
        self.predictor = predictor
        self.num_grasps = num_grasps
        self.scale = scale

    def crop_size(self, depth: np.ndarray, camera) -> float:
        """The crop side in this frame's pixels."""
        if self.scale == "pixels":
            return float(self.predictor.view.crop_size)
        if camera is None:
            raise GraspReproError("policy scale 'metric' needs the camera that rendered the frame")
        return float(self.predictor.view.crop_metres / camera.metres_per_pixel(table_depth(depth)))

    def predict(self, rgb: np.ndarray, depth: np.ndarray, camera=None) -> list[GraspRectangle]:
        depth = np.asarray(depth, dtype=np.float32)
        rgb = None if rgb is None else np.ascontiguousarray(np.asarray(rgb)[..., :3], dtype=np.uint8)
        crop = self.crop_size(depth, camera)
        centers = region_centers(depth) or [None]
        prepared = [self.predictor.prepare(rgb, depth, center, crop) for center in centers]
        q, c, s, w = self.predictor.predict_maps(np.stack([x for x, _ in prepared]))
        grasps = [g for i, (_, view) in enumerate(prepared)
                  for g in self.predictor.decode((q[i], c[i], s[i], w[i]), view, self.num_grasps)]
        return sorted(grasps, key=lambda g: -g.quality)[: self.num_grasps]

    def describe(self) -> dict:
        return {"scale": self.scale, "num_grasps": self.num_grasps, **self.predictor.describe()}


def load_policy(checkpoint_path: str | os.PathLike, device: str = "cpu", dtype: str = "float32",
                num_grasps: int = 5, scale: str = "metric") -> GraspPolicy:
    """A trained checkpoint as a simulation policy (its training view, its decoder)."""
    return GraspPolicy(GraspPredictor.from_checkpoint(checkpoint_path, device=device, dtype=dtype), num_grasps, scale)
