"""The evaluation summary file (grasprepro.evaluate.summary): one shape for evaluate and the baseline, read strictly."""

from __future__ import annotations

import json

import pytest
import resultfiles as rf

from grasprepro import GraspReproError
from grasprepro.evaluate.summary import BASELINE, BASELINE_KEYS, EVALUATION_KEYS, EvaluationSummary, load_summary


@pytest.fixture()
def model_summary(tmp_path) -> dict:
    return rf.write_evaluation(tmp_path, "grcnn", rf.CORNELL, rf.CORNELL, rf.CORNELL_WRONG["grcnn"], {"val": 20, "test": 10})


@pytest.fixture()
def baseline_summary(tmp_path) -> dict:
    return rf.write_evaluation(tmp_path, BASELINE, rf.CORNELL, rf.CORNELL, rf.CORNELL_BASELINE_WRONG, {"val": 20, "test": 10})


def test_a_model_summary_round_trips_in_its_key_order(model_summary):
    summary = EvaluationSummary.from_dict(model_summary, "m.json")
    assert not summary.is_baseline and summary.run.model == "grcnn" and summary.checkpoint_path is None
    assert summary.as_dict() == model_summary and tuple(summary.as_dict()) == EVALUATION_KEYS
    assert EvaluationSummary.from_dict(json.loads(summary.to_json())) == summary


def test_the_baselines_summary_keeps_its_own_key_order(baseline_summary):
    summary = EvaluationSummary.from_dict(baseline_summary, "b.json")
    assert summary.is_baseline and summary.run.seed == 0 and summary.model_spec is None
    assert tuple(summary.as_dict()) == BASELINE_KEYS and "checkpoint_path" not in summary.as_dict()
    assert summary.to_json() == json.dumps(baseline_summary, indent=2) + "\n"


def test_the_file_reads_back_as_written(tmp_path, model_summary):
    path = tmp_path / "train" / "cornell" / rf.SPLIT / "grcnn" / "fold0" / "seed0" / "eval-cornell.json"
    assert path.read_text() == EvaluationSummary.from_dict(model_summary).to_json()
    assert load_summary(path).as_dict() == model_summary


@pytest.mark.parametrize("change, message", [
    (lambda s: s.pop("provenance"), r"f.json: evaluation summary lacks \['provenance'\]"),
    (lambda s: s.update(extra=1), r"f.json: evaluation summary has unknown key\(s\) \['extra'\]"),
    (lambda s: s.update(protocol="loose"), r"f.json: evaluation summary's protocol must be one of"),
    (lambda s: s.update(sensitivity={"public": {}}), r"f.json: sensitivity holds \['public'\], also_protocols names \[\]"),
    (lambda s: s.update(sensitivity={"exact": {}}, also_protocols=["exact"]), r"sensitivity names protocol\(s\) \['exact'\]"),
    (lambda s: s["run"].pop("seed"), r"f.json: run: malformed run identity"),
])
def test_a_summary_off_its_shape_is_an_error_naming_the_file(model_summary, change, message):
    values = json.loads(json.dumps(model_summary))
    change(values)
    with pytest.raises(GraspReproError, match=message):
        EvaluationSummary.from_dict(values, "f.json")


def test_the_baseline_has_no_checkpoint_path(baseline_summary):
    with pytest.raises(GraspReproError, match=r"f.json: baseline summary has unknown key\(s\) \['checkpoint_path'\]"):
        EvaluationSummary.from_dict({**baseline_summary, "checkpoint_path": None}, "f.json")
    with pytest.raises(GraspReproError, match="f.json: evaluation summary must be a JSON object"):
        EvaluationSummary.from_dict([baseline_summary], "f.json")


def test_an_unreadable_file_is_an_error_naming_it(tmp_path):
    path = tmp_path / "eval-x.json"
    path.write_text("{")
    with pytest.raises(GraspReproError, match=r"eval-x.json: cannot read evaluation summary"):
        load_summary(path)
