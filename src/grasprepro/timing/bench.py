"""Inference timing: kernel time against full-pipeline time, for one model, in one run.

Rows measured by :func:`bench` (each warmed up, then N repeats taken round-robin across the
rows so that a slow spell of the machine hits all rows alike; median / p90 / p99 / min):

* ``forward``: the forward pass alone on a prepared input tensor (CPU: wall clock under
  ``inference_mode``; CUDA: events around the call, then synchronisation);
* ``pipeline``: :meth:`GraspPredictor.predict_files` — image files on disk → grasp rectangles
  in native image coordinates (read, depth/RGB preprocessing, crop and normalise, forward,
  post-processing, rectangles), one image at a time;
* ``reference_pipeline``: the reference-style pipeline of :mod:`grasprepro.timing.public_loop`
  (skimage filters and ``peak_local_max``, float64, per-image round trips), same model, float32;
* ``fast_forward`` / ``fast_pipeline``: the optimised path (bf16 autocast, channels_last,
  fused layers), with its top-grasp agreement with the float32 pipeline; timed only where bf16
  is native (the run's precision decision, ``--precision``: :mod:`grasprepro.train.precision_decision`;
  by hand without one, :func:`grasprepro.models.precision.bf16_support`), else skipped with the reason
  (``fast_skipped``) unless asked for on an emulated CPU;
* ``stages``: the pipeline split into read / prepare / forward / decode, to see where time goes
  (taken in the same round-robin as the other rows);
* ``operators``: torch profiler's per-operator self time for the forward pass.

FLOPs per forward come from ``torch.utils.flop_counter`` (a multiply-add counts 2);
achieved GFLOP/s are set beside the ceiling of their dtype and memory format
(:class:`~grasprepro.timing.timers.Ceiling`: the highest of a large matrix product and a large
convolution measured at the same thread count and, on a CPU whose instruction set and clock are
known, its theoretical peak, an estimate).

A timing checks itself (:func:`timing_problems`): a part longer than the whole it belongs to
(a forward pass or a stage longer than its pipeline), stages that do not add up to their
pipeline, or a forward pass above its ceiling, make the result ``valid: false`` with the
reasons and the load the run saw; the tables and the audit do not use such a result.

What is timed is recorded as provenance: the workflow times a trained checkpoint (its sha256)
on its evaluated dataset's own images (the dataset record: name, source, image count) at that
dataset's preprocessing (its crop, the network's input size). By hand, the bench can also time
an untrained network (weights "untrained") on image files it writes itself (a synthetic
"images" dataset); the audit never compares such a timing with a paper claim.
Targets (overhead share, speed-up, agreement) come from the config; the paper's pipeline time
the fast path is compared with comes from ``paper_tables/claims.yaml``.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import cv2
import numpy as np
import torch

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.data.formats import FORMATS, images
from grasprepro.data.formats.images import load_image_pair
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.crops import prepare_input
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import GraspRectangle
from grasprepro.machine.host import CpuShare, environment
from grasprepro.metrics import grasp_correct
from grasprepro.models.checkpoints import load_model
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.precision import bf16_support, resolve_device
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import UNTRAINED, DatasetRef, Provenance
from grasprepro.timing.timers import (
    ImagePair,
    beyond_ceiling,
    count_gflop,
    forward_timer,
    measure_ceiling,
    pipeline_timer,
    profile_operators,
    reference_timer,
    run_interleaved,
    stage_samples,
    stages_timer,
    summarize,
)
from grasprepro.train.precision_decision import load_decision

SYNTHETIC_SHAPES = {"cornell": (480, 640), "multi": (480, 640), "jacquard": (1024, 1024)}


# ---------------------------------------------------------------------------- image files


def synthetic_scene(rng: np.random.Generator, shape: tuple[int, int] = (480, 640), n_objects: int | None = None,
                    object_scale: float | None = None) -> tuple[np.ndarray, np.ndarray, list[GraspRectangle]]:
    """A synthetic table-top RGB-D image: boxes on a noisy table, with grasps across each box.

    Returns RGB uint8, depth float32 (metres, camera ~0.7 m above the table) and, per box, three
    grasp rectangles along its long axis, each across its short side. Synthetic data: every
    number computed on it is labelled synthetic.
    """
    height, width = shape
    scale = min(height, width) / 480.0 if object_scale is None else object_scale
    rows, cols = np.mgrid[0:height, 0:width].astype(np.float32)
    depth = 0.70 + 0.02 * (rows / height - 0.5) + rng.normal(0.0, 5e-4, shape)
    table = rng.uniform(90, 200, size=3)
    rgb = table + 25.0 * (cols / width - 0.5)[..., None] + rng.normal(0.0, 2.0, (height, width, 3))
    grasps: list[GraspRectangle] = []
    count = int(rng.integers(1, 4)) if n_objects is None else n_objects
    spread = 0.12 * min(height, width)
    for _ in range(count):
        length, side = rng.uniform(40, 90) * scale, rng.uniform(15, 30) * scale
        cx = (width - 1) / 2 + rng.uniform(-spread, spread)
        cy = (height - 1) / 2 + rng.uniform(-spread, spread)
        angle = rng.uniform(-math.pi / 2, math.pi / 2)
        box = GraspRectangle(cx, cy, angle, length, side)
        mask = np.zeros(shape, np.uint8)
        cv2.fillPoly(mask, [np.round(box.corners()).astype(np.int32).reshape(-1, 1, 2)], 1)
        inside = mask.astype(bool)
        depth[inside] = 0.70 - rng.uniform(0.02, 0.06) + rng.normal(0.0, 5e-4, int(inside.sum()))
        rgb[inside] = rng.uniform(0, 255, size=3) + rng.normal(0.0, 2.0, (int(inside.sum()), 3))
        across = angle + math.pi / 2
        for offset in (-length / 4, 0.0, length / 4):
            gx, gy = cx + offset * math.cos(angle), cy - offset * math.sin(angle)
            grasps.append(GraspRectangle(gx, gy, float((across + math.pi / 2) % math.pi - math.pi / 2), side + 12 * scale, 10 * scale))
    return np.clip(rgb, 0, 255).astype(np.uint8), depth.astype(np.float32), grasps


def write_synthetic_pairs(folder: str | os.PathLike, n: int, fmt: str = "cornell", seed: int = 0) -> list[ImagePair]:
    """Write `n` synthetic RGB + depth file pairs in the files' native types of `fmt`.

    cornell: 640x480 RGB PNG + float32 TIFF; jacquard: 1024x1024 PNG + TIFF; multi: 640x480
    JPEG + 16-bit PNG in millimetres.
    """
    if fmt not in FORMATS:
        raise GraspReproError(f"unknown image format {fmt!r}; expected one of {', '.join(FORMATS)}")
    folder = Path(folder)
    rng = np.random.default_rng(seed)
    pairs: list[ImagePair] = []
    for i in range(n):
        rgb, depth, _ = synthetic_scene(rng, SYNTHETIC_SHAPES[fmt])
        if fmt == "multi":
            rgb_path, depth_path = folder / f"rgb_{i:04d}.jpg", folder / f"depth_{i:04d}.png"
            images.write_rgb(rgb_path, rgb)
            images.write_gray(depth_path, np.clip(np.round(depth * 1000.0), 0, 65535).astype(np.uint16))
        else:
            rgb_path, depth_path = folder / f"synth{i:04d}r.png", folder / f"synth{i:04d}d.tiff"
            images.write_rgb(rgb_path, rgb)
            images.write_depth_tiff(depth_path, depth)
        pairs.append((rgb_path, depth_path))
    return pairs


def dataset_pairs(record, limit: int) -> list[ImagePair]:
    """Up to `limit` (RGB, depth) file pairs of a dataset (its record), in index order; Jacquard's depth kind as recorded."""
    index = record.open()
    pairs: list[ImagePair] = []
    for image_id in index.ids[:limit]:
        pair = index.image_files(image_id)
        for path in pair:
            if not Path(path).exists():
                raise GraspReproError(f"{path}: missing (needed to time image {image_id} of {record.root})")
        pairs.append(pair)
    return pairs


