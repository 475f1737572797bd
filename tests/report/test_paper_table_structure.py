"""The rendered Tables 2-5 hold every row and column of the paper's tables (paper_tables/structure.yaml).

Result files with every row of the paper preset's rehearsal (tests/preset_results.py: each dataset, split,
model and kernel combination, transfer pair, timing case, policy and number of objects; one fold and seed
per row, since the folds and seeds a row averages add no row or column) are rendered by
``grasprepro tables --rehearsal``, the command of the ``paper_tables`` rule. The comparison
(:func:`grasprepro.report.paper_structure.structure_gaps`) must find nothing missing, and must name the paper row
when one row of the inputs is taken away. No training, no network.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest
import resultfiles as rf
import yaml
from preset_results import one_run_per_row, write_preset_results
from test_claims import PAPER

from grasprepro import GraspReproError, layout
from grasprepro.cli import main
from grasprepro.evaluate.summary import BASELINE
from grasprepro.layout import FIGURE_NAMES
from grasprepro.paper.claims import load_claims
from grasprepro.plan.rehearsal import rehearsal_config
from grasprepro.report.audit.data_backed import as_rehearsal, audit_data_backed
from grasprepro.report.audit.data_free import audit_data_free
from grasprepro.report.audit.report import merge_audit_rows
from grasprepro.report.audit.rows import NOT_CHECKABLE, NOT_COMPARABLE
from grasprepro.report.paper_structure import load_structure, quotes_missing_from_text, read_rendered, structure_gaps
from grasprepro.report.results import discover_inputs, load_results
from grasprepro.report.tables.table import PAPER_COLUMNS
from grasprepro.report.tables.write import paper_tables
from grasprepro.yamlfile import read_yaml

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = ROOT / "paper_tables" / "claims.yaml"
STRUCTURE = ROOT / "paper_tables" / "structure.yaml"


@pytest.fixture(scope="module")
def claims():
    return load_claims(CLAIMS)


@pytest.fixture(scope="module")
def structure(claims):
    return load_structure(STRUCTURE, claims)


@pytest.fixture(scope="module")
def preset() -> dict:
    """The rehearsal of config/paper.yaml, one run per row."""
    return one_run_per_row(rehearsal_config(read_yaml(ROOT / "config" / "paper.yaml"), "config/paper.yaml").config)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory, preset) -> tuple[Path, Path]:
    """(results folder, output folder) after `grasprepro tables --rehearsal` on the preset-shaped results."""
    root = tmp_path_factory.mktemp("paper-shape")
    results = write_preset_results(root, preset)
    out = root / "out"
    code = main(["tables", "--results", str(results), "--claims", str(CLAIMS), "--out", str(out), "--n-max", "2000",
                 "--rehearsal"])
    assert code == 0
    return results, out


@pytest.fixture(scope="module")
def loaded(rendered):
    return load_results(discover_inputs(rendered[0]))


@pytest.fixture(scope="module")
def audit(loaded, claims):
    """The rehearsal's audit rows (the tables' notes and paired rows read them; no paper row depends on them)."""
    return merge_audit_rows(claims, audit_data_free(claims, rf.known_counter, n_max=200),
                            as_rehearsal(audit_data_backed(claims, loaded)))


def frames_of(results, claims, audit) -> dict[str, pd.DataFrame]:
    """Every table's CSV frame, rendered from `results` in memory."""
    return {t.name: t.frame for t in paper_tables(results, claims, audit)}


# --------------------------------------------------------------------------- the structure file


@pytest.mark.skipif(not PAPER.exists(), reason=f"paper text not found at {PAPER} (set GRASPREPRO_PAPER_TEXT)")
def test_every_sentence_the_structure_quotes_is_the_papers(structure):
    assert quotes_missing_from_text(structure, PAPER.read_text(encoding="utf-8")) == []
    for table in structure:
        for column in table.columns:
            assert column.sources, (table.paper, column.id)


