"""Training one model on one fold: the GR-ConvNet recipe, seeded, resumable.

Adam (lr from config), smooth-L1 on each of the four maps summed, ``epochs`` ×
``batches_per_epoch`` batches of ``batch_size`` training crops with the rotation and
zoom augmentation; the width target is encoded as the config's ``width_target`` says.
The learning rate is constant (``lr_schedule: constant``, the public recipe) or follows
torch's one-cycle schedule over all steps (``onecycle``: warm-up over the first 10% of steps
from lr/25 to lr, then cosine annealing to lr/25e4; Adam's betas are left alone).
The images come as sequences (a :class:`~grasprepro.data.sample_store.SampleStore` loads each when used,
within a byte budget; a list works too); the validation examples are prepared from them one at a time
and kept within the same budget (:func:`validation_example_store`), the rest made again when used.
``bf16`` is resolved before training (``auto`` by :func:`grasprepro.models.precision.choose_bf16`).
After each epoch the validation part is scored with the rectangle metric of the config's
``evaluation`` block on un-augmented crops, through the same predictor and decoder as every
later evaluation (the public code augments its validation set at random; we do not).
``metrics.csv`` gets one row per epoch; ``last.pt``
(with optimizer and RNG state, for resuming; see :func:`train` for where
an unfinished run keeps them) and ``best.pt`` (the epoch with the
best validation accuracy, earliest on ties — the paper's selection) are state dicts.

Batches are made through ``torch.utils.data`` (:mod:`grasprepro.train.batches`): in the main process, or in
``workers`` worker processes that make the next batches while the steps run; the validation examples are read the
same way.

Determinism: the epoch's order and each sample's augmentation are drawn in the main process from a generator seeded
by (seed, epoch) before its batches are made (:func:`grasprepro.train.batches.epoch_plan`), and torch's RNG state is
saved in ``last.pt``, so the same config and seed on CPU give identical metrics and weights whether or not the run
was interrupted, and whatever the number of workers.
"""

from __future__ import annotations

import math
import os
import shutil
import sys
from dataclasses import asdict, dataclass
from itertools import islice
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import pandas as pd
import torch

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.sample_store import ByteBudget, CachedSequence, prepared
from grasprepro.data.transforms import Example
from grasprepro.evaluate.evaluation import grasp_loss, protocol_preparer, score_batches
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import WIDTH_TARGETS
from grasprepro.layout import BEST_FILE, LAST_FILE, METRICS_COLUMNS, METRICS_FILE, RUN_FILES
from grasprepro.machine import jobclock
from grasprepro.models.checkpoints import CheckpointHeader, load_checkpoint, save_checkpoint
from grasprepro.train.batches import (
    Requests,
    TrainingData,
    batch_loader,
    epoch_plan,
    make_batch,
    opencv_on_one_thread,
    reading,
)
from grasprepro.train.recipe import RECIPE_KEYS

PROGRESS = "progress"
#: Values of the recipe's ``lr_schedule``.
LR_SCHEDULES = ("constant", "onecycle")


@dataclass(frozen=True)
class TrainSettings:
    """The training recipe."""

    epochs: int = 50
    batches_per_epoch: int = 1000
    batch_size: int = 8
    lr: float = 1e-3
    lr_schedule: str = "constant"
    augment: bool = True
    bf16: bool = False
    channels_last: bool = False
    width_target: str = "scale150"
    seed: int = 0
    threads: int = 1
    workers: int = 0  # processes making the batches (0: the main process); the results do not depend on it

    def __post_init__(self) -> None:
        if self.width_target not in WIDTH_TARGETS:
            raise GraspReproError(f"width_target must be one of {WIDTH_TARGETS}, got {self.width_target!r}")
        if self.lr_schedule not in LR_SCHEDULES:
            raise GraspReproError(f"lr_schedule must be one of {LR_SCHEDULES}, got {self.lr_schedule!r}")
        if not isinstance(self.bf16, bool):
            raise GraspReproError(f"bf16 must be resolved to true or false before training (got {self.bf16!r}; "
                                  "grasprepro.models.precision.choose_bf16 resolves 'auto')")

    @classmethod
    def from_recipe(cls, recipe: dict, seed: int, threads: int, where: str = "--recipe", workers: int = 0) -> "TrainSettings":
        """Settings from the recipe keys of the config's training block (each must be given; bf16 resolved)."""
        unknown = sorted(set(recipe) - set(RECIPE_KEYS))
        missing = [k for k in RECIPE_KEYS if k not in recipe]
        if unknown or missing:
            raise GraspReproError(f"{where}: expected keys {list(RECIPE_KEYS)} (unknown {unknown}, missing {missing})")
        return cls(int(recipe["epochs"]), int(recipe["batches_per_epoch"]), int(recipe["batch_size"]), float(recipe["lr"]),
                   str(recipe["lr_schedule"]), bool(recipe["augment"]), recipe["bf16"], bool(recipe["channels_last"]),
                   str(recipe["width_target"]), seed, threads, workers)

    @property
    def total_steps(self) -> int:
        return self.epochs * self.batches_per_epoch

    @property
    def memory_format(self) -> torch.memory_format:
        return torch.channels_last if self.channels_last else torch.contiguous_format


