"""Batches made by worker processes: the same training for any number of workers, one shared read-only store, and a
failing worker that stops the training (naming its file) instead of hanging or skipping a sample.

The unit of each test is one training run (or one loader pass); the tiny preset's data, recipe and model are read from
config/tiny.yaml, not retyped.
"""

from __future__ import annotations

import os
import shutil
import signal
from dataclasses import replace
from pathlib import Path

import pytest
import torch

from grasprepro import GraspReproError
from grasprepro.data.formats import open_dataset
from grasprepro.data.formats.convert import convert_all
from grasprepro.data.sample_store import ByteBudget, SampleStore, nbytes
from grasprepro.data.splits import SplitSettings, ids_of, make_folds
from grasprepro.data.synthetic import SynthSettings, generate
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.models.checkpoints import CheckpointHeader
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.plan.resources import loader_workers, main_threads
from grasprepro.provenance import Provenance
from grasprepro.train.batches import TrainingData, batch_loader, epoch_plan, reading
from grasprepro.train.recipe import RECIPE_KEYS
from grasprepro.train.training import TrainSettings, shared, train
from grasprepro.yamlfile import read_yaml

ROOT = Path(__file__).resolve().parents[2]
TINY = read_yaml(ROOT / "config" / "tiny.yaml", "preset")
DATASET = next(iter(TINY["datasets"]))
MODEL = next(iter(TINY["models"]))


def tiny_header() -> CheckpointHeader:
    training = TINY["training"]
    spec = ModelSpec.from_config(TINY["models"][MODEL], training["width_mult"], f"models.{MODEL}")
    size = training["input_size"]
    return CheckpointHeader(spec, ViewSettings(TINY["datasets"][DATASET]["crop_size"], size),
                            PostSettings.for_input(size, training["peak_distance"]), training["width_target"], Provenance())


def tiny_settings(workers: int, **changes) -> TrainSettings:
    recipe = {key: TINY["training"][key] for key in RECIPE_KEYS}
    return replace(TrainSettings.from_recipe(recipe, seed=0, threads=1, workers=workers), **changes)


METRIC = MetricSettings.from_config(TINY["evaluation"])


@pytest.fixture(scope="module")
def tiny_root(tmp_path_factory) -> Path:
    """The tiny preset's synthetic Cornell-format set, as its synth rule makes it (depth converted)."""
    block = TINY["datasets"][DATASET]["synthetic"]
    root = tmp_path_factory.mktemp("tiny-cornell")
    generate(SynthSettings(TINY["datasets"][DATASET]["format"], block["n_images"], seed=block["seed"],
                           views_per_object=block["views_per_object"]), root)
    convert_all(root, root / "depth_manifest.csv")
    return root


def fold0(root: Path) -> tuple[object, list[str], list[str]]:
    """The dataset index and fold 0's training and validation ids under the tiny preset's split."""
    index = open_dataset(TINY["datasets"][DATASET]["format"], root)
    name, block = next(iter(TINY["splits"].items()))
    manifest = make_folds(index.ids, index.objects, SplitSettings.from_config(name, block))[0]
    return index, ids_of(manifest, "train"), ids_of(manifest, "val")


def stores(root: Path, budget_images: float | None) -> tuple[SampleStore, SampleStore, ByteBudget]:
    """Training and validation stores as `grasprepro train` opens them, with a budget of about `budget_images` images
    (None: no limit, as the tiny preset's 500 MB amounts to)."""
    index, train_ids, val_ids = fold0(root)
    one = nbytes(index.load(train_ids[0]))
    budget = ByteBudget(None if budget_images is None else int(budget_images * one))
    return SampleStore(index, train_ids, budget), SampleStore(index, val_ids, ByteBudget(0)), budget


def run(root: Path, out: Path, workers: int, budget_images: float | None = None, **changes) -> Path:
    train_s, val_s, budget = stores(root, budget_images)
    train(tiny_header(), train_s, val_s, tiny_settings(workers, **changes), out, METRIC, progress=False, budget=budget)
    return out


def assert_same_run(a: Path, b: Path) -> None:
    """Byte-identical metrics and equal tensors in both checkpoints."""
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()
    for name in ("last.pt", "best.pt"):
        wa, wb = (torch.load(p / name, weights_only=False) for p in (a, b))
        assert wa["epoch"] == wb["epoch"] and wa["model"].keys() == wb["model"].keys()
        assert all(torch.equal(wa["model"][k], wb["model"][k]) for k in wa["model"])
        assert wa.get("torch_rng") is None or torch.equal(wa["torch_rng"], wb["torch_rng"])


