"""Training: loss goes down, runs are seeded and resumable, and a trained model beats trivial ones."""

from dataclasses import replace

import numpy as np
import pytest
import torch
from prepared_examples import centre_baseline, validation_examples

from grasprepro import GraspReproError
from grasprepro.data.formats import open_dataset
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.evaluation import score_examples
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.models.checkpoints import CheckpointHeader, load_checkpoint, load_model
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance
from grasprepro.train.training import TrainSettings, train

SPEC = CheckpointHeader(ModelSpec("grcnn", width_mult=0.25), ViewSettings(160, 96), PostSettings.for_input(96, "scaled"),
                    "scale150", Provenance())
METRIC = MetricSettings()


@pytest.fixture(scope="module")
def data(jacquard_dir):
    index = open_dataset("jacquard", jacquard_dir)
    samples = [index.load(i) for i in index.ids]
    return samples[:45], samples[45:54], samples[54:]  # train, val, held-out test (distinct objects)


def assert_same_run(a, b) -> None:
    """Two run folders hold byte-identical metrics and equal final weights."""
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()
    wa = torch.load(a / "last.pt", weights_only=True)["model"]
    wb = torch.load(b / "last.pt", weights_only=True)["model"]
    assert all(torch.equal(wa[k], wb[k]) for k in wa)


def test_short_run_lowers_the_loss_and_is_reproducible(data, tmp_path):
    train_s, val_s, _ = data
    settings = TrainSettings(epochs=3, batches_per_epoch=6, batch_size=4, seed=1)
    a = train(SPEC, train_s, val_s, settings, tmp_path / "a", METRIC, progress=False)
    assert a["train_loss"].iloc[-1] < a["train_loss"].iloc[0]
    train(SPEC, train_s, val_s, settings, tmp_path / "b", METRIC, progress=False)
    assert (tmp_path / "a" / "metrics.csv").read_bytes() == (tmp_path / "b" / "metrics.csv").read_bytes()
    assert load_checkpoint(tmp_path / "a" / "best.pt")["epoch"] in a["epoch"].tolist()


def test_resumed_run_continues_from_its_checkpoint(data, tmp_path):
    train_s, val_s, _ = data
    full = TrainSettings(epochs=3, batches_per_epoch=4, batch_size=4, seed=2)
    train(SPEC, train_s, val_s, full, tmp_path / "full", METRIC, progress=False)
    short = TrainSettings(epochs=1, batches_per_epoch=4, batch_size=4, seed=2)
    train(SPEC, train_s, val_s, short, tmp_path / "resumed", METRIC, progress=False)  # "interrupted" after epoch 1
    assert load_checkpoint(tmp_path / "resumed" / "last.pt")["epoch"] == 1
    train(SPEC, train_s, val_s, full, tmp_path / "resumed", METRIC, progress=False)
    assert (tmp_path / "full" / "metrics.csv").read_bytes() == (tmp_path / "resumed" / "metrics.csv").read_bytes()
    wa = torch.load(tmp_path / "full" / "last.pt", weights_only=True)["model"]
    wb = torch.load(tmp_path / "resumed" / "last.pt", weights_only=True)["model"]
    assert all(torch.equal(wa[k], wb[k]) for k in wa)


def test_crashed_run_resumes_from_its_progress_folder(data, tmp_path):
    train_s, val_s, _ = data
    settings = TrainSettings(epochs=3, batches_per_epoch=3, batch_size=4, seed=4)
    train(SPEC, train_s, val_s, settings, tmp_path / "full", METRIC, progress=False)
    crashed = tmp_path / "crashed"
    train(SPEC, train_s, val_s, TrainSettings(epochs=2, batches_per_epoch=3, batch_size=4, seed=4), crashed, METRIC, progress=False)
    # what a crash after epoch 2 leaves once a workflow manager has removed the declared outputs
    (crashed / "progress").mkdir()
    for name in ("best.pt", "last.pt", "metrics.csv"):
        (crashed / name).rename(crashed / "progress" / name)
    train(SPEC, train_s, val_s, settings, crashed, METRIC, progress=False)
    assert not (crashed / "progress").exists()
    assert_same_run(tmp_path / "full", crashed)