def make_scheduler(optimizer: torch.optim.Optimizer, settings: TrainSettings) -> torch.optim.lr_scheduler.LRScheduler | None:
    """The recipe's learning-rate schedule, stepped once per batch (None: constant)."""
    if settings.lr_schedule == "constant":
        return None
    return torch.optim.lr_scheduler.OneCycleLR(optimizer, max_lr=settings.lr, total_steps=settings.total_steps,
                                               pct_start=0.1, cycle_momentum=False)


def pick_device() -> str:
    """CUDA when present, else CPU."""
    return "cuda" if torch.cuda.is_available() else "cpu"


def validation_example_store(samples: Sequence[GraspSample], trained: CheckpointHeader, protocol: str = "exact",
                             budget: ByteBudget | None = None) -> CachedSequence[Example]:
    """Un-augmented crops of `samples` at the training view, prepared under the evaluation `protocol`
    (:func:`grasprepro.evaluate.evaluation.protocol_preparer`) with targets encoded as in training, in their order, the
    first ones kept at once within `budget` (None: all kept), the rest prepared again at every use (:func:`shared`)."""
    prepare = protocol_preparer(protocol)
    store = prepared(samples, lambda s: prepare(s, trained.view, trained.spec.channels, width_encoding=trained.width_target),
                     budget)
    shared(store)
    return store


def shared(store: Sequence) -> None:
    """Fill a store within its budget, in order (:meth:`CachedSequence.fill`), and freeze it, before the loader's
    workers start: they share what it keeps and keep nothing more (:mod:`grasprepro.data.sample_store`); a list is
    left as it is."""
    if isinstance(store, CachedSequence):
        store.fill()
        store.freeze()


def _makers(workers: int) -> str:
    """Who makes the batches, in words."""
    return "the main process" if workers == 0 else f"{workers} worker process{'es' if workers > 1 else ''}"


def validate(model: torch.nn.Module, trained: CheckpointHeader, batches: Iterable[Sequence[Example]], metric: MetricSettings,
             settings: TrainSettings, device: str) -> tuple[pd.DataFrame, float]:
    """Per-image validation results and the mean validation loss over the examples in `batches` (the loader's
    validation batches of the epoch), through the evaluation predictor."""
    predictor = GraspPredictor(model, trained.spec, trained.view, trained.post, device=device,
                               dtype="bfloat16" if settings.bf16 else "float32", copy=False)
    per_image, loss = score_batches(predictor, batches, metric, with_loss=True)
    return per_image, float(loss)


def train_step(model: torch.nn.Module, optimizer: torch.optim.Optimizer, x: torch.Tensor, y: torch.Tensor,
               settings: TrainSettings, device: str, scheduler: torch.optim.lr_scheduler.LRScheduler | None = None) -> float:
    """One optimisation step on a batch (bf16 autocast and channels-last as the settings say); returns the loss. The
    copies to the device do not block (the loader pins the batches on CUDA; on the CPU they are no copies)."""
    x = x.to(device, non_blocking=True).contiguous(memory_format=settings.memory_format)
    y = y.to(device, non_blocking=True)
    with torch.autocast(device, dtype=torch.bfloat16, enabled=settings.bf16):
        loss = grasp_loss(model(x), y)
    optimizer.zero_grad()
    loss.backward()
    optimizer.step()
    if scheduler is not None:
        scheduler.step()
    return float(loss.item())


def _write_metrics(rows: list[dict], path: Path) -> None:
    with atomic_path(path) as tmp:
        pd.DataFrame(rows, columns=list(METRICS_COLUMNS)).to_csv(tmp, index=False, float_format="%.8g")


