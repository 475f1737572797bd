"""scripts/gpu-check.sh and grasprepro gpu-check: run on this CPU-only machine, and with CUDA mocked."""

from __future__ import annotations

import datetime as dt
import json
import os
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest
import torch

from grasprepro.plan.gpu_check import (
    EPOCH_WORKERS,
    FAILED,
    RAN,
    SKIPPED,
    CheckSettings,
    Cuda,
    epoch_config,
    epoch_files,
    epoch_window,
    parse_utilisation,
    run_check,
    utilisation_command,
    utilisation_in,
)
from grasprepro.plan.rehearsal import CPU_BATCH_SIZE, rehearsal_config, write_rehearsal
from grasprepro.yamlfile import read_yaml

ROOT = Path(__file__).resolve().parents[2]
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
    assert report.count("# meanwhile: nvidia-smi --id=0 --query-gpu=timestamp,utilization.gpu,memory.used") == 2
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


#: nvidia-smi's lines, as utilisation_command asks for them (local time stamps).
SAMPLES = """2026/12/24 10:00:00.000, 0, 512
2026/12/24 10:00:00.500, 35, 20480
2026/12/24 10:00:01.000, 97, 20480
2026/12/24 10:00:01.500, [N/A], 20480
2026/12/24 10:00:02.000, 91, 20480
2026/12/24 10:00:02.500, 3, 600
"""


@contextmanager
def fake_sampling(path: Path):
    """Stands in for nvidia-smi: the canned samples in the file it is given, once the command has run."""
    yield
    path.write_text(SAMPLES)


def test_with_cuda_every_part_runs_on_cuda_and_the_report_names_the_gpu(tmp_path):
    machine = FakeMachine()
    outcomes, path = run_check(_settings(tmp_path), FAKE_GPU, machine, fake_sampling)
    assert [o.status for o in outcomes] == [RAN, RAN, RAN]
    report = path.read_text()
    assert report.startswith(f"# GPU check of {PRESET}: Fake GPU 80GB") and "GPU: **Fake GPU 80GB**" in report
    assert "Parts run: 3 of 3" in report and "(not run)" not in report
    words = [" ".join(argv) for argv in machine.commands]
    assert any("rehearsal" in w and "--device cuda" in w for w in words)
    snakemake = [w for w in words if "snakemake" in w]
    assert len(snakemake) == 3 and all("--resources gpu=1" in w for w in snakemake)
    benches = [argv for argv in machine.commands if "time-inference" in argv]
    assert len(benches) == 4 and all(argv[argv.index("--device") + 1] == "cuda" for argv in benches)
    assert {argv[argv.index("--label") + 1] for argv in benches} == {"grcnn", "grattnet-3-7"}
    assert all('"width_mult":1.0' in argv[argv.index("--model-spec") + 1] for argv in benches)  # full size
    assert all(argv[argv.index("--size") + 1] == "224" and argv[argv.index("--repeats") + 1] == "100" for argv in benches)
    assert "| cornell_grattnet-3-7 | Fake GPU 80GB | 1.25 | 2.50 | 25.00 | 10.00x | yes |" in report
    assert "One epoch: 8000 samples." in report
    assert "| 0 | 61.0 | no clock (" in report and "| 3 | 61.0 | no clock (" in report  # the fake wrote no job clock
    for workers in EPOCH_WORKERS:
        epoch = read_yaml(tmp_path / "out" / f"paper-core-epoch-cuda-w{workers}.yaml", "preset")
        training = epoch["training"]
        assert (training["epochs"], training["batches_per_epoch"], training["batch_size"]) == (1, 1000, 8)
        assert training["resources"]["gpu"] == 1 and training["resources"]["threads"] == 4
        assert training["loader_workers"] == workers
        assert epoch["timing"]["device"] == "cuda" and epoch["rehearsal"] is True
        assert (tmp_path / "out" / f"epoch-w{workers}_gpu-utilisation.csv").read_text() == SAMPLES


