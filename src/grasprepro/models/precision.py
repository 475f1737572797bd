"""Which compute precision to use: bf16 only where the device runs it natively.

On a CPU, PyTorch runs bf16 convolutions natively only with AMX or AVX512-BF16; elsewhere
(an AVX2-only CPU, or an AMX CPU limited with ``ATEN_CPU_CAPABILITY=avx2`` and
``ONEDNN_MAX_CPU_ISA=AVX2``) it emulates them, about 20x slower than float32. The config's
``training.bf16`` (and the timing bench's fast path) therefore takes ``auto``: bf16 when
:func:`bf16_support` finds it native — the CPU flags torch reports *and*, where they
claim bf16, a short measured probe (a convolution in float32 against the same under bf16
autocast) agree — else float32.
An explicit ``true`` is kept on any CPU, with a warning that states the measured slowdown.
A workflow run's trainings do not use this per-job probe: their ``auto`` is decided once per run, from timed
training steps (:mod:`grasprepro.train.precision_decision`); the benches use it when run by hand.

The choice is recorded as provenance (``precision``, ``cpu_capability``) and in the bench output.
"""

from __future__ import annotations

import functools
import sys
import time
from dataclasses import asdict, dataclass

import torch

from grasprepro import GraspReproError
from grasprepro.models.bf16 import parse_bf16_setting

#: bf16 counts as native only when the probe's bf16 convolution is faster than float32's.
NATIVE_MAX_RATIO = 1.0


@dataclass(frozen=True)
class Bf16Support:
    """Whether a device runs bf16 natively, and the evidence: CPU flags, capability, probe."""

    device: str
    capability: str  # torch.backends.cpu.get_cpu_capability() (CPU) or the GPU's name
    flags: str  # the bf16 instruction sets torch reports ("amx", "avx512_bf16", "none"; "cuda" on a GPU)
    probe_ratio: float | None  # bf16 time / float32 time of the probe convolution (None: not probed)
    native: bool
    reason: str

    def as_dict(self) -> dict:
        return asdict(self)


def cpu_bf16_flags() -> str:
    """The bf16 instruction sets torch reports for this CPU: ``amx``, ``avx512_bf16`` or ``none``."""
    if torch.cpu._is_amx_tile_supported():
        return "amx"
    if torch.cpu._is_avx512_bf16_supported():
        return "avx512_bf16"
    return "none"


def probe_ratio(device: str = "cpu", repeats: int = 3) -> float:
    """Measured bf16-autocast time over float32 time of one small convolution (best of `repeats` each)."""
    conv = torch.nn.Conv2d(32, 32, 3, padding=1).to(device).eval()
    x = torch.randn(1, 32, 64, 64, device=device)  # small convolutions hide the emulation

    def best(bf16: bool) -> float:
        times = []
        with torch.inference_mode(), torch.autocast(device, dtype=torch.bfloat16, enabled=bf16):
            conv(x)  # warm-up (kernel selection)
            for _ in range(repeats):
                if device == "cuda":
                    torch.cuda.synchronize()
                began = time.perf_counter()
                conv(x)
                if device == "cuda":
                    torch.cuda.synchronize()
                times.append(time.perf_counter() - began)
        return min(times)

    return best(True) / best(False)


