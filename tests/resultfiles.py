"""Realistic result files for the tests of the results loaders, tables, figures and audit.

Each writer lays its file out as the workflow does under ``results/<preset>/``:

- ``train/<ds>/<split>/<model>/fold<f>/seed<s>/eval-<eval ds>.csv`` (per image) with its summary
  ``eval-<eval ds>.json`` beside it, shaped exactly as ``grasprepro evaluate`` writes them;
- ``baseline/<ds>/<split>/fold<f>/eval-<eval ds>.{csv,json}`` as ``grasprepro baseline`` writes them;
- ``evaluate/accuracy.csv`` from the summaries through :func:`grasprepro.evaluate.accuracy.accuracy_rows`
  (what ``grasprepro collect-accuracy`` does);
- ``train/<ds>/<split>/<model>/fold<f>/seed<s>/metrics.csv`` (training curves);
- ``timing/<dataset>/<model>.json`` with the keys ``grasprepro time-inference`` writes;
- ``simulation/summary.csv`` through :func:`grasprepro.simulation.summary.summarise`.

Provenance blocks are built with :class:`Provenance` and :class:`DatasetRef`, so their fields are
the real ones. Every number is fixed by the designs below (which images each model gets wrong),
so the tests can state the expected accuracies, discordant counts and p-values by hand.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from grasprepro import layout
from grasprepro.evaluate.accuracy import ACCURACY_COLUMNS, accuracy_rows
from grasprepro.evaluate.summary import BASELINE, EvaluationSummary
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import UNTRAINED, DatasetRef, Provenance, RunIdentity
from grasprepro.simulation.policy import HEURISTIC_WEIGHTS

METRIC = {"num_grasps": 1, "iou_threshold": 0.25, "max_angle_deg": 30.0}
SPLIT, SPLIT_MODE = "image-5fold", "image"
INPUT_SIZE = 224
CPU_NAME = "Intel(R) Xeon(R) Platinum 8480+"
GPU_NAME = "NVIDIA H100 80GB HBM3"
TORCHES = {"cpu": "2.13.0+cpu", "cuda": "2.13.0+cu128"}
COMMIT = "0123456789abcdef0123456789abcdef01234567"
#: The evaluation protocol the fixtures' accuracy rows record (the accuracy table's ``protocol`` column).
PROTOCOL = "public"


@dataclass(frozen=True)
class Dataset:
    """A dataset record as the results see it: name, format, source, image count, crop."""

    name: str
    format: str
    source: str  # synthetic | download | manual
    images: int
    crop_size: int = 224
    split: str = SPLIT  # the split a run on this dataset used (its name, mode, folds and train share)
    split_mode: str = SPLIT_MODE
    split_folds: int = 5
    split_train_share: float = 0.8
    rehearsal: bool = False  # a rehearsal's stand-in (grasprepro rehearsal)

    def ref(self, role: str, split: bool = True) -> DatasetRef:
        if not split:
            return DatasetRef(role, self.name, self.format, self.source, self.images, rehearsal=self.rehearsal)
        return DatasetRef(role, self.name, self.format, self.source, self.images, self.split, self.split_mode, "ab" * 32,
                          self.rehearsal)


CORNELL = Dataset("cornell", "cornell", "download", 885, 224)
JACQUARD = Dataset("jacquard", "jacquard", "manual", 54000, 320)
MULTI = Dataset("multi-cornell", "multi", "download", 96, 320)
CORNELL_SYN = Dataset("cornell-synth", "cornell", "synthetic", 40, 224)
JACQUARD_SYN = Dataset("jacquard-synth", "jacquard", "synthetic", 60, 320)
MULTI_SYN = Dataset("multi-synth", "multi", "synthetic", 12, 320)

#: config key -> (spec, trainable parameters at full width, hand-checked in the reference notes).
MODELS = {
    "grattnet-3-7": (ModelSpec("grattnet", (3, 7), "paper", "softmax"), 2_864_516),
    "grattnet-5-7": (ModelSpec("grattnet", (5, 7), "paper", "softmax"), 3_126_660),
    "grcnn": (ModelSpec("grcnn"), 1_900_900),
    "ggcnn": (ModelSpec("ggcnn"), 62_420),
}

# --------------------------------------------------------------------------- the designs
# Which images (indices into the part's image list) each model gets WRONG, per (checkpoint, part),
# one list per fold. Val parts are disjoint per fold; the test part is the same images for every fold.

CORNELL_VAL_N, CORNELL_TEST_N = 20, 10
CORNELL_WRONG = {
    # val best 20/20 + 19/20 = 39/40; val last 17+17 = 34/40; test best 8/10 per fold; test last 7/10
    "grattnet-3-7": {("best", "val"): ([], [0]), ("last", "val"): ([0, 1, 2], [0, 1, 2]),
                     ("best", "test"): ([8, 9], [8, 9]), ("last", "test"): ([7, 8, 9], [7, 8, 9])},
    # val best 18 + 18 = 36/40; val last 16 + 16; test best 7/10; test last 6/10
    "grattnet-5-7": {("best", "val"): ([0, 1], [0, 1]), ("last", "val"): ([0, 1, 2, 3], [0, 1, 2, 3]),
                     ("best", "test"): ([7, 8, 9], [7, 8, 9]), ("last", "test"): ([6, 7, 8, 9], [6, 7, 8, 9])},
    # val best 17 + 18 = 35/40; against grattnet-3-7: fold 0 b=3 c=0, fold 1 b=2 (images 1, 2) c=1 (image 0);
    # test: b=1 (image 7) c=0 in each fold
    "grcnn": {("best", "val"): ([1, 2, 3], [1, 2]), ("last", "val"): ([0, 1, 2, 3], [0, 1, 2, 3]),
              ("best", "test"): ([7, 8, 9], [7, 8, 9]), ("last", "test"): ([6, 7, 8, 9], [6, 7, 8, 9])},
    # val best 15 + 14 = 29/40; test best 6/10
    "ggcnn": {("best", "val"): (list(range(5)), list(range(6))), ("last", "val"): (list(range(7)), list(range(7))),
              ("best", "test"): ([0, 1, 2, 3], [0, 1, 2, 3]), ("last", "test"): (list(range(5)), list(range(5)))},
}
#: the centre baseline: val 5/20 per fold (10/40), test 2/10
CORNELL_BASELINE_WRONG = {("none", "val"): (list(range(15)), list(range(15))), ("none", "test"): (list(range(8)),) * 2}

JACQUARD_VAL_N, JACQUARD_TEST_N = 50, 50
JACQUARD_WRONG = {
    # val best 48/50; against grcnn on val: b=6 (images 2..7), c=0; test best 45/50, b=1 (image 5), c=0
    "grattnet-5-7": {("best", "val"): ([0, 1],), ("last", "val"): (list(range(5)),),
                     ("best", "test"): (list(range(5)),), ("last", "test"): (list(range(6)),)},
    # val best 42/50; test best 44/50
    "grcnn": {("best", "val"): (list(range(8)),), ("last", "val"): (list(range(10)),),
              ("best", "test"): (list(range(6)),), ("last", "test"): (list(range(7)),)},
}
JACQUARD_BASELINE_WRONG = {("none", "val"): (list(range(40)),), ("none", "test"): (list(range(40)),)}

MULTI_N = 24
#: transfer of grattnet-3-7 (fold 0) to every multi-object image: best 21/24, last 20/24
MULTI_WRONG = {("best", "test"): ([0, 1, 2],), ("last", "test"): ([0, 1, 2, 3],)}
MULTI_BASELINE_WRONG = {("none", "test"): (list(range(20)),)}

#: val accuracy per epoch, fold 0; fold 1: epoch 3 lower by 0.05, the others by 0.1 (best epoch 3 in both)
CURVE = [0.5, 0.8, 1.0, 0.9, 0.85]

#: simulation: objects, trials, trial successes, attempts, successes
SIM_ROWS = [(1, 50, 45, 64, 51), (5, 50, 40, 300, 230), (10, 50, 30, 640, 430), (15, 50, 20, 1500, 640)]


# --------------------------------------------------------------------------- provenance


def provenance(datasets: Iterable[DatasetRef], *, weights: str = "sha256:" + "c0" * 32, device: str = "cpu",
               dtype: str = "float32", train_dtype: str = "", train_precision: str = "") -> Provenance:
    """A provenance block as :meth:`Provenance.here` would write it on a CPU or CUDA machine (`train_dtype`: of the
    network it used, as its checkpoint recorded it; "" where none trained here)."""
    return Provenance(tuple(datasets), weights, device, GPU_NAME if device == "cuda" else CPU_NAME, dtype,
                      TORCHES[device], "0.1.0", COMMIT, train_dtype=train_dtype, train_precision=train_precision)


def weights_of(model: str, train: Dataset, fold: int, seed: int) -> str:
    """A stable fake checkpoint hash per run."""
    import hashlib

    return "sha256:" + hashlib.sha256(f"{model}/{train.name}/{fold}/{seed}".encode()).hexdigest()


# --------------------------------------------------------------------------- evaluations


def image_ids(dataset: Dataset, part: str, fold: int, n: int) -> list[str]:
    """The image ids of a part: each fold's val images are its own; the test images are shared."""
    return [f"{dataset.name}-{part}{'' if part == 'test' else fold}-{i:03d}" for i in range(n)]


