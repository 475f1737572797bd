"""The claims file: it loads, its ids are unique, its sentences are the paper's, bad files fail clearly."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from grasprepro import GraspReproError
from grasprepro.paper.claims import (
    CHECK_CONDITIONS,
    CONDITIONS,
    Claim,
    applicable_conditions,
    claims_missing_from_text,
    load_claims,
)

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = ROOT / "paper_tables" / "claims.yaml"
PAPER = Path(os.environ.get("GRASPREPRO_PAPER_TEXT", Path(__file__).resolve().parents[3] / "shared" / "seed" / "000_cf9eb180d53a5a7d.txt"))

GOOD = {
    "id": "x.model.acc",
    "table": "Table 9",
    "quantity": "accuracy",
    "model": "grattnet",
    "dataset": "cornell",
    "claimed": 98.1,
    "unit": "percent",
    "source": "It reaches 98.1%.",
    "checks": ["accuracy"],
    "number": "stated",
    "conditions": {
        "architecture": {"basis": "stated", "reason": "named"},
        "variant": {"value": ["paper", "released"], "basis": "reconstructed", "reason": "either"},
        "kernels": {"basis": "stated", "reason": "open"},
        "width": {"value": 1.0, "basis": "derived", "reason": "full network"},
        "input_size": {"value": 224, "basis": "assumed", "reason": "GR-CNN's"},
        "dataset": {"basis": "stated", "reason": "named"},
        "dataset_images": {"value": 885, "basis": "derived", "reason": "the whole set"},
        "data_source": {"value": "real", "basis": "stated", "reason": "the dataset"},
        "split_mode": {"value": ["image", "object"], "basis": "stated", "reason": "five folds"},
        "folds": {"value": 5, "basis": "stated", "reason": "five folds"},
        "train_share": {"value": 0.8, "basis": "derived", "reason": "four folds of five"},
        "protocol": {"value": "public", "basis": "assumed", "reason": "public code"},
        "iou_threshold": {"value": 0.25, "basis": "stated", "reason": "the metric"},
        "angle_limit": {"value": 30, "basis": "stated", "reason": "the metric"},
        "grasps_scored": {"value": 1, "basis": "assumed", "reason": "the top grasp"},
        "scoring": {"value": "val_best", "basis": "assumed", "reason": "best validation accuracy"},
        "weights": {"value": ["trained_here", "released"], "basis": "derived", "reason": "trained"},
        "runs": {"value": 5, "basis": "stated", "reason": "five runs"},
    },
}
TIMING_CONDITIONS = {
    "architecture": {"basis": "stated", "reason": "named"},
    "variant": {"value": "paper", "basis": "reconstructed", "reason": "paper"},
    "kernels": {"basis": "stated", "reason": "open"},
    "width": {"value": 1.0, "basis": "derived", "reason": "full"},
    "input_size": {"value": 224, "basis": "assumed", "reason": "GR-CNN's"},
    "dataset": {"basis": "stated", "reason": "named"},
    "dataset_images": {"value": 885, "basis": "derived", "reason": "the whole set"},
    "data_source": {"value": "real", "basis": "assumed", "reason": "own images"},
    "weights": {"value": ["trained_here"], "basis": "derived", "reason": "trained"},
    "device_model": {"value": None, "basis": "stated", "reason": "unnamed"},
}


def write_claims(tmp_path: Path, entries: list) -> Path:
    path = tmp_path / "claims.yaml"
    path.write_text(yaml.safe_dump({"claims": entries}, allow_unicode=True))
    return path


@pytest.fixture(scope="module")
def claims() -> list[Claim]:
    return load_claims(CLAIMS)


def test_claims_file_loads_with_unique_ids(claims):
    ids = [c.id for c in claims]
    assert len(ids) == len(set(ids))
    assert len(claims) >= 20


def test_claims_file_holds_the_required_numbers(claims):
    by_id = {c.id: c for c in claims}
    expected = {
        "t2.grattnet.k3-7.cornell.acc": 98.1,
        "t2.grattnet.k3-7.params": 2_800_000,
        "t2.grattnet.k5-7.jacquard.acc": 95.1,
        "t2.grattnet.k5-7.params": 3_100_000,
        "t3.grattnet.cornell.acc": 98.1,
        "t3.grcnn.cornell.acc": 97.7,
        "t3.ggcnn.cornell.acc": 73,
        "t3.grattnet.params": 2_800_000,
        "t3.grcnn.params": 1_900_000,
        "t3.grattnet.cornell.time": 148,
        "t4.grattnet.jacquard.acc": 94.9,
        "t4.grcnn.jacquard.acc": 94.6,
        "t4.grattnet.jacquard.time": 163,
        "t4.grcnn.time.reported": 20,
        "t4.grcnn.time.measured": 200,
        "t4.latency_bound": 200,
        "multicornell.grattnet.acc": 89.2,
        "t5.sim.trials": 50,
        "t5.sim.1obj.success": 79.7,
        "t5.sim.halfwidth_4x": 5.6,
        "abstract.sim.success_over_50": 50,
    }
    for claim_id, value in expected.items():
        assert by_id[claim_id].claimed == value, claim_id
    intervals = {
        "t5.sim.1obj.success": (68.1, 87.8),
        "t5.sim.5obj.success": (72.8, 81.7),
        "t5.sim.10obj.success": (63.6, 71.0),
        "t5.sim.15obj.success": (40.4, 45.2),
    }
    for claim_id, interval in intervals.items():
        assert by_id[claim_id].interval == interval
        assert by_id[claim_id].trials == 50
    assert by_id["t2.grattnet.k3-7.params"].variants == ("paper", "released")
    assert by_id["t2.grattnet.k5-7.params"].kernels == (5, 7)


def test_every_claim_names_known_checks(claims):
    for claim in claims:
        assert claim.checks
        assert set(claim.checks) <= {"params", "wilson", "halfwidth", "bound", "paired", "accuracy", "timing", "simulation",
                                     "log_accuracy", "log_ranking", "log_protocol", "object_list"}


def test_claims_name_models_by_architecture(claims):
    assert {c.model for c in claims} == {"grattnet", "grcnn", "ggcnn", "-"}  # "-": a dataset's or protocol's fact
    assert {c.id for c in claims if c.model == "-"} == {"t1.cornell.images", "t1.cornell.annotations",
                                                        "t1.cornell.objects", "t3.cornell.folds"}
    assert {c.id: c.kernels for c in claims if c.kernels} == {
        "t2.grattnet.k3-7.cornell.acc": (3, 7), "t2.grattnet.k3-7.params": (3, 7),
        "t2.grattnet.k3-7.rank.accuracy": (3, 7), "t2.grattnet.k3-7.rank.mse": (3, 7),
        "t2.grattnet.k5-7.jacquard.acc": (5, 7), "t2.grattnet.k5-7.params": (5, 7),
        "t3.grattnet.cornell.acc": (3, 7), "t3.grattnet.params": (3, 7), "t3.grattnet.cornell.time": (3, 7),
    }


def test_timing_claims_say_what_they_measure_and_on_which_device(claims):
    timing = {c.id: c for c in claims if "timing" in c.checks}
    assert {i: c.measures for i, c in timing.items()} == {
        "t3.grattnet.cornell.time": "pipeline", "t4.grattnet.jacquard.time": "pipeline",
        "t4.grcnn.time.reported": "kernel", "t4.grcnn.time.measured": "pipeline", "t4.latency_bound": "pipeline",
    }
    assert {c.device_class for c in timing.values()} == {"gpu"}
    assert all(c.device_basis and c.unit == "ms" for c in timing.values())
    assert all(c.device_basis == c.condition("device_class").reason for c in timing.values())
    assert timing["t4.latency_bound"].bound == "upper" and timing["t4.latency_bound"].tolerance is None


def test_every_tolerance_states_its_reason(claims):
    tolerant = [c for c in claims if c.tolerance is not None]
    assert {c.id: c.tolerance for c in tolerant} == {
        "t3.grattnet.cornell.time": 0.1, "t4.grattnet.jacquard.time": 0.1, "t4.grcnn.time.reported": 0.1,
        "t4.grcnn.time.measured": 0.25}
    assert all(c.tolerance_reason and "harness's choice" in c.tolerance_reason for c in tolerant)
    assert "about 200 ms" in next(c for c in tolerant if c.id == "t4.grcnn.time.measured").tolerance_reason


def test_every_data_backed_claim_states_each_condition_its_check_compares(claims):
    for claim in claims:
        for check in claim.checks:
            for name in applicable_conditions(check, claim.model):
                condition = claim.condition(name)
                assert condition is not None and condition.reason and condition.basis, (claim.id, name)
    by_id = {c.id: c for c in claims}
    acc = by_id["t3.grattnet.cornell.acc"]
    assert acc.condition("width").values == (1.0,) and acc.condition("input_size").values == (224,)
    assert acc.condition("kernels").values == ((3, 7),) and acc.condition("architecture").basis == "reconstructed"
    assert acc.condition("data_source").values == ("real",) and acc.condition("runs").values == (5,)
    assert set(acc.condition("weights").values) == {"trained_here", "released"}
    assert acc.condition("protocol").values == ("public",)
    assert by_id["t4.grcnn.jacquard.acc"].condition("split_mode").values == ("ordered",)
    assert by_id["t4.grcnn.jacquard.acc"].condition("split_mode").basis == "assumed"
    assert by_id["t3.grattnet.cornell.time"].condition("device_model").values is None  # the paper names no GPU
    assert {by_id[i].condition("simulator").values for i in ("t5.sim.1obj.success", "abstract.sim.success_over_50")} == {
        ("paper",)}
    assert by_id["t3.grcnn.cornell.acc"].condition("variant") is None  # GR-AttNet conditions only on GR-AttNet claims
    assert set(CHECK_CONDITIONS["accuracy"]) <= set(CONDITIONS)


def test_every_number_is_marked_stated_or_derived(claims):
    assert {c.number for c in claims} == {"stated", "derived"}
    derived = {c.id: c.derivation for c in claims if c.number == "derived"}
    paired = {"t3.grattnet_vs_grcnn.cornell.paired", "t4.grattnet_vs_grcnn.jacquard.paired"}
    worded = {"t2.grattnet.k3-7.rank.accuracy", "t2.grattnet.k3-7.rank.mse", "t2.grattnet.runs", "t3.cornell.folds"}
    assert set(derived) == paired | worded
    assert all("difference of the two stated accuracies" in derived[i] for i in paired)
    assert all(derived[i].count("'") == 2 for i in worded)  # each quotes the words its number is read from


def test_paired_claims_compare_two_accuracy_claims(claims):
    by_id = {c.id: c for c in claims}
    paired = {c.id: c for c in claims if "paired" in c.checks}
    assert {i: (c.refs, [(n.count, n.basis) for n in c.images]) for i, c in paired.items()} == {
        "t3.grattnet_vs_grcnn.cornell.paired": (("t3.grattnet.cornell.acc", "t3.grcnn.cornell.acc"),
                                                [(1035, "stated"), (885, "derived")]),
        "t4.grattnet_vs_grcnn.jacquard.paired": (("t4.grattnet.jacquard.acc", "t4.grcnn.jacquard.acc"),
                                                 [(5350, "assumed")]),
    }
    for claim in paired.values():
        first, second = (by_id[r] for r in claim.refs)
        assert (first.model, second.model) == ("grattnet", "grcnn") and all(n.reason for n in claim.images)
        assert claim.claimed == pytest.approx(first.claimed - second.claimed)  # 98.1 - 97.7, 94.9 - 94.6
        assert claim.condition("runs").values == (5,)


@pytest.mark.skipif(not PAPER.exists(), reason=f"paper text not found at {PAPER} (set GRASPREPRO_PAPER_TEXT)")
def test_cornell_size_stated_is_the_papers_sentence(claims):
    """1,035 is the paper's own number (its sentence is in the paper); 885 is derived from the public code."""
    (paired,) = [c for c in claims if c.id == "t3.grattnet_vs_grcnn.cornell.paired"]
    stated, derived = paired.images
    quoted = stated.reason.split('"')[1]
    assert quoted == "containing 1,035 RGB-D images and 8,019 grasping annotations"
    assert quoted in PAPER.read_text(encoding="utf-8") and "885" not in PAPER.read_text(encoding="utf-8")
    assert "public code" in derived.reason


