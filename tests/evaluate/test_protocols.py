"""The evaluation protocols (public | exact), `evaluate --checkpoint` and `predict` on tiny fixtures.

The public protocol's resize and int cast are checked against values derived by hand from the
public loaders' definitions (scikit-image's resize with its pixel-centre mapping, 'reflect' border and
Gaussian anti-aliasing; ``((p - c) + c).astype(int)``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
import yaml
from probe import modules_after_main

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.record import describe, write_record
from grasprepro.data.transforms import (
    ViewSettings,
    normalise_depth,
    prepare_public_example,
    public_crop,
    public_truths,
    skimage_resize,
)
from grasprepro.evaluate.accuracy import ACCURACY_COLUMNS, accuracy_rows
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.protocol import PROTOCOLS
from grasprepro.evaluate.summary import EvaluationSummary
from grasprepro.grasp import GraspRectangle
from grasprepro.metrics import wilson_interval
from grasprepro.models.checkpoints import CheckpointHeader, save_checkpoint
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.plan.resources import metric_keys
from grasprepro.provenance import DatasetRef, Provenance

ROOT = Path(__file__).resolve().parents[2]
JACQUARD = ROOT / "tests" / "fixtures" / "real" / "jacquard"
OBJECT = "3f1f0d2e7a9b4c5d6e8f00112233aabb"


def sample_with(grasps, size=1024, rgb=None, depth=None) -> GraspSample:
    rgb = np.zeros((size, size, 3), np.uint8) if rgb is None else rgb
    depth = np.ones((size, size), np.float32) if depth is None else depth
    return GraspSample("img", "obj", rgb, depth, list(grasps))


# ---------------------------------------------------------------------------- the public geometry, by hand


def test_int_cast_of_scaled_corners_by_hand():
    # 1024 -> 224: factor 0.21875. Corners (80.6, 40.2) (120.6, 40.2) (120.6, 60.2) (80.6, 60.2) scale to
    # (17.63125, 8.79375) (26.38125, 8.79375) (26.38125, 13.16875) (17.63125, 13.16875): cast to int.
    sample = sample_with([GraspRectangle(100.6, 50.2, 0.0, 40.0, 20.0)])
    truths = public_truths(sample, 0, 0, 224 / 1024, 224)
    assert truths.tolist() == [[[17, 8], [26, 8], [26, 13], [17, 13]]]
    # the cast truncates toward zero, as numpy's astype(int): -3.9375 -> -3 (not floor's -4)
    edge = public_truths(sample_with([GraspRectangle(2.0, 50.0, 0.0, 40.0, 20.0)]), 0, 0, 224 / 1024, 224)
    assert edge[0, 0].tolist() == [-3, 8]  # x: (2 - 20) * 0.21875 = -3.9375; y: 40 * 0.21875 = 8.75


def test_crop_offsets_before_casting_and_whole_image_crop():
    # a 640x480 image with a 224 crop: centred on the int-cast mean of the rounded corners, kept inside
    sample = sample_with([GraspRectangle(600.4, 100.6, 0.0, 20.0, 10.0)], size=480)
    sample.rgb = np.zeros((480, 640, 3), np.uint8)
    sample.depth = np.ones((480, 640), np.float32)
    left, top, side = public_crop(sample, 224)
    assert (left, top, side) == (640 - 224, 0, 224)  # cx 600 - 112 > 640 - 224; cy 100 - 112 < 0
    truths = public_truths(sample, left, top, 1.0, 224)
    # corner 0: (590.4, 95.6) - (416, 0) = (174.4, 95.6) -> (174, 95)
    assert truths[0, 0].tolist() == [174, 95]
    assert public_crop(sample_with([GraspRectangle(10, 10, 0, 5, 5)], size=1024), 1024) == (0, 0, 1024)


def test_skimage_resize_upscale_by_hand_truncates_uint8():
    # 2 -> 4 pixels: output i samples input (i + 0.5) / 2 - 0.5 = -0.25, 0.25, 0.75, 1.25 with a mirrored border,
    # so [0, 101] -> [25.25, 25.25, 75.75, 75.75]; cast back to uint8 by truncation: [25, 25, 75, 75]
    image = np.tile(np.array([[0, 101]], np.uint8), (2, 1))
    assert skimage_resize(image, 4).tolist() == [[25, 25, 75, 75]] * 4
    assert skimage_resize(image.astype(np.float32), 4)[0].tolist() == pytest.approx([25.25, 25.25, 75.75, 75.75])


def test_skimage_resize_downscale_is_anti_aliased_by_hand():
    # 4 -> 2: a Gaussian of sigma (4/2 - 1) / 2 = 0.5 first (weights exp(-2 k^2), |k| <= 2, mirrored border),
    # then output i samples input 2 i + 0.5. Row [0, 0, 100, 100]: filtered f0 = 100 (w2 + w2) / W at the mirror,
    # f1 = 100 (w1 + w2) / W; output 0 = (f0 + f1) / 2, output 1 = 100 - output 0.
    w = {k: math.exp(-2 * k * k) for k in range(3)}
    total = w[0] + 2 * w[1] + 2 * w[2]
    f0, f1 = 100 * 2 * w[2] / total, 100 * (w[1] + w[2]) / total
    out = skimage_resize(np.tile(np.array([[0, 0, 100, 100]], np.float64), (4, 1)), 2)
    assert out[0].tolist() == pytest.approx([(f0 + f1) / 2, 100 - (f0 + f1) / 2], abs=1e-9)
    assert out[0, 0] > 5  # a plain bilinear resize would give 0 and 100


def test_public_example_normalises_depth_before_resizing():
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.5, 2.5, (64, 64)).astype(np.float32)
    rgb = rng.integers(0, 256, (64, 64, 3), dtype=np.uint8)
    sample = sample_with([GraspRectangle(30.3, 31.7, 0.4, 20.0, 8.0)], size=64, rgb=rgb, depth=depth)
    example = prepare_public_example(sample, ViewSettings(64, 24), "rgbd")
    assert np.array_equal(example.x[0], skimage_resize(normalise_depth(depth), 24))
    rgb_small = skimage_resize(rgb, 24).astype(np.float32) / 255.0
    assert np.allclose(example.x[1:], (rgb_small - rgb_small.mean()).transpose(2, 0, 1))
    assert example.truths.dtype == np.float64 and np.array_equal(example.truths, np.trunc(example.truths))


def test_protocols_are_the_schemas():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    block = schema["properties"]["evaluation"]["properties"]
    assert tuple(block["protocol"]["enum"]) == PROTOCOLS
    assert tuple(block["also_protocols"]["items"]["enum"]) == PROTOCOLS
    from grasprepro.grasp import WIDTH_TARGETS
    from grasprepro.models.spec import ARCHITECTURES, MODEL_SETTINGS

    model = schema["properties"]["models"]["additionalProperties"]["properties"]
    assert set(MODEL_SETTINGS) <= set(model) and tuple(model["width_target"]["enum"]) == WIDTH_TARGETS
    assert tuple(model["name"]["enum"]) == ARCHITECTURES


def test_presets_protocols_and_per_model_settings():
    presets = {p.stem: yaml.safe_load(p.read_text()) for p in (ROOT / "config").glob("*.yaml") if p.stem != "datasets"}
    for name, preset in presets.items():
        metric = MetricSettings.from_config({k: preset["evaluation"][k] for k in metric_keys(preset["evaluation"])}, name)
        # every preset but the test fixtures' reports the label-free crop beside its headline (issue 19)
        if name.startswith("paper"):
            assert metric.protocol == "public" and metric.also_protocols == ("exact", "foreground"), name
        elif name == "tiny":
            assert metric.protocol == "exact" and metric.also_protocols == (), name
        else:
            assert metric.protocol == "exact" and metric.also_protocols == ("foreground",), name
    ggcnn = presets["paper"]["models"]["ggcnn"]
    assert ggcnn["input_size"] == 300 and ggcnn["width_target"] == "scale150"
    assert ModelSpec.from_config(ggcnn) == ModelSpec("ggcnn")  # settings beside the spec, not part of it


def test_metric_refuses_unknown_protocols_and_keys():
    base = {"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30.0}
    with pytest.raises(GraspReproError, match="missing \\['protocol'\\]"):
        MetricSettings.from_config(base)
    with pytest.raises(GraspReproError, match="unknown evaluation protocol 'loose'"):
        MetricSettings.from_config({**base, "protocol": "loose"})
    with pytest.raises(GraspReproError, match="unknown \\['iou'\\]"):
        MetricSettings.from_config({**base, "protocol": "exact", "iou": 1})
    with pytest.raises(GraspReproError, match="repeats a protocol"):
        MetricSettings.from_config({**base, "protocol": "exact", "also_protocols": ["exact"]})


def test_protocol_column_follows_metric_in_the_accuracy_table():
    columns = list(ACCURACY_COLUMNS)
    assert columns[columns.index("metric") + 1] == "protocol"


# ---------------------------------------------------------------------------- evaluate and predict on fixtures


@pytest.fixture()
def jacquard_record(tmp_path) -> Path:
    block = {"format": "jacquard", "source": "manual", "crop_size": 128, "jacquard_depth": "perfect", "expected_images": 1}
    out = tmp_path / "jacquard.json"
    write_record(describe("jacquard-fixture", block, JACQUARD), out)
    return out


def write_released_like(path: Path, spec: ModelSpec, input_size: int, seed: int = 0) -> Path:
    torch.manual_seed(seed)
    model = spec.build().eval()
    head = model.heads.quality if hasattr(model, "heads") else model.quality
    with torch.no_grad():  # a flat quality map above the threshold: an untrained network still yields grasps
        head.weight.zero_()
        head.bias.fill_(1.0)
    prov = Provenance.here(weights="sha256:" + "0" * 64, weights_origin="released",
                           weights_source="someone/repo@abc:weights.pt sha256:" + "0" * 64)
    trained = CheckpointHeader(spec, ViewSettings(input_size, input_size), PostSettings(threshold=0.0), "scale150", prov)
    save_checkpoint(path, trained, model)
    return path


def test_evaluate_any_checkpoint_without_a_run_folder(tmp_path, jacquard_record, capsys):
    ckpt = write_released_like(tmp_path / "gg.pt", ModelSpec("ggcnn", width_mult=0.25), 96)
    per_image = tmp_path / "out" / "per-image.csv"
    assert main(["evaluate", "--checkpoint", str(ckpt), "--record", str(jacquard_record), "--protocol", "public",
                 "--also-protocol", "exact", "--per-image", str(per_image)]) == 0
    frame = pd.read_csv(per_image)
    assert sorted(frame["protocol"]) == ["exact", "public"] and set(frame["checkpoint"]) == {"checkpoint"}
    assert (frame.loc[frame["protocol"] == "public", "correct"] == frame.loc[frame["protocol"] == "public", "correct_raster"]).all()
    summary = json.loads(per_image.with_suffix(".json").read_text())
    assert summary["protocol"] == "public" and set(summary["sensitivity"]) == {"exact"}
    assert summary["results"]["checkpoint"]["all"]["n"] == 1 and summary["run"] is None
    prov = summary["provenance"]["checkpoint"]
    assert prov["weights_origin"] == "released" and prov["weights_source"].startswith("someone/repo@abc")
    assert "protocol=public n=1" in capsys.readouterr().out


def test_an_evaluation_job_imports_neither_scipy_stats_nor_matplotlib(tmp_path, jacquard_record):
    """The summary holds counts; the accuracy table adds the interval. scipy.stats would cost each job a second."""
    ckpt = write_released_like(tmp_path / "gg.pt", ModelSpec("ggcnn", width_mult=0.25), 96)
    seen = modules_after_main(["evaluate", "--checkpoint", str(ckpt), "--record", str(jacquard_record), "--protocol",
                               "public", "--per-image", str(tmp_path / "per-image.csv")], ["scipy.stats", "matplotlib"])
    assert seen == {"scipy.stats": False, "matplotlib": False}
    assert json.loads((tmp_path / "per-image.json").read_text())["results"]["checkpoint"]["all"]["n"] == 1


def test_accuracy_rows_carry_protocol_and_role():
    summary = json.loads(json.dumps({
        "run": {"dataset": "d", "split": "s", "split_mode": "image", "fold": 0, "seed": 0, "model": "m", "split_folds": 5,
                "split_train_share": 0.8},
        "eval_dataset": "d", "model_spec": {"name": "ggcnn"}, "description": "GG-CNN", "parameters": 1,
        "parameters_full_width": 1, "best_epoch": 1, "epochs": 2, "metric": {"num_grasps": 1}, "protocol": "public",
        "also_protocols": ["exact"], "checkpoint_path": None, "view": {"crop_size": 10, "input_size": 10}, "post": {"min_distance": 20}, "width_target": "public",
        "results": {"best": {"val": {"n": 4, "exact": {"correct": 1, "accuracy": 0.25},
                                     "raster": {"correct": 3, "accuracy": 0.75}}}},
        "sensitivity": {"exact": {"best": {"val": {"n": 4, "exact": {"correct": 2, "accuracy": 0.5},
                                                   "raster": {"correct": 2, "accuracy": 0.5}}}}},
        "provenance": {"best": Provenance.here([DatasetRef("train", "d", "jacquard", "manual", 4),
                                                DatasetRef("evaluate", "d", "jacquard", "manual", 4)]).as_dict()},
    }))
    rows = accuracy_rows(EvaluationSummary.from_dict(summary))
    assert [(r["protocol"], r["protocol_role"], r["correct"]) for r in rows] == [("public", "headline", 3), ("exact", "sensitivity", 2)]
    # the interval comes from the verdict's counts (the summary holds no interval): scipy's Wilson interval
    assert [(r["ci95_lo"], r["ci95_hi"]) for r in rows] == [wilson_interval(3, 4), wilson_interval(2, 4)]
    with pytest.raises(GraspReproError, match="s.json: evaluation summary's protocol must be one of"):
        EvaluationSummary.from_dict({**summary, "protocol": "loose"}, "s.json")


@pytest.mark.parametrize("argv_tail, message", [
    (["--protocol", "exact"], "ckpt.pt: not a readable checkpoint"),
    (["--metric-json", '{"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30, "protocol": "exact", "iou": 2}'],
     "--metric-json: expected keys"),
    ([], "--checkpoint needs --protocol"),
])
def test_evaluate_refuses_bad_input_in_one_line(tmp_path, jacquard_record, capsys, argv_tail, message):
    ckpt = tmp_path / "ckpt.pt"
    write_released_like(ckpt, ModelSpec("ggcnn", width_mult=0.25), 96)
    ckpt.write_bytes(ckpt.read_bytes()[:500])  # truncated
    code = main(["evaluate", "--checkpoint", str(ckpt), "--record", str(jacquard_record),
                 "--per-image", str(tmp_path / "p.csv"), *argv_tail])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and message in err


def test_predict_draws_and_writes_the_rectangles(tmp_path, capsys):
    ckpt = write_released_like(tmp_path / "gr.pt", ModelSpec("grcnn", width_mult=0.125), 128)
    folder = JACQUARD / OBJECT
    out, rects = tmp_path / "p.png", tmp_path / "p.json"
    assert main(["predict", "--checkpoint", str(ckpt), "--rgb", str(folder / f"0_{OBJECT}_RGB.png"),
                 "--depth", str(folder / f"0_{OBJECT}_perfect_depth.tiff"), "--out", str(out), "--json", str(rects),
                 "--num-grasps", "2"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    document = json.loads(rects.read_text())
    assert document["weights_origin"] == "released" and document["crop"]["input_size"] == 128
    assert 1 <= len(document["grasps"]) <= 2 and len(document["grasps"][0]["corners"]) == 4
    assert "figure:" in capsys.readouterr().out


def test_predict_reads_16bit_png_depth_and_refuses_a_missing_rgb(tmp_path, capsys):
    ckpt = write_released_like(tmp_path / "gg.pt", ModelSpec("ggcnn", width_mult=0.25), 48)
    depth = ROOT / "tests" / "fixtures" / "real" / "multi" / "rgbd" / "depth_0000.png"
    assert main(["predict", "--checkpoint", str(ckpt), "--depth", str(depth), "--out", str(tmp_path / "g.png")]) == 0
    capsys.readouterr()
    rgbd = write_released_like(tmp_path / "gr.pt", ModelSpec("grcnn", width_mult=0.125), 48)
    assert main(["predict", "--checkpoint", str(rgbd), "--depth", str(depth), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "gr.pt" in err and "give --rgb" in err
    assert main(["predict", "--checkpoint", str(rgbd), "--rgb", str(depth), "--depth", str(tmp_path / "none.tiff"),
                 "--out", str(tmp_path / "y.png")]) == 2
    assert "none.tiff" in capsys.readouterr().err


def test_agreement_counts_differing_images_per_protocol(tmp_path, capsys):
    ours = tmp_path / "ours.csv"
    pd.DataFrame({"image_id": ["a", "b", "a", "b"], "protocol": ["public", "public", "exact", "exact"],
                  "correct": [True, False, False, False]}).to_csv(ours, index=False)
    theirs = tmp_path / "theirs.csv"
    pd.DataFrame({"image_id": ["b", "a"], "verdict": [False, True]}).to_csv(theirs, index=False)
    out = tmp_path / "both.csv"
    assert main(["agreement", "--ours", str(ours), "--theirs", str(theirs), "--their-column", "verdict", "--out", str(out)]) == 0
    assert pd.read_csv(out).groupby("protocol")["same"].sum().to_dict() == {"exact": 1, "public": 2}
    assert "differ" in capsys.readouterr().out
    pd.DataFrame({"image_id": ["a", "c"], "verdict": [True, True]}).to_csv(theirs, index=False)
    assert main(["agreement", "--ours", str(ours), "--theirs", str(theirs), "--their-column", "verdict"]) == 2
    assert "name different images" in capsys.readouterr().err
