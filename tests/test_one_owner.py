"""Names the workflow and the library share are written once, where they are owned, and imported elsewhere."""

from __future__ import annotations

from pathlib import Path

from grasprepro.evaluation import BASELINE

ROOT = Path(__file__).resolve().parents[1]


def _code_files() -> list[Path]:
    return sorted([*(ROOT / "src").rglob("*.py"), *(ROOT / "workflow").rglob("*.smk"), ROOT / "Snakefile"])


def test_the_baselines_model_name_is_written_once():
    places = [f"{p.relative_to(ROOT)}:{i}" for p in _code_files()
              for i, line in enumerate(p.read_text().splitlines(), 1) if f'"{BASELINE}"' in line]
    assert len(places) == 1 and places[0].startswith("src/grasprepro/evaluation.py:"), places
