"""The host a timing ran on: its hardware and software record, its theoretical peak, and how busy the other
processes kept it.

:func:`cpu_peak` estimates a CPU's theoretical peak GFLOP/s for a dtype: cores used x clock x FLOP per cycle and
core of the widest instruction set the CPU reports (:data:`FLOP_PER_CYCLE`). It is an estimate, labelled so: it
assumes two fused multiply-add units per core (the most an x86 core has), and it takes the highest clock the system
states (cpufreq's maximum, lscpu's "CPU max MHz", else /proc/cpuinfo's "cpu MHz", which in a virtual machine may be
below the boost clock); the timing bench sets it beside what it measures (:mod:`grasprepro.timing.timers`).
"""

from __future__ import annotations

import os
import platform
import subprocess
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
import torch

from grasprepro.provenance import cpu_name


def cpu_flags(wanted: tuple[str, ...] = ("avx2", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile", "avx512_fp16")) -> dict[str, bool]:
    """Which of the `wanted` instruction-set flags /proc/cpuinfo lists."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {}
    flags = next((line.split(":", 1)[1].split() for line in text.splitlines() if line.startswith("flags")), [])
    return {flag: flag in flags for flag in wanted}


def lscpu_fields() -> dict[str, str]:
    """``lscpu``'s "key: value" lines (Model name, CPU max MHz, Core(s) per socket, ...); empty where it is missing."""
    try:
        done = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10, env={**os.environ, "LC_ALL": "C"})
    except (OSError, subprocess.SubprocessError):
        return {}
    if done.returncode != 0:
        return {}
    fields = {}
    for line in done.stdout.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() not in fields:
            fields[key.strip()] = value.strip()
    return fields


#: FLOP per cycle and core by instruction set (a multiply-add is 2 FLOP; two FMA units assumed), widest first:
#: float32 on 512-bit (AVX-512: 2 x 16 lanes x 2) and 256-bit (AVX2 with FMA: 2 x 8 x 2) vectors; bf16 by AMX
#: (1024 FLOP per cycle, Intel's figure for AMX-BF16) and by AVX512-BF16 (VDPBF16PS: 2 x 32 products x 2), else
#: at most float32's rate (bf16 emulated on the float32 units).
FLOP_PER_CYCLE = {
    "float32": (("avx512f", 64, "AVX-512: 2 FMA units x 16 float32 lanes x 2"),
                ("avx2", 32, "AVX2: 2 FMA units x 8 float32 lanes x 2")),
    "bfloat16": (("amx_bf16", 1024, "AMX-BF16: 1024 bf16 FLOP per cycle"),
                 ("avx512_bf16", 128, "AVX512-BF16: 2 units x 32 bf16 products x 2")),
}


@dataclass(frozen=True)
class PeakEstimate:
    """A CPU's theoretical peak GFLOP/s for one dtype (an estimate), and how it was made."""

    gflops: float
    cores: int
    clock_ghz: float
    clock_source: str
    flop_per_cycle: int
    instruction_set: str

    def describe(self) -> str:
        return (f"estimate: {self.cores} core(s) x {self.clock_ghz:.2f} GHz ({self.clock_source}) x {self.flop_per_cycle} "
                f"FLOP per cycle ({self.instruction_set}) = {self.gflops:.0f} GFLOP/s")

    def as_dict(self) -> dict:
        return {**asdict(self), "basis": self.describe()}


def cpu_clock_ghz(lscpu: dict[str, str] | None = None) -> tuple[float, str] | None:
    """The highest clock the system states, in GHz, and where it was read; None where none is stated."""
    found = []
    for path in Path("/sys/devices/system/cpu").glob("cpu[0-9]*/cpufreq/cpuinfo_max_freq"):
        try:
            found.append((int(path.read_text().strip()) / 1e6, "cpufreq maximum"))
        except (OSError, ValueError):
            pass
    fields = lscpu_fields() if lscpu is None else lscpu
    try:
        found.append((float(fields["CPU max MHz"]) / 1e3, 'lscpu "CPU max MHz"'))
    except (KeyError, ValueError):
        pass
    if not found:
        try:
            mhz = [float(line.split(":", 1)[1]) for line in Path("/proc/cpuinfo").read_text().splitlines()
                   if line.startswith("cpu MHz")]
        except (OSError, ValueError):
            mhz = []
        if mhz:
            found.append((max(mhz) / 1e3, '/proc/cpuinfo "cpu MHz", may be below the boost clock'))
    return max(found) if found else None


def cpu_peak(dtype: str, threads: int, flags: dict[str, bool] | None = None,
             clock: tuple[float, str] | None = None) -> PeakEstimate | None:
    """The CPU's theoretical peak for `dtype` (``float32`` | ``bfloat16``) at `threads` threads (at most the CPUs this
    process may use); None where the instruction set or the clock is unknown."""
    if dtype not in FLOP_PER_CYCLE:
        return None
    flags = cpu_flags(tuple(flag for table in FLOP_PER_CYCLE.values() for flag, _, _ in table)) if flags is None else flags
    table = FLOP_PER_CYCLE[dtype]
    if dtype == "bfloat16":  # without bf16 instructions, bf16 runs on the float32 units
        table += tuple((flag, per_cycle, f"bf16 emulated, at most float32's {words}")
                       for flag, per_cycle, words in FLOP_PER_CYCLE["float32"])
    match = next(((per_cycle, words) for flag, per_cycle, words in table if flags.get(flag)), None)
    clock = cpu_clock_ghz() if clock is None else clock
    if match is None or clock is None:
        return None
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count() or 1
    cores = max(1, min(int(threads), usable))
    per_cycle, words = match
    return PeakEstimate(cores * clock[0] * per_cycle, cores, clock[0], clock[1], per_cycle, words)


def environment(device: torch.device) -> dict:
    """Hardware and software record beside a timing's provenance (which holds the device, its name, the torch
    version and the CPU capability): CUDA versions, threads, the CPU and its flags, library versions."""
    record = {
        "cuda_version": torch.version.cuda,
        "cudnn_version": torch.backends.cudnn.version() if device.type == "cuda" else None,
        "threads": torch.get_num_threads(),
        "interop_threads": torch.get_num_interop_threads(),
        "opencv_threads": cv2.getNumThreads(),
        "cpu_count": os.cpu_count(),
        "cpu_name": cpu_name(),
        "cpu_flags": cpu_flags(),
        "mkldnn_bf16_supported": bool(torch.ops.mkldnn._is_mkldnn_bf16_supported()) if hasattr(torch.ops.mkldnn, "_is_mkldnn_bf16_supported") else None,
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "opencv_version": cv2.__version__,
        "platform": platform.platform(),
    }
    return record


class CpuShare:
    """How much CPU other processes used while a block ran (from /proc/stat and this process's own CPU time).

    ``other_percent`` is their busy time as a share of all cores over the block: near 0 on a
    quiet machine; large values mean the timings were taken under contention. ``steal_percent``
    is the time the hypervisor gave this VM's cores to others (the ``steal`` column).
    """

    def __enter__(self) -> "CpuShare":
        self.other_percent: float | None = None
        self.steal_percent: float | None = None
        self._start = (_busy_seconds(), _own_cpu_seconds(), time.perf_counter(), _steal_seconds())
        return self

    def __exit__(self, *exc) -> None:
        busy0, own0, wall0, steal0 = self._start
        busy1, own1, wall1, steal1 = _busy_seconds(), _own_cpu_seconds(), time.perf_counter(), _steal_seconds()
        if busy0 is None or busy1 is None or wall1 <= wall0:
            return
        capacity = (wall1 - wall0) * (os.cpu_count() or 1)
        self.other_percent = max(0.0, 100.0 * ((busy1 - busy0) - (own1 - own0)) / capacity)
        if steal0 is not None and steal1 is not None:
            self.steal_percent = 100.0 * (steal1 - steal0) / capacity


def _cpu_line() -> list[int] | None:
    """The machine-wide ``cpu`` line of /proc/stat in clock ticks (Linux), or None elsewhere."""
    try:
        return [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    except (OSError, ValueError):
        return None


def _busy_seconds() -> float | None:
    """Non-idle CPU seconds of this machine's guests and processes since boot (steal excluded)."""
    fields = _cpu_line()
    if fields is None:
        return None
    busy = sum(fields[:3]) + sum(fields[5:7])  # user, nice, system, irq, softirq
    return busy / os.sysconf("SC_CLK_TCK")


def _steal_seconds() -> float | None:
    """CPU seconds the hypervisor has given this VM's cores to others since boot."""
    fields = _cpu_line()
    if fields is None or len(fields) < 8:
        return None
    return fields[7] / os.sysconf("SC_CLK_TCK")


def _own_cpu_seconds() -> float:
    times = os.times()
    return times.user + times.system