def _part_summary(correct: Sequence[bool]) -> dict:
    n, k = len(correct), int(sum(correct))
    return {"n": n, "exact": {"correct": k, "accuracy": k / n}, "raster": {"correct": k, "accuracy": k / n}}


def _per_image_rows(ids: Sequence[str], correct: Sequence[bool], checkpoint: str, part: str) -> pd.DataFrame:
    return pd.DataFrame({
        "image_id": list(ids), "n_truths": 3, "n_predicted": 1, "pred_x": 111.5, "pred_y": 112.0,
        "pred_angle_deg": 10.0, "pred_length": 40.0, "pred_quality": 0.8,
        "max_iou": [0.6 if c else 0.1 for c in correct], "protocol": "exact", "correct": list(correct),
        "correct_polygon": list(correct), "correct_raster": list(correct),
        "checkpoint": checkpoint, "part": part,
    })


def write_evaluation(results: Path, model: str, train: Dataset, evaluated: Dataset, wrong: Mapping[tuple[str, str], Sequence],
                     sizes: Mapping[str, int], *, fold: int = 0, seed: int = 0, device: str = "cpu",
                     trained: bool = True, metric: Mapping | None = None, best_epoch: int = 3, epochs: int = 5,
                     entry: tuple[ModelSpec, int] | None = None, input_size: int = INPUT_SIZE,
                     train_dtype: str = "") -> dict:
    """Write one run's (or the baseline's) per-image CSV and summary JSON; return the summary.

    `wrong[(checkpoint, part)][fold]` lists the image indices the model gets wrong in that part;
    `sizes[part]` is the part's number of images. `model` is a key of MODELS or ``centre-baseline``,
    or any config key with its `entry` (spec, parameters at full width) given. The run's split is `train`'s.
    `train_dtype` (a model's, not the baseline's): the dtype its checkpoint trained in, chosen by the run's decision.
    """
    baseline = model == BASELINE
    transfer = evaluated.name != train.name
    results_, provenance_, frames = {}, {}, []
    for (checkpoint, part), per_fold in wrong.items():
        bad = set(per_fold[fold])
        n = sizes[part]
        ids = image_ids(evaluated, part, fold, n)
        correct = [i not in bad for i in range(n)]
        results_.setdefault(checkpoint, {})[part] = _part_summary(correct)
        frames.append(_per_image_rows(ids, correct, checkpoint, part))
    for checkpoint in results_:
        train_ref = train.ref("train")
        eval_ref = evaluated.ref("evaluate", split=not transfer)
        weights = "none (no network)" if baseline else (weights_of(model, train, fold, seed) if trained else UNTRAINED)
        trained_in = {"train_dtype": train_dtype, "train_precision": f"auto: {train_dtype} (the run's decision)"} \
            if train_dtype and not baseline else {}
        provenance_[checkpoint] = provenance((train_ref, eval_ref), weights=weights, device=device, **trained_in).as_dict()
    view = {"crop_size": evaluated.crop_size, "input_size": input_size, "crop_metres": None,
            "resize_factor": input_size / evaluated.crop_size, "training_crop_size": train.crop_size}
    run = RunIdentity(train.name, train.split, train.split_mode, fold, seed, model, train.split_folds, train.split_train_share)
    fields = {"eval_dataset": evaluated.name, "metric": dict(metric or METRIC), "view": view, "protocol": "exact",
              "also_protocols": (), "sensitivity": {}, "results": results_, "provenance": provenance_}
    if baseline:
        summary = EvaluationSummary(
            run=run, model_spec=None,
            description="centre grasp, horizontal, opening 41.0 px (median of the fold's training rectangles)",
            parameters=0, parameters_full_width=0, best_epoch=0, epochs=0, post=None, width_target=None, **fields)
        folder = results / layout.BASELINE_DIR.format(dataset=train.name, split=train.split, fold=fold)
    else:
        spec, full = entry or MODELS[model]
        summary = EvaluationSummary(
            run=run, model_spec=spec.as_dict(), description=spec.label, parameters=full, parameters_full_width=full,
            best_epoch=best_epoch, epochs=epochs, post=PostSettings().as_dict(), width_target="public", **fields)
        folder = results / layout.RUN_DIR.format(dataset=train.name, split=train.split, model=model, fold=fold, seed=seed)
    folder.mkdir(parents=True, exist_ok=True)
    pd.concat(frames).to_csv(folder / f"eval-{evaluated.name}.csv", index=False, float_format="%.6g")
    (folder / f"eval-{evaluated.name}.json").write_text(summary.to_json())
    return summary.as_dict()