@pytest.mark.skipif(not PAPER.exists(), reason=f"paper text not found at {PAPER} (set GRASPREPRO_PAPER_TEXT)")
def test_every_source_sentence_occurs_in_the_paper(claims):
    text = PAPER.read_text(encoding="utf-8")
    assert claims_missing_from_text(claims, text) == []


def test_every_number_occurs_in_its_source_sentence(claims):
    by_id = {c.id: c for c in claims}
    for claim in claims:
        if claim.number == "derived" and "paired" not in claim.checks:  # a number written in words: quoted in the derivation
            words = claim.derivation.split("'")[1]
            assert words in claim.source, (claim.id, words)
            continue
        if "paired" in claim.checks:  # a difference: the sentence prints the two accuracies it is computed from
            numbers = [by_id[r].claimed for r in claim.refs]
        else:
            numbers = [] if claim.claimed is None else [claim.claimed]
        numbers += list(claim.interval or ())
        for value in numbers:
            shown = value / 1e6 if claim.unit == "params" else value
            assert any(form in claim.source for form in (f"{shown:g}", f"{shown:.1f}", f"{shown:,.0f}")), (claim.id, value)


def test_missing_sentence_is_reported():
    claim = load_claims(CLAIMS)[0]
    assert claims_missing_from_text([claim], "a text that lacks it") == [claim.id]
    assert claims_missing_from_text([claim], "  \n ".join(claim.source.split(" "))) == []


