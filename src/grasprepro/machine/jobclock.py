"""What a job measures of itself: CPU and wall seconds from its process's start to where each phase ends.

A workflow job marks where its set-up ends (:func:`mark` with :data:`SET_UP`: the interpreter started, the package,
torch and its inputs loaded, its checkpoints or policy read) and where each phase of its work ends, with how many
units that phase did (images, trials, training steps). ``grasprepro --job-clock FILE <command>`` writes the marks
as JSON when the command succeeds (:func:`write_clock`): the process's CPU seconds (``time.process_time``: every
thread, since the process started) and wall seconds since it started (from ``/proc/self/stat`` on Linux). A set-up
measured this way is the job's own process start, apart from its work: what ``grasprepro overheads`` needs, and
what a job's total seconds (a Snakemake benchmark file) cannot tell.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from typing import Any

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic

FORMAT_VERSION = 1
#: The phase from the process's start to the first unit of work.
SET_UP = "set-up"
#: What the wall seconds count from: the process's start, or (no /proc) this module's import.
PROCESS_START, MODULE_IMPORT = "process start", "module import"


def _process_age_s() -> float | None:
    """Wall seconds since this process started (Linux /proc), None where that cannot be read."""
    try:
        with open("/proc/self/stat", encoding="ascii") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
        with open("/proc/uptime", encoding="ascii") as handle:
            uptime = float(handle.read().split()[0])
        return max(0.0, uptime - int(fields[19]) / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return None


_AGE = _process_age_s()
_WALL_FROM = MODULE_IMPORT if _AGE is None else PROCESS_START
_T0 = time.perf_counter() - (_AGE or 0.0)


@dataclass(frozen=True)
class Mark:
    """Where a phase ended: CPU and wall seconds of the process then, and the units the phase did (if counted)."""

    phase: str
    cpu_s: float
    wall_s: float
    units: int | None = None
    unit: str | None = None


_MARKS: list[Mark] = []


def now() -> tuple[float, float]:
    """The process's CPU seconds and wall seconds since its start (see :data:`PROCESS_START`)."""
    return time.process_time(), time.perf_counter() - _T0


def mark(phase: str, units: int | None = None, unit: str | None = None) -> None:
    """End `phase` now (having done `units` of `unit`); the next phase starts here."""
    if units is not None and unit is None:
        raise GraspReproError(f"job clock: phase {phase!r} counts {units} units but does not say of what")
    cpu, wall = now()
    _MARKS.append(Mark(phase, cpu, wall, units, unit))


def reset() -> None:
    """Forget the marks (a test, or a process that runs several commands)."""
    _MARKS.clear()


def clock_record(command: str) -> dict[str, Any]:
    """The marks as phases (each with its own CPU and wall seconds) and the process's totals so far."""
    import resource

    cpu, wall = now()
    phases, before = [], (0.0, 0.0)
    for m in _MARKS:
        phases.append({"phase": m.phase, "cpu_s": round(m.cpu_s - before[0], 4), "wall_s": round(m.wall_s - before[1], 4),
                       "units": m.units, "unit": m.unit})
        before = (m.cpu_s, m.wall_s)
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return {"format_version": FORMAT_VERSION, "command": command, "cpu_s": round(cpu, 4), "wall_s": round(wall, 4),
            "wall_from": _WALL_FROM, "max_rss_mb": round(usage.ru_maxrss / 1024, 2), "phases": phases,
            "rest": {"cpu_s": round(cpu - before[0], 4), "wall_s": round(wall - before[1], 4)}}


def write_clock(path: str | os.PathLike, command: str) -> None:
    """Write :func:`clock_record` as JSON (atomically)."""
    write_text_atomic(path, json.dumps(clock_record(command), indent=1) + "\n")


def read_clock(path: str | os.PathLike) -> dict[str, Any]:
    """A file :func:`write_clock` wrote; a file of another kind is an error naming it."""
    try:
        data = json.loads(open(path, encoding="utf-8").read())
    except (OSError, ValueError) as error:
        raise GraspReproError(f"{path}: not a job clock file ({error})") from None
    if not isinstance(data, dict) or data.get("format_version") != FORMAT_VERSION or "phases" not in data:
        raise GraspReproError(f"{path}: not a job clock file of format_version {FORMAT_VERSION}")
    return data


def phase(record: dict[str, Any], name: str) -> dict[str, Any] | None:
    """The phase `name` of a record, None if it has none."""
    return next((p for p in record["phases"] if p["phase"] == name), None)
