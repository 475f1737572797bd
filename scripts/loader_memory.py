"""The memory of a training with loader workers beside one without: one Jacquard-format training of the paper-core
rehearsal, run by the workflow once per number of workers, its process tree sampled meanwhile.

usage: python scripts/loader_memory.py OUT_DIR [--workers 0,3] [--images N] [--batches B] [--cores C] [--interval S]

For each number of workers W it writes ``OUT_DIR/loader-memory-w<W>.yaml``: the rehearsal of config/paper-core.yaml
(``grasprepro rehearsal``: the real width and input size, one image a batch on the CPU) with the training's
``loader_workers`` W, ``resources.threads`` W + 1 (so that torch keeps one thread in either case), B batches, and,
with ``--images N``, a Jacquard stand-in of N images in its own folder (``resources/datasets/loader-memory-jacquard-N``;
without it, the rehearsal's own of 4). It runs Snakemake on the first Jacquard training of that preset (the train rule
itself: its cache budget, half the job's mem_mb, holds every image of the stand-in), samples the training's process
tree every S seconds while it runs (:mod:`grasprepro.machine.process_memory`: RSS, PSS and USS summed over the main
process and its workers), and writes ``OUT_DIR/loader-memory.json`` (each run's peaks, its cache line from the
training's log, the machine) and ``OUT_DIR/loader-memory-w<W>_samples.csv``. Run it from the repository root, nothing
else on the cores. PSS is the figure to compare: RSS counts the pages the workers share with the main process (the
kept images, torch) once in each process.
"""

from __future__ import annotations

import argparse
import copy
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import yaml

from grasprepro.atomic import write_text_atomic
from grasprepro.machine.process_memory import FIELDS, find_process, peak, watch
from grasprepro.plan.plan import Plan
from grasprepro.plan.rehearsal import rehearsal_config
from grasprepro.provenance import cpu_capability, cpu_name
from grasprepro.yamlfile import read_yaml

SOURCE = "config/paper-core.yaml"
DATASET = "jacquard"
#: What the training's own process holds as arguments (grasprepro ... train --record ...), not its shell.
TRAINING_WORDS = ("train", "--record")


def memory_preset(config: dict, workers: int, batches: int, images: int | None) -> dict:
    """The paper-core rehearsal with its training's batches made by `workers` loader workers (see the module)."""
    out = copy.deepcopy(rehearsal_config(config, SOURCE).config)
    out["preset"] = f"loader-memory-w{workers}"
    out["training"]["loader_workers"] = workers
    out["training"]["batches_per_epoch"] = batches
    out["training"]["resources"]["threads"] = workers + 1
    if images is not None:
        block = out["datasets"][DATASET]
        block["folder"] = f"loader-memory-{DATASET}-{images}"
        block["synthetic"]["n_images"] = images
    return out


def training_target(preset: dict) -> tuple[str, Path]:
    """The best.pt of the preset's first Jacquard training and that job's log (the plan's train job)."""
    plan = Plan.from_config(preset)
    model = next(m for exp in plan.preset.experiments if exp["dataset"] == DATASET for m in exp["models"])
    job = plan.job("train", plan.preset.first_run(model, DATASET)._asdict())
    return job.outputs["best"], Path(job.log["job"])


def cache_line(log: Path) -> str | None:
    """The training's line about its cache (grasprepro train), if its log has one."""
    if not log.exists():
        return None
    return next((line.strip() for line in log.read_text().splitlines() if line.startswith("cache:")), None)


def measure(preset_file: Path, preset: dict, cores: str, interval: float) -> tuple[list[dict], str | None]:
    """Run the training through Snakemake, sampling its process tree; the samples and its cache line."""
    target, log = training_target(preset)
    argv = [sys.executable, "-m", "snakemake", target, "--cores", cores, "--configfile", str(preset_file),
            "--forcerun", "train"]
    print("$", " ".join(argv), flush=True)
    run = subprocess.Popen(argv)
    samples = watch(lambda: run.poll() is None, lambda: find_process(run.pid, TRAINING_WORDS), interval)
    if run.returncode != 0:
        raise SystemExit(f"snakemake exited {run.returncode}: see {log}")
    return samples, cache_line(log)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--workers", default="0,3", help="numbers of loader workers, comma-separated (default 0,3)")
    parser.add_argument("--images", type=int, default=None, help="images of the Jacquard stand-in (default: the rehearsal's)")
    parser.add_argument("--batches", type=int, default=20, help="batches of the one epoch (default 20)")
    parser.add_argument("--cores", default="2", help="Snakemake's --cores (default 2)")
    parser.add_argument("--interval", type=float, default=0.25, help="seconds between two samples (default 0.25)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    config = read_yaml(SOURCE, "preset")
    runs = []
    for workers in (int(word) for word in args.workers.split(",")):
        preset = memory_preset(config, workers, args.batches, args.images)
        preset_file = args.out / f"{preset['preset']}.yaml"
        write_text_atomic(preset_file, "# written by scripts/loader_memory.py; regenerate, do not edit\n" +
                          yaml.safe_dump(preset, sort_keys=False, default_flow_style=None, width=120))
        samples, cache = measure(preset_file, preset, args.cores, args.interval)
        pd.DataFrame(samples).to_csv(args.out / f"{preset['preset']}_samples.csv", index=False)
        runs.append({"workers": workers, "preset": str(preset_file), "cache": cache, "peak": peak(samples)})
    result = {"written_by": " ".join(["python", "scripts/loader_memory.py", *(argv if argv is not None else sys.argv[1:])]),
              "cpu": cpu_name(), "cpu_capability": cpu_capability(), "source": SOURCE, "dataset": DATASET,
              "images": args.images, "batches": args.batches, "interval_s": args.interval, "runs": runs,
              "note": "peaks over the training's process tree (main process and loader workers), MB of 10^6 bytes; "
                      "PSS divides shared pages among the processes that map them, RSS counts them in each"}
    write_text_atomic(args.out / "loader-memory.json", json.dumps(result, indent=2) + "\n")
    print(f"{'workers':>7s} " + " ".join(f"{'peak ' + key:>14s}" for key in FIELDS) + f" {'processes':>9s}  cache")
    for run in runs:
        print(f"{run['workers']:7d} " + " ".join(f"{run['peak'][key]:14.0f}" for key in FIELDS) +
              f" {run['peak']['processes']:9d}  {run['cache']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
