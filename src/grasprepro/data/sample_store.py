"""Images loaded when they are used, kept in memory only within a byte budget.

Training, evaluation and the centre baseline read a dataset's images through a :class:`SampleStore`, a
``Sequence[GraspSample]`` over a list of image ids: item ``i`` is ``index.load(ids[i])``, in the ids'
order, whatever is cached. A full Jacquard image as loaded (1024x1024 float32 depth and uint8 RGB) is
about 7 MB, so Jacquard's ~48,000 training images would need ~350 GB held at once; the store holds no
more than its :class:`ByteBudget` allows.

Caching policy: an item is kept when it is first loaded if the budget has room for it, and then kept
for good; once the budget is spent, further items are loaded again at every access and dropped after
use. When the whole set fits, every image is loaded once, as a list of them would be. When it does not,
keeping the first items that fit serves both access patterns the harness has, a fresh random
permutation of the training images each epoch and the same sequential pass over the validation images
each epoch, at a hit rate of about budget / set size, where a least-recently-used cache would evict
every item of a sequential pass before its next use.

One budget can be shared by several stores (:class:`CachedSequence` of prepared validation examples
and the training images); whoever fills first takes what it needs. ``grasprepro train --cache-mb``
sets it; the train rule passes :func:`cache_mb` of the job's ``mem_mb``.

Worker processes (``grasprepro train --workers``) share one store, read-only: the training fills its stores in the
main process (:meth:`CachedSequence.fill`) and freezes them (:meth:`CachedSequence.freeze`: nothing more is kept)
before the workers start, forked (:mod:`grasprepro.train.batches`). Each worker sees the kept items in the memory
it shares with the main process, which nothing writes to, and loads every other item through; so the budget is
spent once, whatever the number of workers, and the hit rate is that of one store.
"""

from __future__ import annotations

import dataclasses
import operator
from typing import Callable, Generic, Iterable, Sequence, TypeVar, overload

import numpy as np

from grasprepro import GraspReproError
from grasprepro.data.formats.sample import GraspSample

T = TypeVar("T")
#: The share of a training job's memory (``mem_mb``) that its caches may hold; the rest is for the process,
#: torch (and CUDA's host side), the model and optimizer, the batch in flight and items loaded through.
CACHE_SHARE = 0.5


def cache_mb(mem_mb: int) -> int:
    """The cache budget in MB of a job granted `mem_mb` (:data:`CACHE_SHARE` of it)."""
    if int(mem_mb) < 0:
        raise GraspReproError(f"mem_mb must be at least 0, got {mem_mb!r}")
    return int(int(mem_mb) * CACHE_SHARE)


def nbytes(item: object) -> int:
    """Bytes of the numpy arrays `item` holds: itself, or its dataclass fields and the dict and list values
    among them (one level deep; the small Python objects around them are not counted)."""
    if isinstance(item, np.ndarray):
        return int(item.nbytes)
    if dataclasses.is_dataclass(item) and not isinstance(item, type):
        return sum(_shallow_nbytes(getattr(item, f.name)) for f in dataclasses.fields(item))
    return _shallow_nbytes(item)


def _shallow_nbytes(value: object) -> int:
    if isinstance(value, np.ndarray):
        return int(value.nbytes)
    if isinstance(value, dict):
        value = list(value.values())
    if isinstance(value, (list, tuple)):
        return sum(int(v.nbytes) for v in value if isinstance(v, np.ndarray))
    return 0


class ByteBudget:
    """A number of bytes that caches draw from; never over-drawn."""

    def __init__(self, limit: int | None) -> None:
        """`limit` in bytes; None: no limit (everything is kept, as a list would)."""
        if limit is not None and limit < 0:
            raise GraspReproError(f"a cache budget must be at least 0 bytes, got {limit}")
        self.limit = limit
        self.used = 0

    @classmethod
    def from_mb(cls, mb: float | None) -> "ByteBudget":
        """A budget of `mb` megabytes (10^6 bytes); None: no limit."""
        return cls(None if mb is None else int(float(mb) * 1e6))

    def take(self, n: int) -> bool:
        """Reserve `n` bytes if they fit; whether they did."""
        if self.limit is not None and self.used + n > self.limit:
            return False
        self.used += n
        return True

    def __repr__(self) -> str:
        return f"ByteBudget(limit={self.limit}, used={self.used})"


