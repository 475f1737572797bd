"""scripts/same_outputs.py: two results trees are the same apart from provenance and timing, or the differences are named."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("same_outputs", ROOT / "scripts" / "same_outputs.py")
same_outputs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(same_outputs)

COMMIT_A, COMMIT_B = "a" * 40, "b" * 40


def _tree(root: Path, commit: str, accuracy: str = "0.5", part: str = "split", forward_ms: str = "12.0") -> Path:
    (root / "train" / "run").mkdir(parents=True)
    (root / "train" / "run" / "eval-x.csv").write_text(f"image_id,{part},correct\n1,test,True\n")
    (root / "accuracy.csv").write_text(f"model,accuracy,prov_commit\ngrcnn,{accuracy},{commit}\n")
    (root / "paper_tables").mkdir()
    (root / "paper_tables" / "table3.csv").write_text(f"model,accuracy,forward_ms\ngrcnn,{accuracy},{forward_ms}\n")
    (root / "timing").mkdir()
    (root / "timing" / "x.json").write_text(f'{{"forward_ms_median": {forward_ms}}}')
    return root


def test_commits_and_timing_are_not_differences(tmp_path):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_B + "+dirty", forward_ms="99.0")
    assert same_outputs.compare(base, new) == []
    assert same_outputs.main([str(base), str(new)]) == 0


def test_a_changed_number_or_a_missing_file_is_named(tmp_path):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_A, accuracy="0.6")
    assert same_outputs.compare(base, new) == ["differs: accuracy.csv", "differs: paper_tables/table3.csv"]
    shutil.rmtree(new / "paper_tables")
    assert "only in" in same_outputs.compare(base, new)[0]
    assert same_outputs.main([str(base), str(new)]) == 1


def test_the_part_header_is_accepted_only_when_asked(tmp_path):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_A, part="part")
    assert same_outputs.compare(base, new) == ["differs: train/run/eval-x.csv"]
    assert same_outputs.compare(base, new, allow_part_header=True) == []


def test_a_rendered_file_is_explained_only_by_a_timing_only_csv(tmp_path):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_A, forward_ms="99.0")
    for root, value in ((base, "12.0"), (new, "99.0")):
        (root / "paper_tables" / "table3.tex").write_text(f"grcnn & 0.5 & {value} \\\\\n")
        (root / "paper_tables" / "table2.tex").write_text(f"grcnn & {value}\n")  # no table2.csv beside it
    assert same_outputs.compare(base, new) == ["differs: paper_tables/table2.tex"]
