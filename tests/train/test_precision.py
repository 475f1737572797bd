"""The precision choice: bf16 only where the CPU runs it natively, explicit choices kept, the choice recorded; and the
run's one decision (grasprepro.train.precision_decision): its rule on both sides of the margin, steady under load."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from grasprepro import GraspReproError
from grasprepro.models import precision
from grasprepro.models.bf16 import parse_bf16_setting
from grasprepro.models.precision import Bf16Support, bf16_support, choose_bf16
from grasprepro.train.precision_decision import (
    BF16_MAX_STEP_RATIO,
    PrecisionDecision,
    StepModel,
    StepSettings,
    decide,
    decide_from_times,
    load_decision,
    measure_steps,
    round_ratios,
    write_decision,
)


@pytest.fixture(autouse=True)
def fresh_cache():
    bf16_support.cache_clear()
    yield
    bf16_support.cache_clear()


def force_cpu(monkeypatch, capability: str, amx: bool, avx512_bf16: bool, ratio: float) -> list[int]:
    """Mock what torch reports about the CPU and the probe's measured ratio; returns a list counting probes."""
    probes: list[int] = []
    monkeypatch.setattr(torch.backends.cpu, "get_cpu_capability", lambda: capability)
    monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: amx)
    monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: avx512_bf16)

    def probe(device: str = "cpu", repeats: int = 3) -> float:
        probes.append(1)
        return ratio
    monkeypatch.setattr(precision, "probe_ratio", probe)
    return probes


def test_avx2_cpu_never_selects_bf16_by_default(monkeypatch):
    probes = force_cpu(monkeypatch, "AVX2", amx=False, avx512_bf16=False, ratio=21.0)
    choice = choose_bf16("auto", "cpu")
    assert not choice.bf16 and choice.dtype == "float32"
    assert "AVX2" in choice.describe() and choice.describe().startswith("auto: float32")
    assert probes == []  # no native bf16 claimed: nothing to confirm, no probe spent


def test_amx_cpu_selects_bf16_when_the_probe_confirms(monkeypatch):
    probes = force_cpu(monkeypatch, "AVX512", amx=True, avx512_bf16=True, ratio=0.4)
    choice = choose_bf16("auto", "cpu")
    assert choice.bf16 and choice.dtype == "bfloat16"
    assert "amx" in choice.reason and "0.40x" in choice.reason
    assert len(probes) == 1


def test_amx_cpu_limited_to_avx2_falls_back_on_the_probe(monkeypatch):
    """Flags say AMX, but ATEN_CPU_CAPABILITY/ONEDNN_MAX_CPU_ISA made bf16 slow: the probe decides float32."""
    force_cpu(monkeypatch, "AVX2", amx=True, avx512_bf16=True, ratio=18.0)
    support = bf16_support("cpu")
    assert not support.native and support.probe_ratio == 18.0
    assert not choose_bf16("auto", "cpu").bf16


def test_explicit_true_is_kept_with_a_warning_stating_the_slowdown(monkeypatch, capsys):
    force_cpu(monkeypatch, "AVX2", amx=False, avx512_bf16=False, ratio=21.0)
    choice = choose_bf16(True, "cpu")
    assert choice.bf16 and choice.requested == "true"
    err = capsys.readouterr().err
    assert "warning" in err and "21x the float32 time" in err


def test_explicit_false_never_probes(monkeypatch):
    probes = force_cpu(monkeypatch, "AVX512", amx=True, avx512_bf16=True, ratio=0.4)
    assert choose_bf16(False, "cpu").dtype == "float32"
    assert probes == []


@pytest.mark.parametrize("bad", ["yes", 1, None, "True"])
def test_a_bad_setting_names_the_key(bad):
    with pytest.raises(GraspReproError, match="training.bf16"):
        parse_bf16_setting(bad)


def test_a_given_support_record_is_used_as_is():
    native = Bf16Support("cpu", "AVX512", "amx", 0.5, True, "mocked")
    assert choose_bf16("auto", support=native).bf16
    emulated = Bf16Support("cpu", "AVX2", "none", 20.0, False, "mocked")
    assert not choose_bf16("auto", support=emulated).bf16