def test_decimals_follow_resolution(claims):
    by_id = {c.id: c for c in claims}
    assert by_id["t5.sim.1obj.success"].decimals == 1
    assert by_id["t3.ggcnn.cornell.acc"].decimals == 0


def test_a_good_minimal_file_loads(tmp_path):
    (claim,) = load_claims(write_claims(tmp_path, [GOOD]))
    assert claim.id == "x.model.acc" and claim.claimed == 98.1 and claim.interval is None


@pytest.mark.parametrize(
    "change, key",
    [
        ({"unit": "furlongs"}, "unit"),
        ({"claimed": "lots"}, "claimed"),
        ({"claimed": None}, "claimed"),
        ({"interval": [90.0]}, "interval"),
        ({"interval": [99.0, 90.0]}, "interval"),
        ({"checks": ["vibes"]}, "checks"),
        ({"checks": []}, "checks"),
        ({"colour": "red"}, "colour"),
        ({"kernels": [3, 4]}, "kernels"),
        ({"checks": ["params"], "unit": "params", "resolution": 100000}, "variants"),
        ({"checks": ["wilson"], "interval": [1.0, 2.0], "resolution": 0.1}, "trials"),
        ({"checks": ["timing"], "unit": "ms"}, "measures"),
        ({"checks": ["timing"], "unit": "ms", "measures": "pipeline"}, "device_class"),
        ({"checks": ["timing"], "unit": "ms", "measures": "pipeline", "device_class": "gpu"}, "tolerance"),
        ({"checks": ["timing"], "unit": "ms", "measures": "pipeline", "device_class": "gpu",
          "tolerance": {"value": 0.1, "reason": "why"}, "conditions": TIMING_CONDITIONS}, "conditions.device_class"),
        ({"tolerance": 0.1}, "tolerance"),
        ({"tolerance": {"value": 0.1}}, "tolerance"),
        ({"number": "guessed"}, "number"),
        ({"number": {"derived": ""}}, "number"),
        ({"conditions": {"colour": {"value": 1, "basis": "stated", "reason": "x"}}}, "conditions.colour"),
        ({"conditions": GOOD["conditions"] | {"width": {"value": 1.0, "basis": "stated"}}}, "conditions.width"),
        ({"conditions": GOOD["conditions"] | {"width": {"value": 0, "basis": "stated", "reason": "x"}}}, "conditions.width"),
        ({"conditions": GOOD["conditions"] | {"width": {"value": 1.0, "basis": "hunch", "reason": "x"}}}, "conditions.width"),
        ({"conditions": GOOD["conditions"] | {"protocol": {"value": "fancy", "basis": "stated", "reason": "x"}}},
         "conditions.protocol"),
        ({"conditions": GOOD["conditions"] | {"split_mode": {"value": [], "basis": "stated", "reason": "x"}}},
         "conditions.split_mode"),
        ({"conditions": GOOD["conditions"] | {"architecture": {"value": "grcnn", "basis": "stated", "reason": "x"}}},
         "conditions.architecture"),
        ({"conditions": {k: v for k, v in GOOD["conditions"].items() if k != "runs"}}, "conditions.runs"),
        ({"model": "grcnn"}, "conditions.variant"),
        ({"checks": ["timing"]}, "unit"),
        ({"measures": "wall clock"}, "measures"),
        ({"device_class": "tpu"}, "device_class"),
        ({"model": "GR-AttNet"}, "model"),
        ({"dataset": "imagenet"}, "dataset"),
        ({"checks": ["paired"]}, "refs"),
        ({"checks": ["paired"], "refs": ["a"]}, "images"),
        ({"checks": ["paired"], "refs": ["a"], "images": [{"count": 885, "basis": "stated", "reason": "x"}]}, "refs"),
        ({"images": 885}, "images"),
        ({"images": [{"count": 0, "basis": "stated", "reason": "x"}]}, "images"),
        ({"images": [{"count": 885, "basis": "rumoured", "reason": "x"}]}, "images"),
        ({"bound": "sideways"}, "bound"),
        ({"trials": 0}, "trials"),
        ({"source": "  "}, "source"),
    ],
)
def test_malformed_claim_names_file_id_and_key(tmp_path, change, key):
    path = write_claims(tmp_path, [GOOD | change])
    with pytest.raises(GraspReproError) as error:
        load_claims(path)
    message = str(error.value)
    assert str(path) in message
    assert "x.model.acc" in message
    assert f"'{key}'" in message


