"""One precision per preset run: ``bf16: auto`` decided once, by measurement, and read by every training and timing.

The workflow's ``precision`` rule (``grasprepro decide-precision``) writes ``results/<preset>/precision.json``
(:data:`grasprepro.layout.PRECISION`) before any training; every training (``grasprepro train --precision``) and
timing job (``grasprepro time-inference --precision``) reads it. A resumed run, and trainings on other nodes (SLURM),
therefore train in the run's precision; no job probes on its own.

What decides ``auto``: a training step (forward, loss, backward, Adam step) of each model the preset trains, at its
input size, with the recipe's batch size and memory format and the training's threads, in float32 and under bf16
autocast, timed round-robin after warm-up steps: each round times one step of every model in both precisions, the
order of the two precisions alternating from round to round. A round's ratio is its bf16 time over its float32 time,
each summed over the models weighted by the number of trainings of each the preset runs (the run's own mix).

**The rule:** bf16 when the median of the rounds' ratios is at most :data:`BF16_MAX_STEP_RATIO` (0.9: bf16 saves at
least a tenth of the run's step time); float32, the reference precision, otherwise. The two precisions are paired
within each round, so a slow spell of the machine slows both alike; the median ignores the rounds a neighbouring
process slowed; the margin keeps a CPU where bf16 gains little in float32. Where bf16 cannot be native (a CPU that
reports neither AMX nor AVX512-BF16, a GPU without bf16) the decision is float32, not timed.
``training.bf16: true | false`` are written as forced decisions, not timed.

The file holds the decision, the rule, its figures (per model and precision the median, p10 and p90 seconds of a
step; the rounds' ratios; the other processes' share of the CPU while it ran) and the machine that made it (the CPU
as lscpu and /proc/cpuinfo name it, torch's capability, the bf16 instruction sets, the device, torch's version).
:meth:`PrecisionDecision.describe` is the line each training records as its ``precision`` (and every result made
from its checkpoint as ``train_precision``). The figures are a measurement: no test asserts on a timed value.
"""

from __future__ import annotations

import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from grasprepro import GraspReproError
from grasprepro.layout import PRECISION
from grasprepro.models.bf16 import BF16_SETTINGS as SETTINGS

#: bf16 is chosen when the median over rounds of (bf16 step time / float32 step time) is at most this.
BF16_MAX_STEP_RATIO = 0.9
#: The rule in words, as the decision file states it.
RULE = (f"bf16 when the median over rounds of the bf16 / float32 training-step time (each round: one step of every "
        f"model in both precisions, weighted by its trainings) is at most {BF16_MAX_STEP_RATIO:g}; else float32")
#: Timed rounds and untimed warm-up rounds of ``grasprepro decide-precision`` unless told otherwise.
ROUNDS, WARMUP = 30, 3
PRECISIONS = ("float32", "bfloat16")
KEYS = ("setting", "bf16", "dtype", "reason", "rule", "bf16_native", "native_reason", "machine", "figures")


@dataclass(frozen=True)
class StepModel:
    """One model the preset trains, as the decision times it: its config key, spec, input side and trainings."""

    key: str
    spec: dict  # ModelSpec.as_dict()
    input_size: int
    trainings: int  # how many trainings of it the preset runs (its weight in a round)

    @classmethod
    def list_from(cls, values: Any, where: str = "--models-json") -> list["StepModel"]:
        """The models of a JSON list of ``{key, spec, input_size, trainings}``; anything else is an error naming `where`."""
        keys = set(cls.__dataclass_fields__)
        if not isinstance(values, list) or not values:
            raise GraspReproError(f"{where}: expected a non-empty list of {{{', '.join(sorted(keys))}}}, got {values!r}")
        models = []
        for i, entry in enumerate(values):
            if not isinstance(entry, Mapping) or set(entry) != keys:
                raise GraspReproError(f"{where}[{i}]: expected the keys {sorted(keys)}, got {entry!r}")
            if not isinstance(entry["input_size"], int) or not isinstance(entry["trainings"], int) \
                    or entry["input_size"] < 8 or entry["trainings"] < 1:
                raise GraspReproError(f"{where}[{i}]: input_size (>= 8) and trainings (>= 1) must be integers, got {entry!r}")
            models.append(cls(str(entry["key"]), dict(entry["spec"]), entry["input_size"], entry["trainings"]))
        return models


@dataclass(frozen=True)
class StepSettings:
    """How the decision times a step: the recipe's batch size and memory format, the training's threads and device."""

    batch_size: int
    channels_last: bool
    threads: int
    device: str = "cpu"
    rounds: int = ROUNDS
    warmup: int = WARMUP

    def __post_init__(self) -> None:
        if self.batch_size < 1 or self.threads < 1 or self.rounds < 1 or self.warmup < 0:
            raise GraspReproError(f"precision decision: batch size, threads and rounds must be >= 1 and warm-up >= 0, "
                                  f"got {asdict(self)}")


