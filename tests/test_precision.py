"""The precision choice: bf16 only where the CPU runs it natively, explicit choices kept, the choice recorded."""

from __future__ import annotations

import pytest
import torch

from grasprepro import GraspReproError
from grasprepro.models import precision
from grasprepro.models.precision import Bf16Support, bf16_support, choose_bf16, parse_bf16_setting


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
    import json

    from grasprepro.cli import main

    force_cpu(monkeypatch, "AVX2", amx=False, avx512_bf16=False, ratio=19.0)
    assert main(["precision", "--probe", "--out", str(tmp_path / "p.json")]) == 0
    out = capsys.readouterr().out
    assert "auto: float32" in out and "19.0x the float32 time" in out
    record = json.loads((tmp_path / "p.json").read_text())
    assert record["support"]["native"] is False and record["probe_ratio"] == 19.0
