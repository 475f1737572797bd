"""The sample store: the same images in the same order as loading them all, never more held than its budget,
and training, evaluation and the centre baseline through it give what they gave with every image in a list."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch
from prepared_examples import centre_baseline, prepare_examples, validation_examples

from grasprepro import GraspReproError
from grasprepro.data.formats import open_dataset
from grasprepro.data.formats.convert import convert_all
from grasprepro.data.sample_store import ByteBudget, CachedSequence, SampleStore, cache_mb, chunks, nbytes
from grasprepro.data.synthetic import SynthSettings, generate
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.baseline import score_baseline
from grasprepro.evaluate.evaluation import accuracy_summary, score_examples
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.evaluate.scoring import score_checkpoints, scoring_twins
from grasprepro.models.checkpoints import CheckpointHeader
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance
from grasprepro.train.training import TrainSettings, train

MODEL = CheckpointHeader(ModelSpec("grcnn", width_mult=0.125), ViewSettings(224, 64), PostSettings.for_input(64, "scaled"),
                     "scale150", Provenance())
METRIC = MetricSettings(protocol="exact", also_protocols=("public", "foreground"))


@pytest.fixture(scope="module")
def index(tmp_path_factory):
    """12 Cornell images (6 objects) in the dataset's own layout (PCD files, cpos/cneg, z.txt), depth converted."""
    root = tmp_path_factory.mktemp("cornell-store")
    generate(SynthSettings("cornell", 12, seed=11, views_per_object=2), root)
    convert_all(root, root / "depth_manifest.csv")
    return open_dataset("cornell", root)


def load_samples(index, ids: list[str]) -> list:
    """The listed images, all loaded at once: what the store must give, in the same order."""
    return [index.load(i) for i in ids]


def same_sample(a, b) -> bool:
    return (a.image_id == b.image_id and a.object_id == b.object_id and np.array_equal(a.rgb, b.rgb)
            and np.array_equal(a.depth, b.depth) and [g.corners().tolist() for g in a.grasps] == [g.corners().tolist() for g in b.grasps])


@pytest.mark.parametrize("budget_samples", [None, 0, 3])
def test_store_gives_the_samples_of_load_samples_in_their_order(index, budget_samples):
    ids = list(reversed(index.ids))[::2] + list(reversed(index.ids))[1::2]  # an order that is not the index's
    listed = load_samples(index, ids)
    budget = None if budget_samples is None else ByteBudget(budget_samples * nbytes(listed[0]))
    store = SampleStore(index, ids, budget)
    assert len(store) == len(listed) and store.ids == ids
    for _ in range(2):  # a second pass: kept items and items loaded again alike
        assert all(same_sample(a, b) for a, b in zip(store, listed))
    assert [s.image_id for s in store[2:5]] == ids[2:5] and store[-1].image_id == ids[-1]
    assert store[np.int64(1)].image_id == ids[1]  # numpy indices, as a batch's picks are


def test_a_budget_smaller_than_the_set_is_never_exceeded(index):
    one = nbytes(index.load(index.ids[0]))
    assert one >= 480 * 640 * (3 + 4)  # uint8 RGB and float32 depth (and the rectangles' corners)
    budget = ByteBudget(int(3.5 * one))
    store = SampleStore(index, index.ids, budget)
    rng = np.random.default_rng(0)
    for k in rng.integers(len(store), size=60):
        store[k]
        assert store.kept_bytes <= budget.limit and budget.used <= budget.limit
    assert store.kept == 3  # images differ in size by their rectangles only
    assert store.loads > len(store)  # the rest was loaded again when used
    full = SampleStore(index, index.ids)  # no limit: each image loaded once, as a list
    for _ in range(3):
        list(full)
    assert full.loads == full.kept == len(index.ids)


def test_one_budget_shared_by_two_stores_holds_no_more_than_it(index):
    one = nbytes(index.load(index.ids[0]))
    budget = ByteBudget(5 * one)
    a, b = SampleStore(index, index.ids[:6], budget), SampleStore(index, index.ids[6:], budget)
    assert a.fill() == 5
    list(b)
    assert b.kept == 0 and a.kept_bytes + b.kept_bytes == budget.used <= budget.limit


def test_cached_sequence_and_helpers():
    made = []
    seq = CachedSequence(5, lambda k: made.append(k) or np.zeros(10, np.uint8), ByteBudget(25))
    assert [len(x) for x in seq[::2]] == [10, 10, 10] and seq.kept == 2 and made == [0, 2, 4]
    with pytest.raises(IndexError):
        seq[5]
    assert [len(c) for c in chunks(list(range(10)), 4)] == [4, 4, 2]
    assert cache_mb(16000) == 8000
    with pytest.raises(GraspReproError, match="at least 0"):
        ByteBudget(-1)


def test_an_id_not_in_the_dataset_is_an_error_naming_its_folder(index):
    with pytest.raises(GraspReproError, match=f"{index.root}.*'pcd9999'"):
        SampleStore(index, [index.ids[0], "pcd9999"])