@functools.lru_cache(maxsize=None)
def bf16_support(device: str = "cpu") -> Bf16Support:
    """Does `device` (``cpu`` | ``cuda``) run bf16 natively? Flags first, then the measured probe (cached)."""
    device = str(device).split(":")[0]
    if device == "cuda":
        native = bool(torch.cuda.is_available() and torch.cuda.is_bf16_supported())
        name = torch.cuda.get_device_name() if torch.cuda.is_available() else "no CUDA device"
        return Bf16Support("cuda", name, "cuda", None, native,
                           "the GPU supports bf16" if native else "the GPU lacks bf16 support")
    capability = str(torch.backends.cpu.get_cpu_capability())
    flags = cpu_bf16_flags()
    if flags == "none":  # no native bf16 to confirm: no probe needed
        return Bf16Support("cpu", capability, flags, None, False,
                           f"CPU capability {capability} has neither AMX nor AVX512-BF16: bf16 is emulated")
    ratio = probe_ratio("cpu")
    if ratio > NATIVE_MAX_RATIO:
        native, reason = False, (f"CPU reports {flags} but the probe ran bf16 {ratio:.1f}x the float32 time "
                                 f"(capability {capability}; limited by ATEN_CPU_CAPABILITY/ONEDNN_MAX_CPU_ISA?)")
    else:
        native, reason = True, f"CPU has {flags} (capability {capability}); the probe ran bf16 at {ratio:.2f}x the float32 time"
    return Bf16Support("cpu", capability, flags, ratio, native, reason)


@dataclass(frozen=True)
class PrecisionChoice:
    """The precision chosen for one job: what was asked, what is used, and why."""

    requested: str  # "auto" | "true" | "false"
    bf16: bool
    reason: str

    @property
    def dtype(self) -> str:
        return "bfloat16" if self.bf16 else "float32"

    def describe(self) -> str:
        """One line for provenance, e.g. ``auto: float32 (CPU capability AVX2 ...)``."""
        return f"{self.requested}: {self.dtype} ({self.reason})"


def choose_bf16(setting: object, device: str = "cpu", where: str = "training.bf16",
                support: Bf16Support | None = None) -> PrecisionChoice:
    """Resolve a bf16 setting on `device`: ``auto`` follows :func:`bf16_support`; ``true`` is kept (warned when emulated)."""
    requested = parse_bf16_setting(setting, where)
    if requested == "false":
        return PrecisionChoice(requested, False, "float32 asked for")
    support = support or bf16_support(device)
    if requested == "auto":
        return PrecisionChoice(requested, support.native, support.reason)
    if not support.native:
        ratio = support.probe_ratio if support.probe_ratio is not None else probe_ratio(support.device)
        slowdown = f"{ratio:.0f}x the float32 time in a probe convolution"
        print(f"warning: {where}: bf16 asked for on a device without native bf16 ({support.reason}); "
              f"it runs emulated, {slowdown}", file=sys.stderr, flush=True)
    return PrecisionChoice(requested, True, "bf16 asked for; " + support.reason)


#: The compute dtypes by name.
DTYPES = {"float32": torch.float32, "bfloat16": torch.bfloat16}


def resolve_device(device: str | torch.device) -> torch.device:
    """A torch device; asking for CUDA where there is none is a clear error."""
    device = torch.device(device)
    if device.type == "cuda" and not torch.cuda.is_available():
        raise GraspReproError("device 'cuda' requested but torch.cuda.is_available() is False (no GPU or a CPU-only torch)")
    if device.type not in ("cpu", "cuda"):
        raise GraspReproError(f"unsupported device {str(device)!r}; use cpu or cuda")
    return device


def resolve_dtype(dtype: str) -> torch.dtype:
    """``"float32"`` or ``"bfloat16"`` as a torch dtype."""
    if dtype not in DTYPES:
        raise GraspReproError(f"unknown dtype {dtype!r}; choose one of {', '.join(DTYPES)}")
    return DTYPES[dtype]


# ---------------------------------------------------------------------------- the predictor


def precision_record(device: str, probe: bool = False) -> dict:
    """``grasprepro precision``: what ``bf16: auto`` chooses on `device` here, with the evidence (the CPU, the flags,
    the probe; with `probe`, the probe timed where the flags alone decide)."""
    from grasprepro.provenance import cpu_name

    support = bf16_support(device)
    record = {"device": device, "cpu": cpu_name(), "support": support.as_dict(),
              "auto": choose_bf16("auto", device, support=support).describe()}
    if probe and support.probe_ratio is None:
        record["probe_ratio"] = probe_ratio(device)
    return record
