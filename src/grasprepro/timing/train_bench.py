"""Training throughput (samples/s and GFLOP/s) per precision and memory format (``grasprepro time-training``).

One run on this machine, printed (and written as JSON): the figures that choose a preset's
``training.bf16`` / ``training.channels_last``, each row's GFLOP/s set beside the ceiling of its dtype and
memory format at the same thread count (:class:`grasprepro.timing.timers.Ceiling`: the highest of a large
matrix product, a large convolution and, where known, the CPU's theoretical peak); a row above its ceiling
makes the result ``valid: false`` with the reason. bf16 rows run only where :func:`grasprepro.models.precision.bf16_support`
finds bf16 native (elsewhere they are listed as skipped, with the reason) unless
``--include-emulated`` asks for them. ``--workers 0,1`` adds, for each timed setting and each number of worker
processes, the whole training loop as ``grasprepro train`` runs it (batches through the loader, then the steps:
:func:`grasprepro.train.training.loop_throughput`), set beside the optimisation steps alone, with the goal
:data:`LOOP_GOAL`. A benchmark, never a test assertion.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, replace

import torch

from grasprepro.atomic import write_text_atomic
from grasprepro.data.record import load_record
from grasprepro.data.transforms import ViewSettings
from grasprepro.models.checkpoints import CheckpointHeader
from grasprepro.models.flops import TRAINING_FACTOR
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.precision import bf16_support, choose_bf16
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance, cpu_capability, cpu_name
from grasprepro.timing.timers import beyond_ceiling, count_gflop, measure_ceiling
from grasprepro.train.training import TrainSettings, loop_throughput, pick_device, training_throughput

#: The whole loop's goal with workers: this share of the optimisation steps' rate alone (the batches made beside them).
LOOP_GOAL = 0.9
#: (label, bf16, channels_last) of each row.
SETTINGS = (("float32", False, False), ("float32, channels-last", False, True), ("bf16", True, False),
            ("bf16, channels-last", True, True))


@dataclass(frozen=True)
class TrainingBench:
    """What to time: the dataset record whose images to train on, the network, its input, the batch, the steps, the
    threads, the numbers of loader workers of the whole loop, whether to time emulated bf16, and the JSON to write."""

    record: str
    spec: ModelSpec
    input_size: int
    batch_size: int = 8
    steps: int = 20
    warmup: int = 3
    images: int = 40
    threads: int = 2
    workers: tuple[int, ...] = ()
    include_emulated: bool = False
    out: str | None = None


def time_training(bench: TrainingBench) -> int:
    """Time the rows (printed as they come) and write the JSON when asked; 0."""
    record = load_record(bench.record)
    index = record.open()
    samples = [index.load(i) for i in index.ids[: bench.images]]
    spec = bench.spec
    trained = CheckpointHeader(spec, ViewSettings(record.crop_size, bench.input_size),
                               PostSettings.for_input(bench.input_size, "scaled"), "scale150", Provenance())
    device = pick_device()
    torch.set_num_threads(bench.threads)
    support = bf16_support(device)
    auto = choose_bf16("auto", device, support=support)
    forward_gflop = count_gflop(spec.build().eval(), torch.zeros(1, 1 if spec.channels == "depth" else 4, bench.input_size, bench.input_size))
    train_gflop = TRAINING_FACTOR * forward_gflop  # forward + backward (about twice the forward) per sample
    print(f"{spec.label}, width x{spec.width_mult:g}, input {bench.input_size}, batch {bench.batch_size}, {bench.threads} "
          f"threads, {cpu_name()} (capability {cpu_capability()}); bf16: {support.reason}; auto chooses {auto.dtype}. "
          f"Training {train_gflop:.2f} GFLOP/sample (3x forward)", flush=True)
    rows, timed = [], []
    for label, bf16, channels_last in SETTINGS:
        if bf16 and not support.native and not bench.include_emulated:
            rows.append({"setting": label, "skipped": f"bf16 not native here: {support.reason}"})
            continue
        timed.append((label, TrainSettings(batch_size=bench.batch_size, bf16=bf16, channels_last=channels_last,
                                           threads=bench.threads)))
    figures = training_throughput(trained, samples, [one for _, one in timed], bench.steps, bench.warmup)
    ceilings, problems = {}, []
    for (label, one), row in zip(timed, figures):
        row = {"setting": label, "auto_choice": one.bf16 == auto.bf16, **row}
        dtype = "bfloat16" if one.bf16 else "float32"
        if (dtype, one.channels_last) not in ceilings:
            ceilings[dtype, one.channels_last] = measure_ceiling(torch.device(device), dtype, one.channels_last)
        ceiling = ceilings[dtype, one.channels_last]
        row["step_gflops"] = row["step_samples_per_s"] * train_gflop
        row["ceiling"] = ceiling.as_dict()
        row["step_fraction_of_ceiling"] = row["step_gflops"] / ceiling.gflops
        problem = beyond_ceiling(f"{label}: optimisation steps", row["step_gflops"], row["ceiling"])
        problems += [problem] if problem else []
        rows.append(row)
    rows.sort(key=lambda r: [label for label, *_ in SETTINGS].index(r["setting"]))
    for ceiling in ceilings.values():
        print(ceiling.describe(), flush=True)
    for row in rows:
        if "skipped" in row:
            print(f"{row['setting']:24s} skipped: bf16 is not native on this CPU (--include-emulated times it)")
            continue
        print(f"{row['setting']:24s} {row['samples_per_s']:7.1f} samples/s (training loop)   "
              f"{row['step_samples_per_s']:7.1f} samples/s (optimisation steps only, median step "
              f"{row['step_s_median']:.2f} s [p10 {row['step_s_p10']:.2f}, p90 {row['step_s_p90']:.2f}]) = "
              f"{row['step_gflops']:6.1f} GFLOP/s ({100 * row['step_fraction_of_ceiling']:.0f}% of its ceiling)",
              flush=True)
    base = rows[0]["samples_per_s"]
    others = [r for r in rows[1:] if "samples_per_s" in r]
    if others:
        print("relative to float32 (steps timed round-robin): " +
              ", ".join(f"{r['setting']} {r['samples_per_s'] / base:.2f}x" for r in others))
    loops = []
    for workers in bench.workers:
        for label, one in timed:
            loop = {"setting": label, **loop_throughput(trained, samples, replace(one, workers=workers), bench.steps,
                                                        bench.warmup)}
            loop["goal"] = LOOP_GOAL
            loop["goal_met"] = loop["fraction_of_steps_alone"] >= LOOP_GOAL
            loops.append(loop)
            print(f"{label:24s} {loop['samples_per_s']:7.1f} samples/s, the whole loop with {workers} loader worker"
                  f"{'' if workers == 1 else 's'} = {loop['fraction_of_steps_alone']:.2f} x the optimisation steps alone "
                  f"({loop['steps_alone_samples_per_s']:.1f} samples/s, timed just before); goal >= {LOOP_GOAL:g}: "
                  f"{'met' if loop['goal_met'] else 'not met'}", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end", flush=True)
    if problems:
        print("INVALID: " + "; ".join(problems), flush=True)
    if bench.out:
        write_text_atomic(bench.out, json.dumps({
            "model_spec": spec.as_dict(), "dataset": record.name, "dataset_source": record.source,
            "input_size": bench.input_size, "batch_size": bench.batch_size, "threads": bench.threads,
            "cpu": cpu_name(), "cpu_capability": cpu_capability(), "bf16_support": support.as_dict(),
            "auto_precision": auto.describe(), "forward_gflop_per_sample": forward_gflop,
            "train_gflop_per_sample": train_gflop, "load_average_after": os.getloadavg()[0], "rows": rows, "loops": loops,
            "valid": not problems, "invalid_reasons": problems,
        }, indent=2) + "\n")
    return 0
