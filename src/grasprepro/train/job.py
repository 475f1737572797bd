"""A training job (the workflow's ``train`` rule): one model on one fold of a dataset, at the run's one precision.

:func:`train_job` reads the dataset record and the fold's manifest, takes the run's precision decision
(:func:`run_precision`: ``auto`` is decided once per run, never by a training alone), builds the checkpoint's header
(the spec, the view, the decoder, the width target, the provenance, the run's identity) and trains
(:func:`grasprepro.train.training.train`) with one image cache shared by the validation examples (kept first) and the
training images.
"""

from __future__ import annotations

from pathlib import Path

from grasprepro import GraspReproError, json_object
from grasprepro.data.record import load_record
from grasprepro.data.sample_store import ByteBudget, SampleStore
from grasprepro.data.splits import ids_of, load_fold
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.models.bf16 import parse_bf16_setting
from grasprepro.models.checkpoints import CheckpointHeader
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.precision import PrecisionChoice, choose_bf16, resolve_device
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance, RunIdentity, cpu_capability, device_name
from grasprepro.train.precision_decision import load_decision
from grasprepro.train.training import TrainSettings, train


def train_job(record_path: str | Path, splits: str | Path, fold: int, model_key: str, spec_json: str, recipe_json: str,
              input_size: int, peak_distance: str, metric_json: str, device: str, precision: str | None,
              seed: int, threads: int, workers: int, cache_mb: float | None, out: str | Path) -> list[str]:
    """Train the spec of `spec_json` (the config's `model_key`) on fold `fold` with the recipe of `recipe_json`, the
    best epoch chosen by the metric of `metric_json`, into run folder `out`; the lines to report after it (the cache's
    use). The device is checked first: a GPU preset on a node without a GPU fails before anything is read."""
    try:
        device = resolve_device(device).type
    except GraspReproError as error:
        raise GraspReproError(f"--device {device}: {error}") from None
    record = load_record(record_path)
    split, manifest_path, manifest = load_fold(splits, fold)
    recipe = json_object(recipe_json, "--recipe-json")
    choice = run_precision(recipe.get("bf16"), device, precision)
    if workers < 0:
        raise GraspReproError(f"--workers must be at least 0, got {workers}")
    settings = TrainSettings.from_recipe({**recipe, "bf16": choice.bf16}, seed, threads, workers=workers)
    print(f"precision: {choice.describe()}", flush=True)
    trained = CheckpointHeader(
        spec=ModelSpec.from_json(spec_json),
        view=ViewSettings(record.crop_size, input_size, record.crop_metres()),
        post=PostSettings.for_input(input_size, peak_distance),
        width_target=settings.width_target,
        provenance=Provenance.here([record.ref("train", split.name, split.mode, manifest_path)], weights="(this checkpoint)",
                                   device=device, dtype=choice.dtype, precision=choice.describe(),
                                   train_dtype=choice.dtype, train_precision=choice.describe()),
        identity=RunIdentity.of_split(record.name, split, fold, seed, model_key),
    )
    metric = MetricSettings.from_json(metric_json)
    if cache_mb is not None and cache_mb < 0:
        raise GraspReproError(f"--cache-mb must be at least 0, got {cache_mb:g}")
    index = record.open()
    budget = ByteBudget.from_mb(cache_mb)
    # one budget: the validation examples (kept first) and the training images; the validation images
    # themselves are only read to prepare their examples
    train_samples = SampleStore(index, ids_of(manifest, "train"), budget)
    val_samples = SampleStore(index, ids_of(manifest, "val"), ByteBudget(0))
    train(trained, train_samples, val_samples, settings, out, metric, budget=budget)
    limit = "no limit" if budget.limit is None else f"{budget.limit / 1e6:.0f} MB"
    return [f"cache: {budget.used / 1e6:.0f} MB of {limit}; {train_samples.kept}/{len(train_samples)} training images "
            "kept (kept before the first epoch, shared by the workers)"]




def run_precision(setting: object, device: str, decision_path: str | None) -> PrecisionChoice:
    """The training's precision: the run's decision (`decision_path`), else a forced ``true`` | ``false`` as asked;
    ``auto`` without the run's decision is an error (each training deciding on its own could split a run)."""
    if decision_path is None:
        if parse_bf16_setting(setting, "--recipe-json bf16") == "auto":
            raise GraspReproError("--recipe-json bf16 auto is decided once per run: give --precision FILE "
                                  "(grasprepro decide-precision writes it)")
        return choose_bf16(setting, device, "--recipe-json bf16")
    decision = load_decision(decision_path)
    choice = decision.choice(setting, device, decision_path)
    made_on = (decision.machine["device_name"], decision.machine["capability"])
    if made_on != (device_name(device), cpu_capability()):
        print(f"precision: decided on {made_on[0]} (capability {made_on[1]}), training on {device_name(device)} "
              f"(capability {cpu_capability()}): the run's decision is kept", flush=True)
    return choice
