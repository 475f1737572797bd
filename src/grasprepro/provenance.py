"""Where every number comes from: a provenance block carried by every result file.

A :class:`Provenance` names, for each dataset used to train and to evaluate, its name,
format, source (``synthetic`` | ``download`` | ``manual``), image count, split and the
sha256 of its split manifest; the weights (``sha256:<hex>`` of the checkpoint, or
``untrained``) and where they come from (``weights_origin``: ``trained_here`` | ``released`` |
``untrained`` | ``none``, with ``weights_source`` naming a released file); the device, its name (CPU
model or GPU name), the CPU's capability as torch reports it, the dtype and how it was chosen
(``precision``); the torch version, the harness's version and git commit. Beside the result's own dtype,
``train_dtype`` and ``train_precision`` say in which dtype, chosen how, the network it used was trained
(a checkpoint's own ``dtype`` and ``precision``, carried into every evaluation, timing and simulation of it;
empty where no network trained here is used: the baseline, the heuristic, released or untrained weights).

Tables, figures and the audit decide "synthetic", "untrained" and "which device" from
these fields only (:attr:`Provenance.synthetic`, :attr:`Provenance.trained`,
:attr:`Provenance.device_class`): anything trained or evaluated on synthetic data is synthetic.
"""

from __future__ import annotations

import functools
import hashlib
import os
import platform
import subprocess
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Mapping

from grasprepro import GraspReproError, __version__

SOURCES = ("synthetic", "download", "manual")
#: Where a result's weights come from: trained by this harness, released by someone else (imported),
#: a freshly initialised network, or no network at all (the centre baseline, the heuristic policy).
WEIGHTS_ORIGINS = ("trained_here", "released", "untrained", "none")
ROLES = ("train", "evaluate", "images")
UNTRAINED = "untrained"


def file_sha256(path: str | os.PathLike) -> str:
    """The sha256 hex digest of a file."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def weights_id(path: str | os.PathLike) -> str:
    """``sha256:<hex>`` of a checkpoint file."""
    return f"sha256:{file_sha256(path)}"


@functools.lru_cache(maxsize=None)
def git_commit() -> str:
    """The harness's git commit (``<hash>``, ``<hash>+dirty`` with uncommitted tracked changes), or ``unknown``."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def cpu_name() -> str:
    """The CPU model name from /proc/cpuinfo (or platform's guess)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def device_name(device: str) -> str:
    """The CPU model, or the GPU's name for a CUDA device."""
    if str(device).startswith("cuda"):
        import torch

        return torch.cuda.get_device_name(torch.device(device))
    return cpu_name()


def cpu_capability() -> str:
    """The CPU's vector capability as torch dispatches to it (``AVX2``, ``AVX512``, ...)."""
    import torch

    return str(torch.backends.cpu.get_cpu_capability())


def torch_version() -> str:
    import torch

    return str(torch.__version__)


def derived_weights_origin(weights: str) -> str:
    """The origin a `weights` field implies when none is recorded: untrained, none (no network) or trained here."""
    return "untrained" if weights == UNTRAINED else "none" if str(weights).startswith("none") else "trained_here"


@dataclass(frozen=True)
class DatasetRef:
    """One dataset as a result used it: role (train | evaluate | images), identity, source, size and split."""

    role: str
    name: str
    format: str
    source: str
    images: int
    split: str | None = None
    split_mode: str | None = None
    manifest_sha256: str | None = None
    rehearsal: bool = False  # a synthetic stand-in of a real dataset, written by `grasprepro rehearsal`

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise GraspReproError(f"provenance: dataset role must be one of {ROLES}, got {self.role!r}")
        if self.source not in SOURCES:
            raise GraspReproError(f"provenance: dataset {self.name!r}: source must be one of {SOURCES}, got {self.source!r}")
        if not isinstance(self.rehearsal, bool) or (self.rehearsal and self.source != "synthetic"):
            raise GraspReproError(f"provenance: dataset {self.name!r}: rehearsal must be true or false, and true only for "
                                  f"a synthetic stand-in (got {self.rehearsal!r}, source {self.source!r})")

    @property
    def synthetic(self) -> bool:
        return self.source == "synthetic"