def test_the_rows_follow_from_the_claims(structure):
    rows = {t.paper: [r.describe() for r in t.rows] for t in structure}
    assert rows == {
        "Table 2": ["GR-AttNet 3x3+7x7 on cornell", "GR-AttNet 3x3+7x7 on jacquard", "GR-AttNet 5x5+7x7 on cornell",
                    "GR-AttNet 5x5+7x7 on jacquard"],
        "Table 3": ["GR-AttNet 3x3+7x7 on cornell", "GR-CNN on cornell", "GG-CNN on cornell"],
        "Table 4": ["GR-AttNet on jacquard", "GR-CNN on jacquard"],
        "Table 5": [f"GR-AttNet, {n} object{'s' * (n > 1)}" for n in (1, 5, 10, 15)],
    }
    table2 = structure[0]
    assert [r.claim_ids for r in table2.rows] == [("t2.grattnet.k3-7.cornell.acc",), (), (),
                                                  ("t2.grattnet.k5-7.jacquard.acc",)]


def test_columns_name_their_claims_or_their_sentence(structure):
    columns = {t.paper: {c.id: c for c in t.columns} for t in structure}
    assert columns["Table 4"]["time_kernel"].claim_ids == ("t4.grcnn.time.reported",)
    assert columns["Table 2"]["validation_loss"].basis == "assumed"
    assert "mean squared error" in columns["Table 2"]["validation_loss"].sources[0]
    assert set(columns["Table 5"]) == {"trials", "attempts", "slippage", "occlusion", "recognition", "success_rate",
                                       "interval"}


def test_a_bad_structure_file_names_the_table_and_key(tmp_path, claims):
    good = read_yaml(STRUCTURE)
    cases = [({"id": "mse"}, "columns\\[0\\]: key 'id': 'mse' is not one of grasprepro.report.tables.table.PAPER_COLUMNS"),
             ({"from_claims": {"checks": ["simulation"]}},
              "columns\\[0\\]: key 'from_claims': no claim of Table 2 matches")]
    for change, message in cases:
        broken = copy.deepcopy(good)
        broken["tables"][0]["columns"][0].update(change)
        path = tmp_path / "structure.yaml"
        path.write_text(yaml.safe_dump(broken, allow_unicode=True))
        with pytest.raises(GraspReproError, match=rf"structure\.yaml: tables\[0\] \(Table 2\): {message}"):
            load_structure(path, claims)


# --------------------------------------------------------------------------- the rendered tables


def test_the_results_hold_every_row_of_the_preset(rendered, preset):
    tables = rendered[1] / "paper_tables"
    table3 = pd.read_csv(tables / "table3.csv", keep_default_na=False)
    wanted = {(s, m) for e in preset["experiments"] if e["dataset"] == "cornell" for s in e["splits"]
              for m in e["models"] + [BASELINE]}
    assert set(zip(table3["split"], table3["model"])) == wanted
    table4 = pd.read_csv(tables / "table4.csv", keep_default_na=False)
    assert set(table4["model"]) == {m for e in preset["experiments"] if e["dataset"] == "jacquard"
                                    for m in e["models"] + [BASELINE]}
    table5 = pd.read_csv(tables / "table5.csv", keep_default_na=False)
    sim = preset["simulation"]
    assert set(zip(table5["policy"], table5["objects"])) == {(p, n) for p in sim["policies"] for n in sim["objects"]}
    multi = pd.read_csv(tables / "table3_multi.csv", keep_default_na=False)
    assert set(multi["model"]) == {m for t in preset["transfer"] for m in t["models"] + [BASELINE]}


def test_the_rendered_tables_hold_every_row_and_column_of_the_papers(rendered, structure):
    frames = read_rendered(rendered[1] / "paper_tables", structure)
    assert set(frames) == {t.harness for t in structure}
    assert structure_gaps(structure, frames) == []
    for name, frame in frames.items():
        shown = frame.loc[frame["data"] != "", "data"]
        assert len(shown) and shown.str.startswith("rehearsal").all(), name