def test_missing_key_is_named(tmp_path):
    entry = {k: v for k, v in GOOD.items() if k != "dataset"}
    with pytest.raises(GraspReproError, match=r"claim x\.model\.acc: key 'dataset': missing"):
        load_claims(write_claims(tmp_path, [entry]))


def test_claim_without_id_is_named_by_position(tmp_path):
    entry = {k: v for k, v in GOOD.items() if k != "id"}
    with pytest.raises(GraspReproError, match=r"claim #2: key 'id': missing"):
        load_claims(write_claims(tmp_path, [GOOD, entry]))


def test_duplicate_ids_are_refused(tmp_path):
    with pytest.raises(GraspReproError, match=r"claim x\.model\.acc: key 'id': duplicate"):
        load_claims(write_claims(tmp_path, [GOOD, dict(GOOD)]))


def test_unknown_ref_is_refused(tmp_path):
    bound = GOOD | {"id": "x.bound", "checks": ["bound"], "bound": "lower", "refs": ["nope"]}
    with pytest.raises(GraspReproError, match=r"claim x\.bound: key 'refs': unknown claim id 'nope'"):
        load_claims(write_claims(tmp_path, [GOOD, bound]))


def test_bad_documents_are_refused(tmp_path):
    path = tmp_path / "claims.yaml"
    path.write_text("claims: [unclosed")
    with pytest.raises(GraspReproError, match="not valid YAML"):
        load_claims(path)
    path.write_text("claims: []\n")
    with pytest.raises(GraspReproError, match="key 'claims'"):
        load_claims(path)
    with pytest.raises(GraspReproError, match="not found"):
        load_claims(tmp_path / "absent.yaml")


