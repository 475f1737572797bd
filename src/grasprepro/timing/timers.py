"""Timers: each times one thing (the forward pass, a pipeline from files, its stages), round-robin across rows.

CUDA: the forward pass is timed with CUDA events, read after a device synchronisation;
everything else is wall clock (``perf_counter``) up to the rectangles, after synchronising.
Achieved GFLOP/s are set beside a :class:`Ceiling` of their dtype and memory format.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

from grasprepro import GraspReproError
from grasprepro.data.formats.images import load_image_pair
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import GraspRectangle
from grasprepro.machine.host import PeakEstimate
from grasprepro.models.spec import ModelSpec
from grasprepro.timing.public_loop import reference_predict_files

#: An image's (RGB, depth) files; the RGB is None for a depth-only model.
ImagePair = tuple[Path | None, Path]


# ---------------------------------------------------------------------------- statistics


def summarize(samples_ms: Sequence[float]) -> dict:
    """n, median, p10, p90, p99, min, max and mean of timings in milliseconds."""
    values = np.asarray(samples_ms, dtype=np.float64)
    if values.size == 0:
        raise ValueError("no timing samples")
    p10, p50, p90, p99 = np.percentile(values, [10, 50, 90, 99])
    return {"n": int(values.size), "median_ms": float(p50), "p10_ms": float(p10), "p90_ms": float(p90), "p99_ms": float(p99),
            "min_ms": float(values.min()), "max_ms": float(values.max()), "mean_ms": float(values.mean())}


def synchronize(device: torch.device) -> None:
    """Wait for queued GPU work (no-op on CPU)."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)


# ---------------------------------------------------------------------------- timers


#: One timed sample: repeat index -> (milliseconds, what the call returned).
Timer = Callable[[int], tuple[float, object]]


def forward_timer(predictor: GraspPredictor, x_batch: np.ndarray) -> Timer:
    """A timer of the forward pass alone, on an input already on the device.

    CUDA: CUDA events recorded around the call, read after a device synchronisation.
    CPU: ``perf_counter`` around the call (the predictor runs under ``inference_mode``).
    """
    x = predictor.to_tensor(x_batch)
    if predictor.device.type == "cuda":
        def sample(_: int) -> tuple[float, object]:
            start, end = torch.cuda.Event(enable_timing=True), torch.cuda.Event(enable_timing=True)
            start.record()
            predictor.forward(x)
            end.record()
            torch.cuda.synchronize(predictor.device)
            return float(start.elapsed_time(end)), None
        return sample

    def sample_cpu(_: int) -> tuple[float, object]:
        began = time.perf_counter()
        predictor.forward(x)
        return (time.perf_counter() - began) * 1000.0, None
    return sample_cpu


def files_timer(run: Callable[[Path | None, Path], list[GraspRectangle]], pairs: Sequence[ImagePair],
                device: torch.device = torch.device("cpu")) -> Timer:
    """A timer of ``run(rgb_path, depth_path)`` on image pair ``i % len(pairs)``, wall clock up to the rectangles."""
    if not pairs:
        raise GraspReproError("no image files to time the pipeline on")

    def sample(i: int) -> tuple[float, object]:
        rgb_path, depth_path = pairs[i % len(pairs)]
        began = time.perf_counter()
        grasps = run(rgb_path, depth_path)
        synchronize(device)
        return (time.perf_counter() - began) * 1000.0, grasps
    return sample


def pipeline_timer(predictor: GraspPredictor, pairs: Sequence[ImagePair], num_grasps: int = 1) -> Timer:
    """A timer from the image files on disk to grasp rectangles in native image coordinates."""
    return files_timer(lambda rgb, depth: predictor.predict_files(rgb, depth, num_grasps=num_grasps), pairs, predictor.device)


def reference_timer(model: torch.nn.Module, spec: ModelSpec, view: ViewSettings, device: torch.device,
                    pairs: Sequence[ImagePair], num_grasps: int = 1) -> Timer:
    """A timer of the reference-style pipeline (float32, contiguous, the model as given)."""
    return files_timer(lambda rgb, depth: reference_predict_files(model, spec, view, rgb, depth, num_grasps=num_grasps,
                                                                  device=device), pairs, device)


