"""The label-free ``foreground`` protocol: the crop centred on the depth foreground (or the image centre), on a
hand-made sample whose object stands away from its labels; its per-image ``crop_centre`` record; the centre baseline
under it; the one protocol -> preparer dispatch; the vocabularies; comparability; the tables' label-free column."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import resultfiles as rf
from prepared_examples import centre_baseline, prepare_examples

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.transforms import (
    CROP_CENTRES,
    ViewSettings,
    crop_center,
    foreground_center,
    prepare_example,
    prepare_foreground_example,
    prepare_public_example,
)
from grasprepro.evaluate.evaluation import PREPARERS, accuracy_summary, judge_example, protocol_preparer
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.protocol import PROTOCOL_IOU, PROTOCOLS
from grasprepro.grasp import GraspRectangle
from grasprepro.paper.claims import load_claims
from grasprepro.report.results import LoadedResults, discover_inputs, load_results

ROOT = Path(__file__).resolve().parents[2]
TRUTH = GraspRectangle(50.0, 50.0, 0.0, 20.0, 10.0)  # the label: at the image centre
VIEW = ViewSettings(40, 40)  # a 40-pixel crop, not resized: input pixels are native pixels


def object_sample(table: float = 1.0, height: float = 0.1) -> GraspSample:
    """A 100x100 image: a table `table` metres away and one block `height` metres tall at rows 10-19, cols 60-79,
    away from the ground truth at the centre (foreground centroid x = 69.5, y = 14.5)."""
    depth = np.full((100, 100), table, np.float32)
    depth[10:20, 60:80] = table - height
    return GraspSample("img", "obj", np.zeros((100, 100, 3), np.uint8), depth, [TRUTH])


def test_crop_is_centred_on_the_foreground_centroid_kept_inside_the_image():
    sample = object_sample()
    assert crop_center(sample, 40) == pytest.approx((50.0, 50.0))  # the labels' centre
    center, source = foreground_center(sample, 40)
    assert source == "foreground"
    assert center == pytest.approx((69.5, 19.5))  # y 14.5 moved to (40 - 1) / 2 so the crop stays inside
    assert foreground_center(sample, 10)[0] == pytest.approx((69.5, 14.5))  # a small crop: the centroid itself
    example = prepare_foreground_example(sample, VIEW, "depth")
    assert example.crop_centre == "foreground" and example.view.center == pytest.approx((69.5, 19.5))


def test_a_block_lower_than_the_threshold_is_no_foreground_and_the_image_centre_is_recorded():
    flat = object_sample(height=0.005)  # 5 mm: below the 1 cm a pixel must stand above the table
    center, source = foreground_center(flat, 40)
    assert source == "image" and center == pytest.approx((49.5, 49.5))
    example = prepare_foreground_example(flat, VIEW, "depth")
    row = judge_example(example, [TRUTH], MetricSettings(protocol="foreground"))
    assert row["crop_centre"] == "image" and row["protocol"] == "foreground"
    assert prepare_example(flat, VIEW, "depth").crop_centre == "truth"
    per_image = pd.DataFrame([row, judge_example(prepare_foreground_example(object_sample(), VIEW, "depth"), [TRUTH],
                                                 MetricSettings(protocol="foreground"))])
    assert accuracy_summary(per_image)["crop_centres"] == {"foreground": 1, "image": 1}
    assert set(CROP_CENTRES) == {"truth", "foreground", "image"}


def test_public_crop_records_truth_or_the_whole_image():
    sample = object_sample()
    assert prepare_public_example(sample, VIEW, "depth").crop_centre == "truth"
    assert prepare_public_example(sample, ViewSettings(100, 40), "depth").crop_centre == "image"


def test_centre_baseline_under_foreground_differs_from_exact_on_an_off_centre_object():
    samples = [object_sample()]
    metric = MetricSettings(protocol="exact", also_protocols=("foreground",))
    exact = centre_baseline(prepare_examples(samples, VIEW, "exact", "depth"), 20.0, metric.under("exact"))
    label_free = centre_baseline(prepare_examples(samples, VIEW, "foreground", "depth"), 20.0, metric.under("foreground"))
    assert exact["correct"].tolist() == [True]  # the crop's centre is the label's centre
    assert label_free["correct"].tolist() == [False]  # the crop's centre is the block's, 20-odd px from the label
    assert label_free["crop_centre"].tolist() == ["foreground"] and exact["crop_centre"].tolist() == ["truth"]
    assert PROTOCOL_IOU["foreground"] == "exact"


def test_one_dispatch_from_protocol_to_preparer():
    assert set(PREPARERS) == set(PROTOCOLS) == set(PROTOCOL_IOU)
    assert protocol_preparer("foreground") is prepare_foreground_example
    assert protocol_preparer("public") is prepare_public_example and protocol_preparer("exact") is prepare_example
    with pytest.raises(GraspReproError, match="unknown evaluation protocol 'loose'"):
        protocol_preparer("loose")
    from prepared_examples import validation_examples

    from grasprepro.models.checkpoints import CheckpointHeader
    from grasprepro.models.postprocess import PostSettings
    from grasprepro.models.spec import ModelSpec
    from grasprepro.provenance import Provenance

    trained = CheckpointHeader(ModelSpec("ggcnn", width_mult=0.25), VIEW, PostSettings(), "scale150", Provenance.here())
    assert [e.crop_centre for e in validation_examples([object_sample()], trained, protocol="foreground")] == ["foreground"]
    assert [e.crop_centre for e in validation_examples([object_sample()], trained)] == ["truth"]  # training's default


def test_the_claims_vocabulary_and_the_schema_list_every_protocol():
    import yaml

    assert "foreground" in PROTOCOLS
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    block = schema["properties"]["evaluation"]["properties"]
    assert "foreground" in block["protocol"]["enum"] and "foreground" in block["also_protocols"]["items"]["enum"]
    assert MetricSettings.from_config({"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30, "protocol": "public",
                                       "also_protocols": ["exact", "foreground"]}).protocols == ("public", "exact", "foreground")


# --------------------------------------------------------------------------- evaluate end to end


def test_evaluate_reports_foreground_beside_the_headline(tmp_path, capsys):
    from test_protocols import JACQUARD, write_released_like

    from grasprepro.data.record import describe, write_record
    from grasprepro.models.spec import ModelSpec

    record = tmp_path / "jacquard.json"
    block = {"format": "jacquard", "source": "manual", "crop_size": 128, "jacquard_depth": "perfect", "expected_images": 1}
    write_record(describe("jacquard-fixture", block, JACQUARD), record)
    ckpt = write_released_like(tmp_path / "gg.pt", ModelSpec("ggcnn", width_mult=0.25), 96)
    per_image = tmp_path / "per-image.csv"
    assert main(["evaluate", "--checkpoint", str(ckpt), "--record", str(record), "--protocol", "exact",
                 "--also-protocol", "foreground", "--per-image", str(per_image)]) == 0
    frame = pd.read_csv(per_image).set_index("protocol")
    assert frame.loc["exact", "crop_centre"] == "truth" and frame.loc["foreground", "crop_centre"] in ("foreground", "image")
    summary = json.loads(per_image.with_suffix(".json").read_text())
    assert summary["also_protocols"] == ["foreground"]
    counts = summary["sensitivity"]["foreground"]["checkpoint"]["all"]["crop_centres"]
    assert sum(counts.values()) == 1 and set(counts) <= {"foreground", "image"}
    assert "protocol=foreground n=1" in capsys.readouterr().out


# --------------------------------------------------------------------------- audit and tables


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    return load_results(discover_inputs(rf.write_preset(tmp_path_factory.mktemp("real"))))


@pytest.fixture(scope="module")
def claims():
    return load_claims(ROOT / "paper_tables" / "claims.yaml")


def with_foreground(real: LoadedResults, accuracy: float = 0.125) -> LoadedResults:
    """`real` with every accuracy row repeated under ``foreground`` as a sensitivity row, at `accuracy`."""
    extra = real.accuracy.assign(protocol="foreground", protocol_role="sensitivity", accuracy=accuracy,
                                 correct=lambda f: (f["n"] * accuracy).round().astype(int))
    return LoadedResults(real.accuracy, real.curves, real.timing, real.simulation, real.per_image, sensitivity=extra)


def test_a_foreground_row_is_not_comparable_with_a_public_claim(real, claims):
    from grasprepro.report.audit.data_backed import audit_data_backed, judge_accuracy

    by_id = {c.id: c for c in claims}
    row = judge_accuracy(by_id["t3.grattnet.cornell.acc"], rf.matching_group(real, protocol="foreground"), "val_best")
    assert row.mismatches == ("protocol",) and "protocol: foreground, the claim: public" in row.why
    # a sensitivity row is never a headline: the audit of the same results with foreground rows beside is unchanged
    assert audit_data_backed(claims, with_foreground(real)) == audit_data_backed(claims, real)


def test_accuracy_tables_give_the_label_free_crop_beside_the_headline(real, claims):
    from grasprepro.report.tables.accuracy import comparison_table, multi_table
    from grasprepro.report.tables.protocols import protocol_sensitivity_table

    header = "best-on-val, test, label-free crop, %"
    for results, expect in ((real, "not run"), (with_foreground(real), "12.5")):
        t3 = comparison_table(results, claims, [], "cornell", "table3", "Table 3")
        multi = multi_table(results, claims)
        for table in (t3, multi):
            cells = table.display()[header]
            assert len(cells) and all(c.startswith(expect) for c in cells), (table.name, list(cells))
            assert any("label-free crop" in n for n in table.notes)
    t3 = comparison_table(with_foreground(real), claims, [], "cornell", "table3", "Table 3").frame
    assert (t3["label_free_test_best_mean_pct"] == 12.5).all()
    assert t3["label_free_test_best_mean_pct"].notna().all() and not math.isnan(t3["label_free_test_best_n"].iloc[0])
    sensitivity = protocol_sensitivity_table(with_foreground(real))
    shown = set(sensitivity.display()["protocol"])
    assert "foreground (label-free crop)" in shown
    assert "label-free crop: centred on the depth foreground's centroid, or the image centre when none" in sensitivity.notes[0]