def test_a_failed_command_or_a_missing_file_is_a_failure_never_a_run(tmp_path):
    outcomes, path = run_check(_settings(tmp_path), FAKE_GPU, FakeMachine(fail_word="time-inference"), fake_sampling)
    assert [o.status for o in outcomes] == [RAN, FAILED, RAN]
    assert outcomes[1].detail.startswith("exit 3: python -m grasprepro time-inference")
    assert not list((tmp_path / "out").glob("bench/*.json"))
    outcomes, path = run_check(_settings(tmp_path / "again"), FAKE_GPU, FakeMachine(write=False), fake_sampling)
    assert [o.status for o in outcomes] == [FAILED, FAILED, FAILED]
    assert all("exited 0 but" in o.detail and "is missing" in o.detail for o in outcomes)
    assert "Parts run: 0 of 3" in path.read_text()


def test_the_cli_exits_1_when_a_part_failed(tmp_path, monkeypatch):
    from grasprepro.cli import main
    from grasprepro.plan import gpu_check as gpucheck

    monkeypatch.setattr(gpucheck, "probe_cuda", lambda: FAKE_GPU)
    monkeypatch.setattr(gpucheck, "subprocess_runner", FakeMachine(fail_word="job-times"))
    monkeypatch.setattr(gpucheck, "nvidia_smi_sampling", fake_sampling)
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
    epoch = epoch_config(config, "p", 3)
    assert epoch["preset"] == "paper-core-epoch-cuda-w3" and epoch["training"]["batches_per_epoch"] == 1000
    assert epoch["training"]["loader_workers"] == 3


def test_the_committed_rehearsal_preset_is_what_grasprepro_rehearsal_writes(tmp_path, monkeypatch):
    """The preset of the recorded run of the paper's rehearsal (docs/rehearsal/README.md) is today's rehearsal."""
    monkeypatch.chdir(ROOT)
    write_rehearsal("config/paper.yaml", tmp_path / "r.yaml")
    committed = ROOT / "docs" / "rehearsal" / "paper-rehearsal.yaml"
    assert (tmp_path / "r.yaml").read_text() == committed.read_text()


def test_every_grasprepro_command_of_the_check_is_one_the_cli_accepts(tmp_path, monkeypatch):
    from grasprepro.cli import build_parser, main
    from grasprepro.plan.gpu_check import parts
    from grasprepro.timing import inference

    monkeypatch.chdir(ROOT)
    parser = build_parser()
    commands = [argv[3:] for part in parts(_settings(tmp_path)) for argv in part.commands if argv[1:3] == ["-m", "grasprepro"]]
    assert [words[0] for words in commands] == ["rehearsal", "job-times", *["time-inference"] * 4, "job-times", "job-times"]
    benched = []
    monkeypatch.setattr(inference, "time_inference", lambda settings, out: benched.append(settings) or [])
    for words in commands:
        parser.parse_args(words)
        if words[0] == "time-inference":
            assert main(words) == 0  # the command's options become the bench's settings (the bench itself not run)
            bench = benched[-1]
            assert (bench.device, bench.spec.width_mult, bench.targets is not None) == ("cuda", 1.0, True)
    assert len(benched) == 4


def test_the_utilisation_sampler_is_nvidia_smis_loop_and_its_lines_are_read_strictly(tmp_path):
    assert utilisation_command(250, 1) == ["nvidia-smi", "--id=1", "--query-gpu=timestamp,utilization.gpu,memory.used",
                                           "--format=csv,noheader,nounits", "--loop-ms=250"]
    samples = parse_utilisation(SAMPLES, "s.csv")
    assert list(samples.columns) == ["time_s", "utilisation_percent", "memory_mib"] and len(samples) == 6
    assert samples["time_s"].iloc[0] == dt.datetime(2026, 12, 24, 10, 0, 0).timestamp()
    assert samples["time_s"].diff().dropna().round(3).tolist() == [0.5] * 5
    assert samples["utilisation_percent"].isna().tolist() == [False, False, False, True, False, False]
    with pytest.raises(Exception, match=r"s.csv, line 2: not a line of nvidia-smi .*: '2026/12/24 10:00:00.500, 35'"):
        parse_utilisation("2026/12/24 10:00:00.000, 0, 512\n2026/12/24 10:00:00.500, 35\n", "s.csv")
    with pytest.raises(Exception, match="s.csv, line 1"):
        parse_utilisation("NVIDIA-SMI has failed because it couldn't communicate with the NVIDIA driver\n", "s.csv")