def run_interleaved(timers: dict[str, Timer], warmup: int = 3, repeats: int = 20) -> dict[str, tuple[list[float], list]]:
    """Warm every timer up, then take the repeats round-robin (row 1, row 2, ..., row 1, ...).

    Interleaving spreads any slow spell of the machine over all rows alike, so the rows stay
    comparable. Returns, per row, the milliseconds and the results of repeats 0..repeats-1.
    """
    for timer in timers.values():
        for i in range(warmup):
            timer(i)
    out: dict[str, tuple[list[float], list]] = {name: ([], []) for name in timers}
    for i in range(repeats):
        for name, timer in timers.items():
            ms, result = timer(i)
            out[name][0].append(ms)
            out[name][1].append(result)
    return out


STAGES = ("read", "prepare", "forward", "decode")


def stages_timer(predictor: GraspPredictor, pairs: Sequence[ImagePair]) -> Timer:
    """A timer of the pipeline split into its stages: returns the total and, as its result, ms per stage."""
    needs_rgb = predictor.spec.channels != "depth"

    def sample(i: int) -> tuple[float, object]:
        rgb_path, depth_path = pairs[i % len(pairs)]
        marks = [time.perf_counter()]
        rgb, depth = load_image_pair(rgb_path if needs_rgb else None, depth_path)
        marks.append(time.perf_counter())
        x, view = predictor.prepare(rgb, depth)
        marks.append(time.perf_counter())
        q, c, s, w = predictor.predict_maps(x[None])
        synchronize(predictor.device)
        marks.append(time.perf_counter())
        predictor.decode((q[0], c[0], s[0], w[0]), view)
        marks.append(time.perf_counter())
        per_stage = {name: (t1 - t0) * 1000.0 for name, t0, t1 in zip(STAGES, marks, marks[1:])}
        return (marks[-1] - marks[0]) * 1000.0, per_stage
    return sample


def stage_samples(results: list[dict[str, float]]) -> dict[str, list[float]]:
    """Per-stage milliseconds from a stages timer's results."""
    return {name: [r[name] for r in results] for name in STAGES}


def profile_operators(predictor: GraspPredictor, x_batch: np.ndarray, repeats: int = 3, top: int = 12) -> list[dict]:
    """Per-operator self time of the forward pass (torch profiler), largest first, per forward."""
    from torch.profiler import ProfilerActivity, profile

    x = predictor.to_tensor(x_batch)
    predictor.forward(x)
    synchronize(predictor.device)
    activities = [ProfilerActivity.CPU] + ([ProfilerActivity.CUDA] if predictor.device.type == "cuda" else [])
    with profile(activities=activities) as prof:
        for _ in range(repeats):
            predictor.forward(x)
        synchronize(predictor.device)
    on_gpu = predictor.device.type == "cuda"
    events = [e for e in prof.key_averages() if (e.self_device_time_total if on_gpu else e.self_cpu_time_total) > 0]
    self_us = [(e.self_device_time_total if on_gpu else e.self_cpu_time_total) for e in events]
    total = sum(self_us) or 1.0
    rows = sorted(zip(events, self_us), key=lambda pair: -pair[1])[:top]
    return [{"operator": e.key, "calls_per_forward": e.count / repeats, "self_ms_per_forward": us / 1000.0 / repeats,
             "percent": 100.0 * us / total} for e, us in rows]


def count_gflop(model: torch.nn.Module, x: torch.Tensor) -> float:
    """GFLOP of one forward pass of `model` on `x` (torch's flop counter; a multiply-add is 2 FLOP)."""
    with FlopCounterMode(display=False) as counter, torch.inference_mode():
        model(x)
    return counter.get_total_flops() / 1e9


def _best_gflops(run: Callable[[], object], flop: float, device: torch.device, repeats: int) -> float:
    """GFLOP/s of the fastest of `repeats` calls of `run` (after one warm-up call): the best the machine gave."""
    with torch.inference_mode():
        run()
        synchronize(device)
        fastest = math.inf
        for _ in range(repeats):
            began = time.perf_counter()
            run()
            synchronize(device)
            fastest = min(fastest, time.perf_counter() - began)
    return flop / fastest / 1e9


def matmul_ceiling_gflops(device: torch.device, dtype: torch.dtype, n: int = 2048, repeats: int = 5) -> float:
    """Achieved GFLOP/s of an n x n matrix product in `dtype` (the fastest of `repeats`)."""
    a = torch.randn(n, n, device=device).to(dtype)
    b = torch.randn(n, n, device=device).to(dtype)
    return _best_gflops(lambda: torch.mm(a, b), 2.0 * n**3, device, repeats)


