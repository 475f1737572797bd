"""scripts/same_outputs.py: two results trees are the same apart from provenance and timing, or the differences are named."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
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


def _figure(path: Path, value: int, kind: str = "png") -> None:
    import cv2
    import numpy as np

    path.parent.mkdir(parents=True, exist_ok=True)
    picture = np.full((8, 8, 3), value, dtype=np.uint8)
    if kind == "png":
        cv2.imwrite(str(path), picture)
    else:
        path.write_bytes(b"%PDF-1.4\n/CreationDate (D:2026010101" + str(value).encode() + b")\nstream " + bytes([value]))


def test_figures_are_compared_as_pictures_and_a_changed_one_is_named(tmp_path):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_A)
    _figure(base / "figures" / "accuracy.png", 10)
    _figure(new / "figures" / "accuracy.png", 10)
    _figure(base / "figures" / "accuracy.pdf", 10, "pdf")
    (new / "figures" / "accuracy.pdf").write_bytes(
        (base / "figures" / "accuracy.pdf").read_bytes().replace(b"D:202601010", b"D:202712312"))
    assert same_outputs.compare(base, new) == []  # same pixels; a PDF differing in its date alone
    _figure(new / "figures" / "accuracy.png", 11)
    assert same_outputs.compare(base, new) == ["differs: figures/accuracy.png"]


def test_the_timing_figure_is_explained_only_beside_a_timing_derived_table(tmp_path):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_A)
    _figure(base / "figures" / "timing.png", 10)
    _figure(new / "figures" / "timing.png", 20)
    assert same_outputs.compare(base, new) == ["differs: figures/timing.png"]
    (new / "paper_tables" / "table3.csv").write_text("model,accuracy,forward_ms\ngrcnn,0.5,99.0\n")
    assert same_outputs.compare(base, new) == []


def test_every_skipped_and_explained_file_is_named_with_its_reason(tmp_path, capsys):
    base = _tree(tmp_path / "a", COMMIT_A)
    new = _tree(tmp_path / "b", COMMIT_A, forward_ms="99.0")
    assert same_outputs.compare(base, new) == []
    out = capsys.readouterr().out
    assert "skipped (a timing file: it measures the machine; in both): timing/x.json" in out
    assert "explained (timing-derived): paper_tables/table3.csv" in out
