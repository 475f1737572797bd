"""The host a timing ran on: its hardware and software record, and how busy the other processes kept it."""

from __future__ import annotations

import os
import platform
import time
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
