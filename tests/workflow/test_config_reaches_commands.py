"""Every key of every preset reaches a rule that hands it to a command (no silently ignored setting).

The rules read the config only through grasprepro.plan.trace.ConfigReader; a dry run of each preset
(every job built, every shell command formatted) records what was read, and every leaf of the
preset must be among it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from grasprepro.plan.trace import TRACE_ENV, ConfigReader, leaf_paths

ROOT = Path(__file__).resolve().parents[2]
PRESETS = sorted(p.name for p in (ROOT / "config").glob("*.yaml") if p.name != "datasets.yaml")


def workflow_copy(tmp_path: Path) -> Path:
    for part in ("Snakefile", "workflow", "config", "profiles", "envs", "paper_tables"):
        src = ROOT / part
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, tmp_path / part)
    return tmp_path


def dry_run_trace(tmp_path: Path, preset: str) -> dict:
    trace = tmp_path / "trace.json"
    env = {**os.environ, TRACE_ENV: str(trace)}
    cmd = [sys.executable, "-m", "snakemake", "-n", "-p", "--forceall", "--cores", "2", "--workflow-profile", "none",
           "--configfile", f"config/{preset}"]
    result = subprocess.run(cmd, cwd=workflow_copy(tmp_path), env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return json.loads(trace.read_text())


@pytest.mark.slow
@pytest.mark.parametrize("preset", PRESETS)
def test_every_key_of_the_preset_reaches_a_command(tmp_path, preset):
    config = yaml.safe_load((ROOT / "config" / preset).read_text())
    trace = dry_run_trace(tmp_path, preset)
    assert trace["unread"] == [], f"config/{preset}: keys no rule passes to a command: {trace['unread']}"
    assert len(list(leaf_paths(config))) > 10


def test_the_reader_reports_a_key_nobody_read():
    reader = ConfigReader({"a": {"b": 1, "c": 2}, "d": [{"e": 3}, {"e": 4}]})
    reader.get("a", "b")
    reader.get("d", 0)
    assert reader.unread() == ["a.c", "d.1.e"]
    reader.get("a")
    reader.get("d", 1, "e")
    assert reader.unread() == []


def test_a_missing_key_is_an_error_naming_it():
    from grasprepro import GraspReproError

    with pytest.raises(GraspReproError, match="config: key a.x missing"):
        ConfigReader({"a": {}}).get("a", "x")


@pytest.mark.slow
def test_subset_reaches_the_layout_check(tmp_path):
    """datasets.<name>.subset: true reaches `grasprepro download` (structure check only) and the dataset record."""
    copy = workflow_copy(tmp_path)
    config = yaml.safe_load((copy / "config" / "paper-core.yaml").read_text())
    config["datasets"]["cornell"]["subset"] = True
    (copy / "config" / "subset.yaml").write_text(yaml.safe_dump(config))
    cmd = [sys.executable, "-m", "snakemake", "-n", "-p", "--forceall", "--cores", "2", "--workflow-profile", "none",
           "--configfile", "config/subset.yaml"]
    out = subprocess.run(cmd, cwd=copy, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    fetches = [line for line in out.stdout.splitlines() if "grasprepro download --dataset" in line]
    assert any("--dataset cornell " in f and " --subset " in f for f in fetches), fetches
    assert any("--dataset jacquard " in f and "--subset" not in f for f in fetches), fetches
    records = [line for line in out.stdout.splitlines() if "dataset-record --name cornell " in line]
    assert records and '"subset":true' in records[0]