# ---------------------------------------------------------------------------- agreement


def top_grasp_agreement(a: list[list[GraspRectangle]], b: list[list[GraspRectangle]]) -> float:
    """Fraction of images whose top grasps agree: both empty, or `a`'s passes the rectangle metric against `b`'s."""
    agree = 0
    for grasps_a, grasps_b in zip(a, b):
        if not grasps_a or not grasps_b:
            agree += int(not grasps_a and not grasps_b)
        else:
            agree += int(grasp_correct(grasps_a[0], [grasps_b[0]]))
    return agree / max(1, len(a))


def images_with_grasps(a: list[list[GraspRectangle]], b: list[list[GraspRectangle]]) -> int:
    """How many images have a grasp in `a` or in `b` (the agreement over the others is trivially "both empty")."""
    return sum(bool(grasps_a) or bool(grasps_b) for grasps_a, grasps_b in zip(a, b))


# ---------------------------------------------------------------------------- the benchmark


@dataclass(frozen=True)
class TimingTargets:
    """The harness's speed goals, from the config's ``timing.targets`` only (no built-in values).

    ``pipeline_claim`` names a timing claim of claims.yaml whose value the fast path should beat:
    a goal for the harness, checked only on images of the claim's own dataset format, and never
    an audit verdict (the audit decides comparability from the timing's provenance).
    """

    max_overhead_percent: float
    min_speedup_vs_reference: float
    min_fast_agreement: float
    pipeline_claim: str
    pipeline_claim_ms: float  # the claim's value, read from claims.yaml
    pipeline_claim_format: str | None  # the image format of the claim's dataset

    @classmethod
    def from_config(cls, block: dict, claims_path: str | os.PathLike | None) -> "TimingTargets":
        keys = ("max_overhead_percent", "min_speedup_vs_reference", "min_fast_agreement", "pipeline_claim")
        unknown, missing = sorted(set(block) - set(keys)), [k for k in keys if k not in block]
        if unknown or missing:
            raise GraspReproError(f"--targets-json: expected keys {list(keys)} (unknown {unknown}, missing {missing})")
        if claims_path is None:
            raise GraspReproError("--targets-json names a pipeline claim: give --claims paper_tables/claims.yaml")
        from grasprepro.paper.claims import load_claims

        claims = {c.id: c for c in load_claims(claims_path)}
        claim = claims.get(block["pipeline_claim"])
        if claim is None or claim.unit != "ms":
            raise GraspReproError(f"--targets-json: pipeline_claim {block['pipeline_claim']!r} is not a timing claim of {claims_path}")
        from grasprepro.paper.claims import CLAIM_FORMATS

        return cls(float(block["max_overhead_percent"]), float(block["min_speedup_vs_reference"]),
                   float(block["min_fast_agreement"]), str(block["pipeline_claim"]), float(claim.claimed),
                   CLAIM_FORMATS.get(claim.dataset))