def write_accuracy(results: Path, summaries: Sequence[dict], protocol: str | None = PROTOCOL) -> Path:
    """``evaluate/accuracy.csv`` from the summaries, as ``grasprepro collect-accuracy`` writes it, every row labelled
    with the evaluation ``protocol`` (public | exact; None: each summary's own, as a real evaluation wrote it)."""
    rows = []
    for summary in summaries:
        rows += accuracy_rows(EvaluationSummary.from_dict(summary, "fixture summary"), "fixture summary")
    path = results / layout.ACCURACY.format()
    path.parent.mkdir(parents=True, exist_ok=True)
    frame = pd.DataFrame(rows, columns=list(ACCURACY_COLUMNS))
    if protocol is not None:
        frame["protocol"] = protocol
    frame.to_csv(path, index=False, float_format="%.6g")
    return path


def write_metrics(results: Path, dataset: Dataset, model: str, fold: int, seed: int = 0, n: int = CORNELL_VAL_N,
                  curve: Sequence[float] = CURVE) -> Path:
    """A run's metrics.csv (under `dataset`'s split): `curve` for fold 0; fold 1 lower (epoch 3 by 0.05, the others
    by 0.1); a fold past 1 as fold 1."""
    path = results / layout.METRICS.format(dataset=dataset.name, split=dataset.split, model=model, fold=fold, seed=seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    lower = min(fold, 1)
    acc = [a - 0.05 * lower if i == 2 else a - 0.1 * lower for i, a in enumerate(curve)]
    pd.DataFrame({
        "epoch": range(1, len(acc) + 1), "train_loss": np.linspace(1, 0.2, len(acc)),
        "val_loss": np.linspace(1.2, 0.5, len(acc)), "val_accuracy": acc,
        "val_correct": [round(a * n) for a in acc], "val_n": n,
    }).to_csv(path, index=False)
    return path


# --------------------------------------------------------------------------- timing


def write_timing(results: Path, model: str, forward: float, pipeline: float, reference: float, *,
                 images: Dataset | None, train: Dataset | None = CORNELL, device: str = "cuda", trained: bool = True,
                 label: str | None = None, spec: ModelSpec | None = None, input_size: int = INPUT_SIZE,
                 validity: tuple[bool, list[str]] = (True, []), parameters: int | None = None) -> Path:
    """A ``grasprepro time-inference`` JSON at ``timing/<dataset>/<model>.json``, its FLOPs those of `spec` at `input_size`.

    `images`: the dataset whose files were timed (None: the bench wrote synthetic images itself);
    `train`: the dataset the timed checkpoint was trained on (ignored when untrained); `spec`: the
    network (default: the model's); `validity`: the ``valid`` and ``invalid_reasons`` keys;
    `parameters`: its count at full width (default: the MODELS entry's; a model not in MODELS needs `spec` and it).
    """
    from grasprepro.models.flops import forward_gflop

    default, full = MODELS.get(model, (spec, parameters))
    spec, full = spec or default, parameters or full
    dataset_name = images.name if images is not None else None
    if images is None:
        images_ref = DatasetRef("images", "bench-synthetic-images", "cornell", "synthetic", 20)
        source = {"source": "synthetic", "format": "cornell", "count": 20, "note": "written by the bench"}
    else:
        images_ref = images.ref("images", split=False)
        source = {"source": images.source, "dataset": images.name, "format": images.format, "dir": "/data", "count": 20,
                  "jacquard_depth": "perfect"}
    source["shape"] = [480, 640] if (images is None or images.format != "jacquard") else [1024, 1024]
    weights = weights_of(model, train, 0, 0) if trained else UNTRAINED
    train_refs = (train.ref("train"),) if trained and train is not None else ()
    prov = provenance(train_refs + (images_ref,), weights=weights, device=device)
    data = {
        "model": label or model, "architecture": spec.name, "description": spec.label, "spec": spec.as_dict(),
        "parameters": full, "checkpoint": "best.pt" if trained else None,
        "input_size": input_size, "input_shape": [1, 1 if spec.channels == "depth" else 4, input_size, input_size],
        "crop_size": 224, "post": PostSettings().as_dict(), "batch": 1, "warmup": 3, "repeats": 20, "images": source,
        "gflop": forward_gflop(spec, input_size), "forward_ms_median": forward, "forward_ms_p90": forward * 1.1,
        "pipeline_ms_median": pipeline, "pipeline_ms_p90": pipeline * 1.1,
        "reference_pipeline_ms_median": reference, "reference_pipeline_ms_p90": reference * 1.1,
        "provenance": prov.as_dict(), "dataset": dataset_name,
    }
    data["valid"], data["invalid_reasons"] = validity[0], list(validity[1])
    path = results / "timing" / (dataset_name or "bench") / f"{label or model}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2))
    return path


# --------------------------------------------------------------------------- simulation


def policy_record(architecture: str, train: Dataset | None, model: str | None = None, spec: ModelSpec | None = None) -> dict:
    """What a chunk's setup JSON says about a policy (see ``simulation.summary.policy_records``); `spec` for a model
    not in MODELS."""
    if architecture == "heuristic":
        return {"policy_source": "heuristic", "policy_architecture": "heuristic", "policy_spec": None,
                "policy_scale": None,
                "provenance": provenance((), weights=HEURISTIC_WEIGHTS).as_dict(),
                "runs": [provenance((), weights=HEURISTIC_WEIGHTS).as_dict()]}
    spec = spec or (MODELS[model][0] if model else ModelSpec(architecture))
    prov = provenance((train.ref("train"),), weights=weights_of(model or architecture, train, 0, 0))
    return {"policy_source": "best.pt", "policy_architecture": spec.name, "policy_spec": spec.as_dict(),
            "policy_scale": "metric", "provenance": prov.as_dict(), "runs": [prov.as_dict()]}


def spread_over_trials(trials: int, attempts: int, successes: int) -> list[tuple[int, int]]:
    """(attempts, successes) per trial, as even as whole numbers allow, adding up to the totals."""
    per_attempts = [attempts // trials + (i < attempts % trials) for i in range(trials)]
    per_successes = [successes // trials + (i < successes % trials) for i in range(trials)]
    return list(zip(per_attempts, per_successes))


def write_simulation(results: Path, policies: Mapping[str, dict], rows: Sequence[tuple] = SIM_ROWS) -> Path:
    """``simulation/summary.csv`` through ``summarise``: per policy (name -> :func:`policy_record`) the SIM_ROWS counts."""
    from grasprepro.simulation.summary import summarise

    trials, attempts = [], []
    for policy in policies:
        for objects, n_trials, trial_successes, n_attempts, successes in rows:
            trials += [{"policy": policy, "n_objects": objects, "success": i < trial_successes, "objects_lost": 0,
                        "attempts": n, "successes": k} for i, (n, k) in enumerate(spread_over_trials(n_trials, n_attempts,
                                                                                                   successes))]
            failures = n_attempts - successes
            kinds = (["slippage"] * (failures // 2) + ["occlusion"] * (failures // 3)
                     + ["recognition"] * (failures - failures // 2 - failures // 3))
            attempts += [{"policy": policy, "n_objects": objects, "success": True, "failure_type": ""}
                         for _ in range(successes)]
            attempts += [{"policy": policy, "n_objects": objects, "success": False, "failure_type": kind} for kind in kinds]
    summary = summarise(pd.DataFrame(trials), pd.DataFrame(attempts), dict(policies))
    path = results / "simulation" / "summary.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    summary.to_csv(path, index=False)
    return path


#: Paired trials per policy: (cleared, attempt successes) of trials 0-3 with 5 objects, the same scenes for each.
PAIRED_TRIALS = {"grattnet-3-7": [(True, [True] * 5), (True, [False, True, True, True, True, True]),
                                  (False, [True] + [False] * 5), (True, [True] * 5)],
                 "grcnn": [(True, [True] * 5), (False, [True, True] + [False] * 5),
                           (False, [False] * 5), (True, [True, False, True, True, True, True])]}


def write_simulation_paired(results: Path, policies: Mapping[str, dict]) -> Path:
    """``simulation/paired.csv`` through ``paired_results``: PAIRED_TRIALS of the two named policies."""
    from grasprepro.simulation.paired import paired_results

    trials, attempts = [], []
    for policy, outcomes in zip(policies, PAIRED_TRIALS.values()):
        for trial, (cleared, tries) in enumerate(outcomes):
            key = {"n_objects": 5, "seed": 0, "trial": trial, "policy": policy}
            trials.append({**key, "success": cleared, "attempts": len(tries), "successes": sum(tries)})
            attempts += [{**key, "attempt": i + 1, "success": ok} for i, ok in enumerate(tries)]
    path = results / "simulation" / "paired.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    paired_results(pd.DataFrame(trials), pd.DataFrame(attempts), dict(policies)).to_csv(path, index=False)
    return path


# --------------------------------------------------------------------------- a whole preset


def write_preset(root: Path, *, synthetic: bool = False, jacquard: bool = True, multi: bool = True, timing: bool = True,
                 simulation: bool = True, metric: Mapping | None = None, device: str = "cuda",
                 synthetic_transfer: bool = True) -> Path:
    """A results folder ``root/results/fixture`` with every kind of file, numbers from the designs above.

    Real (``synthetic=False``): cornell (download, 885 images), jacquard (manual, 54,000), multi-cornell
    (download, 96); with `synthetic_transfer`, also grattnet-3-7 trained on the synthetic cornell-synth
    and scored on the real multi-cornell. Synthetic: every dataset synthetic.
    """
    results = root / "results" / "fixture"
    cornell, jacq, multi_ds = (CORNELL_SYN, JACQUARD_SYN, MULTI_SYN) if synthetic else (CORNELL, JACQUARD, MULTI)
    summaries = []
    cornell_sizes = {"val": CORNELL_VAL_N, "test": CORNELL_TEST_N}
    for model, wrong in CORNELL_WRONG.items():
        for fold in (0, 1):
            summaries.append(write_evaluation(results, model, cornell, cornell, wrong, cornell_sizes, fold=fold,
                                              device=device, metric=metric))
            write_metrics(results, cornell, model, fold)
    for fold in (0, 1):
        summaries.append(write_evaluation(results, BASELINE, cornell, cornell, CORNELL_BASELINE_WRONG, cornell_sizes,
                                          fold=fold, device=device, metric=metric))
    if jacquard:
        sizes = {"val": JACQUARD_VAL_N, "test": JACQUARD_TEST_N}
        for model, wrong in JACQUARD_WRONG.items():
            summaries.append(write_evaluation(results, model, jacq, jacq, wrong, sizes, device=device, metric=metric))
            write_metrics(results, jacq, model, 0, n=JACQUARD_VAL_N)
        summaries.append(write_evaluation(results, BASELINE, jacq, jacq, JACQUARD_BASELINE_WRONG, sizes, device=device,
                                          metric=metric))
    if multi:
        sizes = {"test": MULTI_N}
        summaries.append(write_evaluation(results, "grattnet-3-7", cornell, multi_ds, MULTI_WRONG, sizes, device=device,
                                          metric=metric))
        summaries.append(write_evaluation(results, BASELINE, cornell, multi_ds, MULTI_BASELINE_WRONG, sizes,
                                          device=device, metric=metric))
        if synthetic_transfer and not synthetic:
            summaries.append(write_evaluation(results, "grattnet-3-7", CORNELL_SYN, multi_ds, MULTI_WRONG, sizes,
                                              device=device, metric=metric))
    write_accuracy(results, summaries)
    if timing:
        write_timing(results, "grattnet-3-7", 12.0, 140.0, 210.0, images=cornell, train=cornell, device=device)
        write_timing(results, "grcnn", 10.0, 120.0, 190.0, images=cornell, train=cornell, device=device)
        if jacquard:
            write_timing(results, "grcnn", 21.0, 230.0, 400.0, images=jacq, train=jacq, device=device)
            write_timing(results, "grattnet-5-7", 15.0, 170.0, 260.0, images=jacq, train=jacq, device=device)
    if simulation:
        write_simulation(results, {"grattnet-3-7": policy_record("grattnet", cornell, "grattnet-3-7")})
        write_simulation_paired(results, {"grattnet-3-7": policy_record("grattnet", cornell, "grattnet-3-7"),
                                          "grcnn": policy_record("grcnn", cornell, "grcnn")})
    return results


# --------------------------------------------------------------------------- hand-derived expectations

Z = 1.959963984540054  # the 97.5% normal quantile

# Known exact parameter counts (4 input channels) -- test fixtures, not library data (reference notes).
KNOWN_COUNTS = {
    ("grcnn", (), "paper"): 1_900_900,
    ("grattnet", (3, 7), "paper"): 2_864_516,
    ("grattnet", (5, 7), "paper"): 3_126_660,
    ("grattnet", (3, 5), "paper"): 2_471_300,
    ("grattnet", (3, 5, 7), "paper"): 3_278_724,
    ("grattnet", (3, 5), "released"): 1_879_940,
    ("grattnet", (3, 7), "released"): 2_273_156,
    ("grattnet", (5, 7), "released"): 2_535_300,
    ("grattnet", (3, 5, 7), "released"): 2_687_364,
}


def known_counter(model: str, kernels: tuple[int, ...], variant: str) -> int:
    return KNOWN_COUNTS[(model, tuple(kernels), variant)]


def wilson_pct(k: int, n: int) -> tuple[float, float]:
    """The Wilson score interval written out: (k + z²/2)/(n + z²) ± z/(n + z²)·sqrt(k(n-k)/n + z²/4), in percent."""
    centre = (k + Z * Z / 2) / (n + Z * Z)
    half = Z / (n + Z * Z) * math.sqrt(k * (n - k) / n + Z * Z / 4)
    return 100 * (centre - half), 100 * (centre + half)


# --------------------------------------------------------------------------- claims and results that match


def with_claim_fields(claim, **fields):
    """`claim` with `fields` replaced; the conditions that take their value from a claim field follow it."""
    from dataclasses import replace

    from grasprepro.paper.claims import CLAIM_FIELD_CONDITIONS

    changed = replace(claim, **fields)
    conditions = []
    for condition in changed.conditions:
        if condition.name in CLAIM_FIELD_CONDITIONS:
            own = getattr(changed, CLAIM_FIELD_CONDITIONS[condition.name])
            own = tuple(sorted(own)) if condition.name == "kernels" else own
            condition = replace(condition, values=None if own in (None, (), "-") else (own,))
        conditions.append(condition)
    return replace(changed, conditions=tuple(conditions))


def with_protocols(results, protocols: pd.DataFrame):
    """A copy of loaded results whose accuracy groups are `protocols` (rows changed by a test)."""
    from dataclasses import replace

    copy = replace(results)
    object.__setattr__(copy, "protocols", protocols.reset_index(drop=True))
    return copy


def matching_group(results, model: str = "grattnet-3-7", dataset: str = "cornell", **changes) -> dict:
    """The accuracy group of `model` trained and scored on `dataset`, set to the claims' five runs (seeds) and split
    mode of `dataset`'s claims, then `changes` applied: a result that matches every condition unless a test changes one.
    The five runs' accuracies are set to an sd of 1 point around the group's mean, so the verdict interval is
    mean ± t(0.975, 4) · 1 · sqrt(1/5 + 1/5) = mean ± 1.756 (the claims' r_p = 5)."""
    frame = results.protocols
    group = frame[(frame["model"] == model) & (frame["train_dataset"] == dataset)
                  & (frame["eval_dataset"] == dataset)].to_dict("records")[0]
    for p in ("val_best", "val_last", "test_best", "test_last"):
        group.update({f"{p}_seeds": 5, f"{p}_seed_sd_pct": 1.0})
    if dataset == JACQUARD.name:
        group.update(split_mode="ordered", split_folds=1, split_train_share=0.9)
    group.update(changes)
    return group