class CachedSequence(Sequence[T], Generic[T]):
    """Items ``0..n-1`` made by ``load(i)`` on access; kept while `budget` has room (see the module docstring)."""

    def __init__(self, n: int, load: Callable[[int], T], budget: ByteBudget | None = None,
                 size_of: Callable[[T], int] = nbytes) -> None:
        self._n = int(n)
        self._load = load
        self._size_of = size_of
        self.budget = budget if budget is not None else ByteBudget(None)
        self._kept: dict[int, T] = {}
        self.kept_bytes = 0
        self.frozen = False  # once frozen (freeze), no item is kept any more
        self.loads = 0  # how many times an item was made (a kept item once; one loaded through at every access)

    def __len__(self) -> int:
        return self._n

    @overload
    def __getitem__(self, i: int) -> T: ...

    @overload
    def __getitem__(self, i: slice) -> list[T]: ...

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._item(k) for k in range(*i.indices(self._n))]
        k = operator.index(i)
        if k < 0:
            k += self._n
        if not 0 <= k < self._n:
            raise IndexError(f"index {i} out of range for {self._n} items")
        return self._item(k)

    def __iter__(self):
        return (self._item(k) for k in range(self._n))

    def _item(self, k: int) -> T:
        if k in self._kept:
            return self._kept[k]
        item = self._load(k)
        self.loads += 1
        if self.frozen:
            return item
        size = self._size_of(item)
        if self.budget.take(size):
            self._kept[k] = item
            self.kept_bytes += size
        return item

    @property
    def kept(self) -> int:
        """How many items are held."""
        return len(self._kept)

    def freeze(self) -> None:
        """Keep no more items: those kept stay, every other one is loaded at every access (read-only from now on,
        so that forked worker processes share what is kept)."""
        self.frozen = True

    def fill(self) -> int:
        """Make and keep items in order until the budget has no room for the next one; how many are kept."""
        for k in range(self._n):
            if k not in self._kept:
                self._item(k)
                if k not in self._kept:
                    break
        return self.kept


def check_ids(index, ids: Iterable[str]) -> list[str]:
    """`ids` as a list, if every one is an image of `index` (else an error naming the dataset folder)."""
    ids = list(ids)
    known = set(index.ids)
    missing = [i for i in ids if i not in known]
    if missing:
        raise GraspReproError(f"{index.root}: split names images that are not in the dataset, e.g. {missing[0]!r}")
    return ids


class SampleStore(CachedSequence[GraspSample]):
    """The images `ids` of a dataset index, in that order, loaded on access (``index.load``) within `budget`."""

    def __init__(self, index, ids: Sequence[str], budget: ByteBudget | None = None) -> None:
        self.ids = check_ids(index, ids)
        self.index = index
        super().__init__(len(self.ids), lambda k: index.load(self.ids[k]), budget)


def prepared(samples: Sequence[GraspSample], prepare: Callable[[GraspSample], T],
             budget: ByteBudget | None = None) -> CachedSequence[T]:
    """``prepare(samples[i])`` for each sample, in order, made on access and kept within `budget`."""
    return CachedSequence(len(samples), lambda k: prepare(samples[k]), budget)


def chunks(samples: Sequence[T], size: int) -> Iterable[list[T]]:
    """`samples` in consecutive lists of `size` (the last may be shorter): ``samples[0:size]``, ``samples[size:2*size]``, ..."""
    if size < 1:
        raise GraspReproError(f"chunk size must be at least 1, got {size}")
    for start in range(0, len(samples), size):
        yield list(samples[start : start + size])
