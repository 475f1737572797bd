"""scripts/gpu-check.sh and grasprepro gpu-check: run on this CPU-only machine, and with CUDA mocked."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from grasprepro.rehearsal import CPU_BATCH_SIZE, rehearsal_config, write_rehearsal
from grasprepro.timing.gpu_check import FAILED, RAN, SKIPPED, CheckSettings, Cuda, epoch_config, run_check
from grasprepro.yamlfile import read_yaml

ROOT = Path(__file__).resolve().parents[1]
PRESET = ROOT / "config" / "paper-core.yaml"
FAKE_GPU = Cuda(True, "Fake GPU 80GB", "", "2.13.0", "12.4")


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks the CPU-only path: this machine has CUDA")
def test_the_script_on_a_cpu_only_machine_says_cuda_is_absent_and_runs_nothing(tmp_path):
    results = ROOT / "results" / "paper-core-rehearsal-cuda"
    existed = results.exists()
    env = {**os.environ, "PYTHON": sys.executable, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(["bash", str(ROOT / "scripts" / "gpu-check.sh"), str(tmp_path / "out")], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "CUDA: absent" in done.stdout
    report = (tmp_path / "out" / "gpu-check.md").read_text()
    assert report.startswith("# GPU check of config/paper-core.yaml: none (CUDA absent)")
    assert "CUDA: **absent**: torch.cuda.is_available() is False" in report
    rows = [line for line in report.splitlines() if line.startswith("| 1.") or line.startswith("| 2.") or line.startswith("| 3.")]
    assert len(rows) == 3 and all(f"| {SKIPPED} |" in row and "CUDA absent" in row for row in rows)
    for title in ("rehearsal of config/paper-core.yaml on CUDA", "timing bench on CUDA", "one timed epoch of full-size training"):
        assert any(title in row for row in rows)
    assert f"| {RAN} |" not in report and "Parts run: 0 of 3; nothing ran on a GPU." in report
    assert report.count("Commands (not run):") == 3 and "--device cuda" in report
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["gpu-check.md"]  # no bench JSON, no log, no preset
    assert results.exists() == existed


def _written(argv: list[str]) -> dict[str, Path]:
    """The files a command is asked to write (--out, --jobs-out, --stages-out)."""
    return {flag: Path(argv[i + 1]) for i, flag in enumerate(argv[:-1]) if flag in ("--out", "--jobs-out", "--stages-out")}


class FakeMachine:
    """Stands in for the commands: records them and writes what each would (unless told to fail or write nothing)."""

    def __init__(self, fail_word: str | None = None, write: bool = True) -> None:
        self.commands: list[list[str]] = []
        self.fail_word, self.write = fail_word, write

    def __call__(self, argv: list[str], log) -> int:
        self.commands.append(argv)
        if self.fail_word is not None and self.fail_word in argv:
            return 3
        files = _written(argv) if self.write else {}
        if "time-inference" in argv and "--out" in files:
            files["--out"].parent.mkdir(parents=True, exist_ok=True)
            files["--out"].write_text(json.dumps({"provenance": {"device_name": FAKE_GPU.name}, "forward_ms_median": 1.25,
                                                  "pipeline_ms_median": 2.5, "reference_pipeline_ms_median": 25.0,
                                                  "speedup_vs_reference": 10.0, "valid": True}))
        if "--jobs-out" in files:
            files["--jobs-out"].write_text("stage,job,s,cpu_s,max_rss_mb\ntrain,cornell_x,61.0,70.0,3000\n")
            files["--stages-out"].write_text("stage,jobs,job_s_sum,longest_job_s,cpu_s_sum,max_rss_mb\ntrain,1,61.0,61.0,70.0,3000.0\n")
        return 0


def _settings(tmp_path: Path) -> CheckSettings:
    return CheckSettings(PRESET, tmp_path / "out", "4")


def test_with_cuda_every_part_runs_on_cuda_and_the_report_names_the_gpu(tmp_path):
    machine = FakeMachine()
    outcomes, path = run_check(_settings(tmp_path), FAKE_GPU, machine)
    assert [o.status for o in outcomes] == [RAN, RAN, RAN]
    report = path.read_text()
    assert report.startswith(f"# GPU check of {PRESET}: Fake GPU 80GB") and "GPU: **Fake GPU 80GB**" in report
    assert "Parts run: 3 of 3" in report and "(not run)" not in report
    words = [" ".join(argv) for argv in machine.commands]
    assert any("rehearsal" in w and "--device cuda" in w for w in words)
    snakemake = [w for w in words if "snakemake" in w]
    assert len(snakemake) == 2 and all("--resources gpu=1" in w for w in snakemake)
    benches = [argv for argv in machine.commands if "time-inference" in argv]
    assert len(benches) == 4 and all(argv[argv.index("--device") + 1] == "cuda" for argv in benches)
    assert {argv[argv.index("--label") + 1] for argv in benches} == {"grcnn", "grattnet-3-7"}
    assert all('"width_mult":1.0' in argv[argv.index("--model-spec") + 1] for argv in benches)  # full size
    assert all(argv[argv.index("--size") + 1] == "224" and argv[argv.index("--repeats") + 1] == "100" for argv in benches)
    assert "| cornell_grattnet-3-7 | Fake GPU 80GB | 1.25 | 2.50 | 25.00 | 10.00x | yes |" in report
    assert "One epoch (8000 samples) took 61.0 s wall" in report
    epoch = read_yaml(tmp_path / "out" / "paper-core-epoch-cuda.yaml", "preset")
    assert (epoch["training"]["epochs"], epoch["training"]["batches_per_epoch"], epoch["training"]["batch_size"]) == (1, 1000, 8)
    assert epoch["training"]["resources"]["gpu"] == 1 and epoch["training"]["resources"]["threads"] == 4
    assert epoch["timing"]["device"] == "cuda" and epoch["rehearsal"] is True


def test_a_failed_command_or_a_missing_file_is_a_failure_never_a_run(tmp_path):
    outcomes, path = run_check(_settings(tmp_path), FAKE_GPU, FakeMachine(fail_word="time-inference"))
    assert [o.status for o in outcomes] == [RAN, FAILED, RAN]
    assert outcomes[1].detail.startswith("exit 3: python -m grasprepro time-inference")
    assert not list((tmp_path / "out").glob("bench/*.json"))
    outcomes, path = run_check(_settings(tmp_path / "again"), FAKE_GPU, FakeMachine(write=False))
    assert [o.status for o in outcomes] == [FAILED, FAILED, FAILED]
    assert all("exited 0 but" in o.detail and "is missing" in o.detail for o in outcomes)
    assert "Parts run: 0 of 3" in path.read_text()


def test_the_cli_exits_1_when_a_part_failed(tmp_path, monkeypatch):
    from grasprepro.cli import main
    from grasprepro.timing import gpu_check as gpucheck

    monkeypatch.setattr(gpucheck, "probe_cuda", lambda: FAKE_GPU)
    monkeypatch.setattr(gpucheck, "subprocess_runner", FakeMachine(fail_word="job-times"))
    assert main(["gpu-check", "--preset", str(PRESET), "--out-dir", str(tmp_path / "out")]) == 1


def test_the_cuda_rehearsal_differs_from_the_cpu_one_only_in_its_name_timing_device_batch_and_gpu_request():
    config = read_yaml(PRESET, "preset")
    cpu, cuda = rehearsal_config(config, "p").config, rehearsal_config(config, "p", "cuda").config
    assert (cpu["preset"], cuda["preset"]) == ("paper-core-rehearsal", "paper-core-rehearsal-cuda")
    assert (cpu["timing"]["device"], cuda["timing"]["device"]) == ("cpu", "cuda")
    assert (cpu["training"]["resources"]["gpu"], cuda["training"]["resources"]["gpu"]) == (0, 1)
    assert (cpu["training"]["batch_size"], cuda["training"]["batch_size"]) == (CPU_BATCH_SIZE, config["training"]["batch_size"])
    for c in (cpu, cuda):
        c.pop("preset"), c["timing"].pop("device"), c["training"]["resources"].pop("gpu"), c["training"].pop("batch_size")
    assert cpu == cuda
    epoch = epoch_config(config, "p")
    assert epoch["preset"] == "paper-core-epoch-cuda" and epoch["training"]["batches_per_epoch"] == 1000


def test_the_committed_rehearsal_preset_is_what_grasprepro_rehearsal_writes(tmp_path, monkeypatch):
    """The preset of the recorded run of the paper's rehearsal (docs/rehearsal/README.md) is today's rehearsal."""
    monkeypatch.chdir(ROOT)
    write_rehearsal("config/paper.yaml", tmp_path / "r.yaml")
    committed = ROOT / "docs" / "rehearsal" / "paper-rehearsal.yaml"
    assert (tmp_path / "r.yaml").read_text() == committed.read_text()


def test_every_grasprepro_command_of_the_check_is_one_the_cli_accepts(tmp_path, monkeypatch):
    from grasprepro.cli import build_parser
    from grasprepro.cli.time_inference import settings_from_args
    from grasprepro.timing.gpu_check import plan

    monkeypatch.chdir(ROOT)
    parser = build_parser()
    commands = [argv[3:] for part in plan(_settings(tmp_path)) for argv in part.commands if argv[1:3] == ["-m", "grasprepro"]]
    assert [words[0] for words in commands] == ["rehearsal", "job-times", *["time-inference"] * 4, "job-times"]
    for words in commands:
        args = parser.parse_args(words)
        if words[0] == "time-inference":
            bench = settings_from_args(args)
            assert (bench.device, bench.spec.width_mult, bench.targets is not None) == ("cuda", 1.0, True)