@pytest.mark.parametrize("budget_images", [None, 2.5])
def test_the_tiny_preset_trains_to_the_same_results_with_0_1_and_3_workers(tiny_root, tmp_path, budget_images):
    """All images kept (the tiny preset's budget), and a budget of 2 images: the workers then read the rest."""
    runs = [run(tiny_root, tmp_path / f"w{w}", w, budget_images) for w in (0, 1, 3)]
    for other in runs[1:]:
        assert_same_run(runs[0], other)
    assert len((runs[0] / "metrics.csv").read_text().splitlines()) == 1 + TINY["training"]["epochs"]


def test_a_run_interrupted_and_resumed_with_other_workers_is_the_uninterrupted_one(tiny_root, tmp_path):
    full = run(tiny_root, tmp_path / "full", 0, epochs=3)
    resumed = run(tiny_root, tmp_path / "resumed", 3, epochs=1)  # "interrupted" after epoch 1
    run(tiny_root, resumed, 1, epochs=3)
    assert_same_run(full, resumed)


def test_the_epoch_plan_is_drawn_from_seed_and_epoch_alone():
    a = epoch_plan(5, 3, 4, True, seed=7, epoch=2)
    assert a == epoch_plan(5, 3, 4, True, seed=7, epoch=2)
    assert a != epoch_plan(5, 3, 4, True, seed=7, epoch=3) and a != epoch_plan(5, 3, 4, True, seed=8, epoch=2)
    assert [p.batch for p in a] == [0, 1, 2] and all(len(p.indices) == len(p.zooms) == 4 for p in a)
    flat = [i for p in a for i in p.indices]
    assert sorted(flat[:5]) == list(range(5)) and sorted(flat[5:10]) == list(range(5))  # whole permutations
    assert all(0 <= k < 4 and 0.5 <= z <= 1.0 for p in a for k, z in zip(p.rotations, p.zooms))
    plain = epoch_plan(5, 3, 4, False, seed=7, epoch=2)
    assert [p.indices for p in plain] == [p.indices for p in a]  # the order does not depend on the augmentation
    assert all(k == 0 and z == 1.0 for p in plain for k, z in zip(p.rotations, p.zooms))


class _Where(TrainingData):
    """Stands in for the batches: says which process served item k, where its depth lies, and the store's state."""

    def __getitem__(self, k: int) -> tuple[int, int, int, int]:
        sample = self.samples[k]
        return os.getpid(), sample.depth.ctypes.data, self.samples.kept, self.samples.budget.used


def test_the_workers_share_the_kept_images_of_the_main_process_and_keep_nothing_more(tiny_root):
    index, train_ids, _ = fold0(tiny_root)
    one = nbytes(index.load(train_ids[0]))
    store = SampleStore(index, train_ids, ByteBudget(int(2.5 * one)))
    shared(store)
    kept = {k: store[k].depth.ctypes.data for k in range(len(store)) if k in store._kept}
    assert store.kept == len(kept) == 2 and store.frozen
    used = store.budget.used
    requests = list(range(len(store))) * 3
    with reading(batch_loader(_Where(store, tiny_header()), requests, 2, "cpu")) as made:
        seen = list(made)
    assert {pid for pid, *_ in seen} - {os.getpid()} and os.getpid() not in {pid for pid, *_ in seen}
    for k, (_, address, kept_now, used_now) in zip(requests, seen):
        assert (kept_now, used_now) == (2, used)  # frozen in the worker too: nothing more kept
        if k in kept:
            assert address == kept[k]  # the main process's array itself (forked, shared), not a copy
    assert store.kept == 2 and store.loads == 2 + 1  # the main process loaded the kept two and the one that did not fit


def _corrupt_one_training_image(root: Path, tmp_path: Path) -> tuple[Path, Path]:
    """A copy of the set whose second training image's RGB file is not an image."""
    copy = tmp_path / "broken"
    shutil.copytree(root, copy)
    index, train_ids, _ = fold0(copy)
    rgb = Path(index.image_files(train_ids[1])[0])
    rgb.write_bytes(b"this is not a PNG file")
    return copy, rgb


@pytest.mark.parametrize("workers", [0, 2])
def test_an_unreadable_image_stops_the_training_with_the_error_naming_the_file(tiny_root, tmp_path, workers):
    broken, rgb = _corrupt_one_training_image(tiny_root, tmp_path)
    out = tmp_path / "run"
    with pytest.raises(GraspReproError, match="cannot decode image") as error:
        run(broken, out, workers, budget_images=0)  # nothing kept: every training image is read where its batch is made
    assert str(rgb) in str(error.value)
    if workers:
        assert "DataLoader worker process" in str(error.value)
    assert not (out / "metrics.csv").exists() and not (out / "progress" / "metrics.csv").exists()


class _Alarm(Exception):
    pass


