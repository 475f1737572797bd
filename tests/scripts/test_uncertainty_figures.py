"""scripts/uncertainty_figures.py prints each uncertainty figure of a preset's tables with its unit and file."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import resultfiles as rf

from grasprepro.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_the_figures_of_a_results_folder(tmp_path):
    results = rf.write_preset(tmp_path)
    assert main(["tables", "--results", str(results), "--claims", str(ROOT / "paper_tables" / "claims.yaml"),
                 "--out", str(results)]) == 0
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "uncertainty_figures.py"), str(results / "paper_tables")],
                          capture_output=True, text=True, check=True)
    out = done.stdout
    # the fixture's Cornell val part: 40 images, 6 nonzero, +10 points, exact p = 2 x 7 / 64 (tests/report/test_audit.py)
    assert "40 images, 6 nonzero; difference +10.00 pp" in out and "p = 0.219 (MC error 0)" in out
    assert "seed 0 alone (fold 0), val part" in out and "[trial]: 4 units, 1 nonzero" in out
    assert "table3.csv, the run as the unit" in out and "1 run: no estimate of the spread between runs" in out
    assert "table5.csv, the trial as the unit" in out and "(Wilson [" in out
    missing = subprocess.run([sys.executable, str(ROOT / "scripts" / "uncertainty_figures.py"), str(tmp_path / "none")],
                             capture_output=True, text=True)
    assert missing.returncode != 0 and "paired_tests.csv: not found" in missing.stderr