def _resume_source(out: Path) -> Path | None:
    """Where to resume from: an interrupted run's ``progress/``, else a finished run's own files, else nowhere."""
    for folder in (out / PROGRESS, out):
        if (folder / LAST_FILE).exists():
            return folder
    return None


def _resume(out: Path, model: torch.nn.Module, optimizer: torch.optim.Optimizer, trained: CheckpointHeader,
            settings: TrainSettings, scheduler: torch.optim.lr_scheduler.LRScheduler | None) -> tuple[int, list[dict], float]:
    """Restore model, optimizer, schedule, RNG and metrics; returns (next epoch, metric rows so far, best accuracy)."""
    source = _resume_source(out)
    if source is None:
        return 1, [], -math.inf
    last = source / LAST_FILE
    data = load_checkpoint(last, map_location="cpu")
    header = trained.as_dict()
    for key in ("spec", "view", "post", "width_target"):
        if data[key] != header[key]:
            raise GraspReproError(f"{last}: checkpoint has another {key} ({data[key]}, not {header[key]}); remove it to start over")
    if data.get("settings") != _resumable_settings(settings):
        raise GraspReproError(f"{last}: checkpoint was trained with other settings {data.get('settings')}; remove it to start over")
    model.load_state_dict(data["model"])
    optimizer.load_state_dict(data["optimizer"])
    if scheduler is not None:
        scheduler.load_state_dict(data["scheduler"])
    torch.set_rng_state(data["torch_rng"])
    if torch.cuda.is_available() and data.get("cuda_rng") is not None:
        torch.cuda.set_rng_state_all(data["cuda_rng"])
    rows = pd.read_csv(source / METRICS_FILE).to_dict("records") if (source / METRICS_FILE).exists() else []
    rows = [r for r in rows if r["epoch"] <= int(data["epoch"])]
    best = max((r["val_accuracy"] for r in rows), default=-math.inf)
    if source == out:  # extending a finished run: carry its files into progress/
        (out / PROGRESS).mkdir(exist_ok=True)
        for name in RUN_FILES:
            if (out / name).exists():
                shutil.copy2(out / name, out / PROGRESS / name)
    return int(data["epoch"]) + 1, rows, best


def _resumable_settings(settings: TrainSettings) -> dict:
    """The settings a resumed run must share with the checkpoint: all but the threads and the workers, and the number
    of epochs unless the schedule spans them (a finished constant-rate run can be extended; a one-cycle run cannot)."""
    values = asdict(settings)
    if settings.lr_schedule == "constant":
        values.pop("epochs")
    values.pop("threads")
    values.pop("workers")
    return values


def _publish(out: Path) -> None:
    """Move the finished run's files from ``progress/`` to the run folder, then drop ``progress/``."""
    for name in RUN_FILES:
        os.replace(out / PROGRESS / name, out / name)
    shutil.rmtree(out / PROGRESS)


def train(trained: CheckpointHeader, train_samples: Sequence[GraspSample], val_samples: Sequence[GraspSample],
          settings: TrainSettings, out: str | Path, metric: MetricSettings = MetricSettings(), progress: bool | None = None,
          budget: ByteBudget | None = None) -> pd.DataFrame:
    """Train the model `trained` describes (spec, view, decoder, width target, provenance), writing
    ``metrics.csv``, ``last.pt`` and ``best.pt`` to `out`; `metric` picks the best epoch.

    The validation examples are kept within `budget` (None: all of them), taken before any training image
    is drawn, so that a budget shared with a :class:`~grasprepro.data.sample_store.SampleStore` of `train_samples`
    goes to them first (each is used at every epoch), then the training images, in order, before the first epoch (so
    that ``settings.workers`` worker processes share them); the results do not depend on the budget.

    While it runs, each epoch's state goes to ``out/progress/`` (which a workflow
    manager does not know about, so it survives a crash and the job's restart); a
    restarted run resumes from there, and a finished run asked for more epochs resumes
    from its own ``last.pt``. The files appear in `out` only when training is done.
    OpenCV runs on one thread meanwhile (:func:`grasprepro.train.batches.opencv_on_one_thread`).
    """
    with opencv_on_one_thread():
        return _train(trained, train_samples, val_samples, settings, out, metric, progress, budget)