#: Per model key, per precision (float32 | bfloat16), the seconds of each timed round's step.
StepTimes = dict[str, dict[str, list[float]]]


def round_ratios(times: StepTimes, models: Sequence[StepModel]) -> np.ndarray:
    """Each round's bf16 time over its float32 time, both summed over the models weighted by their trainings."""
    rounds = {len(times[m.key][p]) for m in models for p in PRECISIONS}
    if len(rounds) != 1 or 0 in rounds:
        raise GraspReproError(f"precision decision: every model needs the same number of timed rounds in both precisions, "
                              f"got {sorted(rounds)}")
    total = {p: sum(m.trainings * np.asarray(times[m.key][p], dtype=float) for m in models) for p in PRECISIONS}
    return total["bfloat16"] / total["float32"]


def _spread(values: Sequence[float]) -> dict:
    p10, p50, p90 = np.percentile(np.asarray(values, dtype=float), [10, 50, 90])
    return {"median": float(p50), "p10": float(p10), "p90": float(p90)}


def decide_from_times(times: StepTimes, models: Sequence[StepModel]) -> tuple[bool, dict]:
    """The rule (:data:`BF16_MAX_STEP_RATIO`) applied to measured step times: (bf16?, the figures it rests on)."""
    ratios = round_ratios(times, models)
    figures = {
        "rounds": int(ratios.size),
        "ratio": {**_spread(ratios), "per_round": [float(r) for r in ratios]},
        "max_ratio": BF16_MAX_STEP_RATIO,
        "models": {m.key: {"spec": m.spec, "input_size": m.input_size, "trainings": m.trainings,
                           **{f"{p}_step_s": _spread(times[m.key][p]) for p in PRECISIONS}} for m in models},
    }
    return bool(figures["ratio"]["median"] <= BF16_MAX_STEP_RATIO), figures


@dataclass(frozen=True)
class PrecisionDecision:
    """A preset run's precision: what was asked (``setting``), what every training uses (``bf16``), why, by which rule
    and figures, on which machine; and whether bf16 is native there (``bf16_native``: the timing's fast path)."""

    setting: str  # auto | true | false (training.bf16)
    bf16: bool
    reason: str
    rule: str
    bf16_native: bool
    native_reason: str
    machine: dict
    figures: dict | None  # the measurement (None: not timed)

    @property
    def dtype(self) -> str:
        return "bfloat16" if self.bf16 else "float32"

    def describe(self) -> str:
        """The provenance line, e.g. ``auto: bfloat16 (the run's decision (precision.json): ...)``."""
        return f"{self.setting}: {self.dtype} (the run's decision ({PRECISION.template}): {self.reason})"

    def choice(self, setting: object, device: str, where: str):
        """The :class:`~grasprepro.models.precision.PrecisionChoice` of a job on `device` whose config says `setting`:
        this decision's. A decision made for another setting or device is an error naming `where`."""
        from grasprepro.models.bf16 import parse_bf16_setting
        from grasprepro.models.precision import PrecisionChoice

        asked = parse_bf16_setting(setting, "--recipe-json bf16")
        if asked != self.setting:
            raise GraspReproError(f"{where}: decided for training.bf16 {self.setting}, the recipe says {asked} "
                                  "(decide again: grasprepro decide-precision)")
        if str(device).split(":")[0] != self.machine["device"]:
            raise GraspReproError(f"{where}: decided on device {self.machine['device']}, this job runs on {device}")
        return PrecisionChoice(self.setting, self.bf16, f"the run's decision ({PRECISION.template}): {self.reason}")

    def support(self):
        """Whether bf16 is native, as this decision found it (a :class:`~grasprepro.models.precision.Bf16Support`)."""
        from grasprepro.models.precision import Bf16Support

        ratio = self.figures["ratio"]["median"] if self.figures else None
        return Bf16Support(self.machine["device"], self.machine["capability"], self.machine["bf16_flags"], ratio,
                           self.bf16_native, f"the run's decision ({PRECISION.template}): {self.native_reason}")

    def as_dict(self) -> dict:
        values = asdict(self)
        return {key: (self.dtype if key == "dtype" else values[key]) for key in KEYS}

    @classmethod
    def from_dict(cls, values: Any, where: str = "precision decision") -> "PrecisionDecision":
        """A decision from its JSON object: exactly :data:`KEYS` (an unknown or missing key is an error naming `where`)."""
        if not isinstance(values, Mapping) or set(values) != set(KEYS):
            got = sorted(values) if isinstance(values, Mapping) else type(values).__name__
            raise GraspReproError(f"{where}: a precision decision has the keys {list(KEYS)}, got {got} "
                                  "(written by another version? decide again: grasprepro decide-precision)")
        if values["setting"] not in SETTINGS or not isinstance(values["bf16"], bool) \
                or values["dtype"] != ("bfloat16" if values["bf16"] else "float32"):
            raise GraspReproError(f"{where}: setting must be one of {list(SETTINGS)} and dtype agree with bf16, got "
                                  f"setting {values['setting']!r}, bf16 {values['bf16']!r}, dtype {values['dtype']!r}")
        return cls(**{k: values[k] for k in KEYS if k != "dtype"})


