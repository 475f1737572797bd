"""The inference pipeline (the predictor): image files or arrays in, grasp rectangles out.

One path is used everywhere: evaluation (and training's validation) call
:meth:`GraspPredictor.predict_maps` on their prepared crops and :meth:`GraspPredictor.decode_input`;
the simulation policy and timing call :meth:`GraspPredictor.predict`, which is

1. read the RGB and depth files (:func:`load_image_pair`; depth in metres, holes inpainted);
2. crop ``view.crop_size`` native pixels centred on a given point (the image centre when no
   ground truth is known), resized to ``view.input_size`` — the same :class:`~grasprepro.data.transforms.View`
   and :func:`~grasprepro.data.transforms.warp` as training, and the same normalisation;
3. one forward pass (optionally bf16 autocast, channels_last, fused layers: batch norm folded into
   the convolutions, one convolution for the four heads);
4. GR-ConvNet's post-processing (:func:`~grasprepro.models.postprocess.decode_maps`) with the checkpoint's
   :class:`~grasprepro.models.postprocess.PostSettings`;
5. the rectangles mapped back to native image coordinates with the view's inverse.

The optimised settings (``dtype="bfloat16"``, ``channels_last=True``, ``fuse=True``) change
the maps by bf16 rounding only; the test suite checks that the top grasp's grasp_correct verdict
agrees with float32 on >= 95% of 40 synthetic images (a fixed-seed GR-AttNet with batch-norm
statistics estimated on synthetic scenes, ground truth drawn near the decision boundary).
"""

from __future__ import annotations

import os
from copy import deepcopy
from typing import Sequence

import numpy as np
import torch
from torch import nn

from grasprepro.data.formats.images import load_image_pair
from grasprepro.data.transforms import View, ViewSettings, transform_grasps
from grasprepro.evaluate.crops import prepare_input
from grasprepro.grasp import GraspRectangle
from grasprepro.models.checkpoints import CheckpointHeader, load_model
from grasprepro.models.fuse import cast_conv_weights, fold_batchnorm, fuse_heads
from grasprepro.models.postprocess import PostSettings, decode_maps
from grasprepro.models.precision import resolve_device, resolve_dtype
from grasprepro.models.spec import ModelSpec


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
            model = deepcopy(model)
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