def test_the_in_memory_frames_agree(loaded, claims, audit, structure):
    assert structure_gaps(structure, frames_of(loaded, claims, audit)) == []


def test_removing_one_run_row_names_the_missing_paper_row(loaded, claims, audit, structure):
    acc = loaded.accuracy
    gone = (acc["model"] == "grattnet-5-7") & (acc["train_dataset"] == "jacquard")
    assert gone.any()
    fewer = replace(loaded, accuracy=acc[~gone].reset_index(drop=True))
    assert structure_gaps(structure, frames_of(fewer, claims, audit)) == [
        "Table 2 (table2): row GR-AttNet 5x5+7x7 on jacquard (claims: t2.grattnet.k5-7.jacquard.acc): no rendered row"]


def test_removing_one_number_of_objects_names_the_missing_paper_row(loaded, claims, audit, structure):
    sim = loaded.simulation
    fewer = replace(loaded, simulation=sim[sim["objects"] != 15].reset_index(drop=True))
    assert structure_gaps(structure, frames_of(fewer, claims, audit)) == [
        "Table 5 (table5): row GR-AttNet, 15 objects (claims: t5.sim.15obj.success): no rendered row"]


def test_an_empty_or_absent_column_is_named(loaded, claims, audit, structure):
    no_curves = replace(loaded, curves=loaded.curves.iloc[0:0])
    gaps = structure_gaps(structure, frames_of(no_curves, claims, audit))
    assert len(gaps) == 4 and all("column 'mean squared error' (val_loss_best_mean) empty" in g for g in gaps)
    assert gaps[1].startswith("Table 2 (table2): row GR-AttNet 3x3+7x7 on jacquard:")
    frames = frames_of(loaded, claims, audit)
    frames["table5"] = frames["table5"].drop(columns=list(PAPER_COLUMNS["slippage"]))
    assert structure_gaps(structure, frames) == ["Table 5 (table5): column 'Slippage times' absent (no field slippage)"]


# --------------------------------------------------------------------------- figures, audit, report


def test_the_figures_and_the_audit_render(rendered, claims):
    out = rendered[1]
    for name in FIGURE_NAMES:
        for suffix in ("png", "pdf"):
            assert (out / "figures" / f"{name}.{suffix}").stat().st_size > 0, (name, suffix)
    audit = pd.read_csv(out / "audit.csv", keep_default_na=False)
    assert set(audit["claim_id"]) == {c.id for c in claims}
    measured = audit[audit["basis"] == "measured"]
    assert len(measured) > 10 and set(measured["verdict"]) <= {NOT_COMPARABLE, NOT_CHECKABLE}
    assert measured["data"].str.startswith("rehearsal").all()
    assert (out / "audit.md").stat().st_size > 0


def test_the_html_report_shows_every_paper_table(structure):
    """`snakemake --report` shows the files the plan marks shown (common.smk wraps them in report(...)): each table's
    CSV and each figure's PNG (made from layout.TABLE_NAMES and FIGURE_NAMES), each with its caption."""
    import yaml

    from grasprepro.plan.plan import Plan

    outputs = Plan.from_config(yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text())).rule("paper_tables").outputs
    for name in layout.TABLE_NAMES:
        assert outputs[name].shown.caption == f"workflow/report/{name}.rst", name
        assert outputs[f"{name}_tex"].shown is None and outputs[f"{name}_notes"].shown is None
    for name in layout.FIGURE_NAMES:
        assert outputs[f"{name}_png"].shown.caption == f"workflow/report/fig_{name}.rst" and outputs[f"{name}_pdf"].shown is None
    assert layout.FIGURE_FORMATS[0] == "png"
    for table in structure:
        assert table.harness in layout.TABLE_NAMES, table.harness
        assert (ROOT / "workflow" / "report" / f"{table.harness}.rst").read_text().strip(), table.harness
    for name in FIGURE_NAMES:
        assert (ROOT / "workflow" / "report" / f"fig_{name}.rst").read_text().strip(), name