"""Result loading (strict, provenance included), Tables 2-5, their notes and the `tables` CLI.

The result files are written by tests/resultfiles.py in the workflow's layout; every expected
number below follows by hand from its designs (which images each model gets wrong).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest
import resultfiles as rf
import yaml

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.evaluate.accuracy import accuracy_rows
from grasprepro.evaluate.summary import BASELINE, EvaluationSummary
from grasprepro.layout import FIGURE_NAMES, TABLE_NAMES
from grasprepro.paper.claims import load_claims
from grasprepro.report.audit.data_backed import NOT_RUN, audit_data_backed
from grasprepro.report.audit.data_free import audit_data_free
from grasprepro.report.audit.report import merge_audit_rows
from grasprepro.report.results import (
    discover_inputs,
    load_accuracy,
    load_per_image,
    load_results,
    load_simulation,
    load_timing,
    load_training_metrics,
    pooled_accuracy,
    run_identity,
)
from grasprepro.report.tables.format import latex_escape
from grasprepro.report.tables.simulation import table5
from grasprepro.report.tables.table import write_table
from grasprepro.report.tables.write import paper_tables

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = ROOT / "paper_tables" / "claims.yaml"
from resultfiles import known_counter, wilson_pct  # noqa: E402


@pytest.fixture(scope="module")
def claims():
    return load_claims(CLAIMS)


@pytest.fixture(scope="module")
def real_dir(tmp_path_factory) -> Path:
    return rf.write_preset(tmp_path_factory.mktemp("real"))


@pytest.fixture(scope="module")
def real(real_dir):
    return load_results(discover_inputs(real_dir))


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return load_results(discover_inputs(rf.write_preset(tmp_path_factory.mktemp("syn"), synthetic=True)))


@pytest.fixture(scope="module")
def free_rows(claims):
    return audit_data_free(claims, known_counter)


def audit_of(results, claims, free_rows):
    return merge_audit_rows(claims, free_rows, audit_data_backed(claims, results))


def tables_of(results, claims, free_rows) -> dict:
    return {t.name: t for t in paper_tables(results, claims, audit_of(results, claims, free_rows))}


# --------------------------------------------------------------------------- accuracy.csv rows from the summaries


def test_accuracy_rows_of_an_evaluation_summary(tmp_path):
    summary = rf.write_evaluation(tmp_path, "grattnet-3-7", rf.CORNELL, rf.CORNELL, rf.CORNELL_WRONG["grattnet-3-7"],
                                  {"val": 20, "test": 10}, fold=1, device="cuda")
    rows = {(r["checkpoint"], r["part"]): r for r in accuracy_rows(EvaluationSummary.from_dict(summary))}
    assert sorted(rows) == [("best", "test"), ("best", "val"), ("last", "test"), ("last", "val")]
    best_val = rows[("best", "val")]
    assert (best_val["n"], best_val["correct"], best_val["accuracy"]) == (20, 19, 0.95)  # fold 1 misses image 0
    assert rows[("last", "test")]["correct"] == 7
    assert best_val["epoch"] == 3 and rows[("last", "val")]["epoch"] == 5
    assert best_val["architecture"] == "grattnet" and json.loads(best_val["model_spec"])["kernels"] == [3, 7]
    assert best_val["parameters_full_width"] == 2_864_516 and best_val["transfer"] is False
    assert (best_val["train_source"], best_val["eval_source"], best_val["eval_images"]) == ("download", "download", 885)
    assert best_val["prov_synthetic"] is False and best_val["prov_device"] == "cuda"
    assert best_val["prov_device_name"] == rf.GPU_NAME and best_val["prov_weights"].startswith("sha256:")
    assert best_val["prov_train_datasets"] == "cornell[download, 885 images, split image-5fold]"
    assert json.loads(best_val["metric"]) == {"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30.0}
    assert best_val["min_distance"] == 20 and best_val["width_target"] == "public"


def test_accuracy_rows_of_the_centre_baseline(tmp_path):
    summary = rf.write_evaluation(tmp_path, BASELINE, rf.CORNELL, rf.CORNELL, rf.CORNELL_BASELINE_WRONG,
                                  {"val": 20, "test": 10})
    rows = accuracy_rows(EvaluationSummary.from_dict(summary))
    assert [(r["checkpoint"], r["part"], r["correct"]) for r in rows] == [("none", "val", 5), ("none", "test", 2)]
    assert {r["architecture"] for r in rows} == {"baseline"} and {r["model_spec"] for r in rows} == {""}
    assert {(r["parameters"], r["epoch"], r["min_distance"], r["width_target"]) for r in rows} == {(0, 0, "", "")}


def test_synthetic_comes_from_the_provenance_sources_not_from_names(tmp_path):
    wrong = rf.MULTI_WRONG
    trained_on_synthetic = rf.write_evaluation(tmp_path, "grattnet-3-7", rf.CORNELL_SYN, rf.MULTI, wrong, {"test": 24})
    rows = accuracy_rows(EvaluationSummary.from_dict(trained_on_synthetic))
    assert {r["prov_synthetic"] for r in rows} == {True}  # evaluated on real images
    assert {r["transfer"] for r in rows} == {True}
    misleading = rf.Dataset("synthetic-looking-name", "cornell", "download", 885)
    real_data = rf.write_evaluation(tmp_path, "grcnn", misleading, misleading, rf.CORNELL_WRONG["grcnn"],
                                    {"val": 20, "test": 10})
    assert {r["prov_synthetic"] for r in accuracy_rows(EvaluationSummary.from_dict(real_data))} == {False}


def test_accuracy_rows_refuse_old_or_ambiguous_summaries(tmp_path):
    summary = rf.write_evaluation(tmp_path, "grcnn", rf.CORNELL, rf.CORNELL, rf.CORNELL_WRONG["grcnn"],
                                  {"val": 20, "test": 10})
    old = {k: v for k, v in summary.items() if k != "provenance"}
    with pytest.raises(GraspReproError, match=r"eval-cornell.json: evaluation summary lacks \['provenance'\]"):
        EvaluationSummary.from_dict(old, "runs/eval-cornell.json")
    two = json.loads(json.dumps(summary))
    two["provenance"]["best"]["datasets"].append(dict(two["provenance"]["best"]["datasets"][1], name="other"))
    with pytest.raises(GraspReproError, match=r"s.json: provenance names 2 evaluate dataset\(s\), expected one"):
        accuracy_rows(EvaluationSummary.from_dict(two), "s.json")
    bad_source = json.loads(json.dumps(summary))
    bad_source["provenance"]["last"]["datasets"][0]["source"] = "internet"
    with pytest.raises(GraspReproError, match=r"source must be one of"):
        accuracy_rows(EvaluationSummary.from_dict(bad_source), "s.json")
    standalone = EvaluationSummary.from_dict({**summary, "run": None})
    with pytest.raises(GraspReproError, match=r"s.json: evaluation summary has no run"):
        accuracy_rows(standalone, "s.json")


# --------------------------------------------------------------------------- strict loaders


def test_accuracy_loader_names_file_and_missing_column(tmp_path):
    path = rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False, simulation=False) / "evaluate" / "accuracy.csv"
    pd.read_csv(path).drop(columns=["correct"]).to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=rf"{re.escape(str(path))}: accuracy table: missing column\(s\) \['correct'\]"):
        load_accuracy(path)


@pytest.mark.parametrize(
    ("column", "value", "message"),
    [("accuracy", 1.5, r"line 4: column 'accuracy': expected a number >= 0.0 <= 1.0, got 1.5"),
     ("part", "train", r"line 4: column 'part': expected one of \['val', 'test'\], got 'train'"),
     ("checkpoint", "middle", r"line 4: column 'checkpoint'"),
     ("prov_synthetic", "maybe", r"line 4: column 'prov_synthetic': expected True or False"),
     ("transfer", "perhaps", r"line 4: column 'transfer'"),
     ("fold", -1, r"line 4: column 'fold': expected an integer >= 0"),
     ("n", 0, r"line 4: column 'n': expected an integer >= 1"),
     ("correct", 99, r"line 4: column 'correct': 99 exceeds n=20")],
)
def test_accuracy_loader_names_the_bad_line(tmp_path, column, value, message):
    path = rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False, simulation=False) / "evaluate" / "accuracy.csv"
    frame = pd.read_csv(path)
    frame[column] = frame[column].astype(object)
    frame.loc[2, column] = value  # line 4: header, then rows 0 and 1
    frame.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=re.escape(str(path)) + ".*" + message):
        load_accuracy(path)


def test_accuracy_loader_refuses_a_repeated_run_and_empty_files(tmp_path):
    path = rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False, simulation=False) / "evaluate" / "accuracy.csv"
    frame = pd.read_csv(path)
    pd.concat([frame, frame.iloc[[1]]]).to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=rf"line {len(frame) + 2}: a second row for the same run"):
        load_accuracy(path)
    frame.iloc[:0].to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="header but no rows"):
        load_accuracy(path)
    path.write_text("")
    with pytest.raises(GraspReproError, match="empty"):
        load_accuracy(path)
    with pytest.raises(GraspReproError, match="accuracy table not found"):
        load_accuracy(tmp_path / "absent.csv")


def test_timing_loader_names_file_and_key(tmp_path):
    path = rf.write_timing(tmp_path, "grcnn", 10.0, 120.0, 190.0, images=rf.CORNELL)
    good = json.loads(path.read_text())
    assert path == tmp_path / "timing" / "cornell" / "grcnn.json"
    for change, message in [
        ({"pipeline_ms_median": None}, r"grcnn.json: timing: missing key\(s\) \['pipeline_ms_median'\]"),
        ({"forward_ms_median": -1.0}, r"grcnn.json: key 'forward_ms_median': expected a positive finite number, got -1.0"),
        ({"gflop": "lots"}, r"grcnn.json: key 'gflop'"),
        ({"provenance": {}}, r"grcnn.json: provenance: no provenance block"),
        ({"provenance": dict(good["provenance"], colour="red")}, r"grcnn.json: provenance: unknown provenance key"),
        # a block without a field is an error naming it, never a default (no device read as the CPU)
        ({"provenance": {k: v for k, v in good["provenance"].items() if k != "device"}},
         r"grcnn.json: provenance: missing provenance key\(s\) \['device'\]"),
        ({"provenance": dict(good["provenance"], weights_origin="")}, r"grcnn.json: provenance: weights_origin is empty"),
        ({"provenance": dict(good["provenance"], datasets=[{"role": "images", "name": "c"}])},
         r"grcnn.json: provenance: datasets\[0\]: expected the keys"),
        ({"valid": None}, r"grcnn.json: key 'valid': expected true or false"),
    ]:
        data = dict(good, **change)
        if change.get("pipeline_ms_median", 0) is None:
            del data["pipeline_ms_median"]
        path.write_text(json.dumps(data))
        with pytest.raises(GraspReproError, match=message):
            load_timing([path])
    path.write_text("{not json")
    with pytest.raises(GraspReproError, match="grcnn.json: not valid JSON"):
        load_timing([path])
    with pytest.raises(GraspReproError, match="timing file not found"):
        load_timing([tmp_path / "none.json"])


def test_timing_loader_reads_conditions_from_provenance(tmp_path):
    paths = [rf.write_timing(tmp_path, "grcnn", 10.0, 120.0, 190.0, images=rf.CORNELL, device="cpu", trained=False),
             rf.write_timing(tmp_path, "ggcnn", 2.0, 30.0, 60.0, images=None, device="cuda")]
    frame = load_timing(paths).set_index("model")
    assert frame.loc["grcnn", ["device_class", "trained", "synthetic", "images_format", "weights"]].tolist() == [
        "cpu", False, False, "cornell", "untrained"]
    assert frame.loc["ggcnn", ["device_class", "trained", "synthetic", "images_source"]].tolist() == [
        "gpu", True, True, "synthetic"]  # trained on real cornell, timed on the bench's synthetic images
    assert frame.loc["grcnn", "forward_ms_median"] == 10.0 and frame.loc["ggcnn", "architecture"] == "ggcnn"
    twice = rf.write_timing(tmp_path / "again", "grcnn", 11.0, 121.0, 191.0, images=rf.CORNELL)
    with pytest.raises(GraspReproError, match=r"a second timing file for 'grcnn' on 'cornell'"):
        load_timing([paths[0], twice])


def test_a_policy_of_released_weights_stays_released_in_the_summary(tmp_path):
    record = rf.policy_record("grattnet", rf.CORNELL, "grattnet-3-7")
    source = "example/GR-AttNet@0000000:weights/best.pt sha256:00"
    for block in (record["provenance"], *record["runs"]):
        block.update(weights_origin="released", weights_source=source)
    sim = load_simulation(rf.write_simulation(tmp_path, {"grattnet-3-7": record}))
    assert set(sim["weights_origin"]) == {"released"} and set(sim["prov_weights_source"]) == {source}


def test_simulation_loader(tmp_path):
    path = rf.write_simulation(tmp_path, {"grattnet-3-7": rf.policy_record("grattnet", rf.CORNELL, "grattnet-3-7")})
    sim = load_simulation(path)
    assert sim["objects"].tolist() == [1, 5, 10, 15] and sim["attempts"].tolist() == [64, 300, 640, 1500]
    for (_, _, _, attempts, successes), row in zip(rf.SIM_ROWS, sim.to_dict("records")):
        assert row["success_rate_pct"] == pytest.approx(100 * successes / attempts)
        assert (row["ci95_lo_pct"], row["ci95_hi_pct"]) == pytest.approx(wilson_pct(successes, attempts), abs=1e-9)
    assert sim["slippage"].tolist()[0] == 6 and sim["prov_synthetic"].tolist() == [False] * 4
    assert set(sim["prov_train_datasets"]) == {"cornell[download, 885 images]"}
    assert set(sim["weights_origin"]) == {"trained_here"}
    frame = pd.read_csv(path)
    bad = frame.astype({"prov_synthetic": object})
    bad.loc[1, "prov_synthetic"] = "maybe"
    bad.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=r"summary.csv: line 3: column 'prov_synthetic'"):
        load_simulation(path)
    frame.drop(columns=["policy_architecture"]).to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=r"simulation summary: missing column\(s\) \['policy_architecture'\]"):
        load_simulation(path)
    pd.concat([frame, frame.iloc[[0]]]).to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=r"line 6: a second row for objects=1, policy='grattnet-3-7'"):
        load_simulation(path)
    frame.iloc[:0].to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="header but no rows"):
        load_simulation(path)


def test_metrics_loader_and_run_identity(tmp_path):
    path = rf.write_metrics(tmp_path, rf.CORNELL, "grattnet-3-7", 1, seed=4)
    assert run_identity(path) == {"dataset": "cornell", "split": "image-5fold", "model": "grattnet-3-7", "fold": 1,
                                  "seed": 4}
    curves = load_training_metrics([path])
    assert list(curves["epoch"]) == [1, 2, 3, 4, 5] and curves["val_accuracy"].tolist()[2] == pytest.approx(0.95)
    with pytest.raises(GraspReproError, match="not a run's metrics file"):
        load_training_metrics([tmp_path / "metrics.csv"])
    frame = pd.read_csv(path)
    frame.loc[3, "val_accuracy"] = 1.2
    frame.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=r"metrics.csv: line 5: column 'val_accuracy'"):
        load_training_metrics([path])
    frame.assign(epoch=[1, 2, 2, 3, 4], val_accuracy=0.5).to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="repeated epochs"):
        load_training_metrics([path])
    frame.iloc[:0].to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="header but no epochs"):
        load_training_metrics([path])


def test_per_image_loader(tmp_path):
    rf.write_evaluation(tmp_path, "grcnn", rf.CORNELL, rf.CORNELL, rf.CORNELL_WRONG["grcnn"], {"val": 20, "test": 10})
    (path,) = discover_inputs(tmp_path).per_image
    frame = load_per_image([path])
    assert len(frame) == 60 and set(frame["model"]) == {"grcnn"} and set(frame["part"]) == {"val", "test"}
    best_val = frame[(frame["checkpoint"] == "best") & (frame["part"] == "val")]
    assert best_val["correct"].sum() == 17 and best_val["split"].unique().tolist() == ["image-5fold"]
    table = pd.read_csv(path)
    table["correct"] = table["correct"].astype(object)
    table.loc[4, "correct"] = "yes"
    table.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=r"eval-cornell.csv: line 6: column 'correct': expected True or False"):
        load_per_image([path])
    summary = json.loads(path.with_suffix(".json").read_text())
    path.with_suffix(".json").write_text(json.dumps({k: v for k, v in summary.items() if k != "run"}))
    with pytest.raises(GraspReproError, match=r"eval-cornell.json: evaluation summary lacks \['run'\]"):
        load_per_image([path])
    path.with_suffix(".json").unlink()
    with pytest.raises(GraspReproError, match=r"eval-cornell.json: cannot read evaluation summary"):
        load_per_image([path])


def test_discover_inputs_finds_every_file(real_dir):
    found = discover_inputs(real_dir)
    assert found.accuracy == real_dir / "evaluate" / "accuracy.csv" and found.simulation.exists()
    assert len(found.metrics) == 10  # 4 models x 2 cornell folds + 2 jacquard runs
    assert sorted(p.relative_to(real_dir).parts[:2] for p in found.timing) == [
        ("timing", "cornell"), ("timing", "cornell"), ("timing", "jacquard"), ("timing", "jacquard")]
    assert len(found.per_image) == 16  # 12 model evaluations (2 of them transfers) + 4 of the baseline
    assert sum("baseline" in p.parts for p in found.per_image) == 4


# --------------------------------------------------------------------------- pooling and protocols


def test_pooled_accuracy_adds_val_folds_and_averages_the_shared_test_set(real):
    a = real.accuracy
    part = a[(a["model"] == "grattnet-3-7") & (a["eval_dataset"] == "cornell")]
    val = pooled_accuracy(part[(part["checkpoint"] == "best") & (part["part"] == "val")])
    assert (val.correct, val.n, val.runs) == (39, 40, 2)
    assert val.mean_pct == pytest.approx(97.5) and val.std_pct == pytest.approx(math.sqrt(12.5))  # 100 and 95
    assert (val.ci95_lo_pct, val.ci95_hi_pct) == pytest.approx(wilson_pct(39, 40), abs=1e-9)
    assert (round(val.ci95_lo_pct, 1), round(val.ci95_hi_pct, 1)) == (87.1, 99.6)
    test = pooled_accuracy(part[(part["checkpoint"] == "best") & (part["part"] == "test")])
    assert (test.correct, test.n) == (8, 10)  # two folds scored the same 10 test images
    assert (test.ci95_lo_pct, test.ci95_hi_pct) == pytest.approx(wilson_pct(8, 10), abs=1e-9)


def test_pooled_accuracy_refuses_one_image_set_with_two_sizes(real):
    a = real.accuracy
    part = a[(a["model"] == "grcnn") & (a["eval_dataset"] == "cornell") & (a["part"] == "test")
             & (a["checkpoint"] == "best")].copy()
    part.loc[part.index[0], "n"] = 11
    with pytest.raises(GraspReproError, match="different n"):
        pooled_accuracy(part)


def test_protocols_group_by_dataset_pair_and_model_with_provenance(real):
    p = real.protocols.set_index(["train_dataset", "eval_dataset", "model"])
    baseline = p.loc[("cornell", "cornell", BASELINE)]
    assert baseline["architecture"] == "baseline"
    # the baseline has no checkpoint: its val and test scores stand in every protocol of their part
    assert baseline["val_best_pooled_pct"] == baseline["val_last_pooled_pct"] == 25.0
    assert baseline["test_best_pooled_pct"] == baseline["test_last_pooled_pct"] == 20.0
    grcnn = p.loc[("cornell", "cornell", "grcnn")]
    assert (grcnn["val_best_pooled_pct"], grcnn["val_last_pooled_pct"], grcnn["test_best_pooled_pct"]) == (87.5, 80.0, 70.0)
    assert grcnn["selection_gap_pct"] == pytest.approx(17.5) and grcnn["runs"] == 2
    assert (grcnn["train_source"], grcnn["eval_images"], grcnn["synthetic"]) == ("download", 885, False)
    assert grcnn["devices"] == rf.GPU_NAME
    assert p.loc[("cornell-synth", "multi-cornell", "grattnet-3-7"), "synthetic"]
    assert not p.loc[("cornell", "multi-cornell", "grattnet-3-7"), "synthetic"]
    assert p.loc[("cornell", "multi-cornell", "grattnet-3-7"), "test_last_pooled_pct"] == pytest.approx(100 * 20 / 24)


def test_the_metric_is_read_from_the_results(tmp_path, real):
    assert real.metric == {"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30.0}
    results = rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False, simulation=False)
    path = results / "evaluate" / "accuracy.csv"
    frame = pd.read_csv(path)
    frame.loc[0, "metric"] = json.dumps({"num_grasps": 1, "iou_threshold": 0.3, "max_angle_deg": 30.0}, sort_keys=True)
    frame.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="record different metric values"):
        load_results(discover_inputs(results)).metric
    # one whole group at 0.3: its rows agree, the table's evaluations do not
    group = (frame["model"] == frame.loc[0, "model"]) & (frame["train_dataset"] == frame.loc[0, "train_dataset"])
    frame.loc[group, "metric"] = frame.loc[0, "metric"]
    frame.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="evaluations used different metrics"):
        load_results(discover_inputs(results)).metric


# --------------------------------------------------------------------------- tables


def test_table_names_and_claimed_values_beside_reproduced(real, claims, free_rows):
    tables = tables_of(real, claims, free_rows)
    assert tuple(tables) == TABLE_NAMES
    t2 = tables["table2"].frame.set_index(["eval_dataset", "model"])
    row = t2.loc[("cornell", "grattnet-3-7")]
    assert row["claimed_accuracy_pct"] == 98.1 and row["claimed_parameters"] == 2_800_000
    assert row["val_best_mean_pct"] == pytest.approx(97.5) and row["test_best_mean_pct"] == pytest.approx(80.0)
    assert row["selection_gap_pct"] == pytest.approx(17.5) and row["parameters_full_width"] == 2_864_516
    assert t2.loc[("jacquard", "grattnet-5-7"), "claimed_accuracy_pct"] == 95.1
    assert math.isnan(t2.loc[("cornell", "grattnet-5-7"), "claimed_accuracy_pct"])  # no Table 2 claim for 5x5+7x7 on Cornell
    t3 = tables["table3"].frame.set_index("model")
    assert t3.loc["grcnn", "claimed_accuracy_pct"] == 97.7 and t3.loc["ggcnn", "claimed_accuracy_pct"] == 73
    assert t3.loc["grattnet-3-7", "claimed_pipeline_ms"] == 148 and t3.loc["grattnet-3-7", "pipeline_ms"] == 140.0
    assert t3.loc["grattnet-3-7", "forward_ms"] == 12.0 and t3.loc["grattnet-3-7", "reference_pipeline_ms"] == 210.0
    assert t3.loc["grcnn", "parameters_full_width"] == 1_900_900 and t3.loc["ggcnn", "timing_status"] == NOT_RUN
    t4 = tables["table4"].frame.set_index("model")
    assert t4.loc["grcnn", "claimed_kernel_ms"] == 20 and t4.loc["grcnn", "claimed_pipeline_ms"] == 200
    assert t4.loc["grcnn", "forward_ms"] == 21.0 and "NVIDIA H100" in t4.loc["grcnn", "timing_device"]
    multi = tables["table3_multi"].frame.set_index(["train_dataset", "model"])
    assert multi.loc[("cornell", "grattnet-3-7"), "claimed_accuracy_pct"] == 89.2
    assert multi.loc[("cornell", "grattnet-3-7"), "test_best_mean_pct"] == pytest.approx(87.5)  # 21 of 24
    t5 = tables["table5"].frame
    assert t5["claimed_ci95_lo_pct"].tolist() == [68.1, 72.8, 63.6, 40.4] and t5["claimed_trials"].tolist() == [50] * 4
    assert t5["successes"].tolist() == [51, 230, 430, 640] and t5["policy_architecture"].tolist() == ["grattnet"] * 4


def test_table2_shows_the_validation_loss_at_the_best_epoch(real, claims, free_rows):
    """The paper's 'mean squared error' column, read as the validation loss: each run's metrics.csv at the epoch of
    its best-on-val checkpoint (rf.write_metrics: val_loss 1.2 to 0.5 over 5 epochs, 0.85 at the best epoch 3)."""
    t2 = tables_of(real, claims, free_rows)["table2"]
    frame = t2.frame.set_index(["eval_dataset", "model"])
    assert frame.loc[("cornell", "grattnet-3-7"), "val_loss_best_mean"] == pytest.approx(0.85)
    assert frame.loc[("jacquard", "grattnet-5-7"), "val_loss_best_mean"] == pytest.approx(0.85)
    assert math.isnan(frame.loc[("cornell", BASELINE), "val_loss_best_mean"])  # no training, no loss
    assert set(t2.display().loc[t2.frame["model"] == "grattnet-3-7", "val loss, best epoch"]) == {"0.8500"}
    assert any("not a mean squared error" in note for note in t2.notes)
    shifted = real.accuracy.copy()  # fold 0's best checkpoint at the last epoch (5): its loss 0.5
    moved = (shifted["model"] == "grattnet-3-7") & (shifted["train_dataset"] == "cornell") & (shifted["fold"] == 0)
    shifted.loc[moved & (shifted["checkpoint"] == "best"), "epoch"] = 5
    frame = tables_of(replace(real, accuracy=shifted), claims, free_rows)["table2"].frame.set_index(["eval_dataset", "model"])
    assert frame.loc[("cornell", "grattnet-3-7"), "val_loss_best_mean"] == pytest.approx((0.5 + 0.85) / 2)
    no_curves = tables_of(replace(real, curves=real.curves.iloc[0:0]), claims, free_rows)["table2"].frame
    assert no_curves["val_loss_best_mean"].isna().all()


def test_rows_say_real_or_synthetic_and_the_dataset_image_counts(real, claims, free_rows):
    tables = tables_of(real, claims, free_rows)
    t2 = tables["table2"]
    assert set(t2.frame["data"]) == {"real"}
    assert set(t2.display()["dataset"]) == {"cornell (885 images)", "jacquard (54,000 images)"}
    cornell = t2.frame[t2.frame["eval_dataset"] == "cornell"]
    assert set(cornell["train_source"]) == {"download"} and set(cornell["eval_images"]) == {885}
    assert set(t2.frame.loc[t2.frame["eval_dataset"] == "jacquard", "eval_source"]) == {"manual"}
    # each row names the weights, dtype and software it rests on (from the provenance blocks)
    networks = t2.frame[t2.frame["model"] != BASELINE]
    assert all(w.startswith("sha256:") for row in networks["weights"] for w in row.split("; "))
    assert set(t2.frame.loc[t2.frame["model"] == BASELINE, "weights"]) == {"none (no network)"}
    assert set(t2.frame["torch_versions"]) <= set(rf.TORCHES.values()) and set(t2.frame["harness_versions"]) == {"0.1.0"}
    multi = tables["table3_multi"]
    shown = multi.display().set_index(multi.frame["train_dataset"] + "/" + multi.frame["model"])
    assert set(zip(multi.frame["train_dataset"], multi.frame["data"])) == {("cornell", "real"), ("cornell-synth", "synthetic")}
    column = "best-on-val, test, %"
    assert shown.loc["cornell-synth/grattnet-3-7", column].endswith("(synthetic)")
    assert not shown.loc["cornell/grattnet-3-7", column].endswith("(synthetic)")
    assert shown.loc["cornell-synth/grattnet-3-7", "trained on"] == "cornell-synth (image-5fold, 40 images)"
    assert shown.loc["cornell/grattnet-3-7", "scored on"] == "multi-cornell (96 images)"
    assert "SYNTHETIC DATA" in multi.latex() and "SYNTHETIC DATA" not in tables["table3"].latex()


def test_centre_baseline_is_a_row_of_every_accuracy_table(real, claims, free_rows):
    tables = tables_of(real, claims, free_rows)
    for name in ("table2", "table3", "table3_multi", "table4", "selection_bias"):
        frame = tables[name].frame
        assert (frame["model"] == BASELINE).any(), name
    t3 = tables["table3"].frame.set_index("model")
    assert t3.loc[BASELINE, "val_best_mean_pct"] == 25.0 and t3.loc[BASELINE, "test_best_mean_pct"] == 20.0
    assert t3.loc[BASELINE, "architecture"].startswith("centre grasp") and t3.loc[BASELINE, "parameters_full_width"] == 0
    shown = tables["table3"].display().set_index(tables["table3"].frame["model"])
    assert shown.loc[BASELINE, "params"] == "" and shown.loc[BASELINE, "best-on-val, test, %"] == "20.0 ± 0.0 [5.7, 51.0]"


def test_missing_optional_inputs_say_not_run(tmp_path, claims, free_rows):
    results = load_results(discover_inputs(rf.write_preset(tmp_path, jacquard=False, timing=False, simulation=False)))
    tables = tables_of(results, claims, free_rows)
    assert tables["table4"].frame["status"].tolist() == [NOT_RUN]
    t2 = tables["table2"].frame
    assert t2.loc[t2["format"] == "jacquard", "status"].tolist() == [NOT_RUN]
    assert tables["table5"].frame["status"].tolist() == [NOT_RUN]
    assert set(tables["table3"].frame["timing_status"]) == {NOT_RUN}
    assert NOT_RUN in tables["table4"].latex() and NOT_RUN in tables["table5"].latex()
    assert "no timing in this preset" in " ".join(tables["table3"].notes)


def balanced(text: str) -> bool:
    depth = 0
    for char in re.sub(r"\\[{}]", "", text):
        depth += {"{": 1, "}": -1}.get(char, 0)
        if depth < 0:
            return False
    return depth == 0


def header_cells(latex: str) -> list[str]:
    lines = latex.splitlines()
    header = lines[lines.index("\\toprule") + 1]
    return [cell.strip() for cell in header.rstrip("\\ ").split("&")]


def test_latex_is_booktabs_with_expected_columns_and_balanced_braces(real, claims, free_rows):
    tables = tables_of(real, claims, free_rows)
    for t in tables.values():
        latex = t.latex()
        assert balanced(latex), t.name
        assert latex.isascii(), t.name  # pdflatex-safe: ± is written as $\pm$
        for rule in ("\\toprule", "\\midrule", "\\bottomrule"):
            assert latex.count(rule) == 1, (t.name, rule)
        assert len(header_cells(latex)) == len(t.columns)
        body = latex.split("\\midrule")[1].split("\\bottomrule")[0]
        assert all(line.count("&") == len(t.columns) - 1 for line in body.strip().splitlines()), t.name
    t2 = tables["table2"].latex()
    assert header_cells(t2) == [
        "data", "dataset", "split", "model", "runs", "params", "claimed params",
        "best-on-val, val (paper protocol), \\%", "last epoch, val, \\%", "best-on-val, test, \\%",
        "verdict interval (runs as units), \\%", "gap",
        "claimed, \\%", "val loss, best epoch",
    ]
    assert "97.5 $\\pm$ 3.5 [87.1, 99.6]" in t2 and "\\caption{Table 2" in t2 and "SYNTHETIC" not in t2


def test_synthetic_is_labelled_in_every_table(synthetic, claims, free_rows):
    for t in tables_of(synthetic, claims, free_rows).values():
        run = t.frame[t.frame["status"] == "run"]
        latex = t.latex()
        assert "SYNTHETIC DATA" in latex, t.name
        if t.name == "paired_tests":  # the data-free rows rest on the paper's own numbers
            assert set(run["data"]) == {"synthetic", "arithmetic"}
            claimed = run[(run["data"] == "synthetic") & (run["claim_id"] != "")]  # the simulation rows have no claim
            verdicts = set(claimed["verdict"])
            assert verdicts and all(v.startswith("not comparable (") and "data source" in v for v in verdicts)
            continue
        assert (run["data"] == "synthetic").all(), t.name
        reproduced = [c.header for c in t.columns if c.reproduced]
        assert reproduced, t.name
        for cell in header_cells(latex):
            if any(latex_escape(h) in cell for h in reproduced):
                assert cell.endswith("(synthetic)"), (t.name, cell)


def test_mixed_tables_mark_each_synthetic_cell(real, claims, free_rows):
    t = tables_of(real, claims, free_rows)["table3"]
    frame = t.frame.copy()
    frame.loc[0, "data"] = "synthetic"
    mixed = type(t)(t.name, t.caption, frame, t.columns, t.notes)
    shown = mixed.display()
    protocol = "best-on-val, val (paper protocol), %"
    assert shown[protocol][0].endswith("(synthetic)") and not shown[protocol][1].endswith("(synthetic)")


def test_write_table_writes_csv_tex_and_notes(tmp_path, real, claims, free_rows):
    t = tables_of(real, claims, free_rows)["table2"]
    csv_path, tex_path = write_table(t, tmp_path)
    assert tex_path.read_text() == t.latex()
    assert csv_path == tmp_path / "paper_tables" / "table2.csv"  # where the layout puts it
    assert (tmp_path / "paper_tables" / "table2.notes.txt").read_text() == "\n".join(t.all_notes()) + "\n"
    frame = pd.read_csv(csv_path, dtype=str)
    assert "2800000" in set(frame["claimed_parameters"]) and "2864516" in set(frame["parameters_full_width"])


def test_paired_table_rows_come_from_the_audit(real, claims, free_rows):
    t = tables_of(real, claims, free_rows)["paired_tests"]
    frame = t.frame
    for column in ("unit", "test", "n_units", "difference_pct", "ci95_lo", "ci95_hi", "p_value", "detectable_pct"):
        assert column in frame.columns, column
    arithmetic = frame[frame["data"] == "arithmetic"]
    # Cornell: 1,035 (stated) and 885 (derived) images, each scored once and five runs pooled; Jacquard: 5,350 (assumed)
    assert list(zip(arithmetic["claim_id"], arithmetic["n_units"], arithmetic["nonzero"])) == [
        ("t3.grattnet_vs_grcnn.cornell.paired", 1035, 4), ("t3.grattnet_vs_grcnn.cornell.paired", 5175, 25),
        ("t3.grattnet_vs_grcnn.cornell.paired", 885, 3), ("t3.grattnet_vs_grcnn.cornell.paired", 4425, 21),
        ("t4.grattnet_vs_grcnn.jacquard.paired", 5350, 20), ("t4.grattnet_vs_grcnn.jacquard.paired", 26750, 106)]
    assert list(arithmetic["p_value"])[:1] == [0.125]  # b = 4, c = 0: 2 / 2^4
    assert set(arithmetic["verdict"]) == {"cannot be significant if each image is scored once; can be if 5 runs are pooled",
                                          "can be significant if each image is scored once; can be if 5 runs are pooled"}
    measured = frame[(frame["data"] == "real") & (frame["claim_id"] != "")]
    assert len(measured) == 15 and set(measured["status"]) == {"run"} and set(measured["unit"]) == {"image", "run"}
    assert len(measured[measured["unit"] == "run"]) == 4  # the architectures, whole runs as units, beside each part
    decides = measured[measured["test"] == "paired sign-flip test on per-image share differences"]
    assert len(decides) == 4  # Cornell and Jacquard, val and test parts
    cornell_val = decides[decides["quantity"].str.contains("grattnet-3-7 vs grcnn, val part")].iloc[0]
    assert (cornell_val["n_units"], cornell_val["nonzero"], cornell_val["p_value"]) == (40, 6, 0.21875)
    assert cornell_val["difference_pct"] == pytest.approx(10.0) and cornell_val["ci95_lo"] <= 10 <= cornell_val["ci95_hi"]
    simulated = frame[frame["claim_id"] == ""]  # the two CNN policies on the same scenes: trials and scenes
    assert list(simulated["unit"]) == ["trial", "scene"]
    trials = simulated.iloc[0]  # rf.PAIRED_TRIALS: only GR-AttNet cleared trial 1, none only GR-CNN: p = 1
    assert (trials["n_units"], trials["nonzero"], trials["p_value"]) == (4, 1, 1.0)
    scenes = simulated.iloc[1]  # per-scene shares: 5/5 - 5/5, 5/6 - 2/7, 1/6 - 0/5, 5/5 - 5/6 (x 100)
    differences = [0, 100 * (5 / 6 - 2 / 7), 100 * (1 / 6), 100 * (1 - 5 / 6)]
    assert scenes["difference_pct"] == pytest.approx(sum(differences) / 4)
    # three nonzero differences, all positive: of the 2^3 sign assignments one gives the sum or more, p = 2 / 8
    assert (scenes["n_units"], scenes["nonzero"], scenes["p_value"]) == (4, 3, 0.25)
    without = replace(real, per_image=real.per_image.iloc[:0])
    frame = tables_of(without, claims, free_rows)["paired_tests"].frame
    not_run = frame[frame["status"] == NOT_RUN]
    assert len(not_run) == 2 and set(not_run["data"]) == {""}  # no data: neither real nor synthetic


# --------------------------------------------------------------------------- notes computed from results and audit


def write_claims(path: Path, entries: list[dict]) -> Path:
    path.write_text(yaml.safe_dump({"claims": entries}, allow_unicode=True))
    return path


def test_table5_note_counts_the_intervals_consistent_with_the_stated_trials(tmp_path, real, claims, free_rows):
    note = tables_of(real, claims, free_rows)["table5"].notes[0]
    assert "0 of its 4 printed intervals are consistent with its stated number of trials" in note
    assert "back-solved, 2 of 4 fit some number of attempts" in note
    # 40 of 50: 80.0% with Wilson [66.96, 88.76] -> printed [67.0, 88.8], consistent with 50 trials
    own = load_claims(write_claims(tmp_path / "claims.yaml", [{
        "id": "t5.sim.1obj.success", "table": "Table 5", "quantity": "success rate (1 object)", "model": "grattnet",
        "dataset": "simulation", "claimed": 80.0, "interval": [67.0, 88.8], "unit": "percent", "resolution": 0.1,
        "trials": 50, "objects": 1, "checks": ["wilson"], "number": "stated", "source": "80.0% [67.0%, 88.8%]"}]))
    rows = audit_data_free(own, known_counter, n_max=200)
    note = table5(real, own, rows).notes[0]
    assert "1 of its 1 printed intervals are consistent with its stated number of trials (t5.sim.1obj.success)" in note


def test_notes_select_audit_rows_by_their_fields_not_their_wording(real, claims, free_rows):
    """Rewording every audit row (quantity, data label) changes no finding a note states."""
    reworded = [replace(r, quantity=f"reworded {i}", data="reworded") for i, r in enumerate(free_rows)]
    assert tables_of(real, claims, reworded)["table5"].notes == tables_of(real, claims, free_rows)["table5"].notes
    note = tables_of(real, claims, reworded)["table5"].notes[0]
    assert "0 of its 4 printed intervals are consistent with its stated number of trials" in note
    params = tables_of(real, claims, reworded)["table3"].notes[1]  # quotes each row's quantity, selects by basis
    assert "2,864,516 vs the printed 2,800,000, inconsistent" in params and "1,900,900 vs the printed 1,900,000, consistent" in params


def test_accuracy_note_names_the_metric_recorded_in_the_results(tmp_path, real, claims, free_rows):
    note = tables_of(real, claims, free_rows)["table2"].notes[0]
    assert "top-1 grasp, IoU > 0.25" in note and "within 30 degrees" in note
    # the width target the checkpoints recorded (the fixture's runs: public), never the config's
    assert "Width target (training.width_target): public = clip(length, 0, size/2) / (size/2)" in note
    assert "scale150" not in note
    other = rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False, simulation=False,
                            metric={"num_grasps": 3, "iou_threshold": 0.3, "max_angle_deg": 20.0})
    tables = tables_of(load_results(discover_inputs(other)), claims, free_rows)
    note = tables["table3"].notes[0]
    assert "top-3 grasps, IoU > 0.3" in note and "within 20 degrees" in note and "IoU > 0.25" not in note


def test_params_note_states_what_the_audit_found(real, claims):
    def printed_counter(model, kernels, variant):
        return 2_800_000 if model == "grattnet" else 1_900_000

    for counter, expected in ((known_counter, "2,864,516 vs the printed 2,800,000, inconsistent"),
                              (printed_counter, "2,800,000 vs the printed 2,800,000, consistent")):
        rows = audit_data_free(claims, counter, n_max=100)
        note = {t.name: t for t in paper_tables(real, claims, rows)}["table2"].notes[1]
        assert expected in note and "t2.grattnet.k3-7.params" in note, note


def test_timing_note_names_the_device_and_the_audit_verdicts(tmp_path, real, claims, free_rows):
    note = tables_of(real, claims, free_rows)["table3"].notes[2]
    assert f"measured on {rf.GPU_NAME} (cuda)" in note
    assert "Audit of this table's timing claims (t3.grattnet.cornell.time): 1 consistent, 1 inconsistent" in note
    cpu = load_results(discover_inputs(rf.write_preset(tmp_path, device="cpu", simulation=False)))
    note = tables_of(cpu, claims, free_rows)["table3"].notes[2]
    assert f"measured on {rf.CPU_NAME} (cpu)" in note and "timing claims (t3.grattnet.cornell.time): 2 not comparable" in note


# --------------------------------------------------------------------------- CLI and rule


def test_cli_writes_every_output(tmp_path, capsys):
    results = rf.write_preset(tmp_path, synthetic=True)
    out = tmp_path / "out"
    code = main(["tables", "--results", str(results), "--claims", str(CLAIMS), "--out", str(out), "--n-max", "2000"])
    assert code == 0, capsys.readouterr().err
    for name in TABLE_NAMES:
        for suffix in ("csv", "tex", "notes.txt"):
            assert (out / "paper_tables" / f"{name}.{suffix}").stat().st_size > 0, (name, suffix)
    for name in FIGURE_NAMES:
        for suffix in ("png", "pdf"):
            assert (out / "figures" / f"{name}.{suffix}").stat().st_size > 0
    audit = pd.read_csv(out / "audit.csv")
    synthetic_rows = audit[audit["synthetic"]]
    assert len(synthetic_rows) > 10
    assert set(synthetic_rows["verdict"]) <= {"not checkable on this data", "not comparable"}
    assert set(audit["claim_id"]) == {c.id for c in load_claims(CLAIMS)}
    assert "(synthetic)" in (out / "audit.md").read_text()
    assert "tables: 20 files, figures: 8 files" in capsys.readouterr().out  # 10 tables, CSV + LaTeX


def test_cli_with_explicit_inputs_and_without_any(tmp_path, capsys):
    results = rf.write_preset(tmp_path, timing=False, simulation=False)
    accuracy = results / "evaluate" / "accuracy.csv"
    code = main(["tables", "--accuracy", str(accuracy), "--metrics", "--timing", "--claims", str(CLAIMS), "--n-max", "2000",
                 "--out", str(tmp_path / "out")])
    assert code == 0, capsys.readouterr().err
    assert (tmp_path / "out" / "figures" / "training_curves.png").exists()
    table4 = pd.read_csv(tmp_path / "out" / "paper_tables" / "table4.csv")
    assert set(table4["timing_status"]) == {NOT_RUN}
    assert main(["tables", "--out", str(tmp_path / "out2")]) == 2
    assert "give --results or --accuracy" in capsys.readouterr().err


def test_rule_declares_every_output():
    """The tables rule's outputs come from the layout's table and figure names (not retyped), each with its report
    caption; every caption the plan gives any rule's output is a file of the workflow."""
    import yaml

    from grasprepro.plan.plan import Plan

    plan = Plan.from_config(yaml.safe_load((ROOT / "config" / "tiny.yaml").read_text()))
    outputs = plan.rule("paper_tables").outputs
    assert {name for name in TABLE_NAMES} | {f"{name}_png" for name in FIGURE_NAMES} <= set(outputs)
    captions = [f"workflow/report/{name}.rst" for name in TABLE_NAMES] + [f"workflow/report/fig_{name}.rst" for name in FIGURE_NAMES]
    shown = [o.shown.caption for rule in plan.rules.values() for o in rule.outputs.values() if o.shown is not None]
    assert set(captions) <= set(shown)
    for caption in shown:
        if caption.startswith("workflow/"):
            assert (ROOT / caption).exists(), caption


