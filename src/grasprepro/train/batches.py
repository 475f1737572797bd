"""A training's batches: planned in the main process, made through ``torch.utils.data``, the same for any number of
worker processes.

**Plans.** Every random choice of an epoch is drawn before any of its batches is made (:func:`epoch_plan`), from one
generator seeded by (seed, epoch): the epoch's order (permutations of the training images, as many as its batches
need), then, batch by batch and sample by sample, each sample's rotation and zoom
(:func:`grasprepro.data.transforms.random_augmentation`; the crop is centred on the ground truth, not drawn). Each
sample's choices are thus fixed by (seed, epoch, batch, its place in the batch) and travel with its batch's request
(:class:`BatchPlan`): whoever makes the batch, the main process or any worker, carries them out and draws nothing,
so no worker's state reaches a batch. These are the draws, in the order, that the loop made when it built its batches
in the main process, so the results are those of that loop.

**Loading.** :class:`Requests` is the sampler: for each epoch of the run, in order, its training batches and then its
validation batches (:class:`ValidationBatch`). :class:`TrainingData` is the dataset: it makes the batch a request
names, inputs and targets (:class:`TrainBatch`) or the validation examples. :func:`batch_loader` reads them with
`workers` processes (0: in the main process), each preparing up to :data:`PREFETCH` batches ahead. One pass over the
requests (:func:`reading`) serves the whole run, so the same workers serve every epoch (what ``persistent_workers``
gives a loader read once an epoch), and they prepare the next epoch's first batches during the validation. On CUDA
the batches come in pinned memory and are copied without blocking (:func:`grasprepro.train.training.train_step`).
The loader draws its workers' base seed from a generator of its own, never from torch's global one (which the
model's initialisation and dropout use): torch's random state is the same for any number of workers.

**Memory.** The workers are forked after the training's stores are filled and frozen in the main process
(:mod:`grasprepro.data.sample_store`): they share one read-only store, and its budget is spent once. A worker's own
memory is the batch it makes and the images it loads through (:func:`reading` keeps its garbage collector off the
main process's objects).

**Bad input.** An error in a worker stops the training: the loader raises it in the main process with the worker's
message and traceback (a file that cannot be read or decoded names itself); a worker that dies ends the training with
torch's error naming it, and workers that make no batch for :data:`WORKER_TIMEOUT_S` end it with torch's timeout
error. Nothing is skipped, and nothing waits for ever.
"""

from __future__ import annotations

import gc
import math
import multiprocessing
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator, NamedTuple, Sequence

import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, Sampler

from grasprepro import GraspReproError
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.transforms import Example, prepare_example, random_augmentation
from grasprepro.evaluate.evaluation import MAP_NAMES
from grasprepro.models.checkpoints import CheckpointHeader

#: Batches each worker prepares ahead of the one in use (torch's ``prefetch_factor``).
PREFETCH = 2
#: How the workers start: forked, so that they share the main process's stores (kept items are never copied).
START_METHOD = "fork"
#: Seconds the main process waits for its next batch before it takes the workers as hung (alive but making nothing,
#: e.g. a reader stuck on a lock) and stops the training with torch's timeout error; a batch takes well under a second.
WORKER_TIMEOUT_S = 600


@dataclass(frozen=True)
class BatchPlan:
    """One training batch: its epoch and number, and per sample the image's index, rotation (quarter turns) and zoom."""

    epoch: int
    batch: int
    indices: tuple[int, ...]
    rotations: tuple[int, ...]
    zooms: tuple[float, ...]


@dataclass(frozen=True)
class ValidationBatch:
    """The validation examples ``start`` to ``stop`` (exclusive), in the validation pass of `epoch`."""

    epoch: int
    start: int
    stop: int


class TrainBatch(NamedTuple):
    """A training batch as made: inputs (B, C, H, W), targets (B, 4, H, W), and the images it read from disk."""

    x: torch.Tensor
    y: torch.Tensor
    reads: int


