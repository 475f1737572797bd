"""A timing job (the workflow's ``time_inference`` rule, ``grasprepro time-inference``): a model's forward pass, its full
pipeline and the reference-style pipeline timed (:func:`grasprepro.timing.bench.bench`), written as one JSON file with
the targets checked and a provenance block, and summarised in a few lines.

The workflow times a trained checkpoint on its dataset's own images (a checkpoint and a dataset record). By hand, a
model spec times an untrained network (on a record's images, or on image files the bench writes itself).
"""

from __future__ import annotations

import os

from grasprepro import GraspReproError
from grasprepro.models.spec import ModelSpec
from grasprepro.timing.bench import BenchSettings, TimingTargets, bench, write_json


def positive_int(option: str, text: str, minimum: int = 1) -> int:
    """An integer option at least `minimum`; anything else is an error naming the option."""
    try:
        value = int(text)
    except ValueError:
        raise GraspReproError(f"{option} must be an integer, got {text!r}") from None
    if value < minimum:
        raise GraspReproError(f"{option} must be >= {minimum}, got {value}")
    return value


def bench_settings(checkpoint: str | None, spec: ModelSpec | None, record: str | None = None, device: str = "cpu",
                   dtype: str = "float32", size: str | None = None, crop_size: str | None = None, repeats: str = "20",
                   warmup: str = "3", format: str = "cornell", seed: str = "0", threads: str | None = None,
                   profile: bool = True, fast: bool = True, fast_emulated: bool = False, reference: bool = True,
                   ceiling_size: str = "2048", label: str | None = None, targets: dict | None = None,
                   claims: str | None = None, precision: str | None = None) -> BenchSettings:
    """BenchSettings from the command's options (the numbers as the command line gives them: each is checked, and an
    error names its option)."""
    if checkpoint is not None and spec is not None:
        raise GraspReproError("--checkpoint fixes the architecture: drop --model-spec")
    if checkpoint is None and spec is None:
        raise GraspReproError("give --checkpoint PATH, or --model-spec JSON for an untrained network")
    checked = None if targets is None else TimingTargets.from_config(targets, claims)
    return BenchSettings(
        spec=spec,
        checkpoint=checkpoint,
        dataset=record,
        device=device,
        dtype=dtype,
        size=None if size is None else positive_int("--size", size, 8),
        crop_size=None if crop_size is None else positive_int("--crop-size", crop_size, 8),
        repeats=positive_int("--repeats", repeats),
        warmup=positive_int("--warmup", warmup, 0),
        format=format,
        seed=int(seed),
        threads=None if threads is None else positive_int("--threads", threads),
        profile=profile,
        fast=fast,
        fast_emulated=fast_emulated,
        reference=reference,
        ceiling_size=positive_int("--ceiling-size", ceiling_size, 16),
        label=label,
        targets=checked,
        decision=precision,
    )


def summary_lines(result: dict) -> list[str]:
    """A short human-readable summary of a bench result."""
    images = result["images"]
    where = images.get("dataset") or images["source"]
    lines = [] if result["valid"] else [
        "INVALID timing, not used by the tables or the audit: " + "; ".join(result["invalid_reasons"])
        + f" (load average {result['load_average_before']:.1f} before, {result['load_average_after']:.1f} after)"]
    where_run = result["provenance"]
    lines += [f"{result['description']} ({where_run['weights'][:19]}) on {where_run['device_name']} ({where_run['device']}, "
             f"{result['threads']} threads, torch {where_run['torch_version']}), crop {result['crop_size']} -> input "
             f"{result['input_size']}x{result['input_size']}, {result['repeats']} repeats, images: {where} "
             f"({images['source']}, {images['shape'][1]}x{images['shape'][0]})",
             f"  GFLOP/forward {result['gflop']:.2f}; forward {_spread(result, 'forward')} "
             f"({result['forward_gflops']:.0f} GFLOP/s, {100 * result['forward_fraction_of_ceiling']:.0f}% of its "
             f"{result['forward_ceiling_gflops']:.0f} GFLOP/s ceiling); pipeline {_spread(result, 'pipeline')} "
             f"(overhead {result['overhead_percent_of_forward']:.1f}% of forward); median [p10-p90]"]
    if "reference_pipeline_ms_median" in result:
        lines.append(f"  re-implemented public evaluation loop {_spread(result, 'reference_pipeline')} "
                     f"(ours {result['speedup_vs_reference']:.2f}x faster)")
    if "fast_pipeline_ms_median" in result:
        lines.append(f"  fast path (bf16, channels_last, fused): forward {_spread(result, 'fast_forward')} "
                     f"({result['fast_forward_gflops']:.0f} GFLOP/s, {100 * result['fast_forward_fraction_of_ceiling']:.0f}% "
                     f"of its {result['fast_forward_ceiling_gflops']:.0f} GFLOP/s ceiling), pipeline "
                     f"{_spread(result, 'fast_pipeline')}, "
                     f"top-grasp agreement with fp32 {100 * result['fast_top_grasp_agreement']:.0f}% "
                     f"({result['fast_top_grasp_images_with_grasps']} of {result['repeats']} images with a grasp)")
    if "fast_skipped" in result:
        lines.append(f"  fast path skipped: {result['fast_skipped']}")
    lines.append("  stages (ms): " + ", ".join(f"{k} {v:.2f}" for k, v in result["stages_ms_median"].items()))
    if result.get("other_processes_cpu_percent") is not None:
        steal = result.get("steal_cpu_percent") or 0.0
        contended = result["other_processes_cpu_percent"] > 10 or steal > 10
        lines.append(f"  other processes used {result['other_processes_cpu_percent']:.0f}% of the CPU during the run, "
                     f"hypervisor steal {steal:.0f}%" + (" (timings taken under contention)" if contended else ""))
    lines.append("  targets: " + (", ".join(f"{k} {v['target']:g}: {v['met']}" for k, v in result["targets"].items())
                                  or "none given (--targets-json)"))
    return lines


def _spread(result: dict, row: str) -> str:
    """A row's median with its p10-p90 spread, in ms."""
    return (f"{result[f'{row}_ms_median']:.1f} ms [{result[f'{row}_ms_p10']:.1f}-{result[f'{row}_ms_p90']:.1f}]")


def time_inference(settings: BenchSettings, out: str | os.PathLike) -> list[str]:
    """Run the bench, write its JSON to `out`; the summary's lines."""
    result = bench(settings)
    write_json(result, out)
    return [*summary_lines(result), f"wrote {out}"]
