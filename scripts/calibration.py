"""The paired tests' false-positive rates on simulated data sets with no true difference, the old tests beside the new.

usage: python scripts/calibration.py [--out docs/calibration] [--data-sets 2000]

Writes OUT/README.md (the tables, the designs, the seeds and this command) and OUT/levels.csv (one row per design and
test). Every simulation is grasprepro.report.calibration's, seeded with its CALIBRATION_SEED, so the first rows are
exactly the data sets tests/report/test_calibration.py tests. Synthetic by construction: no result of any preset is read.
"""

from __future__ import annotations

import argparse
import subprocess
from dataclasses import asdict
from pathlib import Path

import pandas as pd

from grasprepro.report.calibration import (
    CALIBRATION_DATA_SETS,
    CALIBRATION_FLIPS,
    CALIBRATION_SEED,
    ImageDesign,
    TrialDesign,
    image_levels,
    trial_levels,
)
from grasprepro.uncertainty import ALPHA

IMAGE_DESIGNS = [
    ("CPU preset's test split, difficulty shared by every seed of both models", ImageDesign()),
    ("the same, with an image x model effect of sd 1 shared by a model's seeds", ImageDesign(interaction_sd=1.0)),
    ("the same, with an image x model effect of sd 2", ImageDesign(interaction_sd=2.0)),
    ("CPU preset's validation part (96 images)", ImageDesign(images=96)),
    ("Cornell's 885 images, 5 seeds per model (the paper preset's val folds)", ImageDesign(images=885, seeds=5)),
    ("CPU preset's test split, a run effect of sd 1.3 per seed (its fitted between-run variance there: 1.73)",
     ImageDesign(run_sd=1.3)),
    ("Cornell's 885 images, 5 seeds per model, a run effect of sd 0.5 per seed", ImageDesign(images=885, seeds=5, run_sd=0.5)),
]
TRIAL_DESIGNS = [(f"{n} object(s), 20 trials", TrialDesign(objects=n)) for n in (1, 5, 10, 15)]


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _rows(kind: str, designs, levels_of, data_sets: int) -> list[dict]:
    rows = []
    for name, design in designs:
        for test, level in levels_of(design, data_sets).items():
            rows.append({"kind": kind, "design": name, "test": test, "data_sets": level.data_sets,
                         "rejections": level.rejections, "rate": level.rate, "standard_error": level.standard_error,
                         **{f"design_{k}": v for k, v in asdict(design).items()}})
    return rows


def _table(frame: pd.DataFrame) -> str:
    tests = list(dict.fromkeys(frame["test"]))
    lines = ["| design | " + " | ".join(tests) + " |", "|---|" + "---|" * len(tests)]
    for design, rows in frame.groupby("design", sort=False):
        cells = [f"{100 * r.rate:.1f}% ± {100 * r.standard_error:.1f}" for r in rows.set_index("test").loc[tests].itertuples()]
        lines.append(f"| {design} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/calibration"))
    parser.add_argument("--data-sets", type=int, default=CALIBRATION_DATA_SETS)
    args = parser.parse_args()
    images = pd.DataFrame(_rows("images", IMAGE_DESIGNS, lambda d, n: image_levels(d, n), args.data_sets))
    trials = pd.DataFrame(_rows("trials", TRIAL_DESIGNS, lambda d, n: trial_levels(d, n), args.data_sets))
    args.out.mkdir(parents=True, exist_ok=True)
    pd.concat([images, trials]).to_csv(args.out / "levels.csv", index=False, float_format="%.6g")
    command = "python scripts/calibration.py" + ("" if args.out == Path("docs/calibration") else f" --out {args.out}") + (
        "" if args.data_sets == CALIBRATION_DATA_SETS else f" --data-sets {args.data_sets}")
    text = f"""# How often the paired tests reject when nothing differs

**Synthetic by construction**: simulated data sets with no true difference between the two models (or policies);
no result of any preset is read. Written by `{command}` at commit {_commit()}; every row is in `levels.csv`. Each rate is the share of {args.data_sets:,} data sets whose p < {ALPHA:g}, ± its
Monte-Carlo standard error; seed {CALIBRATION_SEED} (`grasprepro.report.calibration.CALIBRATION_SEED`), the sign-flip
tests against {CALIBRATION_FLIPS:,} random flips shared by the data sets of a design. The first row of each table is
the simulation `tests/report/test_calibration.py` holds to 3-7%.

## GR-AttNet against GR-CNN on the same images

Each image has a difficulty u_i ~ N(0, 1.5²) on the logit scale shared by every seed of both models (base logit 1.7,
about 85% correct); where stated, an image x model effect g ~ N(0, sd²), mean zero, shared by the seeds of one model
(an image that suits one architecture in every seed); where stated, a run effect r ~ N(0, sd²) per seed of each model
(one training better than another of the same architecture). Tests: the image-level sign-flip test on the per-image
differences of the two models' shares of correct scorings over their seeds (the image the unit; it holds the runs
fixed), the run-label permutation test (each seed's accuracy one unit, whole runs reassigned between the models,
exact; what the tables use to compare the architectures), and the test the harness used before: seed s of one model
against seed s of the other, the discordant pairs summed over seeds, Σb ~ Binomial(Σ(b + c), ½), which counts an image
once per seed.

{_table(images)}

Without a run effect the image-level test keeps its level. With one it rejects in most data sets although neither
architecture is better: it compares these runs on these images, and a difference between two sets of runs is then
not a difference between the architectures. The run-label permutation test keeps its level whatever the run effect;
with 3 seeds a side it has 20 reassignments and its smallest p is 0.1, so it never rejects (0%): three runs a side
cannot show a difference between architectures at 0.05, however large. With 5 seeds a side (252 reassignments) its
smallest p is 0.008.

## Two policies on the same simulated scenes (Table 5, paired)

Each scene's objects have a difficulty shared by both policies (scene sd 0.5 and object sd 1.0 on the logit of an
attempt's success, base logit 1.4, about 80%); each policy takes the objects in an order of its own and retries the
same object after a failure (a failed attempt leaves the scene as it was); a trial ends when the table is clear or
after five successive failures. Tests: the per-scene sign-flip test on the differences of the two policies' shares
of successful attempts (the scene the unit, what table5_paired uses), the exact McNemar test of tables cleared (the
trial the unit), and the test the harness used before: Cochran-Mantel-Haenszel on attempts, one stratum per scene,
which counts attempts as independent trials.

{_table(trials)}

At 1 object most scenes end at the first attempt for both policies, so few per-scene differences are nonzero and the
sign-flip test is conservative (with fewer than 6 nonzero differences no p falls below 0.05: 2/2^5 = 0.0625); the
McNemar test of tables cleared is conservative at every size for the same reason (few discordant trials in 20).
"""
    (args.out / "README.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
