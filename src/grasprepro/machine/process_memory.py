"""The memory a process and its descendants hold, read from Linux's /proc: what a training with loader workers costs in all.

RSS counts every page a process maps, so a page that the workers share with the main process (forked, never written
since) counts once in each of them; PSS (proportional set size) divides each page among the processes that map it, so
the PSS summed over a process tree is the memory the tree holds; USS (a process's private pages, clean and dirty) is
what it alone holds. :func:`tree_memory` sums the three over a process and its descendants; :func:`watch` samples a
tree while a command runs (``scripts/loader_memory.py``). A measurement, never a test assertion of a size.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable

from grasprepro import GraspReproError

PROC = Path("/proc")
#: The figures of one process or tree, in MB (10^6 bytes).
FIELDS = ("rss_mb", "pss_mb", "uss_mb")


def process_memory(pid: int) -> dict[str, float] | None:
    """RSS, PSS and USS of one process (``/proc/<pid>/smaps_rollup``); None when it has gone meanwhile."""
    try:
        text = (PROC / str(pid) / "smaps_rollup").read_text()
    except FileNotFoundError:
        if not PROC.exists():
            raise GraspReproError("no /proc here: process memory is read from Linux's /proc") from None
        return None
    except ProcessLookupError:
        return None
    kb: dict[str, int] = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].endswith(":") and parts[1].isdigit():
            kb[parts[0][:-1]] = int(parts[1])
    if "Rss" not in kb or "Pss" not in kb:
        raise GraspReproError(f"{PROC / str(pid) / 'smaps_rollup'}: no Rss and Pss lines")
    uss = kb.get("Private_Clean", 0) + kb.get("Private_Dirty", 0)
    return {"rss_mb": kb["Rss"] * 1024 / 1e6, "pss_mb": kb["Pss"] * 1024 / 1e6, "uss_mb": uss * 1024 / 1e6}


def _parents() -> dict[int, int]:
    """pid -> parent pid of every process now (``/proc/<pid>/stat``)."""
    out = {}
    for entry in PROC.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except (FileNotFoundError, ProcessLookupError):
            continue
        out[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def descendants(pid: int) -> list[int]:
    """Every process below `pid` (children, their children, ...), now."""
    parents = _parents()
    found, frontier = [], [pid]
    while frontier:
        children = [child for child, parent in parents.items() if parent in frontier]
        found += children
        frontier = children
    return found


def command_line(pid: int) -> list[str]:
    """A process's argv (empty when it has gone)."""
    try:
        return [word for word in (PROC / str(pid) / "cmdline").read_bytes().decode(errors="replace").split("\0") if word]
    except (FileNotFoundError, ProcessLookupError):
        return []


def tree_memory(pid: int) -> dict[str, float]:
    """:data:`FIELDS` summed over `pid` and its descendants, and how many processes they were."""
    total = dict.fromkeys(FIELDS, 0.0)
    processes = 0
    for one in [pid, *descendants(pid)]:
        memory = process_memory(one)
        if memory is None:
            continue
        processes += 1
        for key in FIELDS:
            total[key] += memory[key]
    return {**total, "processes": processes}


def watch(running: Callable[[], bool], root: Callable[[], int | None], interval_s: float = 0.25) -> list[dict]:
    """Samples of :func:`tree_memory` of the process `root` finds (None: not started yet, or gone), every `interval_s`
    while `running` says so; each sample with its seconds since the first."""
    samples, began = [], time.perf_counter()
    while running():
        pid = root()
        if pid is not None:
            samples.append({"s": round(time.perf_counter() - began, 3), "pid": pid, **tree_memory(pid)})
        time.sleep(interval_s)
    return samples


def find_process(top: int, words: tuple[str, ...]) -> int | None:
    """The first process below `top` whose argv holds every one of `words` as an argument (not as part of one: a
    shell running the command line holds it as one argument), None if there is none."""
    for pid in descendants(top):
        argv = command_line(pid)
        if argv and all(word in argv for word in words):
            return pid
    return None


def peak(samples: list[dict]) -> dict[str, float]:
    """The highest of each figure over the samples (each taken at its own sample), and the most processes."""
    if not samples:
        raise GraspReproError("no memory samples: the process watched never ran while it was sampled")
    return {**{key: max(s[key] for s in samples) for key in FIELDS}, "processes": max(s["processes"] for s in samples),
            "samples": len(samples)}