def test_table5_rows_say_which_data_fed_each_policy(tmp_path, real, claims, free_rows):
    """A CNN trained on synthetic images is 'synthetic'; the heuristic, fed by no dataset, is 'none', never 'real'."""
    policies = {"grattnet-3-7": rf.policy_record("grattnet", rf.CORNELL_SYN, "grattnet-3-7"),
                "heuristic": rf.policy_record("heuristic", None)}
    results = replace(real, simulation=load_simulation(rf.write_simulation(tmp_path, policies)))
    frame = tables_of(results, claims, free_rows)["table5"].frame
    assert frame.groupby("policy")["data"].agg(set).to_dict() == {"grattnet-3-7": {"synthetic"}, "heuristic": {"none"}}
    heuristic = frame[frame["policy"] == "heuristic"]
    assert set(heuristic["weights"]) == {"none (geometric heuristic)"} and set(heuristic["trained_on"]) == {""}
    assert set(frame["commit"]) == {rf.COMMIT} and set(frame["device"]) == {f"{rf.CPU_NAME} (cpu)"}  # where trials ran
    shown = tables_of(results, claims, free_rows)["table5"].display()
    assert set(shown.loc[frame["policy"] == "grattnet-3-7", "trained on"]) == {"cornell-synth[synthetic, 40 images]"}