@dataclass(frozen=True)
class Provenance:
    """The provenance block of one result (see the module docstring)."""

    datasets: tuple[DatasetRef, ...] = ()
    weights: str = UNTRAINED
    device: str = "cpu"
    device_name: str = ""
    dtype: str = "float32"
    torch_version: str = ""
    harness_version: str = __version__
    git_commit: str = "unknown"
    weights_origin: str = ""  # one of WEIGHTS_ORIGINS; empty: derived from `weights`
    weights_source: str = ""  # released weights: "<repository>@<commit>:<path> sha256:<hex>"
    cpu_capability: str = ""  # torch.backends.cpu.get_cpu_capability() where the result was computed
    precision: str = ""  # how `dtype` was chosen, e.g. "auto: float32 (AVX2: bf16 not native)"
    train_dtype: str = ""  # the dtype the network was trained in (its checkpoint's dtype); "" where none trained here
    train_precision: str = ""  # how that was chosen (the checkpoint's precision: the run's decision for bf16 auto)

    def __post_init__(self) -> None:
        if not self.weights_origin:
            object.__setattr__(self, "weights_origin", derived_weights_origin(self.weights))
        if self.weights_origin not in WEIGHTS_ORIGINS:
            raise GraspReproError(f"provenance: weights_origin must be one of {WEIGHTS_ORIGINS}, got {self.weights_origin!r}")

    @classmethod
    def here(cls, datasets=(), weights: str = UNTRAINED, device: str = "cpu", dtype: str = "float32",
             precision: str = "", weights_origin: str = "", weights_source: str = "", train_dtype: str = "",
             train_precision: str = "") -> "Provenance":
        """A block for a result computed now, on this machine (`train_dtype`, `train_precision`: of the network it
        uses, :meth:`training_fields` of that network's checkpoint)."""
        return cls(tuple(datasets), weights, str(device).split(":")[0], device_name(device), dtype, torch_version(),
                   __version__, git_commit(), weights_origin, weights_source, cpu_capability(), precision, train_dtype,
                   train_precision)

    def training_fields(self) -> dict:
        """``train_dtype`` and ``train_precision`` of the network this block's result used, to carry into the block of
        a result computed from it (an evaluation, a timing, a simulation: :meth:`here`'s keyword arguments)."""
        return {"train_dtype": self.train_dtype, "train_precision": self.train_precision}

    # -- what the tables and the audit decide from --

    @property
    def synthetic(self) -> bool:
        """True when any dataset that trained or evaluated this result is synthetic."""
        return any(d.synthetic for d in self.datasets)

    @property
    def rehearsal(self) -> bool:
        """True when any dataset that trained or evaluated this result is a rehearsal's stand-in."""
        return any(d.rehearsal for d in self.datasets)

    @property
    def trained(self) -> bool:
        return self.weights != UNTRAINED

    @property
    def device_class(self) -> str:
        """``gpu`` for CUDA devices, else ``cpu``."""
        return "gpu" if self.device == "cuda" else "cpu"

    def datasets_of(self, role: str) -> tuple[DatasetRef, ...]:
        return tuple(d for d in self.datasets if d.role == role)

    # -- serialisation --

    def as_dict(self) -> dict:
        values = asdict(self)
        values["datasets"] = [asdict(d) for d in self.datasets]
        values["synthetic"] = self.synthetic  # derived, written for readers of the JSON
        return values

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "provenance") -> "Provenance":
        """Rebuild from :meth:`as_dict` output. Every field is required, of the block and of each dataset entry: a
        missing one is an error naming it, never a default (no device read as the CPU, no origin guessed)."""
        if not isinstance(values, Mapping) or "datasets" not in values:
            raise GraspReproError(f"{where}: no provenance block")
        fields = set(cls.__dataclass_fields__)
        missing, unknown = sorted(fields - set(values)), sorted(set(values) - fields - {"synthetic"})
        if missing or unknown:
            problems = ([f"missing provenance key(s) {missing}"] if missing else []) + \
                ([f"unknown provenance key(s) {unknown}"] if unknown else [])
            raise GraspReproError(f"{where}: {'; '.join(problems)} (written by another version?)")
        ref_fields = set(DatasetRef.__dataclass_fields__)
        for i, entry in enumerate(values["datasets"]):
            if not isinstance(entry, Mapping) or set(entry) != ref_fields:
                got = sorted(entry) if isinstance(entry, Mapping) else entry
                raise GraspReproError(f"{where}: datasets[{i}]: expected the keys {sorted(ref_fields)}, got {got}")
        if not values["weights_origin"]:
            raise GraspReproError(f"{where}: weights_origin is empty (one of {', '.join(WEIGHTS_ORIGINS)})")
        datasets = tuple(DatasetRef(**d) for d in values["datasets"])
        rest = {k: v for k, v in values.items() if k not in ("datasets", "synthetic")}
        return cls(datasets=datasets, **rest)

    def flat(self, splits: bool = True) -> dict:
        """The block as CSV columns (:data:`PROV_COLUMNS`); datasets as ``name[source, N images, split]`` lists per
        role (without the split when `splits` is false: the simulation summary lists what trained its policies so)."""
        def listing(role: str) -> str:
            return "; ".join(f"{d.name}[{d.source}, {d.images} images" + (f", split {d.split}" if splits and d.split else "")
                             + "]" for d in self.datasets_of(role))

        return {
            "prov_synthetic": self.synthetic, "prov_rehearsal": self.rehearsal, "prov_train_datasets": listing("train"),
            "prov_eval_datasets": listing("evaluate") or listing("images"), "prov_weights": self.weights,
            "prov_weights_origin": self.weights_origin, "prov_weights_source": self.weights_source,
            "prov_device": self.device, "prov_device_name": self.device_name, "prov_cpu_capability": self.cpu_capability,
            "prov_dtype": self.dtype, "prov_precision": self.precision,
            "prov_train_dtype": self.train_dtype, "prov_train_precision": self.train_precision,
            "prov_torch": self.torch_version, "prov_harness": self.harness_version, "prov_commit": self.git_commit,
        }