def test_a_worker_that_dies_ends_the_training_instead_of_hanging(tiny_root, tmp_path, monkeypatch):
    import grasprepro.data.formats as formats

    parent = os.getpid()
    real_load = formats.DatasetIndex.load

    def load_or_die(self, image_id):
        if os.getpid() != parent:
            os._exit(3)  # a worker killed mid-batch (out of memory, a crash in a decoder)
        return real_load(self, image_id)

    monkeypatch.setattr(formats.DatasetIndex, "load", load_or_die)

    def alarm(*_):
        raise _Alarm("the training hung after its worker died")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(120)
    try:
        with pytest.raises(RuntimeError, match="DataLoader worker .* exited unexpectedly"):
            run(tiny_root, tmp_path / "run", 2, budget_images=0)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def test_loader_workers_auto_is_the_jobs_threads_less_one_and_torch_gets_what_they_leave():
    assert [loader_workers("auto", t) for t in (1, 2, 4)] == [0, 1, 3]
    assert loader_workers(0, 4) == 0 and loader_workers(5, 1) == 5
    assert [main_threads(t, loader_workers("auto", t)) for t in (1, 2, 4)] == [1, 1, 1]
    assert main_threads(4, 0) == 4 and main_threads(1, 3) == 1
    for bad in (-1, "two", True, 1.5):
        with pytest.raises(GraspReproError, match="training.loader_workers"):
            loader_workers(bad, 4)


@pytest.mark.parametrize("value, ok", [("auto", True), (0, True), (3, True), (-1, False), ("all", False), (1.5, False)])
def test_the_schema_checks_loader_workers(value, ok):
    from grasprepro.plan.trace import validate_preset

    config = {**TINY, "training": {**TINY["training"], "loader_workers": value}}
    if ok:
        validate_preset(config, "tiny.yaml")
    else:
        with pytest.raises(GraspReproError, match="loader_workers"):
            validate_preset(config, "tiny.yaml")


def test_a_negative_worker_count_is_an_error():
    with pytest.raises(GraspReproError, match="--workers must be a count"):
        batch_loader(TrainingData([], tiny_header()), [], -1, "cpu")


def test_pss_summed_over_a_tree_counts_the_pages_a_forked_child_shares_once():
    """The measure scripts/loader_memory.py compares: a forked child maps its parent's pages (RSS counts them again)
    but holds none of them (PSS does not)."""
    import multiprocessing
    import time

    import numpy as np

    from grasprepro.machine.process_memory import find_process, tree_memory

    held = np.ones(40_000_000 // 8)  # 40 MB, resident
    before = tree_memory(os.getpid())
    child = multiprocessing.get_context("fork").Process(target=time.sleep, args=(60,))
    child.start()
    try:
        time.sleep(0.5)
        after = tree_memory(os.getpid())
        assert find_process(os.getpid(), ("--no-such-word",)) is None
    finally:
        child.terminate()
        child.join()
    assert after["processes"] == before["processes"] + 1
    assert after["rss_mb"] - before["rss_mb"] > held.nbytes / 1e6  # the child's RSS: the parent's pages again
    assert after["pss_mb"] - before["pss_mb"] < 0.25 * (after["rss_mb"] - before["rss_mb"])


def test_the_memory_presets_differ_only_in_their_workers_and_threads():
    import importlib.util

    from grasprepro.plan.trace import validate_preset

    spec = importlib.util.spec_from_file_location("loader_memory", ROOT / "scripts" / "loader_memory.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    config = read_yaml(ROOT / "config" / "paper-core.yaml", "preset")
    presets = {w: script.memory_preset(config, w, 20, 120) for w in (0, 3)}
    for w, preset in presets.items():
        validate_preset(preset, f"loader-memory-w{w}")
        assert preset["training"]["loader_workers"] == w and preset["training"]["resources"]["threads"] == w + 1
        assert preset["datasets"]["jacquard"]["synthetic"]["n_images"] == 120
        assert preset["datasets"]["jacquard"]["folder"] == "loader-memory-jacquard-120"
    target, log = script.training_target(presets[3])
    assert target.startswith("results/loader-memory-w3/train/jacquard/") and target.endswith("/best.pt")
    assert log.parts[:3] == ("logs", "loader-memory-w3", "train")
    strip = lambda p: {**p, "preset": None, "training": {**p["training"], "loader_workers": None, "resources": None}}
    assert strip(presets[0]) == strip(presets[3])


class _Stuck(TrainingData):
    """Stands in for a reader that hangs in a worker (alive, making nothing)."""

    def __getitem__(self, k: int) -> int:
        if k == 1:
            import time

            time.sleep(600)
        return k


def test_workers_that_make_nothing_end_the_pass_with_a_timeout_not_a_hang():
    import time

    began = time.perf_counter()
    with pytest.raises(RuntimeError, match="DataLoader timed out after 2 seconds"):
        with reading(batch_loader(_Stuck([], tiny_header()), [0, 1, 2], 1, "cpu", timeout_s=2)) as made:
            list(made)
    assert time.perf_counter() - began < 60