def conv_ceiling_gflops(device: torch.device, dtype: torch.dtype, channels_last: bool, channels: int = 256, side: int = 64,
                        repeats: int = 5) -> float:
    """Achieved GFLOP/s of a `channels` -> `channels` 3x3 convolution on a `side` x `side` input (batch 1) in `dtype`
    and the given memory format (the fastest of `repeats`)."""
    memory_format = torch.channels_last if channels_last else torch.contiguous_format
    conv = torch.nn.Conv2d(channels, channels, 3, padding=1, bias=False).to(device=device, dtype=dtype)
    conv = conv.to(memory_format=memory_format).eval()
    x = torch.randn(1, channels, side, side, device=device).to(dtype).contiguous(memory_format=memory_format)
    return _best_gflops(lambda: conv(x), 2.0 * channels * channels * 9 * side * side, device, repeats)


@dataclass(frozen=True)
class Ceiling:
    """The most GFLOP/s a figure in one dtype and memory format can reach here: the highest of a large matrix
    product and a large convolution measured in that dtype and format, and, where known, the CPU's theoretical peak
    (an estimate, :func:`grasprepro.machine.host.cpu_peak`). A figure above it was not measured right (a FLOP count
    or a time is wrong): the timing that reports it is invalid (:func:`beyond_ceiling`)."""

    dtype: str
    channels_last: bool
    matmul_gflops: float
    conv_gflops: float
    peak: PeakEstimate | None  # None: not known (a GPU, an unknown instruction set or clock)

    @property
    def gflops(self) -> float:
        return max(self.matmul_gflops, self.conv_gflops, self.peak.gflops if self.peak else 0.0)

    @property
    def bound_by(self) -> str:
        """Which of the three sets the ceiling: ``matmul``, ``conv`` or ``peak estimate``."""
        found = {"matmul": self.matmul_gflops, "conv": self.conv_gflops, "peak estimate": self.peak.gflops if self.peak else 0.0}
        return max(found, key=found.get)

    @property
    def label(self) -> str:
        """E.g. ``bfloat16, channels-last``."""
        return f"{self.dtype}, {'channels-last' if self.channels_last else 'contiguous'}"

    def describe(self) -> str:
        peak = self.peak.describe() if self.peak else "theoretical peak not known here"
        return (f"{self.label} ceiling {self.gflops:.0f} GFLOP/s, the highest of: matrix product {self.matmul_gflops:.0f}, "
                f"convolution {self.conv_gflops:.0f} (measured), {peak}")

    def as_dict(self) -> dict:
        return {"dtype": self.dtype, "channels_last": self.channels_last, "gflops": self.gflops, "bound_by": self.bound_by,
                "matmul_gflops": self.matmul_gflops, "conv_gflops": self.conv_gflops,
                "peak": self.peak.as_dict() if self.peak else None, "describe": self.describe()}


def measure_ceiling(device: torch.device, dtype: str, channels_last: bool, size: int = 2048, repeats: int = 5) -> Ceiling:
    """The :class:`Ceiling` of `dtype` (``float32`` | ``bfloat16``) in one memory format, at torch's thread count: a
    `size` x `size` matrix product and a (`size` / 8)-channel 3x3 convolution at (`size` / 32)² pixels."""
    from grasprepro.machine.host import cpu_peak
    from grasprepro.models.precision import DTYPES

    torch_dtype = DTYPES[dtype]
    matmul = matmul_ceiling_gflops(device, torch_dtype, size, repeats)
    conv = conv_ceiling_gflops(device, torch_dtype, channels_last, max(8, size // 8), max(8, size // 32), repeats)
    peak = cpu_peak(dtype, torch.get_num_threads()) if device.type == "cpu" else None
    return Ceiling(dtype, channels_last, matmul, conv, peak)


def beyond_ceiling(name: str, gflops: float, ceiling: dict) -> str | None:
    """Why a figure of `gflops` is invalid (it exceeds its ceiling, a :meth:`Ceiling.as_dict`), or None when it does not."""
    if gflops <= ceiling["gflops"]:
        return None
    return (f"{name} {gflops:.0f} GFLOP/s exceeds its ceiling of {ceiling['gflops']:.0f} GFLOP/s "
            f"({100 * gflops / ceiling['gflops']:.0f}%; {ceiling['describe']})")