def _train(trained: CheckpointHeader, train_samples: Sequence[GraspSample], val_samples: Sequence[GraspSample],
           settings: TrainSettings, out: str | Path, metric: MetricSettings, progress: bool | None,
           budget: ByteBudget | None) -> pd.DataFrame:
    """:func:`train`'s work."""
    if len(train_samples) == 0 or len(val_samples) == 0:
        raise GraspReproError("training needs at least one training and one validation image")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if trained.width_target != settings.width_target:
        raise GraspReproError(f"width target {trained.width_target!r} of the model record differs from the recipe's {settings.width_target!r}")
    torch.set_num_threads(settings.threads)
    torch.manual_seed(settings.seed)
    device = trained.provenance.device  # where the checkpoint's record says it trains (grasprepro train --device)
    model = trained.spec.build().to(device).to(memory_format=settings.memory_format)
    optimizer = torch.optim.Adam(model.parameters(), lr=settings.lr)
    scheduler = make_scheduler(optimizer, settings)
    start, rows, best = _resume(out, model, optimizer, trained, settings, scheduler)
    work = out / PROGRESS
    work.mkdir(exist_ok=True)
    val_examples = validation_example_store(val_samples, trained, metric.protocol, budget)
    show = sys.stderr.isatty() if progress is None else progress
    epochs = range(start, settings.epochs + 1)
    if epochs:
        shared(train_samples)
    requests = Requests(len(train_samples), len(val_examples), epochs, settings.batches_per_epoch, settings.batch_size,
                        settings.augment, settings.seed)
    loader = batch_loader(TrainingData(train_samples, trained, val_examples), requests, settings.workers if epochs else 0,
                          device)
    reads = 0
    with reading(loader) as made:  # the workers start here
        jobclock.mark(jobclock.SET_UP)
        for epoch in epochs:
            model.train()
            losses = []
            batches = range(settings.batches_per_epoch)
            if show:
                from tqdm import tqdm

                batches = tqdm(batches, desc=f"epoch {epoch}/{settings.epochs}", leave=False)
            for _ in batches:
                batch = next(made)
                reads += batch.reads
                losses.append(train_step(model, optimizer, batch.x, batch.y, settings, device, scheduler))
            validation = islice(made, requests.validation_batches)
            per_image, val_loss = validate(model, trained, validation, metric, settings, device)
            if next(validation, None) is not None:
                raise GraspReproError(f"epoch {epoch}: the validation left some of its batches unread")
            accuracy = float(per_image["correct"].mean())
            rows.append({
                "epoch": epoch, "train_loss": float(np.mean(losses)), "val_loss": val_loss,
                "val_accuracy": accuracy, "val_correct": int(per_image["correct"].sum()), "val_n": len(per_image),
            })
            if accuracy > best:
                best = accuracy
                save_checkpoint(work / BEST_FILE, trained, model, epoch=epoch)
            save_checkpoint(work / LAST_FILE, trained, model, epoch=epoch, optimizer=optimizer.state_dict(),
                            scheduler=scheduler.state_dict() if scheduler is not None else None,
                            torch_rng=torch.get_rng_state(), settings=_resumable_settings(settings),
                            cuda_rng=torch.cuda.get_rng_state_all() if device == "cuda" else None)
            _write_metrics(rows, work / METRICS_FILE)
            print(f"epoch {epoch}/{settings.epochs}: train_loss {rows[-1]['train_loss']:.4f} val_loss {rows[-1]['val_loss']:.4f} "
                  f"val_acc {accuracy:.3f} ({rows[-1]['val_correct']}/{len(per_image)})", flush=True)
    jobclock.mark("epochs", settings.epochs + 1 - start, "epoch")
    if epochs:
        print(f"batches: made by {_makers(settings.workers)}; {reads} training images read from disk for them "
              f"({len(epochs)} epochs)", flush=True)
    if all((work / name).exists() for name in RUN_FILES):
        _publish(out)
    return pd.DataFrame(rows, columns=list(METRICS_COLUMNS))