def test_the_real_probe_measures_a_ratio():
    ratio = precision.probe_ratio("cpu", repeats=1)
    assert ratio > 0.0


def test_cli_precision_reports_the_choice_and_writes_json(tmp_path, monkeypatch, capsys):
    from grasprepro.cli import main

    force_cpu(monkeypatch, "AVX2", amx=False, avx512_bf16=False, ratio=19.0)
    assert main(["precision", "--probe", "--out", str(tmp_path / "p.json")]) == 0
    out = capsys.readouterr().out
    assert "auto: float32" in out and "19.0x the float32 time" in out
    record = json.loads((tmp_path / "p.json").read_text())
    assert record["support"]["native"] is False and record["probe_ratio"] == 19.0


# ---------------------------------------------------------------------------- the run's one decision

MODELS = [StepModel("grcnn", {"name": "grcnn"}, 64, 3), StepModel("ggcnn", {"name": "ggcnn"}, 64, 1)]
STEP = StepSettings(batch_size=8, channels_last=True, threads=1)
AVX512_BF16 = {"device": "cpu", "device_name": "AMD EPYC", "cpu": "AMD EPYC", "lscpu_model": "AMD EPYC",
               "capability": "AVX512", "bf16_flags": "avx512_bf16", "torch": "2.13.0+cpu"}
AVX2 = {**AVX512_BF16, "capability": "AVX2", "bf16_flags": "none"}


def seeded_times(ratio: float, rounds: int = 20, noise: float = 0.15, seed: int = 0) -> dict:
    """Step times whose bf16 takes `ratio` x float32 on average, with each round slowed at random (the same spell for
    both precisions of a round, as round-robin timing gives) and independent jitter on top (a seeded simulation)."""
    rng = np.random.default_rng(seed)
    times = {}
    for m, base in (("grcnn", 0.14), ("ggcnn", 0.05)):
        spell = 1.0 + rng.exponential(noise, rounds)  # a neighbour's load, per round
        f32 = base * spell * rng.normal(1.0, 0.03, rounds)
        b16 = base * ratio * spell * rng.normal(1.0, 0.03, rounds)
        times[m] = {"float32": list(f32), "bfloat16": list(b16)}
    return times


def test_a_rounds_ratio_weights_each_model_by_its_trainings():
    times = {"grcnn": {"float32": [1.0, 1.0], "bfloat16": [0.5, 0.5]}, "ggcnn": {"float32": [1.0, 1.0], "bfloat16": [2.0, 2.0]}}
    # (3 x 0.5 + 1 x 2.0) / (3 x 1 + 1 x 1) = 3.5 / 4
    assert round_ratios(times, MODELS) == pytest.approx([0.875, 0.875])
    with pytest.raises(GraspReproError, match="same number of timed rounds"):
        round_ratios({**times, "ggcnn": {"float32": [1.0], "bfloat16": [2.0]}}, MODELS)


@pytest.mark.parametrize(("ratio", "bf16"), [(0.80, True), (0.87, True), (0.93, False), (1.2, False)])
def test_the_rule_takes_bf16_only_below_its_margin(ratio, bf16):
    chosen, figures = decide_from_times(seeded_times(ratio), MODELS)
    assert chosen is bf16 and figures["max_ratio"] == BF16_MAX_STEP_RATIO
    assert figures["rounds"] == 20 and len(figures["ratio"]["per_round"]) == 20
    assert figures["ratio"]["p10"] <= figures["ratio"]["median"] <= figures["ratio"]["p90"]
    assert set(figures["models"]["grcnn"]) >= {"float32_step_s", "bfloat16_step_s", "trainings", "input_size"}