def load_decision(path: str | Path) -> PrecisionDecision:
    """Read a decision file strictly (every error names it)."""
    try:
        values = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise GraspReproError(f"{path}: cannot read the precision decision ({error})") from None
    return PrecisionDecision.from_dict(values, str(path))


def write_decision(decision: PrecisionDecision, path: str | Path) -> None:
    """Write a decision file atomically."""
    from grasprepro.atomic import write_text_atomic

    write_text_atomic(path, json.dumps(decision.as_dict(), indent=2) + "\n")


# ---------------------------------------------------------------------------- the machine, and what it can run


def machine_record(device: str) -> dict:
    """The machine that decides: the device, its name, the CPU (lscpu's and /proc/cpuinfo's model), torch's capability,
    the bf16 instruction sets torch reports (``cuda`` on a GPU) and torch's version."""
    from grasprepro.machine.host import lscpu_fields
    from grasprepro.models.precision import cpu_bf16_flags
    from grasprepro.provenance import cpu_capability, cpu_name, device_name, torch_version

    return {"device": device, "device_name": device_name(device), "cpu": cpu_name(),
            "lscpu_model": lscpu_fields().get("Model name", ""), "capability": cpu_capability(),
            "bf16_flags": "cuda" if device == "cuda" else cpu_bf16_flags(), "torch": torch_version()}


def _where(machine: Mapping) -> str:
    """The machine in a few words: ``AMD EPYC, capability AVX512, avx512_bf16``."""
    name = machine["device_name"] if machine["device"] == "cuda" else (machine["lscpu_model"] or machine["cpu"])
    return f"{name}, capability {machine['capability']}, bf16 instructions {machine['bf16_flags']}"


def _bf16_possible(device: str, machine: Mapping) -> tuple[bool, str]:
    """Whether the device can run bf16 natively by what it reports (no timing): CPU flags, or the GPU's support."""
    if device == "cuda":
        import torch

        native = bool(torch.cuda.is_available() and torch.cuda.is_bf16_supported())
        return native, "the GPU supports bf16" if native else "the GPU lacks bf16 support"
    if machine["bf16_flags"] == "none":
        return False, f"CPU capability {machine['capability']} has neither AMX nor AVX512-BF16: bf16 is emulated"
    return True, f"the CPU reports {machine['bf16_flags']}"


# ---------------------------------------------------------------------------- deciding


def _models_words(models: Sequence[StepModel], step: StepSettings) -> str:
    listed = ", ".join(f"{m.key} x{m.trainings} at {m.input_size}" for m in models)
    return (f"{listed}; batch {step.batch_size}, {'channels-last' if step.channels_last else 'contiguous'}, "
            f"{step.threads} thread(s)")


def decide(setting: object, models: Sequence[StepModel], step: StepSettings,
           measure: Callable[[Sequence[StepModel], StepSettings], tuple[StepTimes, dict]] | None = None,
           machine: dict | None = None) -> PrecisionDecision:
    """The run's decision for ``training.bf16`` = `setting`: forced (``true`` | ``false``) as asked, untimed; ``auto``
    timed by `measure` (default :func:`measure_steps`) where bf16 can be native, then the rule."""
    from grasprepro.models.bf16 import parse_bf16_setting

    asked = parse_bf16_setting(setting, "--bf16")
    machine = machine_record(step.device) if machine is None else machine
    where = _where(machine)
    possible, possible_reason = _bf16_possible(step.device, machine)
    untimed = f"{possible_reason}; not timed (decided on {where})"
    if asked == "false":
        return PrecisionDecision(asked, False, f"float32 asked for (training.bf16: false); decided on {where}", RULE,
                                 possible, untimed, machine, None)
    if asked == "true":
        if not possible:
            print(f"warning: training.bf16: true on a device without native bf16 ({possible_reason}): every training "
                  "runs bf16 emulated, many times slower than float32", file=sys.stderr, flush=True)
        return PrecisionDecision(asked, True, f"bf16 asked for (training.bf16: true); {possible_reason}; decided on {where}",
                                 RULE, possible, untimed, machine, None)
    if not possible:
        return PrecisionDecision(asked, False, f"{possible_reason}; not timed; decided on {where}", RULE, False, untimed,
                                 machine, None)
    times, conditions = (measure or measure_steps)(models, step)
    bf16, figures = decide_from_times(times, models)
    figures = {**figures, "conditions": conditions}
    ratio = figures["ratio"]
    measured = (f"a training step of {_models_words(models, step)} took {ratio['median']:.2f}x its float32 time in bf16 "
                f"(median of {figures['rounds']} rounds, p10 {ratio['p10']:.2f}, p90 {ratio['p90']:.2f}; bf16 at "
                f"<= {BF16_MAX_STEP_RATIO:.2f}x)")
    native = ratio["median"] < 1.0
    return PrecisionDecision(asked, bf16, f"{measured}; decided on {where}", RULE, native,
                             f"{possible_reason}; bf16 {'faster' if native else 'not faster'} than float32 in the "
                             f"decision's training steps ({ratio['median']:.2f}x; decided on {where})", machine, figures)