def training_throughput(trained: CheckpointHeader, samples: list[GraspSample], settings: Sequence[TrainSettings],
                        steps: int = 20, warmup: int = 3) -> list[dict]:
    """Samples per second of the training loop under each of `settings`, timed round-robin (a benchmark, never a test
    assertion): step 1 of every setting, then step 2 of every setting, ..., so that load drift hits all alike.

    Per setting: ``step_samples_per_s``, the optimisation steps alone on batches made beforehand (median step);
    ``batch_s_per_step``, the time to make one batch on one core (crop, augment, targets, as
    in :func:`train`); ``samples_per_s``, a loop that makes each batch between two steps (their sum: the loop of
    :func:`train` without workers; :func:`loop_throughput` measures the loop itself).
    """
    import time

    device = pick_device()
    torch.set_num_threads(settings[0].threads)
    plans = epoch_plan(len(samples), warmup + steps, settings[0].batch_size, settings[0].augment, settings[0].seed, 1)
    with opencv_on_one_thread():  # as in train()
        batches = [make_batch(samples, plan, trained) for plan in plans]
    runs = []
    for one in settings:
        torch.manual_seed(one.seed)
        model = trained.spec.build().to(device).to(memory_format=one.memory_format).train()
        runs.append((one, model, torch.optim.Adam(model.parameters(), lr=one.lr), []))
    for i, (x, y) in enumerate(batches):
        for one, model, optimizer, times in runs:
            began = time.perf_counter()
            train_step(model, optimizer, x, y, one, device)
            if i >= warmup:
                times.append(time.perf_counter() - began)
    batch_seconds = []
    with opencv_on_one_thread():
        for plan in plans[warmup:]:
            began = time.perf_counter()
            make_batch(samples, plan, trained)
            batch_seconds.append(time.perf_counter() - began)
    batch_s = float(np.median(batch_seconds))
    out = []
    for one, _, _, times in runs:
        step_s = float(np.median(times))
        out.append({"steps": steps, "batch_size": one.batch_size, "bf16": one.bf16, "channels_last": one.channels_last,
                    "threads": one.threads, "device": device, "step_s_median": step_s,
                    "step_s_p10": float(np.percentile(times, 10)), "step_s_p90": float(np.percentile(times, 90)),
                    "batch_s_per_step": batch_s, "step_samples_per_s": one.batch_size / step_s,
                    "samples_per_s": one.batch_size / (step_s + batch_s)})
    return out


def loop_throughput(trained: CheckpointHeader, samples: Sequence[GraspSample], settings: TrainSettings, steps: int = 20,
                    warmup: int = 3) -> dict:
    """The whole training loop as :func:`train` runs it against its optimisation steps alone, in samples per second
    (a benchmark, never a test assertion), timed back to back on one model: first `warmup` + `steps` steps on batches
    made beforehand (``steps_alone_samples_per_s``), then `warmup` + `steps` iterations of the loop, each batch read
    through the loader, made by ``settings.workers`` processes (0: the main process), then its step
    (``samples_per_s``); in both only the last `steps` are timed (the workers start within the loop's warm-up).

    The loader starts the timed steps with up to ``workers`` x PREFETCH batches made ahead, which flatters a loop whose
    workers are slower than its steps by at most that many batches over `steps` (give many steps)."""
    import time

    device = pick_device()
    torch.set_num_threads(settings.threads)
    torch.manual_seed(settings.seed)
    model = trained.spec.build().to(device).to(memory_format=settings.memory_format).train()
    optimizer = torch.optim.Adam(model.parameters(), lr=settings.lr)
    requests = Requests(len(samples), 0, range(1, 2), warmup + steps, settings.batch_size, settings.augment, settings.seed)
    with opencv_on_one_thread():
        made = [make_batch(samples, plan, trained) for plan in requests]
    seconds = {}
    for i, (x, y) in enumerate(made):
        if i == warmup:
            began = time.perf_counter()
        train_step(model, optimizer, x, y, settings, device)
    seconds["steps"] = time.perf_counter() - began
    loader = batch_loader(TrainingData(samples, trained), requests, settings.workers, device)
    with opencv_on_one_thread(), reading(loader) as batches:
        for i in range(warmup + steps):
            if i == warmup:
                began = time.perf_counter()
            batch = next(batches)
            train_step(model, optimizer, batch.x, batch.y, settings, device)
        seconds["loop"] = time.perf_counter() - began
    loop, alone = (steps * settings.batch_size / seconds[k] for k in ("loop", "steps"))
    return {"workers": settings.workers, "steps": steps, "warmup": warmup, "batch_size": settings.batch_size,
            "bf16": settings.bf16, "channels_last": settings.channels_last, "threads": settings.threads, "device": device,
            "loop_seconds": seconds["loop"], "steps_alone_seconds": seconds["steps"], "samples_per_s": loop,
            "steps_alone_samples_per_s": alone, "fraction_of_steps_alone": loop / alone}