def test_the_decision_does_not_flip_with_load():
    """A run's load slows both precisions of a round alike: 200 seeded runs at each load choose one precision."""
    for ratio, expected in ((0.82, True), (0.97, False)):
        for noise in (0.0, 0.3, 1.0):  # quiet, a neighbour now and then, a busy neighbour
            chosen = {decide_from_times(seeded_times(ratio, noise=noise, seed=s), MODELS)[0] for s in range(200)}
            assert chosen == {expected}, (ratio, noise)


def test_unpaired_load_would_flip_a_spread_rule_the_paired_median_keeps():
    """Why not 'bf16 p90 below float32 p10': a busy neighbour widens each precision's spread, and that rule turns to
    float32 while the paired median still sees the same ratio (seeded simulation)."""
    times = seeded_times(0.80, noise=1.0, seed=3)
    assert decide_from_times(times, MODELS)[0]
    spread = {p: np.percentile(times["grcnn"][p], [10, 90]) for p in ("float32", "bfloat16")}
    assert not spread["bfloat16"][1] < spread["float32"][0]


def timed(ratio: float):
    calls = []

    def measure(models, step):
        calls.append(step)
        return seeded_times(ratio), {"step": {}, "other_processes_cpu_percent": 3.0}
    return measure, calls


def test_auto_times_where_bf16_can_be_native_and_records_why():
    measure, calls = timed(0.8)
    decision = decide("auto", MODELS, STEP, measure=measure, machine=AVX512_BF16)
    assert len(calls) == 1 and decision.bf16 and decision.dtype == "bfloat16" and decision.bf16_native
    line = decision.describe()
    assert line.startswith("auto: bfloat16 (the run's decision (precision.json): a training step of grcnn x3 at 64")
    assert "median of 20 rounds" in line and "AMD EPYC, capability AVX512, bf16 instructions avx512_bf16" in line
    slow = decide("auto", MODELS, STEP, measure=timed(1.3)[0], machine=AVX512_BF16)
    assert not slow.bf16 and not slow.bf16_native and slow.describe().startswith("auto: float32")


def test_auto_on_an_emulating_cpu_and_forced_settings_are_not_timed(capsys):
    measure, calls = timed(0.5)
    emulated = decide("auto", MODELS, STEP, measure=measure, machine=AVX2)
    assert not emulated.bf16 and emulated.figures is None and "neither AMX nor AVX512-BF16" in emulated.reason
    forced = decide(False, MODELS, STEP, measure=measure, machine=AVX512_BF16)
    assert not forced.bf16 and forced.setting == "false" and forced.figures is None and forced.bf16_native
    on = decide(True, MODELS, STEP, measure=measure, machine=AVX2)
    assert on.bf16 and on.setting == "true" and not on.bf16_native
    assert calls == [] and "warning" in capsys.readouterr().err  # bf16 forced where it is emulated: said so


def test_the_decision_file_round_trips_and_is_read_strictly(tmp_path):
    decision = decide("auto", MODELS, STEP, measure=timed(0.8)[0], machine=AVX512_BF16)
    write_decision(decision, tmp_path / "precision.json")
    assert load_decision(tmp_path / "precision.json") == decision
    values = json.loads((tmp_path / "precision.json").read_text())
    assert values["dtype"] == "bfloat16" and values["machine"]["lscpu_model"] == "AMD EPYC" and values["rule"]
    for broken in ({**values, "extra": 1}, {k: v for k, v in values.items() if k != "figures"},
                   {**values, "dtype": "float32"}, {**values, "setting": "maybe"}):
        (tmp_path / "bad.json").write_text(json.dumps(broken))
        with pytest.raises(GraspReproError, match="bad.json"):
            load_decision(tmp_path / "bad.json")


def test_a_job_takes_the_runs_decision_and_refuses_one_made_for_another_setting_or_device():
    decision = decide("auto", MODELS, STEP, measure=timed(0.8)[0], machine=AVX512_BF16)
    choice = decision.choice("auto", "cpu", "results/x/precision.json")
    assert choice.bf16 and choice.describe() == decision.describe()
    with pytest.raises(GraspReproError, match="decided for training.bf16 auto, the recipe says false"):
        decision.choice(False, "cpu", "results/x/precision.json")
    with pytest.raises(GraspReproError, match="decided on device cpu"):
        decision.choice("auto", "cuda", "results/x/precision.json")
    support = decision.support()
    assert support.native and "the run's decision" in support.reason