def epoch_plan(images: int, batches: int, batch_size: int, augment: bool, seed: int, epoch: int) -> list[BatchPlan]:
    """The `batches` batches of `epoch` over `images` training images: the order, then each sample's rotation and zoom,
    drawn in that order from a generator seeded by (`seed`, `epoch`) (no augmentation: no rotation, zoom 1)."""
    if images < 1:
        raise GraspReproError("training needs at least one training image")
    rng = np.random.default_rng([seed, epoch])
    needed = batches * batch_size
    order = np.concatenate([rng.permutation(images) for _ in range(-(-needed // images))])
    plans = []
    for b in range(batches):
        picks = [int(i) for i in order[b * batch_size : (b + 1) * batch_size]]
        choices = [random_augmentation(rng) if augment else (0, 1.0) for _ in picks]
        plans.append(BatchPlan(epoch, b, tuple(picks), tuple(k for k, _ in choices), tuple(z for _, z in choices)))
    return plans


def validation_batches(examples: int, batch_size: int, epoch: int) -> list[ValidationBatch]:
    """The validation pass of `epoch`: `examples` in order, in batches of `batch_size` (the last may be shorter)."""
    return [ValidationBatch(epoch, start, min(start + batch_size, examples)) for start in range(0, examples, batch_size)]


def make_batch(samples: Sequence[GraspSample], plan: BatchPlan, trained: CheckpointHeader) -> tuple[torch.Tensor, torch.Tensor]:
    """Inputs (B, C, H, W) and targets (B, 4, H, W) of the batch `plan` names: each sample cropped, rotated and
    zoomed as planned, normalised, its targets painted."""
    xs, ys = [], []
    for i, k, zoom in zip(plan.indices, plan.rotations, plan.zooms):
        ex = prepare_example(samples[i], trained.view, trained.spec.channels, k, zoom, trained.width_target)
        xs.append(ex.x)
        ys.append(np.stack([ex.targets[name] for name in MAP_NAMES]))
    return torch.from_numpy(np.stack(xs)), torch.from_numpy(np.stack(ys))


def _reads(store: Sequence) -> int:
    """How often a store has loaded an item so far (a list holds everything: 0)."""
    return int(getattr(store, "loads", 0))


class TrainingData(Dataset):
    """The batches of a training: ``data[plan]`` is a :class:`TrainBatch`, ``data[validation batch]`` its examples."""

    def __init__(self, samples: Sequence[GraspSample], trained: CheckpointHeader, examples: Sequence[Example] = ()) -> None:
        self.samples = samples
        self.trained = trained
        self.examples = examples

    def __getitem__(self, request: BatchPlan | ValidationBatch) -> TrainBatch | list[Example]:
        if isinstance(request, BatchPlan):
            before = _reads(self.samples)
            x, y = make_batch(self.samples, request, self.trained)
            return TrainBatch(x, y, _reads(self.samples) - before)
        if isinstance(request, ValidationBatch):
            return [self.examples[k] for k in range(request.start, request.stop)]
        raise GraspReproError(f"not a batch request: {request!r}")


class Requests(Sampler):
    """Every batch of a run in the order it is used: for each epoch from `first_epoch` to the last, its
    ``batches_per_epoch`` training batches (:func:`epoch_plan`), then its validation batches."""

    def __init__(self, images: int, examples: int, epochs: range, batches: int, batch_size: int, augment: bool,
                 seed: int) -> None:
        super().__init__()
        self.images, self.examples, self.epochs = images, examples, epochs
        self.batches, self.batch_size, self.augment, self.seed = batches, batch_size, augment, seed

    @property
    def validation_batches(self) -> int:
        """Validation batches an epoch."""
        return math.ceil(self.examples / self.batch_size)

    def __iter__(self) -> Iterator[BatchPlan | ValidationBatch]:
        for epoch in self.epochs:
            yield from epoch_plan(self.images, self.batches, self.batch_size, self.augment, self.seed, epoch)
            yield from validation_batches(self.examples, self.batch_size, epoch)

    def __len__(self) -> int:
        return len(self.epochs) * (self.batches + self.validation_batches)


def _as_made(batch):
    """The loader's collate function: a batch comes made (the dataset's item is a whole batch)."""
    return batch


@contextmanager
def opencv_on_one_thread() -> Iterator[None]:
    """OpenCV on one thread while a training prepares its examples and batches, then as it was.

    Three reasons: a warp's result can depend on how many threads split it (``cv2.warpAffine`` to 224 px differs in a
    few pixels by one unit in the last place between 1 and 2 threads), so on one thread the batches are the same in the
    main process and in every worker, on a machine of any number of cores; the workers are forked from this process and
    inherit the setting (a forked process must not change it: OpenCV's thread pool would wait for the parent's threads,
    for ever); and each worker is then one of the job's cores (torch runs on one thread in them)."""
    import cv2

    before = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(before)


def batch_loader(data: TrainingData, requests: Requests, workers: int, device: str,
                 timeout_s: float = WORKER_TIMEOUT_S) -> DataLoader:
    """The loader of `data`'s batches in `requests`' order, made by `workers` forked processes (0: the main process),
    each :data:`PREFETCH` batches ahead, none awaited longer than `timeout_s`; pinned memory on CUDA. Read it within
    :func:`opencv_on_one_thread`."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise GraspReproError(f"--workers must be a count of processes (0 or more), got {workers!r}")
    options = {}
    if workers:
        if START_METHOD not in multiprocessing.get_all_start_methods():
            raise GraspReproError(f"--workers {workers}: the loader's workers share the sample store by forking, which this "
                                  f"platform cannot do (start methods: {', '.join(multiprocessing.get_all_start_methods())}); "
                                  "give --workers 0")
        options = {"multiprocessing_context": START_METHOD, "prefetch_factor": PREFETCH, "timeout": timeout_s}
    return DataLoader(data, batch_size=None, sampler=requests, num_workers=workers, collate_fn=_as_made,
                      pin_memory=device == "cuda", generator=torch.Generator(), **options)


@contextmanager
def reading(loader: DataLoader) -> Iterator[Iterator]:
    """One pass over `loader`'s batches (its workers start here); the workers are stopped when the pass ends, or
    fails, rather than when the iterator is collected.

    Before the workers fork, the garbage collector's objects are frozen (``gc.freeze``) until the pass ends: a
    collection in a worker then leaves the pages of the main process's objects shared instead of writing to every
    one of them (some 50 MB a worker once torch is imported)."""
    forks = loader.num_workers > 0
    if forks:
        gc.freeze()
    try:
        made = iter(loader)
        try:
            yield made
        finally:
            stop = getattr(made, "_shutdown_workers", None)  # torch's multi-process iterator
            if stop is not None:
                stop()
    finally:
        if forks:
            gc.unfreeze()