@dataclass(frozen=True)
class BenchSettings:
    """What to time: a checkpoint (or an untrained spec), the images (a dataset record or bench-written files), device."""

    spec: ModelSpec | None = None  # untrained network of this architecture (when no checkpoint)
    checkpoint: str | None = None
    dataset: str | None = None  # dataset record JSON; None: synthetic image files written by the bench
    device: str = "cpu"
    dtype: str = "float32"
    size: int | None = None  # untrained: network input side (default 224)
    crop_size: int | None = None  # untrained: native crop side (default: jacquard the image side, else the size)
    repeats: int = 20
    warmup: int = 3
    format: str = "cornell"  # of the bench-written images
    seed: int = 0
    threads: int | None = None
    profile: bool = True
    fast: bool = True
    fast_emulated: bool = False  # time the bf16 fast path even where bf16 is emulated (slow)
    reference: bool = True
    ceiling_size: int = 2048  # side of the matrix product that measures the GFLOP/s ceiling
    label: str | None = None  # the name written as "model" (the config's model key); default the architecture
    targets: TimingTargets | None = None  # None: no goals checked (the JSON's "targets" is empty)
    decision: str | None = None  # the run's precision decision (precision.json): whether bf16 is native; None: probe here


def calibrate_batchnorm(model: torch.nn.Module, x_batch: torch.Tensor) -> torch.nn.Module:
    """Set every BatchNorm's running statistics to those of `x_batch` (one train-mode forward, no gradient).

    An untrained model timed or compared with default statistics (mean 0, variance 1) gives
    nearly flat maps; estimated statistics give maps with real contrast, as a trained model has.
    """
    norms = [m for m in model.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    momenta = [m.momentum for m in norms]
    for m in norms:
        m.reset_running_stats()
        m.momentum = None  # cumulative average over the batch
    was_training = model.training
    model.train()
    with torch.no_grad():
        model(x_batch)
    model.train(was_training)
    for m, momentum in zip(norms, momenta):
        m.momentum = momentum
    return model


@dataclass
class TimedModel:
    """The network timed, with its input geometry, decoder and provenance."""

    model: torch.nn.Module
    spec: ModelSpec
    view: ViewSettings
    post: PostSettings
    weights: str
    train_datasets: tuple[DatasetRef, ...] = ()
    weights_origin: str = ""  # the checkpoint's (trained_here | released); empty: derived from `weights`
    weights_source: str = ""
    training: dict = field(default_factory=dict)  # the checkpoint's train_dtype and train_precision (Provenance)


def _check_settings(settings: BenchSettings) -> None:
    if settings.format not in FORMATS:
        raise GraspReproError(f"unknown --format {settings.format!r}; expected one of {', '.join(FORMATS)}")
    if settings.repeats < 1 or settings.warmup < 0:
        raise GraspReproError(f"--repeats must be >= 1 and --warmup >= 0, got {settings.repeats} and {settings.warmup}")
    if (settings.checkpoint is None) == (settings.spec is None):
        raise GraspReproError("give a checkpoint or an (untrained) model spec, not both and not neither")
    if settings.checkpoint is not None and (settings.size or settings.crop_size):
        raise GraspReproError("a checkpoint fixes the input size and the dataset record the crop: drop --size/--crop-size")


def _timed_model(settings: BenchSettings, record, image_shape: tuple[int, int]) -> TimedModel:
    """A checkpoint's trained model at the dataset's crop, or a freshly initialised one (seeded)."""
    if settings.checkpoint is not None:
        model, trained = load_model(settings.checkpoint)
        crop = record.crop_size if record is not None else trained.view.crop_size
        view = ViewSettings(crop, trained.view.input_size, trained.view.crop_metres)
        return TimedModel(model, trained.spec, view, trained.post, trained.weights,
                          trained.provenance.datasets_of("train"), trained.provenance.weights_origin,
                          trained.provenance.weights_source, trained.provenance.training_fields())
    size = settings.size or 224
    crop = settings.crop_size or (record.crop_size if record is not None else
                                  (min(image_shape) if settings.format == "jacquard" else size))
    torch.manual_seed(settings.seed)
    return TimedModel(settings.spec.build().eval(), settings.spec, ViewSettings(crop, size), PostSettings.for_input(size, "public"),
                      UNTRAINED)


def _calibration_batch(timed: TimedModel, pairs: Sequence[ImagePair], count: int = 8) -> torch.Tensor:
    """Network inputs of the first `count` images, for :func:`calibrate_batchnorm`."""
    inputs = []
    for rgb_path, depth_path in pairs[:count]:
        rgb, depth = load_image_pair(rgb_path if timed.spec.channels != "depth" else None, depth_path)
        inputs.append(prepare_input(timed.spec, timed.view, rgb, depth)[0])
    return torch.from_numpy(np.stack(inputs))


def _flatten(prefix: str, stats: dict) -> dict:
    return {f"{prefix}_{key}": value for key, value in stats.items() if key != "n"}


def _image_pairs(settings: BenchSettings, record, scratch: Path) -> tuple[list[ImagePair], dict, DatasetRef]:
    count = max(1, settings.repeats)
    if record is None:
        pairs = write_synthetic_pairs(scratch, count, settings.format, settings.seed)
        source = {"source": "synthetic", "format": settings.format, "count": len(pairs),
                  "note": "synthetic RGB + depth files written by the bench into a temporary folder"}
        ref = DatasetRef("images", "bench-synthetic-images", settings.format, "synthetic", len(pairs))
    else:
        pairs = dataset_pairs(record, count)
        source = {"source": record.source, "dataset": record.name, "format": record.format, "dir": str(record.root),
                  "count": len(pairs), "jacquard_depth": record.jacquard_depth}
        ref = record.ref("images")
    _, depth = load_image_pair(None, pairs[0][1])
    source["shape"] = list(depth.shape)
    source["in_page_cache"] = "probably: files are read during warm-up before the timed repeats"
    return pairs, source, ref


def bench(settings: BenchSettings) -> dict:
    """Time one model: forward, pipeline, reference-style pipeline, optimised path, stages, operators."""
    from grasprepro.data.record import load_record

    _check_settings(settings)
    device = resolve_device(settings.device)
    if settings.threads is not None:
        torch.set_num_threads(settings.threads)
    record = load_record(settings.dataset) if settings.dataset is not None else None
    with tempfile.TemporaryDirectory(prefix="grasprepro-bench-") as scratch:
        pairs, source, images_ref = _image_pairs(settings, record, Path(scratch))
        timed = _timed_model(settings, record, tuple(source["shape"]))
        if settings.checkpoint is None:
            calibrate_batchnorm(timed.model, _calibration_batch(timed, pairs)).eval()
        with CpuShare() as share:
            result = _bench_rows(settings, device, timed, pairs, source)
    fast_note = f"fast path {result['fast_settings']['dtype']}" if "fast_settings" in result else \
        f"fast path skipped: {result['fast_skipped']}"
    provenance = Provenance.here(timed.train_datasets + (images_ref,), weights=timed.weights, device=str(device),
                                 dtype=settings.dtype, precision=f"main rows {settings.dtype} (asked for); {fast_note}"
                                 + (f"; the run's decision: {load_decision(settings.decision).describe()}"
                                    if settings.decision else ""),
                                 weights_origin=timed.weights_origin, weights_source=timed.weights_source,
                                 **timed.training)
    result["provenance"] = provenance.as_dict()
    result["dataset"] = record.name if record is not None else None
    result["other_processes_cpu_percent"] = share.other_percent
    result["steal_cpu_percent"] = share.steal_percent
    result["invalid_reasons"] = timing_problems(result)
    result["valid"] = not result["invalid_reasons"]
    return result


def _bench_rows(settings: BenchSettings, device: torch.device, timed: TimedModel, pairs: list[ImagePair], source: dict) -> dict:
    warmup, repeats = settings.warmup, settings.repeats
    model, spec, view = timed.model, timed.spec, timed.view
    base = GraspPredictor(model, spec, view, timed.post, device, settings.dtype)
    rgb, depth = load_image_pair(pairs[0][0] if spec.channels != "depth" else None, pairs[0][1])
    x_batch = base.prepare(rgb, depth)[0][None]
    gflop = count_gflop(base.model, base.to_tensor(x_batch))
    result: dict = {
        "model": settings.label or spec.name,
        "architecture": spec.name,
        "description": spec.label,
        "spec": spec.as_dict(),
        "parameters": spec.parameters(),
        "checkpoint": settings.checkpoint,
        "load_average_before": os.getloadavg()[0],
        **environment(device),
        "channels_last": False,
        "input_size": view.input_size,
        "input_shape": list(x_batch.shape),
        "crop_size": view.crop_size,
        "crop_center": "image centre",
        "post": timed.post.as_dict(),
        "batch": 1,
        "warmup": warmup,
        "repeats": repeats,
        "images": source,
        "gflop": gflop,
    }
    support = bf16_support(device.type) if settings.decision is None else load_decision(settings.decision).support()
    result["bf16_support"] = support.as_dict()
    fast = None
    if not settings.fast:
        result["fast_skipped"] = "not asked for (--no-fast)"
    elif not support.native and not settings.fast_emulated:
        result["fast_skipped"] = f"bf16 is not native here ({support.reason}); --fast-emulated times it anyway"
    else:
        fast = GraspPredictor(model, spec, view, timed.post, device, dtype="bfloat16", channels_last=True, fuse=True)
    timers = {"forward": forward_timer(base, x_batch), "pipeline": pipeline_timer(base, pairs),
              "stages": stages_timer(base, pairs)}
    if settings.reference:
        timers["reference_pipeline"] = reference_timer(model.to(device).eval(), spec, view, device, pairs)
    if fast is not None:
        timers["fast_forward"] = forward_timer(fast, x_batch)
        timers["fast_pipeline"] = pipeline_timer(fast, pairs)
    measured = run_interleaved(timers, warmup, repeats)
    stage_results = measured.pop("stages")[1]
    stats = {name: summarize(ms) for name, (ms, _) in measured.items()}
    grasps = {name: results for name, (_, results) in measured.items()}
    result["stats"] = stats
    for name, row in stats.items():
        result |= _flatten(f"{name}_ms", _ms_keys(row))
    result |= _derived_figures(stats, grasps, gflop)
    if fast is not None:
        result["fast_settings"] = fast.describe()
    stages = {name: summarize(values) for name, values in stage_samples(stage_results).items()}
    result["stages_ms_median"] = {name: row["median_ms"] for name, row in stages.items()}
    result["stats"]["stages"] = stages
    # each timed row against the ceiling of its own dtype and memory format (never an emulated bf16 one unasked)
    ceiling = measure_ceiling(device, settings.dtype, False, settings.ceiling_size)
    fast_ceiling = measure_ceiling(device, "bfloat16", True, settings.ceiling_size) if fast is not None else None
    result["ceilings"] = {"forward": ceiling.as_dict(), **({"fast_forward": fast_ceiling.as_dict()} if fast_ceiling else {})}
    result["matmul_ceiling_gflops"] = {c.dtype: c.matmul_gflops for c in (ceiling, fast_ceiling) if c is not None}
    result["forward_ceiling_gflops"] = ceiling.gflops
    result["forward_fraction_of_ceiling"] = result["forward_gflops"] / ceiling.gflops
    if fast_ceiling is not None:
        result["fast_forward_ceiling_gflops"] = fast_ceiling.gflops
        result["fast_forward_fraction_of_ceiling"] = result["fast_forward_gflops"] / fast_ceiling.gflops
    if settings.profile:
        result["operators"] = profile_operators(base, x_batch)
        if fast is not None:
            result["fast_operators"] = profile_operators(fast, x_batch)
    result["load_average_after"] = os.getloadavg()[0]
    result["targets"] = check_targets(result, settings.targets)
    return result


def _derived_figures(stats: dict[str, dict], grasps: dict[str, list], gflop: float) -> dict:
    """Overheads, achieved GFLOP/s, speed-ups and top-grasp agreements from the timed rows."""
    forward, pipeline = stats["forward"]["median_ms"], stats["pipeline"]["median_ms"]
    out = {
        "overhead_ms_median": pipeline - forward,
        "overhead_percent_of_forward": 100.0 * (pipeline - forward) / forward,
        "forward_gflops": gflop / (forward / 1000.0),
        "grasps_found_fraction": sum(bool(g) for g in grasps["pipeline"]) / len(grasps["pipeline"]),
    }
    if "reference_pipeline" in stats:
        out["speedup_vs_reference"] = stats["reference_pipeline"]["median_ms"] / pipeline
        out["reference_top_grasp_agreement"] = top_grasp_agreement(grasps["pipeline"], grasps["reference_pipeline"])
        out["reference_top_grasp_images_with_grasps"] = images_with_grasps(grasps["pipeline"], grasps["reference_pipeline"])
    if "fast_pipeline" in stats:
        fast_forward, fast_pipeline = stats["fast_forward"]["median_ms"], stats["fast_pipeline"]["median_ms"]
        out["fast_overhead_percent_of_forward"] = 100.0 * (fast_pipeline - fast_forward) / fast_forward
        out["fast_forward_gflops"] = gflop / (fast_forward / 1000.0)
        out["fast_top_grasp_agreement"] = top_grasp_agreement(grasps["fast_pipeline"], grasps["pipeline"])
        out["fast_top_grasp_images_with_grasps"] = images_with_grasps(grasps["fast_pipeline"], grasps["pipeline"])
        out["fast_speedup_vs_pipeline"] = pipeline / fast_pipeline
        if "reference_pipeline" in stats:
            out["fast_speedup_vs_reference"] = stats["reference_pipeline"]["median_ms"] / fast_pipeline
    return out


def _ms_keys(stats: dict) -> dict:
    return {"median": stats["median_ms"], "p10": stats["p10_ms"], "p90": stats["p90_ms"], "p99": stats["p99_ms"],
            "min": stats["min_ms"]}


#: A part's median may exceed its whole's by this factor before it counts as a contradiction (noise).
PART_TOLERANCE = 1.10
#: The stages must add up to the pipeline's median within this factor either way.
STAGE_SUM_TOLERANCE = 1.5


def timing_problems(result: dict) -> list[str]:
    """Where a bench result contradicts itself (an empty list: it does not).

    A forward pass is part of its pipeline, so its median cannot exceed the pipeline's (beyond
    :data:`PART_TOLERANCE`, for noise); each stage is part of the pipeline too; the stages,
    timed in the same round-robin, must add up to the pipeline within :data:`STAGE_SUM_TOLERANCE`;
    and a forward pass's GFLOP/s cannot exceed its ceiling (``ceilings``: the highest of a large matrix
    product, a large convolution in its dtype and memory format and, where known, the CPU's theoretical peak).
    """
    problems = []
    for forward, pipeline in (("forward", "pipeline"), ("fast_forward", "fast_pipeline")):
        f, p = result.get(f"{forward}_ms_median"), result.get(f"{pipeline}_ms_median")
        if f is not None and p is not None and f > p * PART_TOLERANCE:
            problems.append(f"{forward} median {f:.1f} ms exceeds the {pipeline} median {p:.1f} ms it is part of")
    pipeline = result["pipeline_ms_median"]
    stages = result.get("stages_ms_median", {})
    for name, ms in stages.items():
        if ms > pipeline * PART_TOLERANCE:
            problems.append(f"stage {name} median {ms:.1f} ms exceeds the pipeline median {pipeline:.1f} ms")
    total = sum(stages.values())
    if stages and not pipeline / STAGE_SUM_TOLERANCE <= total <= pipeline * STAGE_SUM_TOLERANCE:
        problems.append(f"the stages add up to {total:.1f} ms against a pipeline median of {pipeline:.1f} ms")
    for row, ceiling in result.get("ceilings", {}).items():
        problem = beyond_ceiling(row, result[f"{row}_gflops"], ceiling) if f"{row}_gflops" in result else None
        problems += [problem] if problem else []
    return problems


def check_targets(result: dict, targets: TimingTargets | None) -> dict:
    """The config's speed goals, checked on this run's figures (``met`` None where a row was skipped).

    Each entry: the target's value and whether it was met. The claim-time goal names its claim and
    is skipped (``met`` None, with the reason) on images of another format than the claim's dataset.
    """
    if targets is None:
        return {}
    best_pipeline = min(result["pipeline_ms_median"], result.get("fast_pipeline_ms_median", math.inf))
    checks = {
        "overhead_percent_at_most": (targets.max_overhead_percent, result["overhead_percent_of_forward"] <= targets.max_overhead_percent),
        "fast_overhead_percent_at_most": (targets.max_overhead_percent,
                                          result["fast_overhead_percent_of_forward"] <= targets.max_overhead_percent
                                          if "fast_overhead_percent_of_forward" in result else None),
        "best_pipeline_speedup_vs_reference_at_least": (
            targets.min_speedup_vs_reference,
            best_pipeline * targets.min_speedup_vs_reference <= result["reference_pipeline_ms_median"]
            if "reference_pipeline_ms_median" in result else None),
        "fast_top_grasp_agreement_at_least": (targets.min_fast_agreement,
                                              result["fast_top_grasp_agreement"] >= targets.min_fast_agreement
                                              if "fast_top_grasp_agreement" in result else None),
    }
    out = {name: {"target": value, "met": met} for name, (value, met) in checks.items()}
    images_format = (result.get("images") or {}).get("format")
    goal = {"target": targets.pipeline_claim_ms, "claim": targets.pipeline_claim,
            "kind": "speed goal of the harness, not an audit verdict"}
    if targets.pipeline_claim_format is not None and images_format != targets.pipeline_claim_format:
        goal.update(met=None, skipped=f"images of a {images_format}-format dataset; the claim is about "
                                      f"{targets.pipeline_claim_format} images")
    else:
        goal["met"] = (result["fast_pipeline_ms_median"] < targets.pipeline_claim_ms
                       if "fast_pipeline_ms_median" in result else None)
    out["fast_pipeline_ms_below_claim"] = goal
    return out


def write_json(result: dict, path: str | os.PathLike) -> None:
    """Write a bench result as JSON, atomically."""
    write_text_atomic(path, json.dumps(result, indent=2, sort_keys=False) + "\n")