def test_training_through_a_small_store_equals_training_on_lists(index, tmp_path):
    ids_train, ids_val = index.ids[:8], index.ids[8:]
    settings = TrainSettings(epochs=2, batches_per_epoch=3, batch_size=4, seed=3)
    train(MODEL, load_samples(index, ids_train), load_samples(index, ids_val), settings, tmp_path / "list", METRIC,
          progress=False)
    example = nbytes(validation_examples(load_samples(index, ids_val[:1]), MODEL)[0])
    budget = ByteBudget(2 * example + int(2.5 * nbytes(index.load(ids_train[0]))))  # 2 validation examples, then 2 images
    store = SampleStore(index, ids_train, budget)
    train(MODEL, store, SampleStore(index, ids_val, ByteBudget(0)), settings, tmp_path / "store", METRIC,
          progress=False, budget=budget)
    assert store.kept == 2 and budget.used <= budget.limit
    assert (tmp_path / "list" / "metrics.csv").read_bytes() == (tmp_path / "store" / "metrics.csv").read_bytes()
    for name in ("best.pt", "last.pt"):
        a = torch.load(tmp_path / "list" / name, weights_only=True)["model"]
        b = torch.load(tmp_path / "store" / name, weights_only=True)["model"]
        assert all(torch.equal(a[k], b[k]) for k in a)


def list_scoring(checkpoints, samples, metric):
    """Scoring as `grasprepro evaluate` did before the store: per checkpoint, protocol and part, every example at once."""
    results, frames = {}, {}
    for label, (model, trained, view) in checkpoints.items():
        predictor = GraspPredictor.from_trained(model, trained, view=view)
        results[label], frames[label] = {}, []
        for protocol in metric.protocols:
            results[label][protocol] = {}
            for part, part_samples in samples.items():
                examples = validation_examples(list(part_samples), trained, view, protocol)
                per_image, _ = score_examples(predictor, examples, metric.under(protocol))
                results[label][protocol][part] = accuracy_summary(per_image)
                frames[label].append(per_image.assign(part=part))
    return results, frames


def test_evaluation_a_batch_at_a_time_equals_scoring_every_image_at_once(index):
    torch.manual_seed(0)
    checkpoints = {label: (MODEL.spec.build().eval(), MODEL, ViewSettings(224, 64)) for label in ("best", "last")}
    parts = {"val": index.ids[:9], "test": index.ids[9:]}  # 9: a batch of 8 and one more
    lists = {part: load_samples(index, ids) for part, ids in parts.items()}
    stores = {part: SampleStore(index, ids, ByteBudget(0)) for part, ids in parts.items()}
    expected, expected_frames = list_scoring(checkpoints, lists, METRIC)
    got, got_frames = score_checkpoints(checkpoints, stores, METRIC)
    assert got == expected
    for label in checkpoints:
        assert pd.concat(got_frames[label]).to_csv() == pd.concat(expected_frames[label]).to_csv()
    assert all(s.kept == 0 and s.loads == len(s) for s in stores.values())  # each image read once


def test_a_checkpoint_with_the_same_weights_is_scored_once_and_gets_the_same_rows(index):
    torch.manual_seed(0)
    best = MODEL.spec.build().eval()
    same = MODEL.spec.build().eval()
    same.load_state_dict(best.state_dict())  # a run whose best epoch is its last: another object, the same weights
    other = MODEL.spec.build().eval()
    with torch.no_grad():
        other.load_state_dict(best.state_dict())
        next(other.parameters()).add_(1e-3)
    view = ViewSettings(224, 64)
    checkpoints = {"best": (best, MODEL, view), "last": (same, MODEL, view), "other": (other, MODEL, view),
                   "wider": (same, MODEL, ViewSettings(300, 64))}
    assert scoring_twins(checkpoints) == {"last": "best"}
    stores = {"val": SampleStore(index, index.ids[:3], ByteBudget(0))}
    once, once_frames = score_checkpoints(checkpoints, stores, METRIC)
    each, each_frames = score_checkpoints(checkpoints, stores, METRIC, twins={})
    assert once == each and once["last"] == once["best"]
    for label in checkpoints:
        assert pd.concat(once_frames[label]).to_csv() == pd.concat(each_frames[label]).to_csv()


def test_baseline_image_by_image_equals_the_baseline_on_lists(index):
    view, parts = ViewSettings(224, 64), {"val": index.ids[:5], "test": index.ids[5:]}
    expected, expected_frames = {p: {"none": {}} for p in METRIC.protocols}, []
    for part, ids in parts.items():
        samples = load_samples(index, ids)
        for protocol in METRIC.protocols:
            per_image = centre_baseline(prepare_examples(samples, view, protocol, "depth"), 30.0, METRIC.under(protocol))
            expected[protocol]["none"][part] = accuracy_summary(per_image)
            expected_frames.append(per_image.assign(checkpoint="none", part=part))
    got, frames = score_baseline({p: SampleStore(index, ids, ByteBudget(0)) for p, ids in parts.items()}, view, 30.0, METRIC)
    assert got == expected
    assert pd.concat(frames).to_csv() == pd.concat(expected_frames).to_csv()
