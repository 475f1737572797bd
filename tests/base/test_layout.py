"""The results tree's patterns (grasprepro.layout): what the rules format, the tables parse back."""

from __future__ import annotations

from pathlib import Path

import pytest

from grasprepro import GraspReproError, layout
from grasprepro.layout import Pattern

RUN = {"dataset": "cornell", "split": "image-5fold", "model": "grattnet-3-7", "fold": 1, "seed": 4}
PATTERNS = [(name, value) for name, value in vars(layout).items() if isinstance(value, Pattern)]


def _values(pattern: Pattern) -> dict:
    """One value for every field of `pattern`: integers for the integer fields, names (no dot or underscore: the
    separators of some patterns) for the others."""
    return {f: 3 if f in layout.INTEGER_FIELDS else f"{f}-x1" for f in pattern.fields}


@pytest.mark.parametrize("name, pattern", PATTERNS, ids=[n for n, _ in PATTERNS])
def test_every_pattern_formats_and_parses_back(name, pattern):
    values = _values(pattern)
    path = pattern.format(**values)
    assert pattern.parse(path) == values
    assert pattern.parse(f"results/preset/{path}") == values  # under a preset's results folder
    assert Path("results").joinpath(path).match(pattern.glob())


def test_the_run_paths_are_the_workflows():
    assert layout.RUN_DIR.format(**RUN) == "train/cornell/image-5fold/grattnet-3-7/fold1/seed4"
    assert layout.METRICS.format(**RUN) == "train/cornell/image-5fold/grattnet-3-7/fold1/seed4/metrics.csv"
    assert layout.RUN_SUMMARY.format(**RUN, eval_dataset="jacquard").endswith("/seed4/eval-jacquard.json")
    assert layout.BASELINE_PER_IMAGE.format(dataset="c", split="s", fold=0, eval_dataset="c") == "baseline/c/s/fold0/eval-c.csv"
    assert layout.CHUNK_ATTEMPTS.format(policy="heuristic", objects=5, chunk=2) == "simulation/heuristic/n5/chunk2.attempts.csv"
    assert layout.EVALUATE_JOB.format(**RUN, eval_dataset="c") == "cornell_image-5fold_grattnet-3-7_fold1_seed4_c"
    assert layout.METRICS.glob() == "train/*/*/*/fold*/seed*/metrics.csv"
    assert layout.METRICS.parse(f"results/p/{layout.METRICS.format(**RUN)}") == RUN


def test_summary_and_per_image_sit_side_by_side():
    summary = layout.RUN_SUMMARY.format(**RUN, eval_dataset="cornell")
    per_image = layout.RUN_PER_IMAGE.format(**RUN, eval_dataset="cornell")
    assert layout.per_image_of(summary) == Path(per_image) and layout.summary_of(per_image) == Path(summary)


def test_a_path_outside_the_pattern_is_an_error_naming_it():
    with pytest.raises(GraspReproError, match=r"runs/metrics.csv: not a run's metrics file: expected \.\.\./train/"):
        layout.METRICS.parse("runs/metrics.csv", "a run's metrics file")
    with pytest.raises(GraspReproError, match="not a path of this layout"):
        layout.METRICS.parse(layout.METRICS.format(**RUN).replace("fold1", "foldA"))
    with pytest.raises(GraspReproError, match=r"expected fields \['dataset', 'model'\], got \['dataset'\]"):
        layout.TIMING.format(dataset="cornell")


def test_tables_and_figures_have_a_file_per_name():
    assert len(set(layout.TABLE_NAMES)) == len(layout.TABLE_NAMES) and len(set(layout.FIGURE_NAMES)) == len(layout.FIGURE_NAMES)
    assert layout.TABLE_NOTES.format(name="seeds") == "paper_tables/seeds.notes.txt"
    assert layout.FIGURE.format(name="timing", format="pdf") == "figures/timing.pdf"