# --------------------------------------------------------------------------- the training's precision in every table


def precision_results(root: Path, dtypes: dict[str, str]):
    """Results of the Cornell runs of each model in `dtypes`, its checkpoints trained in that dtype, and the baseline."""
    results = root / "results" / "p"
    sizes = {"val": rf.CORNELL_VAL_N, "test": rf.CORNELL_TEST_N}
    summaries = [rf.write_evaluation(results, model, rf.CORNELL, rf.CORNELL, rf.CORNELL_WRONG[model], sizes, fold=fold,
                                     train_dtype=dtype) for model, dtype in dtypes.items() for fold in (0, 1)]
    summaries += [rf.write_evaluation(results, BASELINE, rf.CORNELL, rf.CORNELL, rf.CORNELL_BASELINE_WRONG, sizes, fold=fold)
                  for fold in (0, 1)]
    rf.write_accuracy(results, summaries)
    return load_results(discover_inputs(results))


def test_the_training_precision_reaches_every_row_table_and_audit_row(tmp_path, claims, free_rows):
    from grasprepro.report.audit.report import write_audit

    mixed = precision_results(tmp_path / "mixed", {"grattnet-3-7": "bfloat16", "grcnn": "float32"})
    trained_in = mixed.accuracy.groupby("model")["prov_train_dtype"].agg(set)
    assert trained_in["grattnet-3-7"] == {"bfloat16"} and trained_in["grcnn"] == {"float32"} and trained_in[BASELINE] == {""}
    assert set(mixed.accuracy["prov_dtype"]) == {"float32"}  # the evaluation's own dtype, beside the training's
    tables = tables_of(mixed, claims, free_rows)
    rows = tables["table3"].frame.set_index("model")
    assert (rows.loc["grattnet-3-7", "train_dtypes"], rows.loc["grcnn", "train_dtypes"]) == ("bfloat16", "float32")
    assert "the run's decision" in rows.loc["grattnet-3-7", "train_precisions"] and rows.loc[BASELINE, "train_dtypes"] == ""
    for name in ("table3", "selection_bias", "protocol_sensitivity", "seeds"):
        note = next((n for n in tables[name].all_notes() if n.startswith("MIXED TRAINING PRECISIONS")), "")
        assert "bfloat16: grattnet-3-7" in note and "float32: grcnn" in note, name
    only_grattnet = tables["table2"].all_notes()  # its rows: GR-AttNet (bf16) and the baseline: not mixed
    assert not any(n.startswith("MIXED") for n in only_grattnet)
    assert any("every network here trained in bfloat16" in n for n in only_grattnet)
    audit = audit_of(mixed, claims, free_rows)
    measured = [r for r in audit if r.claim_id.startswith("t3.") and r.basis == "measured" and ": grattnet-3-7 on" in r.quantity]
    assert measured and {(r.prov_dtype, r.prov_train_dtype) for r in measured} == {("float32", "bfloat16")}
    csv_path, md_path = write_audit(audit, tmp_path / "audit")
    written = pd.read_csv(csv_path, keep_default_na=False)
    assert "bfloat16" in set(written["prov_train_dtype"]) and "the run's decision" in " ".join(written["prov_train_precision"])
    assert "| trained in |" in md_path.read_text()
    one = tables_of(precision_results(tmp_path / "one", {"grattnet-3-7": "bfloat16", "grcnn": "bfloat16"}), claims, free_rows)
    notes = one["table3"].all_notes()
    assert not any(n.startswith("MIXED") for n in notes) and any("trained in bfloat16" in n for n in notes)


def test_table5_says_which_precision_each_policy_trained_in(tmp_path, real, claims, free_rows):
    bf16 = rf.policy_record("grattnet", rf.CORNELL, "grattnet-3-7")
    bf16["provenance"] = {**bf16["provenance"], "train_dtype": "bfloat16", "train_precision": "auto: bfloat16 (mocked)"}
    f32 = rf.policy_record("grcnn", rf.CORNELL, "grcnn")
    f32["provenance"] = {**f32["provenance"], "train_dtype": "float32", "train_precision": "false: float32 (mocked)"}
    policies = {"grattnet-3-7": bf16, "grcnn": f32, "heuristic": rf.policy_record("heuristic", None)}
    results = replace(real, simulation=load_simulation(rf.write_simulation(tmp_path, policies)))
    table = tables_of(results, claims, free_rows)["table5"]
    assert table.frame.groupby("policy")["train_dtypes"].agg(set).to_dict() == {
        "grattnet-3-7": {"bfloat16"}, "grcnn": {"float32"}, "heuristic": {""}}
    note = next(n for n in table.all_notes() if n.startswith("MIXED TRAINING PRECISIONS"))
    assert "bfloat16: grattnet-3-7" in note and "float32: grcnn" in note