def test_resume_refuses_other_settings(data, tmp_path):
    train_s, val_s, _ = data
    train(SPEC, train_s, val_s, TrainSettings(epochs=1, batches_per_epoch=1, batch_size=2), tmp_path, METRIC, progress=False)
    with pytest.raises(GraspReproError, match="other settings"):
        train(SPEC, train_s, val_s, TrainSettings(epochs=2, batches_per_epoch=1, batch_size=2, lr=0.01), tmp_path, METRIC, progress=False)


def test_resume_refuses_another_models_checkpoint(data, tmp_path):
    train_s, val_s, _ = data
    train(SPEC, train_s, val_s, TrainSettings(epochs=1, batches_per_epoch=1, batch_size=2), tmp_path, METRIC, progress=False)
    other = replace(SPEC, spec=ModelSpec("grattnet", (3, 7), "paper", "softmax", 0.25))
    with pytest.raises(GraspReproError, match="another spec"):
        train(other, train_s, val_s, TrainSettings(epochs=2, batches_per_epoch=1, batch_size=2), tmp_path, METRIC, progress=False)


def test_resume_refuses_another_width_target(data, tmp_path):
    train_s, val_s, _ = data
    train(SPEC, train_s, val_s, TrainSettings(epochs=1, batches_per_epoch=1, batch_size=2), tmp_path, METRIC, progress=False)
    public = replace(SPEC, width_target="public")
    with pytest.raises(GraspReproError, match="another width_target"):
        train(public, train_s, val_s, TrainSettings(epochs=2, batches_per_epoch=1, batch_size=2, width_target="public"),
              tmp_path, METRIC, progress=False)


def test_checkpoint_carries_view_decoder_width_target_and_provenance(data, tmp_path):
    train_s, val_s, _ = data
    train(SPEC, train_s, val_s, TrainSettings(epochs=1, batches_per_epoch=1, batch_size=2), tmp_path, METRIC, progress=False)
    _, record = load_model(tmp_path / "best.pt")
    assert (record.spec, record.view, record.post, record.width_target) == (SPEC.spec, SPEC.view, SPEC.post, "scale150")
    assert record.weights.startswith("sha256:") and len(record.weights) == 71


def test_corrupted_checkpoint_is_a_clear_error(tmp_path):
    bad = tmp_path / "best.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(GraspReproError, match="best.pt: not a readable checkpoint"):
        load_model(bad)


@pytest.mark.slow
def test_trained_model_beats_untrained_and_centre_baseline(data, tmp_path):
    train_s, val_s, test_s = data
    settings = TrainSettings(epochs=25, batches_per_epoch=20, batch_size=8, seed=0, threads=2)
    train(SPEC, train_s, val_s, settings, tmp_path, METRIC, progress=False)
    examples = validation_examples(test_s, SPEC)
    trained, record = load_model(tmp_path / "best.pt")
    torch.manual_seed(0)
    untrained = SPEC.spec.build()
    acc = lambda m: float(score_examples(GraspPredictor(m, SPEC.spec, SPEC.view, record.post), examples, METRIC)[0]["correct"].mean())
    median_length = float(np.median([g.length for e in validation_examples(train_s, SPEC) for g in e.grasps]))
    baseline = float(centre_baseline(examples, median_length, METRIC)["correct"].mean())
    trained_acc = acc(trained)
    print(f"held-out accuracy: trained {trained_acc:.2f}, untrained {acc(untrained):.2f}, centre {baseline:.2f}")
    assert trained_acc > acc(untrained)
    assert trained_acc > baseline