def measure_steps(models: Sequence[StepModel], step: StepSettings, seed: int = 0) -> tuple[StepTimes, dict]:
    """Seconds of a training step of each model in float32 and in bf16, timed round-robin (see the module docstring),
    on inputs and targets drawn at random (a step's time does not depend on the pixels); and the conditions it ran
    under (the other processes' share of the CPU, the load average)."""
    import os
    import time

    import torch

    from grasprepro.machine.host import CpuShare
    from grasprepro.models.spec import ModelSpec
    from grasprepro.train.training import TrainSettings, train_step

    torch.set_num_threads(step.threads)
    generator = torch.Generator().manual_seed(seed)
    pairs = []
    for m in models:
        spec = ModelSpec.from_dict(m.spec, f"--models-json: {m.key}")
        size = m.input_size
        x = torch.randn(step.batch_size, spec.config().in_channels, size, size, generator=generator)
        y = torch.rand(step.batch_size, 4, size, size, generator=generator)
        pair = []
        for bf16 in (False, True):
            settings = TrainSettings(batch_size=step.batch_size, bf16=bf16, channels_last=step.channels_last,
                                     threads=step.threads, seed=seed)
            torch.manual_seed(seed)
            model = spec.build().to(step.device).to(memory_format=settings.memory_format).train()
            pair.append(("bfloat16" if bf16 else "float32", model, torch.optim.Adam(model.parameters(), lr=1e-3), settings))
        pairs.append((m.key, pair, x, y))
    times: StepTimes = {m.key: {p: [] for p in PRECISIONS} for m in models}
    with CpuShare() as share:
        for r in range(step.warmup + step.rounds):
            for key, pair, x, y in pairs:
                for name, model, optimizer, settings in (pair if r % 2 == 0 else pair[::-1]):
                    began = time.perf_counter()
                    train_step(model, optimizer, x, y, settings, step.device)  # ends with loss.item(): synchronised
                    if r >= step.warmup:
                        times[key][name].append(time.perf_counter() - began)
    conditions = {"step": asdict(step), "other_processes_cpu_percent": share.other_percent,
                  "steal_cpu_percent": share.steal_percent, "load_average_after": os.getloadavg()[0]}
    return times, conditions


def decide_precision(setting: str, models_listed: Sequence[Mapping], batch_size: int, channels_last: bool, device: str,
                     threads: int, rounds: int, warmup: int, out: str | Path) -> list[str]:
    """``grasprepro decide-precision``: the run's decision for `setting` (``auto`` | ``true`` | ``false``) on the
    models listed (``--models-json``: :meth:`StepModel.list_from`), written to `out`; returns the lines to report."""
    from grasprepro.models.precision import resolve_device

    models = StepModel.list_from(models_listed)
    step = StepSettings(batch_size, channels_last, threads, resolve_device(device).type, rounds, warmup)
    decision = decide({"true": True, "false": False}.get(setting, setting), models, step)
    write_decision(decision, out)
    lines = [f"precision: {decision.describe()}"]
    if decision.figures:
        for key, model in decision.figures["models"].items():
            f32, b16 = model["float32_step_s"], model["bfloat16_step_s"]
            lines.append(f"  {key}: float32 step {f32['median']:.4f} s [p10 {f32['p10']:.4f}, p90 {f32['p90']:.4f}], "
                         f"bf16 {b16['median']:.4f} s [p10 {b16['p10']:.4f}, p90 {b16['p90']:.4f}]")
        share = decision.figures["conditions"]["other_processes_cpu_percent"]
        if share is not None:
            lines.append(f"  other processes used {share:.0f}% of the CPU while it was timed")
    lines.append(f"wrote {out}")
    return lines
