"""Names the workflow and the library share are written once, where they are owned, and imported elsewhere."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from grasprepro import layout
from grasprepro.evaluate import metric, protocol
from grasprepro.evaluate.summary import BASELINE
from grasprepro.paper import claims
from grasprepro.report import results
from grasprepro.report.tables import accuracy, write
from grasprepro.simulation import paired
from grasprepro.train import recipe, training

ROOT = Path(__file__).resolve().parents[2]


def _code_files() -> list[Path]:
    return sorted([*(ROOT / "src").rglob("*.py"), *(ROOT / "workflow").rglob("*.smk"), ROOT / "Snakefile"])


def _places(pattern: str) -> list[str]:
    """file:line of every line of the code that matches `pattern`."""
    found = re.compile(pattern)
    return [f"{p.relative_to(ROOT)}:{i}" for p in _code_files()
            for i, line in enumerate(p.read_text().splitlines(), 1) if found.search(line)]


def test_the_baselines_model_name_is_written_once():
    places = _places(f'"{BASELINE}"')
    assert len(places) == 1 and places[0].startswith("src/grasprepro/evaluate/summary.py:"), places



def test_every_prov_column_is_provenance_flats():
    """The ``prov_*`` columns of the accuracy rows and the simulation summary are those of Provenance.flat, and
    every ``"prov_…": value`` pair written outside provenance.py takes its value from ``.flat()``."""
    import re

    from grasprepro.evaluate.accuracy import ACCURACY_COLUMNS
    from grasprepro.provenance import PROV_COLUMNS, Provenance
    from grasprepro.simulation.summary import SUMMARY_COLUMNS

    assert PROV_COLUMNS == tuple(Provenance().flat())
    for columns in (ACCURACY_COLUMNS, SUMMARY_COLUMNS):
        assert {c for c in columns if c.startswith("prov_")} <= set(PROV_COLUMNS)
    built = re.compile(r'"prov_\w+":')
    places = [f"{p.relative_to(ROOT)}:{i}" for p in _code_files()
              for i, line in enumerate(p.read_text().splitlines(), 1) if built.search(line) and ".flat()" not in line]
    assert all(place.startswith("src/grasprepro/provenance.py:") for place in places), places


# Each shared name: the one module that assigns it. Every other module imports it from there.
OWNERS = {
    "METRICS_COLUMNS": "src/grasprepro/layout.py",
    "TABLE_NAMES": "src/grasprepro/layout.py",
    "FIGURE_NAMES": "src/grasprepro/layout.py",
    "RUN": "src/grasprepro/layout.py",
    "RECIPE_KEYS": "src/grasprepro/train/recipe.py",
    "PROTOCOLS": "src/grasprepro/evaluate/protocol.py",
    "PROTOCOL_IOU": "src/grasprepro/evaluate/protocol.py",
    "BASELINE": "src/grasprepro/evaluate/summary.py",
}


@pytest.mark.parametrize("name", sorted(OWNERS))
def test_a_shared_name_is_assigned_once(name):
    places = _places(rf"^\s*{name}\s*(:[^=]*)?=")
    assert len(places) == 1 and places[0].startswith(OWNERS[name] + ":"), places


def test_the_users_hold_the_owners_objects():
    assert claims.PROTOCOLS is metric.PROTOCOLS is results.PROTOCOLS is protocol.PROTOCOLS
    assert training.METRICS_COLUMNS is results.METRICS_COLUMNS is layout.METRICS_COLUMNS
    assert training.RECIPE_KEYS is recipe.RECIPE_KEYS
    assert write.TABLE_NAMES is layout.TABLE_NAMES and accuracy.RUN is paired.RUN is layout.RUN


def test_the_workflow_reads_the_plan_and_retypes_no_path():
    common = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    for imported in ("from grasprepro.plan.plan import Plan", "PLAN = Plan.from_config(config, MANIFEST_FILE)"):
        assert imported in common
    rules = "".join(p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk"))
    for spelled in ("/train/", "fold{fold}", "eval-", "/baseline/", "chunk{chunk}", "}/paper_tables/", "}/figures/",
                    "itertools.product"):
        assert spelled not in rules, spelled


def test_the_rules_and_the_cost_list_the_same_runs():
    """The train rule's jobs are the plan's runs, which cost.py counts: one list of the experiment runs."""
    import yaml

    from grasprepro.plan.plan import Plan

    plan = Plan.from_config(yaml.safe_load((ROOT / "config" / "paper.yaml").read_text()))
    assert [tuple(int(v) if k in ("fold", "seed") else v for k, v in job.wildcards.items())
            for job in plan.rule("train").jobs] == [tuple(run) for run in plan.preset.runs]
    cost = (ROOT / "src" / "grasprepro" / "plan" / "cost.py").read_text()
    assert "preset.runs" in cost and "itertools" not in cost


def test_the_snakefile_constrains_wildcards_as_the_layout_parses_them():
    snakefile = (ROOT / "Snakefile").read_text()
    block = snakefile[snakefile.index("wildcard_constraints:"):snakefile.index("include:")]
    constraints = dict(re.findall(r'(\w+)=r?"([^"]+)"', block))
    for name, regex in constraints.items():
        kind = "integer" if name in layout.INTEGER_FIELDS else "name"
        assert regex == layout.FIELD_PATTERNS[kind], name


@pytest.mark.parametrize("module", ["layout", "evaluate.protocol", "evaluate.metric", "train.recipe", "models.bf16",
                                    "simulation.policy_kinds", "evaluate.summary", "plan.plan", "report.results"])
def test_the_shared_owners_import_no_torch(module):
    code = f"import sys, grasprepro.{module}; sys.exit('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0, f"grasprepro.{module} imports torch"


def _choices(command: str, option: str) -> tuple:
    """The choices the CLI's `command` offers for `option` (the parser is built without importing the owners)."""
    from grasprepro.cli import build_parser

    parser = build_parser(command)
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    return tuple(next(a for a in sub._actions if option in a.option_strings).choices)


def test_vocabularies_the_cli_and_the_manifest_schema_spell_out_are_their_owners():
    """The command line keeps its imports light, so it writes a few choices out; each must be its owner's."""
    from grasprepro.data.download import MANIFEST_SCHEMA
    from grasprepro.data.formats import FORMATS
    from grasprepro.models.postprocess import PEAK_DISTANCE_RULES
    from grasprepro.simulation.cnn_policy import POLICY_SCALES

    assert _choices("train", "--peak-distance") == PEAK_DISTANCE_RULES
    assert _choices("simulate", "--policy-scale") == POLICY_SCALES
    entry = MANIFEST_SCHEMA["properties"]["datasets"]["additionalProperties"]["properties"]
    assert tuple(entry["format"]["enum"]) == FORMATS