#: The ``prov_*`` columns of every table row that carries a provenance, in :meth:`Provenance.flat`'s order.
PROV_COLUMNS = tuple(Provenance().flat())
#: The simulation summary's provenance columns: what trained the policy (its weights, where they come from, the dtype
#: and precision it trained in), and where the trials ran.
POLICY_PROV_COLUMNS = ("prov_synthetic", "prov_rehearsal", "prov_train_datasets", "prov_weights", "prov_weights_origin",
                       "prov_weights_source", "prov_train_dtype", "prov_train_precision")
RUN_PROV_COLUMNS = ("prov_device", "prov_device_name", "prov_torch", "prov_harness", "prov_commit")


@dataclass(frozen=True)
class RunIdentity:
    """Which training run a checkpoint is: dataset, split (its name, mode, number of folds and the nominal share of
    the labelled images a run trains on), fold, seed and the model's config key."""

    dataset: str
    split: str
    split_mode: str
    fold: int
    seed: int
    model: str
    split_folds: int
    split_train_share: float

    @classmethod
    def of_split(cls, dataset: str, split: Any, fold: int, seed: int, model: str) -> "RunIdentity":
        """The run `fold` and `seed` of `model` on `split` (a :class:`grasprepro.data.splits.SplitSettings`)."""
        return cls(dataset, split.name, split.mode, fold, seed, model, split.folds, split.train_share)

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], where: str = "run identity") -> "RunIdentity":
        """Rebuild from :meth:`as_dict` output; every field is required (a checkpoint or summary of an older
        version lacks the split's folds and train share: an error naming the file)."""
        keys = set(cls.__dataclass_fields__)
        given = set(values) if isinstance(values, Mapping) else set()
        if given != keys:
            raise GraspReproError(f"{where}: malformed run identity (missing {sorted(keys - given)}, unknown "
                                  f"{sorted(given - keys)}); results of an older version: run the workflow again")
        return cls(**dict(values))


__all__ = [
    "DatasetRef", "Provenance", "PROV_COLUMNS", "RunIdentity", "UNTRAINED", "SOURCES", "WEIGHTS_ORIGINS", "cpu_capability", "file_sha256", "weights_id", "git_commit",
    "cpu_name", "device_name", "derived_weights_origin",
]
