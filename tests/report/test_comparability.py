"""The comparability rule, one condition at a time: a result that matches every condition of a claim gets a
verdict; changing any one condition alone makes it "not comparable", naming that condition. Then a full-size
check with no training: a hand-made width-1.0 checkpoint with released weights, scored and timed on the tiny
real-format Cornell fixture, gets exactly the mismatches that remain."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest
import resultfiles as rf

from grasprepro import GraspReproError
from grasprepro.models.spec import ModelSpec
from grasprepro.paper.claims import load_claims
from grasprepro.report.audit.data_backed import audit_simulation, audit_timing, judge_accuracy
from grasprepro.report.audit.rows import CONSISTENT, INCONSISTENT, NOT_COMPARABLE
from grasprepro.report.comparability import mismatches, simulation_measured, timing_mismatches
from grasprepro.report.results import discover_inputs, load_results, load_timing

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = {c.id: c for c in load_claims(ROOT / "paper_tables" / "claims.yaml")}
REAL = Path(__file__).resolve().parents[1] / "fixtures" / "real"


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    return load_results(discover_inputs(rf.write_preset(tmp_path_factory.mktemp("real"))))


def spec_json(spec: ModelSpec) -> str:
    return json.dumps(spec.as_dict(), sort_keys=True)


# --------------------------------------------------------------------------- accuracy, one condition at a time

GRATTNET = ModelSpec("grattnet", (3, 7), "paper", "softmax")
ACCURACY_CHANGES = {
    "kernels": {"model_spec": spec_json(replace(GRATTNET, kernels=(5, 7)))},
    "width": {"model_spec": spec_json(replace(GRATTNET, width_mult=0.25))},
    "input_size": {"input_size": 96},
    "dataset": {"eval_format": "jacquard"},
    "dataset_images": {"eval_images": 3},
    "data_source": {"synthetic": True},
    "split_mode": {"split_mode": "ordered"},
    "folds": {"split_folds": 3},
    "train_share": {"split_train_share": 0.64},  # 5 folds of what a 20% test part leaves
    "protocol": {"protocol": "exact"},
    "iou_threshold": {"metric": json.dumps({"iou_threshold": 0.2, "max_angle_deg": 30.0, "num_grasps": 1})},
    "angle_limit": {"metric": json.dumps({"iou_threshold": 0.25, "max_angle_deg": 45.0, "num_grasps": 1})},
    "grasps_scored": {"metric": json.dumps({"iou_threshold": 0.25, "max_angle_deg": 30.0, "num_grasps": 5})},
    "weights": {"weights_origins": "untrained"},
    "runs": {"val_best_seeds": 1},
}


def test_a_fully_matching_accuracy_result_gets_a_verdict(real):
    row = judge_accuracy(CLAIMS["t3.grattnet.cornell.acc"], rf.matching_group(real), "val_best")
    assert row.verdict == CONSISTENT and row.mismatches == ()


@pytest.mark.parametrize("condition", sorted(ACCURACY_CHANGES))
def test_each_accuracy_condition_on_its_own(real, condition):
    row = judge_accuracy(CLAIMS["t3.grattnet.cornell.acc"], rf.matching_group(real, **ACCURACY_CHANGES[condition]),
                         "val_best")
    assert row.verdict == NOT_COMPARABLE and row.mismatches == (condition,)
    assert row.why.startswith("not comparable: ") and row.reproduced == 97.5  # the number stands beside the claim


def test_the_rectangle_metric_and_the_split_in_words(real):
    claim = CLAIMS["t3.grattnet.cornell.acc"]
    changes = {**ACCURACY_CHANGES["iou_threshold"], **ACCURACY_CHANGES["train_share"]}
    row = judge_accuracy(claim, rf.matching_group(real, **changes), "val_best")
    assert row.mismatches == ("train_share", "iou_threshold")
    assert "train share: 0.64, the claim: 0.8" in row.why and "IoU threshold: 0.2, the claim: 0.25" in row.why
    unrecorded = judge_accuracy(claim, rf.matching_group(real, metric="", split_folds=None), "val_best")
    assert unrecorded.mismatches == ("folds", "iou_threshold", "angle_limit", "grasps_scored")
    assert "folds not recorded (the claim: 5)" in unrecorded.why


def test_architecture_on_its_own(real):
    claim = CLAIMS["t3.grcnn.cornell.acc"]
    group = rf.matching_group(real, "grcnn")
    assert judge_accuracy(claim, group, "val_best").verdict == INCONSISTENT  # 35/40: [73.2, 94.5] misses 97.7
    row = judge_accuracy(claim, {**group, "model_spec": spec_json(ModelSpec("ggcnn"))}, "val_best")
    assert row.mismatches == ("architecture",) and "architecture: ggcnn, the claim: grcnn" in row.why


def test_variant_on_its_own(real):
    """claims.yaml accepts both variants (the paper's is not established); a claim naming one refuses the other."""
    claim = CLAIMS["t3.grattnet.cornell.acc"]
    one = replace(claim, conditions=tuple(replace(c, values=("paper",)) if c.name == "variant" else c
                                          for c in claim.conditions))
    group = rf.matching_group(real, model_spec=spec_json(replace(GRATTNET, variant="released")))
    assert judge_accuracy(claim, group, "val_best").verdict == CONSISTENT
    row = judge_accuracy(one, group, "val_best")
    assert row.mismatches == ("variant",) and "variant: released, the claim: paper" in row.why


def test_a_missing_protocol_column_is_not_comparable(real):
    row = judge_accuracy(CLAIMS["t3.grattnet.cornell.acc"], rf.matching_group(real, protocol=None), "val_best")
    assert row.mismatches == ("protocol",) and "protocol not recorded (the claim: public)" in row.why


def test_an_accuracy_table_without_the_protocol_column_is_refused(tmp_path):
    """Every evaluation writes its protocol: a table without the column is an error naming it, never a guess."""
    results = rf.write_preset(tmp_path, jacquard=False, multi=False, timing=False, simulation=False)
    path = results / "evaluate" / "accuracy.csv"
    frame = pd.read_csv(path)
    frame.drop(columns=["protocol"]).to_csv(path, index=False)
    with pytest.raises(GraspReproError, match="protocol"):
        load_results(discover_inputs(results))


def test_every_difference_is_listed_at_once(real):
    group = rf.matching_group(real, **ACCURACY_CHANGES["width"], **ACCURACY_CHANGES["input_size"],
                              **ACCURACY_CHANGES["runs"])
    row = judge_accuracy(CLAIMS["t3.grattnet.cornell.acc"], group, "val_best")
    assert row.mismatches == ("width", "input_size", "runs")
    assert "width: 0.25, the claim: 1" in row.why and "input size: 96, the claim: 224" in row.why
    assert row.verdict_text == "not comparable (width, input size, runs)"


# --------------------------------------------------------------------------- timing, one condition at a time


def timing_record(tmp_path, **changes) -> dict:
    path = rf.write_timing(tmp_path, "grattnet-3-7", 12.0, 150.0, 210.0, images=rf.CORNELL)
    return {**load_timing([path]).to_dict("records")[0], **changes}


TIMING_CHANGES = {
    "kernels": {"model_spec": spec_json(replace(GRATTNET, kernels=(5, 7)))},
    "width": {"model_spec": spec_json(replace(GRATTNET, width_mult=0.5))},
    "input_size": {"input_size": 128},
    "gflop": {"gflop": 2.4},
    "dataset": {"images_format": "jacquard"},
    "dataset_images": {"images_count": 3},
    "data_source": {"synthetic": True},
    "weights": {"weights_origin": "untrained"},
    "device_class": {"device_class": "cpu"},
    "timing_valid": {"valid": False, "invalid_reasons": "pipeline faster than its forward pass"},
}


def test_a_fully_matching_timing_gets_a_verdict(tmp_path):
    claim = CLAIMS["t3.grattnet.cornell.time"]
    assert timing_mismatches(claim, timing_record(tmp_path)) == []


@pytest.mark.parametrize("condition", sorted(TIMING_CHANGES))
def test_each_timing_condition_on_its_own(tmp_path, condition):
    found = timing_mismatches(CLAIMS["t3.grattnet.cornell.time"], timing_record(tmp_path, **TIMING_CHANGES[condition]))
    assert [m.condition for m in found] == [condition]


def test_width_and_input_size_show_in_the_flops(tmp_path):
    """The CPU preset's networks: width 0.5 at 128 px, a fraction of the claim's 28 GFLOP at 224."""
    path = rf.write_timing(tmp_path, "grattnet-3-7", 12.0, 150.0, 210.0, images=rf.CORNELL,
                           spec=replace(GRATTNET, width_mult=0.5), input_size=128)
    found = {m.condition: m for m in timing_mismatches(CLAIMS["t3.grattnet.cornell.time"],
                                                       load_timing([path]).to_dict("records")[0])}
    assert sorted(found) == ["gflop", "input_size", "width"]
    assert found["gflop"].words == "FLOPs: 2.4 GFLOP per forward pass at 128 px, the claim's network 28.0 GFLOP at 224 px"


def test_a_device_model_the_claim_names_is_compared(tmp_path):
    claim = CLAIMS["t3.grattnet.cornell.time"]
    named = replace(claim, conditions=tuple(replace(c, values=("NVIDIA A100",)) if c.name == "device_model" else c
                                            for c in claim.conditions))
    assert [m.condition for m in timing_mismatches(named, timing_record(tmp_path))] == ["device_model"]
    assert "unstated device model" in "; ".join(audit_timing(claim, _with_timing(tmp_path))[0].rests_on)


def _with_timing(tmp_path):
    results = rf.write_preset(tmp_path / "p", jacquard=False, multi=False, simulation=False)
    return load_results(discover_inputs(results))


def test_an_invalid_timing_is_never_judged(tmp_path):
    results = rf.write_preset(tmp_path, jacquard=False, multi=False, simulation=False)
    claim = CLAIMS["t3.grattnet.cornell.time"]
    # write_preset's timings say valid: true with no invalid_reasons (write_timing's default validity)
    assert audit_timing(claim, load_results(discover_inputs(results)))[0].verdict == CONSISTENT
    rf.write_timing(results, "grattnet-3-7", 12.0, 140.0, 210.0, images=rf.CORNELL,
                    validity=(False, ["forward slower than the pipeline"]))
    rows = audit_timing(claim, load_results(discover_inputs(results)))
    assert {r.verdict for r in rows} == {NOT_COMPARABLE} and {r.mismatches for r in rows} == {("timing_valid",)}
    assert "invalid timing: forward slower than the pipeline" in rows[0].why
    rf.write_timing(results, "grattnet-3-7", 12.0, 140.0, 210.0, images=rf.CORNELL, validity=(True, []))
    assert audit_timing(claim, load_results(discover_inputs(results)))[0].verdict == CONSISTENT


# --------------------------------------------------------------------------- simulation, one condition at a time


def test_each_simulation_condition_on_its_own(real):
    claim = CLAIMS["t5.sim.1obj.success"]
    record = real.simulation.to_dict("records")[0]
    assert [m.condition for m in mismatches(claim, "simulation", simulation_measured(record))] == ["simulator"]
    same_simulator = replace(claim, conditions=tuple(replace(c, values=("harness",)) if c.name == "simulator" else c
                                                     for c in claim.conditions))
    assert mismatches(same_simulator, "simulation", simulation_measured(record)) == []
    for condition, change in {"architecture": {"policy_architecture": "grcnn"}, "weights": {"weights_origin": "untrained"},
                              "data_source": {"prov_synthetic": True}}.items():
        found = mismatches(same_simulator, "simulation", simulation_measured({**record, **change}))
        assert [m.condition for m in found] == [condition]
    (row,) = audit_simulation(claim, real, CLAIMS)
    assert row.verdict == NOT_COMPARABLE and row.mismatches == ("simulator",)


# --------------------------------------------------------------------------- the full-size check


def _record(tmp_path: Path) -> Path:
    """The dataset record of a copy of the Cornell fixture, its depth converted (as the convert_cornell_depth rule does)."""
    import shutil

    from grasprepro.data.formats.convert import convert_all
    from grasprepro.data.record import describe, write_record

    root = tmp_path / "cornell"
    shutil.copytree(REAL / "cornell", root)
    convert_all(root, root / "depth_manifest.csv")
    path = tmp_path / "cornell.json"
    write_record(describe("cornell", {"format": "cornell", "source": "manual", "crop_size": 224, "expected_images": 3},
                          root), path)
    return path


def _released_checkpoint(run: Path, record_path: Path) -> Path:
    """A hand-made GR-AttNet 3x3+7x7 checkpoint at width 1.0 whose provenance says its weights are released."""
    import torch

    from grasprepro.data.record import load_record
    from grasprepro.data.transforms import ViewSettings
    from grasprepro.models.checkpoints import CheckpointHeader, save_checkpoint
    from grasprepro.models.postprocess import PostSettings
    from grasprepro.provenance import Provenance, RunIdentity

    record = load_record(record_path)
    torch.manual_seed(0)
    model = GRATTNET.build().eval()
    provenance = Provenance.here([record.ref("train")], weights="(this checkpoint)", weights_origin="released",
                                 weights_source="example/GR-AttNet@0000000:weights/best.pt sha256:00")
    trained = CheckpointHeader(GRATTNET, ViewSettings(224, 224), PostSettings.for_input(224, "public"), "public", provenance,
                           RunIdentity("cornell", "image-2fold", "image", 0, 0, "grattnet-3-7", 2, 0.5), epoch=1)
    run.mkdir(parents=True)
    for name in ("best.pt", "last.pt"):
        save_checkpoint(run / name, trained, model, epoch=1)  # one epoch, as a run folder records it
    (run / "metrics.csv").write_text("epoch,train_loss,val_loss,val_accuracy,val_correct,val_n\n1,1.0,1.0,0.5,1,2\n")
    return run / "best.pt"


@pytest.fixture(scope="module")
def full_size(tmp_path_factory):
    """Scored (every image of the fixture) and timed (3 repeats, no optional rows) on 3 real-format Cornell images."""
    from grasprepro.cli import main
    from grasprepro.timing.bench import BenchSettings, bench, write_json

    tmp = tmp_path_factory.mktemp("full")
    record = _record(tmp)
    results = tmp / "results" / "full"
    run = results / "train" / "cornell" / "image-2fold" / "grattnet-3-7" / "fold0" / "seed0"
    checkpoint = _released_checkpoint(run, record)
    metric = json.dumps({**rf.METRIC, "protocol": "public"})  # the claim's protocol: the public loaders'
    assert main(["evaluate", "--run", str(run), "--record", str(record), "--all-images", "--metric-json", metric,
                 "--per-image", str(run / "eval-cornell.csv"), "--summary", str(run / "eval-cornell.json")]) == 0
    rf.write_accuracy(results, [json.loads((run / "eval-cornell.json").read_text())], protocol=None)
    timing = bench(BenchSettings(checkpoint=str(checkpoint), dataset=str(record), repeats=3, warmup=1, profile=False,
                                 fast=False, reference=False, ceiling_size=64, label="grattnet-3-7"))
    write_json(timing, results / "timing" / "cornell" / "grattnet-3-7.json")
    return load_results(discover_inputs(results))


def test_full_size_released_weights_get_exactly_the_remaining_mismatches(full_size):
    from grasprepro.report.audit.data_backed import audit_accuracy

    (timed,) = [r for r in audit_timing(CLAIMS["t3.grattnet.cornell.time"], full_size)]
    t = full_size.timing.to_dict("records")[0]
    # a CPU, not the paper's dataset (3 fixture images); never the width, input size or FLOPs (and the timing's own
    # self-check, where three repeats on a busy machine contradict each other)
    invalid = () if t["valid"] else ("timing_valid",)
    assert timed.verdict == NOT_COMPARABLE and timed.mismatches == ("dataset_images", "device_class") + invalid
    assert t["weights_origin"] == "released" and t["gflop"] == pytest.approx(28.0, abs=0.05) and t["input_size"] == 224
    rows = audit_accuracy(CLAIMS["t3.grattnet.cornell.acc"], full_size)
    assert [r.quantity.split("; ")[1] for r in rows] == ["best-on-val checkpoint on the held-out test split"]
    # the 3 fixture images, their 2-fold split scored on its test part, and one seed: nothing else (the evaluation ran
    # under the claim's public protocol and rectangle metric)
    assert rows[0].mismatches == ("dataset_images", "folds", "train_share", "scoring", "runs")
    assert full_size.protocols["weights_origins"].tolist() == ["released"]
