"""Time the synthetic generator's Cornell PCD writer against the general (pandas) PCD writer, in one run.

usage: python scripts/bench_pcd_writer.py [--points 60000] [--repeats 3]

Prints each writer's best of `repeats` wall times and their ratio (the general writer's time over the generator's),
with the CPU; a benchmark, not a test: the ratio is a figure to read on a quiet machine, never asserted.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from grasprepro.data.formats import pcd
from grasprepro.data.synthetic import write_cornell_pcd
from grasprepro.machine.host import cpu_name


def best_of(write, path: Path, points: np.ndarray, repeats: int) -> float:
    """The shortest of `repeats` wall times of one write."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        write(path, points)
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=60_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(1)
    n = args.points
    points = np.column_stack([rng.uniform(-300, 300, (n, 2)), rng.uniform(300, 600, n),
                              rng.integers(0, 1 << 24, n), np.arange(n)])
    with tempfile.TemporaryDirectory() as folder:
        fast = best_of(write_cornell_pcd, Path(folder) / "fast.txt", points, args.repeats)
        slow = best_of(pcd.write_pcd, Path(folder) / "slow.txt", points, args.repeats)
    print(f"{n} points, best of {args.repeats}, on {cpu_name()}")
    print(f"generator's writer {fast * 1e3:.1f} ms, pandas writer {slow * 1e3:.1f} ms, ratio {slow / fast:.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
