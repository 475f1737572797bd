"""`grasprepro rehearsal`: the paper presets' DAG on synthetic stand-ins, at minimal budgets and the real width."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import jsonschema
import pandas as pd
import pytest
import yaml

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data.record import check_block
from grasprepro.data.splits import SplitSettings, make_folds
from grasprepro.layout import RUN
from grasprepro.plan.plan import Plan
from grasprepro.plan.rehearsal import (
    CPU_BATCH_SIZE,
    MIN_PER_PART,
    REAL_ONLY_KEYS,
    VIEWS_PER_OBJECT,
    rehearsal_config,
    write_rehearsal,
)
from grasprepro.report.audit.data_backed import NOT_RUN, as_rehearsal
from grasprepro.report.audit.rows import CONSISTENT, NOT_CHECKABLE, NOT_COMPARABLE, AuditRow
from grasprepro.report.tables.table import Column, PaperTable
from grasprepro.report.tables.table import as_rehearsal as table_as_rehearsal

ROOT = Path(__file__).resolve().parents[2]
PAPER_PRESETS = ["paper-core.yaml", "paper.yaml"]
SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())


def original(preset: str) -> dict:
    return yaml.safe_load((ROOT / "config" / preset).read_text())


@pytest.fixture(params=PAPER_PRESETS)
def pair(request, tmp_path):
    """(original, rehearsal as written and read back, the written text) of one paper preset."""
    out = tmp_path / f"rehearsal-{request.param}"
    assert main(["rehearsal", str(ROOT / "config" / request.param), "--out", str(out)]) == 0
    return original(request.param), yaml.safe_load(out.read_text()), out.read_text()


def test_the_rehearsal_validates_against_the_schema(pair):
    _, rehearsal, _ = pair
    jsonschema.validate(rehearsal, SCHEMA)


def test_the_schema_refuses_a_rehearsal_flag_that_is_not_a_boolean(pair):
    _, rehearsal, _ = pair
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**rehearsal, "rehearsal": "yes"}, SCHEMA)


def test_every_experiment_transfer_timing_and_simulation_entry_is_kept(pair):
    paper, rehearsal, _ = pair
    for key in ("experiments", "transfer", "splits", "models", "evaluation"):
        assert rehearsal[key] == paper[key], key
    assert rehearsal["timing"]["cases"] == paper["timing"]["cases"]
    assert rehearsal["timing"]["targets"] == paper["timing"]["targets"]
    for key in ("objects", "seed", "policies", "policy_scale"):
        assert rehearsal["simulation"][key] == paper["simulation"][key], key
    assert list(rehearsal["datasets"]) == list(paper["datasets"])  # the same names: every wildcard matches
    assert Plan.from_config(rehearsal).preset.runs == Plan.from_config(paper).preset.runs


def test_the_same_number_of_simulation_chunks_one_trial_each(pair):
    paper, rehearsal, _ = pair
    chunks = -(-paper["simulation"]["trials"] // paper["simulation"]["chunk"])
    assert rehearsal["simulation"]["chunk"] == 1
    assert rehearsal["simulation"]["trials"] == chunks


def test_every_dataset_is_a_synthetic_stand_in_of_the_same_format_in_its_own_folder(pair):
    paper, rehearsal, _ = pair
    for name, block in rehearsal["datasets"].items():
        real = paper["datasets"][name]
        assert block["source"] == "synthetic" and block["format"] == real["format"]
        assert block["rehearsal"] is True  # what every result made from it records (prov_rehearsal)
        assert block["crop_size"] == real["crop_size"]
        assert block.get("jacquard_depth") == real.get("jacquard_depth")
        assert not set(REAL_ONLY_KEYS) & set(block)
        assert block["folder"] not in (name, real.get("manifest_name"))  # never the real data's folder
        if block["format"] == "jacquard":
            assert block["synthetic"]["size"] >= block["crop_size"]  # the whole image is the crop, as in the real set
        check_block(name, block)  # what `grasprepro dataset-record` accepts
    real = next(iter(paper["datasets"].items()))
    with pytest.raises(GraspReproError, match=rf"datasets.{real[0]}.rehearsal: only for source: synthetic"):
        check_block(real[0], {**real[1], "rehearsal": True})  # a real dataset is never a stand-in
    unstated = {k: v for k, v in real[1].items() if k not in ("expected_images", "min_images")}
    with pytest.raises(GraspReproError, match="state the images expected"):
        check_block(real[0], unstated)  # the real set's own checks stay
    stand_in = next(iter(rehearsal["datasets"].items()))
    with pytest.raises(GraspReproError, match=r"rehearsal: expected true or false"):
        check_block(stand_in[0], {**stand_in[1], "rehearsal": "yes"})


def _folds_of(block: dict, split: str, settings: dict) -> list[pd.DataFrame]:
    """The folds `grasprepro splits` would make of the stand-in (ids and object ids as the generator numbers them)."""
    n = block["synthetic"]["n_images"]
    ids = [f"pcd{100 + i:04d}" for i in range(n)]
    views = block["synthetic"].get("views_per_object", 1)
    objects = {image: str(i // views) for i, image in enumerate(ids)}
    return make_folds(ids, objects, SplitSettings.from_config(split, settings))


def test_every_stand_in_holds_enough_images_and_objects_for_every_split_and_fold(pair):
    paper, rehearsal, _ = pair
    uses = [(e["dataset"], s, e["folds"]) for e in paper["experiments"] for s in e["splits"]]
    uses += [(t["train_dataset"], t["split"], t["folds"]) for t in paper.get("transfer", [])]
    assert uses
    for dataset, split, folds in uses:
        frames = _folds_of(rehearsal["datasets"][dataset], split, rehearsal["splits"][split])
        for fold in folds:
            counts = frames[fold]["split"].value_counts()
            assert counts.get("train", 0) >= MIN_PER_PART and counts.get("val", 0) >= MIN_PER_PART, (dataset, split, fold)
            if rehearsal["splits"][split]["mode"] == "object":
                val_objects = frames[fold].loc[frames[fold]["split"] == "val", "object_id"].nunique()
                assert val_objects >= MIN_PER_PART


def test_an_object_wise_stand_in_has_several_views_per_object(pair):
    paper, rehearsal, _ = pair
    object_wise = {e["dataset"] for e in paper["experiments"] for s in e["splits"] if paper["splits"][s]["mode"] == "object"}
    for name in object_wise:
        assert rehearsal["datasets"][name]["synthetic"]["views_per_object"] == VIEWS_PER_OBJECT > 1


def test_minimal_budgets_but_the_real_width_and_input_sizes(pair):
    paper, rehearsal, _ = pair
    training = rehearsal["training"]
    assert (training["epochs"], training["batches_per_epoch"]) == (1, 1)
    for key in ("width_mult", "input_size", "width_target", "peak_distance", "lr", "augment"):
        assert training[key] == paper["training"][key], key
    assert training["batch_size"] == CPU_BATCH_SIZE < paper["training"]["batch_size"]
    assert training["resources"]["gpu"] == 0 and training["resources"]["threads"] == 1
    assert training["resources"]["mem_mb"] == paper["training"]["resources"]["mem_mb"]
    assert rehearsal["timing"]["repeats"] == 2 and rehearsal["timing"]["device"] == "cpu"
    assert rehearsal["models"] == paper["models"]  # GG-CNN keeps its 300 px


def test_the_rehearsal_is_labelled_and_its_header_names_each_change(pair):
    paper, rehearsal, text = pair
    assert rehearsal["preset"] == f"{paper['preset']}-rehearsal"
    assert rehearsal["rehearsal"] is True
    head = "".join(line for line in text.splitlines(keepends=True) if line.startswith("#"))
    assert "REHEARSAL" in head and "timing.device: cpu (was cuda" in head
    for name, block in paper["datasets"].items():
        for key in REAL_ONLY_KEYS:
            if key in block:
                assert re.search(rf"datasets\.{name}: .*{key} .*dropped", head), (name, key)


def test_a_rehearsal_of_a_rehearsal_and_a_missing_key_are_errors_naming_file_and_key(tmp_path):
    paper = original("paper-core.yaml")
    twice = rehearsal_config(paper, "config/paper-core.yaml").config
    with pytest.raises(GraspReproError, match=r"x\.yaml: rehearsal"):
        rehearsal_config(twice, "x.yaml")
    broken = {**paper, "training": {k: v for k, v in paper["training"].items() if k != "epochs"}}
    with pytest.raises(GraspReproError, match=r"x\.yaml: config: key training\.epochs missing"):
        rehearsal_config(broken, "x.yaml")
    with pytest.raises(GraspReproError, match="nope.yaml"):
        write_rehearsal(tmp_path / "nope.yaml", tmp_path / "out.yaml")


def _row(verdict: str, why: str = "fits", data: str = "real", **extra) -> AuditRow:
    return AuditRow("t2.grattnet.cornell", "accuracy", 97.7, 97.5, (96.0, 98.5), verdict, why, data, **extra)


def test_the_audit_gives_no_verdict_from_a_rehearsal_and_says_why():
    rows = as_rehearsal([_row(CONSISTENT), _row(NOT_COMPARABLE, "data source: synthetic", "synthetic", mismatches=("data_source",)),
                         _row(NOT_CHECKABLE, f"{NOT_RUN}: no Cornell run", "none")])
    consistent, synthetic, not_run = rows
    assert consistent.verdict == NOT_COMPARABLE and consistent.why.startswith("rehearsal")
    assert consistent.mismatches == ("rehearsal",) and "rehearsal" in consistent.verdict_text
    assert synthetic.mismatches == ("rehearsal", "data_source") and synthetic.data == "rehearsal (synthetic)"
    assert not_run.verdict == NOT_CHECKABLE and not_run.data == "rehearsal (none)"


def test_a_rehearsal_table_marks_every_row_and_its_caption():
    frame = pd.DataFrame({"data": ["synthetic", "synthetic"], "status": [RUN, RUN], "acc": [97.0, 96.0]})
    table = PaperTable("table2", "Accuracy", frame, (Column("acc", lambda r: f"{r['acc']:.1f}", reproduced=True),))
    marked = table_as_rehearsal(table)
    assert list(marked.frame["data"]) == ["rehearsal (synthetic)"] * 2
    assert list(marked.display().columns) == ["acc (rehearsal, synthetic)"]
    assert "REHEARSAL. SYNTHETIC DATA." in marked.latex()
    assert marked.all_notes()[0].startswith("REHEARSAL")
    assert list(table.display().columns) == ["acc (synthetic)"]  # the original is untouched


# --------------------------------------------------------------------------- the DAG itself (slow: dry runs)


def job_stats(text: str) -> dict[str, int]:
    """Rule -> jobs from the last "Job stats" table of `snakemake -n`."""
    block = text.rsplit("Job stats:", 1)[1]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", block, re.M) if m[1] != "total"}


def dry_run(cwd: Path, configfile: Path) -> dict[str, int]:
    cmd = [sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--workflow-profile", "none", "--configfile", str(configfile)]
    result = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=1200)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return job_stats(result.stdout)


@pytest.mark.slow
def test_the_paper_core_rehearsal_has_the_originals_jobs_with_synthesis_for_fetching(tmp_path):
    from test_config_reaches_commands import workflow_copy

    (tmp_path / "wf").mkdir()
    cwd = workflow_copy(tmp_path / "wf")
    write_rehearsal(cwd / "config/paper-core.yaml", tmp_path / "rehearsal.yaml")
    paper, rehearsal = dry_run(cwd, cwd / "config/paper-core.yaml"), dry_run(cwd, tmp_path / "rehearsal.yaml")
    fetched = paper.pop("fetch_dataset")
    assert rehearsal.pop("synth_dataset") == fetched == 3
    assert rehearsal == paper and paper["train"] == 12


def test_tables_of_a_rehearsal_say_rehearsal_in_every_row_and_the_audit_gives_no_verdict(tmp_path, capsys):
    import resultfiles as rf

    from grasprepro.layout import TABLE_NAMES
    from grasprepro.paper.claims import load_claims
    from grasprepro.report.audit.data_backed import audit_data_backed
    from grasprepro.report.results import discover_inputs, load_results

    claims_file = ROOT / "paper_tables/claims.yaml"
    results = rf.write_preset(tmp_path / "res")  # real-looking results: as they are, some rows get a verdict
    backed = audit_data_backed(load_claims(claims_file), load_results(discover_inputs(results)))
    assert {r.verdict for r in backed} & {"consistent", "inconsistent"}
    out = tmp_path / "out"
    command = ["tables", "--results", str(results), "--claims", str(claims_file), "--out", str(out), "--n-max", "2000",
               "--rehearsal"]
    # the preset says rehearsal, the results' provenance does not: an error, not a relabelling
    assert main(command) == 2 and "no result's provenance names a rehearsal's stand-in" in capsys.readouterr().err
    # the same numbers, their accuracy rows recording a rehearsal's stand-ins: the provenance decides
    accuracy = results / "evaluate" / "accuracy.csv"
    frame = pd.read_csv(accuracy, keep_default_na=False)
    frame.loc[0, "prov_rehearsal"] = True  # one row of a stand-in among real ones: two presets' results mixed
    frame.to_csv(accuracy, index=False)
    assert main(command[:-1]) == 2 and "rows of a rehearsal's stand-ins and of other datasets mixed" in capsys.readouterr().err
    frame["prov_rehearsal"] = True
    frame.to_csv(accuracy, index=False)
    code = main(command[:-1])
    assert code == 0, capsys.readouterr().err
    audit = pd.read_csv(out / "audit.csv", keep_default_na=False)
    measured = audit[audit["basis"] == "measured"]
    assert len(measured) > 10
    assert set(measured["verdict"]) <= {NOT_COMPARABLE, NOT_CHECKABLE}
    assert measured["data"].str.startswith("rehearsal").all()
    assert measured.loc[measured["verdict"] == NOT_COMPARABLE, "why"].str.startswith("rehearsal").all()
    for name in TABLE_NAMES:
        frame = pd.read_csv(out / "paper_tables" / f"{name}.csv", keep_default_na=False)
        if "data" in frame and len(frame):
            shown = frame.loc[frame["data"] != "", "data"]
            assert shown.str.startswith("rehearsal").all(), name
        assert (out / "paper_tables" / f"{name}.notes.txt").read_text().startswith("REHEARSAL"), name
