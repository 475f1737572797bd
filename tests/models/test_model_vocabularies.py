"""Each vocabulary has one owner: the schema, claims.py and the audit are checked against it, and the model
specs the workflow builds its DAG from need no torch."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import yaml

from grasprepro.data.formats import FORMATS
from grasprepro.grasp import WIDTH_SCALE
from grasprepro.models.configs import GATES, GRATTNET_VARIANTS, VARIANTS
from grasprepro.models.spec import ARCHITECTURES, MODEL_SETTINGS, SPEC_KEYS
from grasprepro.paper import claims
from grasprepro.plan.resources import KEYS, RULES

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())


def test_the_schema_lists_the_owners_vocabularies():
    model = SCHEMA["properties"]["models"]["additionalProperties"]["properties"]
    assert tuple(model["name"]["enum"]) == ARCHITECTURES
    assert tuple(model["variant"]["enum"]) == VARIANTS
    assert tuple(model["gate"]["enum"]) == GATES
    assert set(model) == set(SPEC_KEYS) | set(MODEL_SETTINGS)
    dataset = SCHEMA["properties"]["datasets"]["additionalProperties"]["properties"]
    assert tuple(dataset["format"]["enum"]) == FORMATS


def test_the_timing_bench_uses_the_formats_owner():
    from grasprepro.timing import bench

    assert bench.FORMATS is FORMATS and set(bench.SYNTHETIC_SHAPES) == set(FORMATS)


def test_the_schema_lists_the_split_modes_and_the_sources_of_their_owners():
    from grasprepro.data.splits import SPLIT_MODES
    from grasprepro.provenance import SOURCES

    split = SCHEMA["properties"]["splits"]["additionalProperties"]["properties"]
    assert tuple(split["mode"]["enum"]) == SPLIT_MODES
    dataset = SCHEMA["properties"]["datasets"]["additionalProperties"]["properties"]
    assert tuple(dataset["source"]["enum"]) == SOURCES


def test_the_schema_checks_the_evaluation_resources_keys():
    """The schema is the one check of evaluation.resources (grasprepro.plan.resources owns its rules and keys)."""
    block = SCHEMA["properties"]["evaluation"]["properties"]["resources"]
    assert block["additionalProperties"] is False and tuple(block["properties"]) == RULES
    entry = SCHEMA["definitions"]["evaluation_resources"]
    assert entry["additionalProperties"] is False and tuple(entry["properties"]) == KEYS


def test_claims_use_the_owners_vocabularies():
    assert claims.MODELS == frozenset(ARCHITECTURES) | {claims.NO_MODEL}  # "-": a claim about a dataset or protocol
    assert claims.VARIANTS == frozenset(VARIANTS)
    assert set(claims.CLAIM_FORMATS.values()) <= set(FORMATS)


def test_the_audit_counts_the_variants_blocks_of_their_presets():
    from grasprepro.report.audit.rows import VARIANT_BLOCKS

    assert VARIANT_BLOCKS == {"paper": 5, "released": 3}
    assert VARIANT_BLOCKS == {name: preset.residual_blocks for name, preset in GRATTNET_VARIANTS.items()}


def test_the_results_order_every_architecture():
    from grasprepro.evaluate.accuracy import BASELINE_ARCHITECTURE
    from grasprepro.report.results import ARCHITECTURE_ORDER

    assert set(ARCHITECTURE_ORDER) == {*ARCHITECTURES, BASELINE_ARCHITECTURE}


def test_one_width_scale():
    from grasprepro.models.postprocess import PostSettings

    assert PostSettings().width_scale == WIDTH_SCALE == 150.0
    places = [f"{p.relative_to(ROOT)}:{i}" for p in sorted((ROOT / "src").rglob("*.py"))
              for i, line in enumerate(p.read_text().splitlines(), 1) if re.search(r"=\s*150\.0\b", line)]
    assert len(places) == 1 and places[0].startswith("src/grasprepro/grasp.py:"), places


def test_the_variants_are_written_once():
    """The variant vocabulary and its block counts live in grasprepro.models.spec alone."""
    def names_both(line: str) -> bool:
        return all(re.search(rf"""["']{name}["']""", line) for name in VARIANTS)

    places = [f"{p.relative_to(ROOT)}:{i}" for p in sorted((ROOT / "src").rglob("*.py"))
              for i, line in enumerate(p.read_text().splitlines(), 1) if names_both(line)]
    assert places == [], places


def test_specs_and_model_configs_need_no_torch():
    code = ("import sys\n"
            "from grasprepro.models.spec import ModelSpec\n"
            "import grasprepro.models\n"
            "spec = ModelSpec.from_config({'name': 'grattnet', 'kernels': [5, 7], 'variant': 'released'}, 0.5)\n"
            "assert spec.config().residual_blocks == 3\n"
            "print('torch' in sys.modules)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"


def test_a_preset_read_outside_the_workflow_is_checked_by_the_schema(tmp_path, capsys):
    """`grasprepro cost` reads presets itself: the schema checks their keys there too, naming the key."""
    from grasprepro.cli import main

    config = yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text())
    model = next(iter(config["models"]))
    config["models"][model]["depth"] = 3
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(config))
    assert main(["cost", str(tmp_path / "bad.yaml"), "--overheads", "none"]) == 2
    err = capsys.readouterr().err
    assert f"models.{model}" in err and "'depth'" in err
