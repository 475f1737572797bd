"""Print the uncertainty figures a preset's tables hold, each with its unit and its file, for a README to quote.

usage: python scripts/uncertainty_figures.py DIR

DIR holds a preset's paper_tables CSVs (``results/<preset>/paper_tables`` or a copy such as ``docs/cpu-preset``):
``paired_tests.csv`` (the image-level test, each seed pair described, the policies' trial and scene tests),
``table3.csv`` (the verdict interval: the run as the unit), ``seeds.csv`` (each run's Wilson interval) and
``table5.csv`` (the per-attempt rate's bootstrap over trials beside the Wilson over attempts). Reads only; every
figure printed names the file and the columns it comes from.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

IMAGE_TEST = "paired sign-flip test on per-image share differences"


def _read(folder: Path, name: str) -> pd.DataFrame:
    path = folder / name
    if not path.is_file():
        sys.exit(f"{path}: not found")
    return pd.read_csv(path, keep_default_na=False, na_values=[""])


def _interval(lo: float, hi: float, decimals: int = 1) -> str:
    return "" if pd.isna(lo) or pd.isna(hi) else f"[{lo:.{decimals}f}, {hi:.{decimals}f}]"


def paired(folder: Path) -> None:
    frame = _read(folder, "paired_tests.csv")
    print("paired_tests.csv, unit image (columns n_units, nonzero, difference_pct, ci95_lo/hi, p_value, p_mc_error, "
          "detectable_pct, between_image_var, between_run_var):")
    for r in frame[frame["test"] == IMAGE_TEST].itertuples():
        print(f"  {r.quantity}\n    {r.n_units:.0f} images, {r.nonzero:.0f} nonzero; difference {r.difference_pct:+.2f} pp "
              f"{_interval(r.ci95_lo, r.ci95_hi, 2)}; p = {r.p_value:.3g} (MC error {r.p_mc_error:.2g}); detectable "
              f"{r.detectable_pct:.1f} pp; between-image variance {r.between_image_var:.3g}, between-run "
              f"{r.between_run_var:.3g}; {r.verdict}")
    print("paired_tests.csv, one seed pair each (descriptive; exact McNemar):")
    for r in frame[frame["test"].astype(str).str.startswith("exact McNemar, one run pair")].itertuples():
        print(f"  {r.quantity}: {r.nonzero:.0f} discordant, difference {r.difference_pct:+.2f} pp, p = {r.p_value:.3g}")
    print("paired_tests.csv, units trial and scene (the policies on the same scenes):")
    for r in frame[frame["unit"].isin(["trial", "scene"])].itertuples():
        print(f"  {r.quantity} [{r.unit}]: {r.n_units:.0f} units, {r.nonzero:.0f} nonzero, difference {r.difference_pct:+.1f} pp "
              f"{_interval(r.ci95_lo, r.ci95_hi)}, p = {r.p_value:.3g}")


def verdicts(folder: Path) -> None:
    frame = _read(folder, "table3.csv")
    print("table3.csv, the run as the unit (columns runs, mean_pct, between_run_sd_pct, verdict_lo/hi, verdict_rule; "
          "val_best_ci95_*: the pooled Wilson, image sampling only):")
    for r in frame[frame["status"] == "run"].itertuples():
        print(f"  {r.model} ({r.verdict_scoring}): {r.runs:.0f} runs, mean {r.mean_pct:.2f}%, sd {r.between_run_sd_pct:.2f}; "
              f"verdict {_interval(r.verdict_lo, r.verdict_hi)}; pooled Wilson "
              f"{_interval(r.val_best_ci95_lo_pct, r.val_best_ci95_hi_pct)}; claimed {r.claimed_accuracy_pct}; "
              f"{r.verdict_rule}")
    seeds = _read(folder, "seeds.csv")
    print("seeds.csv, each run's Wilson 95% (image sampling only) and the verdict interval of its scoring:")
    for r in seeds[seeds["status"] == "run"].itertuples():
        print(f"  {r.model} {r.scoring} seed {r.seed}: {r.accuracy_pct:.1f}% {_interval(r.ci95_lo_pct, r.ci95_hi_pct)}; "
              f"verdict {_interval(r.verdict_lo, r.verdict_hi)}")


def simulation(folder: Path) -> None:
    frame = _read(folder, "table5.csv")
    print("table5.csv, the trial as the unit (attempt_ci_lo/hi: bootstrap over trials; ci95_*: Wilson over attempts, "
          "which assumes independent attempts):")
    for r in frame[frame["status"] == "run"].itertuples():
        print(f"  {r.policy}, {r.objects} object(s): {r.success_rate_pct:.1f}% {_interval(r.attempt_ci_lo, r.attempt_ci_hi)}"
              f" (Wilson {_interval(r.ci95_lo_pct, r.ci95_hi_pct)})")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    folder = parser.parse_args().folder
    paired(folder)
    verdicts(folder)
    simulation(folder)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
