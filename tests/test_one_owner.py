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


def test_every_prov_column_is_provenance_flats():
    """The ``prov_*`` columns of the accuracy rows and the simulation summary are those of Provenance.flat, and
    every ``"prov_…": value`` pair written outside provenance.py takes its value from ``.flat()``."""
    import re

    from grasprepro.provenance import PROV_COLUMNS, Provenance
    from grasprepro.results import ACCURACY_COLUMNS
    from grasprepro.simulation.summary import SUMMARY_COLUMNS

    assert PROV_COLUMNS == tuple(Provenance().flat())
    for columns in (ACCURACY_COLUMNS, SUMMARY_COLUMNS):
        assert {c for c in columns if c.startswith("prov_")} <= set(PROV_COLUMNS)
    built = re.compile(r'"prov_\w+":')
    places = [f"{p.relative_to(ROOT)}:{i}" for p in _code_files()
              for i, line in enumerate(p.read_text().splitlines(), 1) if built.search(line) and ".flat()" not in line]
    assert all(place.startswith("src/grasprepro/provenance.py:") for place in places), places