def test_training_without_the_runs_decision_never_decides_auto_on_its_own(tmp_path, monkeypatch):
    from grasprepro.train.job import run_precision

    probes = force_cpu(monkeypatch, "AVX512", amx=False, avx512_bf16=True, ratio=0.5)
    with pytest.raises(GraspReproError, match="decided once per run: give --precision"):
        run_precision("auto", "cpu", None)
    assert run_precision(False, "cpu", None).dtype == "float32" and probes == []
    decision = decide("auto", MODELS, STEP, measure=timed(0.8)[0], machine=AVX512_BF16)
    write_decision(decision, tmp_path / "precision.json")
    assert run_precision("auto", "cpu", str(tmp_path / "precision.json")).bf16 and probes == []


def test_the_measurement_times_real_steps_round_robin():
    """A real (tiny) measurement: every model, both precisions, the rounds asked for (no assertion on speed)."""
    from grasprepro.models.spec import ModelSpec

    models = [StepModel("ggcnn", ModelSpec("ggcnn", width_mult=0.25).as_dict(), 16, 1)]
    times, conditions = measure_steps(models, StepSettings(batch_size=2, channels_last=False, threads=1, rounds=3,
                                                               warmup=1))
    assert {p: len(v) for p, v in times["ggcnn"].items()} == {"float32": 3, "bfloat16": 3}
    assert all(t > 0 for v in times["ggcnn"].values() for t in v) and conditions["step"]["rounds"] == 3


def test_cli_decide_precision_writes_the_forced_decision(tmp_path, capsys):
    from grasprepro.cli import main
    from grasprepro.models.spec import ModelSpec

    models = json.dumps([{"key": "grcnn", "spec": ModelSpec("grcnn").as_dict(), "input_size": 64, "trainings": 2}])
    out = tmp_path / "precision.json"
    assert main(["decide-precision", "--bf16", "false", "--models-json", models, "--batch-size", "8",
                 "--channels-last", "true", "--device", "cpu", "--out", str(out)]) == 0
    decision = load_decision(out)
    assert isinstance(decision, PrecisionDecision) and decision.setting == "false" and not decision.bf16
    assert "precision: false: float32" in capsys.readouterr().out
    assert main(["decide-precision", "--bf16", "false", "--models-json", "[]", "--batch-size", "8",
                 "--channels-last", "true", "--device", "cpu", "--out", str(out)]) == 2
    assert "--models-json" in capsys.readouterr().err


def test_an_evaluation_carries_the_precision_its_checkpoint_trained_in_beside_its_own():
    from grasprepro.data.transforms import ViewSettings
    from grasprepro.evaluate.scoring import evaluation_provenance
    from grasprepro.models.checkpoints import CheckpointHeader
    from grasprepro.models.postprocess import PostSettings
    from grasprepro.models.spec import ModelSpec
    from grasprepro.provenance import DatasetRef, Provenance

    train_ref = DatasetRef("train", "c", "cornell", "synthetic", 8, "image", "image", "ab" * 32)
    line = "auto: bfloat16 (the run's decision (precision.json): mocked)"
    trained = CheckpointHeader(ModelSpec("grcnn"), ViewSettings(224, 64), PostSettings(), "scale150",
                               Provenance((train_ref,), "sha256:" + "0" * 64, dtype="bfloat16", precision=line,
                                          train_dtype="bfloat16", train_precision=line))
    flat = evaluation_provenance(trained, DatasetRef("evaluate", "c", "cornell", "synthetic", 8)).flat()
    assert (flat["prov_dtype"], flat["prov_precision"]) == ("float32", "")  # the evaluation's own
    assert (flat["prov_train_dtype"], flat["prov_train_precision"]) == ("bfloat16", line)