def test_onecycle_schedule_warms_up_then_anneals_and_resumes_exactly(data, tmp_path, monkeypatch):
    """The one-cycle rate rises over the first 10% of steps, falls to near zero, and survives an interruption."""
    from grasprepro.train.training import make_scheduler

    settings = TrainSettings(epochs=3, batches_per_epoch=4, batch_size=4, seed=5, lr=1e-3, lr_schedule="onecycle")
    optimizer = torch.optim.Adam(SPEC.spec.build().parameters(), lr=settings.lr)
    scheduler = make_scheduler(optimizer, settings)
    rates = []
    for _ in range(settings.total_steps):
        rates.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    assert rates[0] == pytest.approx(1e-3 / 25) and max(rates) == pytest.approx(1e-3, rel=0.05)
    assert int(np.argmax(rates)) <= 2 and rates[-1] < 1e-4
    assert make_scheduler(optimizer, replace(settings, lr_schedule="constant")) is None

    train_s, val_s, _ = data
    train(SPEC, train_s, val_s, settings, tmp_path / "full", METRIC, progress=False)
    crashed = tmp_path / "crashed"
    import grasprepro.train.training as training

    real_validate, calls = training.validate, []

    def crash_in_epoch_2(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("killed")
        return real_validate(*args, **kwargs)

    monkeypatch.setattr(training, "validate", crash_in_epoch_2)
    with pytest.raises(RuntimeError, match="killed"):
        train(SPEC, train_s, val_s, settings, crashed, METRIC, progress=False)
    monkeypatch.setattr(training, "validate", real_validate)
    saved = load_checkpoint(crashed / "progress" / "last.pt")
    assert saved["epoch"] == 1 and saved["scheduler"] is not None and saved["settings"]["lr_schedule"] == "onecycle"
    train(SPEC, train_s, val_s, settings, crashed, METRIC, progress=False)  # resumes mid-schedule
    assert_same_run(tmp_path / "full", crashed)


def test_a_onecycle_run_cannot_be_extended_with_more_epochs(data, tmp_path):
    train_s, val_s, _ = data
    settings = TrainSettings(epochs=1, batches_per_epoch=2, batch_size=2, lr_schedule="onecycle")
    train(SPEC, train_s, val_s, settings, tmp_path, METRIC, progress=False)
    with pytest.raises(GraspReproError, match="other settings"):
        train(SPEC, train_s, val_s, replace(settings, epochs=2), tmp_path, METRIC, progress=False)


@pytest.mark.parametrize("field, value, words", [("lr_schedule", "cosine", "lr_schedule must be one of"),
                                                 ("bf16", "auto", "resolved to true or false")])
def test_settings_refuse_an_unknown_schedule_and_an_unresolved_bf16(field, value, words):
    with pytest.raises(GraspReproError, match=words):
        TrainSettings(**{field: value})


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the error where CUDA is absent")
def test_a_training_asked_for_cuda_where_there_is_none_is_an_error_not_a_cpu_run(tmp_path, capsys):
    from grasprepro.cli import main

    code = main(["train", "--record", str(tmp_path / "none.json"), "--splits", str(tmp_path), "--fold", "0",
                 "--out", str(tmp_path / "run"), "--model-key", "m", "--model-spec", '{"name": "grcnn"}',
                 "--recipe-json", "{}", "--input-size", "64", "--peak-distance", "public", "--metric-json", "{}",
                 "--device", "cuda", "--seed", "0"])
    assert code == 2 and "--device cuda: device 'cuda' requested but torch.cuda.is_available() is False" in \
        capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_the_training_device_is_the_presets_not_the_machines():
    from grasprepro.plan.resources import training_device

    assert training_device({"gpu": 1}) == "cuda" and training_device({"gpu": 0}) == "cpu"
    with pytest.raises(GraspReproError, match=r"training.resources.gpu: expected a count of GPUs"):
        training_device({"gpu": "yes"})