def test_a_paired_claim_loads_and_its_refs_must_exist(tmp_path):
    other = GOOD | {"id": "y.model.acc", "model": "grcnn", "claimed": 97.7}
    other["conditions"] = {k: v for k, v in GOOD["conditions"].items() if k not in ("variant", "kernels")}
    paired = GOOD | {"id": "x.paired", "claimed": 0.4, "checks": ["paired"], "refs": ["x.model.acc", "y.model.acc"],
                     "images": [{"count": 885, "basis": "stated", "reason": "x"}],
                     "conditions": {"runs": {"value": 5, "basis": "stated", "reason": "five"}}}
    loaded = load_claims(write_claims(tmp_path, [GOOD, other, paired]))
    assert loaded[2].refs == ("x.model.acc", "y.model.acc") and [n.count for n in loaded[2].images] == [885]
    missing = paired | {"refs": ["x.model.acc", "z.model.acc"]}
    with pytest.raises(GraspReproError, match=r"claim x\.paired: key 'refs': unknown claim id 'z\.model\.acc'"):
        load_claims(write_claims(tmp_path, [GOOD, other, missing]))
    itself = paired | {"refs": ["x.model.acc", "x.paired"]}
    with pytest.raises(GraspReproError, match=r"claim x\.paired: key 'refs': a claim cannot refer to itself"):
        load_claims(write_claims(tmp_path, [GOOD, other, itself]))