def test_the_utilisation_over_the_epoch_that_the_job_clock_bounds(tmp_path):
    samples = parse_utilisation(SAMPLES, "s.csv")
    start = samples["time_s"].iloc[0]
    clock = tmp_path / "job.clock.json"
    clock.write_text(json.dumps({"format_version": 1, "command": "train", "cpu_s": 9.0, "wall_s": 9.0,
                                 "phases": [{"phase": "set-up", "wall_s": 6.0, "cpu_s": 6.0, "units": None, "unit": None},
                                            {"phase": "epochs", "wall_s": 1.6, "cpu_s": 1.6, "units": 1, "unit": "epoch"}],
                                 "rest": {"wall_s": 0.2, "cpu_s": 0.2}}))
    os.utime(clock, (start + 2.3, start + 2.3))  # written as the process ended: the epochs from 0.5 s to 2.1 s
    window = epoch_window(clock)
    assert window == pytest.approx((start + 0.5, start + 2.1))
    # in the window: 35, 97, [N/A], 91
    assert utilisation_in(samples, window) == {"samples": 3, "median": 91.0, "mean": pytest.approx(223 / 3),
                                               "under_50": pytest.approx(1 / 3)}
    assert utilisation_in(samples, (start + 10, start + 11))["samples"] == 0


def test_the_epochs_report_gives_each_number_of_workers_its_utilisation(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the job clocks are read where Snakemake writes its logs: logs/<preset>/train/
    settings = _settings(tmp_path)
    config = read_yaml(PRESET, "preset")
    samples = parse_utilisation(SAMPLES, "s.csv")
    machine = FakeMachine()

    def with_clock(argv, log):
        status = machine(argv, log)
        if "snakemake" in argv[2] and any("epoch-cuda" in word for word in argv):
            workers = next(w for w in EPOCH_WORKERS if any(f"epoch-cuda-w{w}" in word for word in argv))
            clock = epoch_files(settings, config, workers).clock
            clock.parent.mkdir(parents=True, exist_ok=True)
            clock.write_text(json.dumps({"format_version": 1, "command": "train", "cpu_s": 3, "wall_s": 3, "phases": [
                {"phase": "epochs", "wall_s": 1.6, "cpu_s": 1.6, "units": 1, "unit": "epoch"}], "rest": {"wall_s": 0.2, "cpu_s": 0}}))
            when = samples["time_s"].iloc[0] + 2.3
            os.utime(clock, (when, when))
        return status

    outcomes, path = run_check(settings, FAKE_GPU, with_clock, fake_sampling)
    assert outcomes[2].status == RAN
    report = path.read_text()
    for workers in EPOCH_WORKERS:
        assert f"| {workers} | 61.0 | 1.6 | 91 | 74 | 33% | 3 | 0.02 |" in report
    sampled = [line for line in (tmp_path / "out" / "logs" / "epoch.log").read_text().splitlines() if "meanwhile" in line]
    assert len(sampled) == 2 and all("epoch-w" in line and "gpu-utilisation.csv" in line for line in sampled)


def test_a_missing_sampler_fails_the_epoch_part_saying_so(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # no nvidia-smi to be found
    outcomes, _ = run_check(_settings(tmp_path), FAKE_GPU, FakeMachine())
    assert outcomes[2].status == FAILED and "nvidia-smi not found" in outcomes[2].detail
