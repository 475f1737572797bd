"""Tests for the timing harness (grasprepro.timing.bench) and `grasprepro time-inference`.

These check what is measured and recorded, never how fast it is: speed targets are
checked by the benchmark's own output.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import torch

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.data.formats import images
from grasprepro.data.formats.images import load_image_pair
from grasprepro.data.record import DatasetRecord
from grasprepro.data.transforms import ViewSettings
from grasprepro.evaluate.predictor import GraspPredictor
from grasprepro.grasp import GraspRectangle
from grasprepro.machine.host import CpuShare, environment
from grasprepro.models.checkpoints import CheckpointHeader, save_checkpoint
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import DatasetRef, Provenance
from grasprepro.timing.bench import (
    BenchSettings,
    TimingTargets,
    bench,
    calibrate_batchnorm,
    dataset_pairs,
    images_with_grasps,
    synthetic_scene,
    top_grasp_agreement,
    write_json,
    write_synthetic_pairs,
)
from grasprepro.timing.timers import (
    count_gflop,
    files_timer,
    forward_timer,
    profile_operators,
    run_interleaved,
    summarize,
)


def time_forward(predictor, x_batch, warmup: int = 3, repeats: int = 20) -> list[float]:
    """Milliseconds of the forward pass alone (the bench's forward row, by itself)."""
    return run_interleaved({"forward": forward_timer(predictor, x_batch)}, warmup, repeats)["forward"][0]


def time_calls(run, pairs, warmup: int = 3, repeats: int = 20, device=torch.device("cpu")):
    """Milliseconds of ``run(rgb_path, depth_path)`` per image (pairs cycled), and its results."""
    return run_interleaved({"run": files_timer(run, pairs, device)}, warmup, repeats)["run"]


CUDA = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")
REQUIRED_KEYS = ("forward_ms_median", "pipeline_ms_median", "reference_pipeline_ms_median", "gflop", "provenance")
TINY = dict(spec=ModelSpec("grattnet", width_mult=0.25), size=32, repeats=2, warmup=1, ceiling_size=128)


def tiny_predictor(size: int = 32) -> GraspPredictor:
    spec = ModelSpec("grattnet", (3, 7), "paper", "softmax", width_mult=0.25)
    torch.manual_seed(0)
    return GraspPredictor(spec.build(), spec, ViewSettings(size, size))


def cornell_record(root, source: str = "download", crop: int = 224) -> DatasetRecord:
    return DatasetRecord("c", "cornell", source, str(root), crop, None, 2, None, "none", None, None, "not known", False)


def test_summarize_percentiles() -> None:
    stats = summarize(list(range(1, 101)))
    assert stats["n"] == 100
    assert stats["median_ms"] == pytest.approx(50.5)
    assert stats["p90_ms"] == pytest.approx(90.1)
    assert stats["p99_ms"] == pytest.approx(99.01)
    assert stats["min_ms"] == 1 and stats["max_ms"] == 100 and stats["mean_ms"] == pytest.approx(50.5)
    with pytest.raises(ValueError):
        summarize([])


def test_time_forward_counts_repeats_not_warmup() -> None:
    predictor = tiny_predictor()
    calls = []
    original = predictor.forward
    predictor.forward = lambda x: calls.append(1) or original(x)
    samples = time_forward(predictor, np.zeros((1, 4, 32, 32), np.float32), warmup=2, repeats=5)
    assert len(samples) == 5 and len(calls) == 7
    assert all(s > 0 for s in samples)


def test_time_calls_cycles_through_files_and_keeps_results(tmp_path) -> None:
    pairs = [(tmp_path / f"{i}.png", tmp_path / f"{i}.tiff") for i in range(3)]
    seen = []

    def run(rgb, depth):
        seen.append(rgb.name)
        return [GraspRectangle(1.0, 2.0, 0.0, 3.0, 1.5)]

    samples, results = time_calls(run, pairs, warmup=1, repeats=4)
    assert seen == ["0.png", "0.png", "1.png", "2.png", "0.png"]
    assert len(samples) == len(results) == 4 and results[0][0].length == 3.0
    with pytest.raises(GraspReproError, match="no image files"):
        time_calls(run, [], 0, 1)


@pytest.mark.parametrize(("name", "kwargs", "gflop"), [("grcnn", {}, 22.04), ("grattnet", {"kernels": (3, 7), "variant": "paper"}, 28.00)])
def test_count_gflop_matches_published_figures(name: str, kwargs: dict, gflop: float) -> None:
    model = ModelSpec(name, **kwargs).build().to("meta").eval()
    assert count_gflop(model, torch.empty(1, 4, 224, 224, device="meta")) == pytest.approx(gflop, abs=0.01)


def test_profile_operators_lists_convolutions() -> None:
    rows = profile_operators(tiny_predictor(), np.zeros((1, 4, 32, 32), np.float32), repeats=2, top=20)
    assert rows and all(r["self_ms_per_forward"] >= 0 for r in rows)
    assert any("conv" in r["operator"] for r in rows)
    assert sum(r["percent"] for r in rows) <= 100.0 + 1e-6
    assert rows == sorted(rows, key=lambda r: -r["self_ms_per_forward"])


def test_environment_records_versions_and_threads() -> None:
    record = environment(torch.device("cpu"))
    assert record["threads"] == torch.get_num_threads() and record["cpu_name"]
    # what the provenance block records (device, its name, torch, CPU capability) is not repeated here
    assert not {"device", "device_name", "torch_version", "cpu_capability"} & set(record)


@pytest.mark.parametrize(("fmt", "shape"), [("cornell", (480, 640)), ("jacquard", (1024, 1024)), ("multi", (480, 640))])
def test_synthetic_pairs_are_real_files(tmp_path, fmt: str, shape: tuple[int, int]) -> None:
    pairs = write_synthetic_pairs(tmp_path, 2, fmt, seed=1)
    assert len(pairs) == 2
    rgb, depth = load_image_pair(*pairs[1])
    assert rgb.shape == (*shape, 3) and depth.shape == shape and depth.dtype == np.float32
    assert 0.6 < float(np.median(depth)) < 0.75
    again = write_synthetic_pairs(tmp_path / "again", 2, fmt, seed=1)
    assert pairs[1][0].read_bytes() == again[1][0].read_bytes()  # seeded


def test_synthetic_scene_grasps_lie_across_boxes() -> None:
    rgb, depth, grasps = synthetic_scene(np.random.default_rng(0), (120, 160), n_objects=2, object_scale=0.3)
    assert len(grasps) == 6
    for g in grasps:
        assert depth[int(round(g.y)), int(round(g.x))] < 0.69  # centre on a box, above the table


def test_dataset_pairs_reads_a_cornell_folder(tmp_path) -> None:
    rgb, depth, grasps = synthetic_scene(np.random.default_rng(0), (480, 640))
    for image_id in ("pcd0100", "pcd0101"):
        images.write_rgb(tmp_path / "01" / f"{image_id}r.png", rgb)
        (tmp_path / "01" / f"{image_id}cpos.txt").write_text("".join(f"{x} {y}\n" for x, y in grasps[0].corners()))
    images.write_depth_tiff(tmp_path / "01" / "pcd0100d.tiff", depth)
    record = cornell_record(tmp_path)
    with pytest.raises(GraspReproError, match="pcd0101d.tiff"):
        dataset_pairs(record, 5)
    images.write_depth_tiff(tmp_path / "01" / "pcd0101d.tiff", depth)
    pairs = dataset_pairs(record, 5)
    assert [p[0].name for p in pairs] == ["pcd0100r.png", "pcd0101r.png"]
    assert dataset_pairs(record, 1) == pairs[:1]


def test_cpu_share_reports_a_share() -> None:
    with CpuShare() as share:
        sum(i * i for i in range(200_000))
    assert share.other_percent is not None and share.other_percent >= 0.0


def test_top_grasp_agreement() -> None:
    g = GraspRectangle(50, 50, 0.0, 30, 15)
    near, far = GraspRectangle(52, 50, 0.1, 30, 15), GraspRectangle(90, 50, 0.0, 30, 15)
    assert top_grasp_agreement([[g], [g], [], []], [[near], [far], [], [g]]) == 0.5
    assert images_with_grasps([[g], [g], [], []], [[near], [far], [], [g]]) == 3


def test_calibrate_batchnorm_sets_statistics_and_keeps_momentum() -> None:
    model = ModelSpec("grcnn", width_mult=0.25).build().eval()
    x = torch.randn(4, 4, 32, 32) * 3 + 1
    calibrate_batchnorm(model, x)
    first = model.encoder[0][1]
    assert not model.training and first.momentum == 0.1
    with torch.no_grad():
        conv_out = model.encoder[0][0](x)
    torch.testing.assert_close(first.running_mean, conv_out.mean(dim=(0, 2, 3)), rtol=1e-4, atol=1e-5)


CONFIG_TARGETS = {"max_overhead_percent": 10, "min_speedup_vs_reference": 3, "min_fast_agreement": 0.95,
                  "pipeline_claim": "t3.grattnet.cornell.time"}


def test_bench_records_every_row(tmp_path) -> None:
    result = bench(BenchSettings(**TINY, fast_emulated=True,  # the bf16 rows on any CPU (a tiny network: cheap)
                                 targets=TimingTargets.from_config(CONFIG_TARGETS, "paper_tables/claims.yaml")))
    for key in REQUIRED_KEYS:
        assert key in result
    assert result["provenance"]["device"] == "cpu" and result["provenance"]["dtype"] == "float32"
    assert result["input_size"] == 32 and not {"device", "device_name", "dtype", "torch_version"} & set(result)
    assert result["images"]["source"] == "synthetic" and result["images"]["shape"] == [480, 640]
    provenance = Provenance.from_dict(result["provenance"])
    assert provenance.synthetic and not provenance.trained and provenance.weights == "untrained"
    assert provenance.datasets_of("images")[0].name == "bench-synthetic-images" and provenance.device_class == "cpu"
    for row in ("forward", "pipeline", "reference_pipeline", "fast_forward", "fast_pipeline"):
        stats = result["stats"][row]
        assert stats["n"] == 2
        assert 0 < stats["min_ms"] <= stats["p10_ms"] <= stats["median_ms"] <= stats["p90_ms"] <= stats["p99_ms"] <= stats["max_ms"]
        assert result[f"{row}_ms_median"] == stats["median_ms"]
    assert result["gflop"] > 0 and result["forward_gflops"] > 0
    assert set(result["stages_ms_median"]) == {"read", "prepare", "forward", "decode"}
    assert result["operators"] and result["fast_operators"]
    assert set(result["matmul_ceiling_gflops"]) == {"float32", "bfloat16"}
    fast = result["fast_settings"]
    assert (fast["dtype"], fast["channels_last"], fast["fuse"], fast["crop_size"], fast["input_size"]) == ("bfloat16", True, True, 32, 32)
    assert all(v["met"] is None or isinstance(v["met"], bool) for v in result["targets"].values())
    assert result["targets"]["overhead_percent_at_most"]["target"] == 10.0
    goal = result["targets"]["fast_pipeline_ms_below_claim"]  # Cornell-format images: the goal is checked
    assert isinstance(goal["met"], bool) and "skipped" not in goal and "not an audit verdict" in goal["kind"]
    assert 0.0 <= result["other_processes_cpu_percent"] <= 100.0 and result["steal_cpu_percent"] >= 0.0
    write_json(result, tmp_path / "out" / "bench.json")
    assert json.loads((tmp_path / "out" / "bench.json").read_text())["gflop"] == result["gflop"]


@pytest.mark.parametrize("native", [False, True])
def test_bench_times_the_bf16_path_only_where_bf16_is_native(monkeypatch, native: bool) -> None:
    import grasprepro.timing.bench as timing
    from grasprepro.models.precision import Bf16Support

    support = Bf16Support("cpu", "AVX512" if native else "AVX2", "amx" if native else "none", 0.5 if native else None,
                          native, "mocked: native" if native else "mocked: emulated")
    monkeypatch.setattr(timing, "bf16_support", lambda device: support)
    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, reference=False))
    assert result["bf16_support"]["native"] is native
    assert ("fast_pipeline_ms_median" in result) is native
    assert set(result["matmul_ceiling_gflops"]) == ({"float32", "bfloat16"} if native else {"float32"})
    if native:
        assert "fast_skipped" not in result and "fast path bfloat16" in result["provenance"]["precision"]
    else:
        assert "mocked: emulated" in result["fast_skipped"] and "fast_forward" not in result["stats"]
        assert "fast path skipped" in result["provenance"]["precision"]
    assert result["provenance"]["cpu_capability"] == str(torch.backends.cpu.get_cpu_capability())


def consistent_result(**changes) -> dict:
    """A bench result's figures that agree with each other (hand-made), with `changes` applied."""
    result = {"forward_ms_median": 30.0, "pipeline_ms_median": 40.0, "fast_forward_ms_median": 10.0,
              "fast_pipeline_ms_median": 15.0,
              "stages_ms_median": {"read": 4.0, "prepare": 3.0, "forward": 30.0, "decode": 3.0}}
    return {**result, **changes}


def test_timing_problems_pass_a_consistent_result() -> None:
    from grasprepro.timing.bench import timing_problems

    assert timing_problems(consistent_result()) == []
    assert timing_problems(consistent_result(fast_forward_ms_median=None)) == []  # a skipped row is no contradiction
    assert timing_problems(consistent_result(forward_ms_median=43.0)) == []  # within the 10% noise allowance


@pytest.mark.parametrize("changes, words", [
    ({"forward_ms_median": 118.3, "pipeline_ms_median": 39.9}, "forward median 118.3 ms exceeds the pipeline median 39.9"),
    ({"fast_forward_ms_median": 17.0}, "fast_forward median 17.0 ms exceeds the fast_pipeline"),
    ({"stages_ms_median": {"read": 1.0, "prepare": 1.0, "forward": 45.0, "decode": 1.0}}, "stage forward median 45.0 ms"),
    ({"stages_ms_median": {"read": 1.0, "prepare": 1.0, "forward": 20.0, "decode": 1.0}}, "the stages add up to 23.0 ms"),
    ({"stages_ms_median": {"read": 20.0, "prepare": 10.0, "forward": 30.0, "decode": 5.0}}, "the stages add up to 65.0 ms"),
])
def test_timing_problems_name_each_contradiction(changes: dict, words: str) -> None:
    from grasprepro.timing.bench import timing_problems

    problems = timing_problems(consistent_result(**changes))
    assert len(problems) == 1 and words in problems[0]


def test_an_invalid_timing_is_flagged_in_the_summary_and_in_the_tables_row(tmp_path) -> None:
    from grasprepro.report.results import load_timing
    from grasprepro.timing.bench import timing_problems
    from grasprepro.timing.inference import summary_lines

    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, fast=False))
    assert result["valid"] is (result["invalid_reasons"] == [])
    result["forward_ms_median"] = result["pipeline_ms_median"] * 3
    result["invalid_reasons"] = timing_problems(result)
    result["valid"] = False
    assert summary_lines(result)[0].startswith("INVALID timing") and "load average" in summary_lines(result)[0]
    write_json(result, tmp_path / "t.json")
    row = load_timing([tmp_path / "t.json"]).iloc[0]
    assert not row["valid"] and "exceeds the pipeline median" in row["invalid_reasons"]


def test_bench_without_targets_checks_none() -> None:
    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, fast=False, reference=False))
    assert result["targets"] == {}  # no goals given: none checked, none invented


def test_bench_on_a_jacquard_style_set_crops_the_whole_image() -> None:
    targets = TimingTargets.from_config(CONFIG_TARGETS, "paper_tables/claims.yaml")
    assert targets.pipeline_claim_ms == 148.0  # from claims.yaml, not a constant in the code
    result = bench(BenchSettings(**{**TINY, "spec": ModelSpec("grcnn", width_mult=0.25), "format": "jacquard", "repeats": 1,
                                    "warmup": 0}, profile=False, fast=False, targets=targets))
    assert result["crop_size"] == 1024 and result["images"]["shape"] == [1024, 1024]
    assert "fast_pipeline_ms_median" not in result
    goal = result["targets"]["fast_pipeline_ms_below_claim"]
    assert goal["target"] == 148.0 and goal["claim"] == "t3.grattnet.cornell.time" and goal["met"] is None
    assert goal["skipped"] == "images of a jacquard-format dataset; the claim is about cornell images"


def test_bench_times_a_checkpoint_on_its_dataset_at_the_datasets_crop(tmp_path) -> None:
    spec = ModelSpec("ggcnn", width_mult=0.5)
    torch.manual_seed(0)
    train_ref = DatasetRef("train", "c", "cornell", "download", 2, "image", "image", "ab" * 32)
    trained = CheckpointHeader(spec, ViewSettings(48, 40), PostSettings(min_distance=3), "scale150", Provenance((train_ref,)))
    save_checkpoint(tmp_path / "gg.pt", trained, spec.build())
    rgb, depth, grasps = synthetic_scene(np.random.default_rng(0), (480, 640))
    for image_id in ("pcd0100", "pcd0101"):
        images.write_rgb(tmp_path / "data" / "01" / f"{image_id}r.png", rgb)
        images.write_depth_tiff(tmp_path / "data" / "01" / f"{image_id}d.tiff", depth)
        (tmp_path / "data" / "01" / f"{image_id}cpos.txt").write_text("".join(f"{x} {y}\n" for x, y in grasps[0].corners()))
    record_path = tmp_path / "c.json"
    record_path.write_text(json.dumps({**cornell_record(tmp_path / "data", crop=64).__dict__, "path": "", "sha256": ""}))
    result = bench(BenchSettings(checkpoint=str(tmp_path / "gg.pt"), dataset=str(record_path), repeats=1, warmup=0,
                                 ceiling_size=64, profile=False))
    assert result["model"] == "ggcnn" and result["input_shape"] == [1, 1, 40, 40]
    assert result["crop_size"] == 64  # the dataset's crop, at the network's input size
    assert result["dataset"] == "c" and result["images"]["dataset"] == "c"
    provenance = Provenance.from_dict(result["provenance"])
    assert provenance.trained and provenance.weights.startswith("sha256:") and not provenance.synthetic
    assert [d.role for d in provenance.datasets] == ["train", "images"]
    assert provenance.datasets_of("images")[0].source == "download"


def test_cli_bench_writes_json(tmp_path, capsys) -> None:
    out = tmp_path / "grattnet.json"
    code = main(["time-inference", "--model-spec", '{"name": "grattnet", "kernels": [3, 7], "variant": "paper", "width_mult": 0.25}',
                 "--size", "32", "--repeats", "1", "--warmup", "0", "--no-profile", "--no-fast", "--ceiling-size", "64", "--out", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    assert all(key in data for key in REQUIRED_KEYS) and data["spec"]["kernels"] == [3, 7]
    assert "re-implemented public evaluation loop" in capsys.readouterr().out


GRCNN, GRATTNET = '{"name": "grcnn"}', '{"name": "grattnet"}'


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--model-spec", '{"name": "grcnn", "kernels": [3, 7]}'], ["kernels", "grattnet only"]),
        (["--model-spec", GRATTNET, "--repeats", "0"], ["--repeats", ">= 1"]),
        (["--model-spec", GRATTNET, "--size", "abc"], ["--size", "integer"]),
        (["--model-spec", GRCNN, "--record", "/nonexistent/record.json"], ["/nonexistent/record.json", "missing"]),
        (["--checkpoint", "/x.pt", "--model-spec", GRCNN], ["--checkpoint fixes the architecture"]),
        (["--checkpoint", "/nonexistent/model.pt"], ["/nonexistent/model.pt"]),
        ([], ["--checkpoint", "--model-spec"]),
    ],
)
def test_cli_bench_errors_are_one_clear_line(tmp_path, capsys, argv: list[str], words: list[str]) -> None:
    assert main(["time-inference", *argv, "--out", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err
    for word in words:
        assert word in err
    assert not (tmp_path / "x.json").exists()


@pytest.mark.skipif(torch.cuda.is_available(), reason="a GPU is present")
def test_cli_bench_cuda_without_gpu_is_a_clear_error(tmp_path, capsys) -> None:
    assert main(["time-inference", "--model-spec", GRCNN, "--device", "cuda", "--out", str(tmp_path / "x.json")]) == 2
    assert "cuda" in capsys.readouterr().err


@CUDA
def test_bench_on_cuda_uses_events(tmp_path) -> None:
    result = bench(BenchSettings(**{**TINY, "device": "cuda"}))
    assert result["provenance"]["device"] == "cuda" and result["cuda_version"]
    assert result["forward_ms_median"] > 0 and result["fast_pipeline_ms_median"] > 0


def test_the_timing_json_names_each_provenance_field_once() -> None:
    """Device, its name, torch, dtype, weights and training data are the provenance block's; no key repeats them."""
    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, fast=False, reference=False))
    repeated = {"device", "device_name", "torch_version", "dtype", "weights", "trained_on", "cpu_capability"}
    assert not repeated & set(result) and repeated - {"trained_on"} <= set(result["provenance"])


# ---------------------------------------------------------------------------- the ceiling a figure is set beside


def peak(gflops: float) -> "PeakEstimate":
    from grasprepro.machine.host import PeakEstimate

    return PeakEstimate(gflops, 2, 2.5, "test", 64, "AVX-512: test")


def test_a_ceiling_is_the_highest_of_what_it_measures_and_the_peak_estimate() -> None:
    from grasprepro.timing.timers import Ceiling

    assert Ceiling("float32", False, 79.0, 130.0, None).gflops == 130.0  # the convolution beats the matrix product
    assert Ceiling("float32", False, 79.0, 130.0, None).bound_by == "conv"
    with_peak = Ceiling("float32", True, 79.0, 130.0, peak(320.0))
    assert with_peak.gflops == 320.0 and with_peak.bound_by == "peak estimate"
    described = with_peak.as_dict()["describe"]
    assert "float32, channels-last ceiling 320 GFLOP/s" in described and "estimate: 2 core(s) x 2.50 GHz" in described
    assert Ceiling("bfloat16", True, 305.0, 250.0, peak(200.0)).bound_by == "matmul"  # a low estimate never lowers it


def test_the_peak_estimate_follows_the_instruction_sets_the_cpu_reports() -> None:
    from grasprepro.machine.host import cpu_peak

    clock = (2.5, "test clock")
    avx512 = cpu_peak("float32", 2, {"avx512f": True, "avx2": True}, clock)
    assert avx512.gflops == pytest.approx(2 * 2.5 * 64) and "AVX-512" in avx512.describe()
    assert cpu_peak("float32", 1, {"avx512f": False, "avx2": True}, clock).gflops == pytest.approx(2.5 * 32)
    assert cpu_peak("bfloat16", 1, {"avx512f": True, "avx512_bf16": True}, clock).gflops == pytest.approx(2.5 * 128)
    assert cpu_peak("bfloat16", 1, {"amx_bf16": True, "avx512_bf16": True}, clock).gflops == pytest.approx(2.5 * 1024)
    emulated = cpu_peak("bfloat16", 1, {"avx2": True}, clock)
    assert emulated.gflops == pytest.approx(2.5 * 32) and "emulated" in emulated.instruction_set
    assert cpu_peak("float32", 1, {}, clock) is None  # an instruction set it does not know: no estimate
    assert cpu_peak("float32", 10_000, {"avx2": True}, clock).cores <= (os.cpu_count() or 1)  # no more cores than it has


def test_a_measured_ceiling_measures_the_dtype_and_format_it_names() -> None:
    from grasprepro.timing.timers import measure_ceiling

    ceiling = measure_ceiling(torch.device("cpu"), "float32", True, size=64, repeats=1)
    assert ceiling.dtype == "float32" and ceiling.channels_last
    assert ceiling.matmul_gflops > 0 and ceiling.conv_gflops > 0
    assert ceiling.gflops >= max(ceiling.matmul_gflops, ceiling.conv_gflops)


def test_a_forward_pass_above_its_ceiling_makes_the_timing_invalid(monkeypatch) -> None:
    import grasprepro.timing.bench as timing
    from grasprepro.timing.timers import Ceiling

    monkeypatch.setattr(timing, "measure_ceiling", lambda device, dtype, channels_last, size: Ceiling(
        dtype, channels_last, 1e-6, 2e-6, None))
    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, fast=False, reference=False))
    assert not result["valid"] and result["forward_fraction_of_ceiling"] > 1
    reason = next(r for r in result["invalid_reasons"] if "ceiling" in r)
    assert reason.startswith("forward ") and "exceeds its ceiling of 0 GFLOP/s" in reason
    assert "float32, contiguous ceiling" in reason
    monkeypatch.setattr(timing, "measure_ceiling", lambda device, dtype, channels_last, size: Ceiling(
        dtype, channels_last, 1e9, 1e9, None))
    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, fast=False, reference=False))
    assert not any("ceiling" in r for r in result["invalid_reasons"]) and result["forward_fraction_of_ceiling"] < 1
    assert result["ceilings"]["forward"]["dtype"] == "float32" and result["forward_ceiling_gflops"] == 1e9


def test_the_bench_takes_the_runs_decision_for_its_fast_path_and_records_it(tmp_path) -> None:
    from grasprepro.train.precision_decision import PrecisionDecision, write_decision

    machine = {"device": "cpu", "device_name": "AMD EPYC", "cpu": "AMD EPYC", "lscpu_model": "AMD EPYC",
               "capability": "AVX512", "bf16_flags": "avx512_bf16", "torch": torch.__version__}
    decision = PrecisionDecision("auto", False, "mocked: bf16 0.95x", "rule", False, "mocked: not faster", machine, None)
    write_decision(decision, tmp_path / "precision.json")
    result = bench(BenchSettings(**{**TINY, "repeats": 1, "warmup": 0}, profile=False, reference=False,
                                 decision=str(tmp_path / "precision.json")))
    assert "fast_forward" not in result["stats"] and "mocked: not faster" in result["fast_skipped"]
    assert "the run's decision: auto: float32" in result["provenance"]["precision"]


def test_a_timing_carries_the_precision_its_checkpoint_trained_in(tmp_path) -> None:
    spec = ModelSpec("ggcnn", width_mult=0.25)
    trained = CheckpointHeader(spec, ViewSettings(32, 32), PostSettings(min_distance=3), "scale150",
                               Provenance(dtype="bfloat16", precision="auto: bfloat16 (mocked)", train_dtype="bfloat16",
                                          train_precision="auto: bfloat16 (mocked)"))
    save_checkpoint(tmp_path / "gg.pt", trained, spec.build())
    result = bench(BenchSettings(checkpoint=str(tmp_path / "gg.pt"), repeats=1, warmup=0, ceiling_size=64, profile=False,
                                 fast=False, reference=False))
    provenance = Provenance.from_dict(result["provenance"])
    assert provenance.dtype == "float32" and provenance.train_dtype == "bfloat16"
    assert provenance.train_precision == "auto: bfloat16 (mocked)"


def test_time_training_sets_each_row_beside_its_own_ceiling_and_flags_one_above_it(tmp_path, monkeypatch, capsys) -> None:
    import grasprepro.timing.timers as timers
    from grasprepro.timing.timers import Ceiling

    rgb, depth, grasps = synthetic_scene(np.random.default_rng(0), (480, 640))
    for image_id in ("pcd0100", "pcd0101"):
        images.write_rgb(tmp_path / "data" / "01" / f"{image_id}r.png", rgb)
        images.write_depth_tiff(tmp_path / "data" / "01" / f"{image_id}d.tiff", depth)
        (tmp_path / "data" / "01" / f"{image_id}cpos.txt").write_text("".join(f"{x} {y}\n" for x, y in grasps[0].corners()))
        (tmp_path / "data" / "01" / f"{image_id}cneg.txt").write_text("")
    record_path = tmp_path / "c.json"
    record_path.write_text(json.dumps({**cornell_record(tmp_path / "data", crop=64).__dict__, "path": "", "sha256": ""}))
    measured = []

    def tiny_ceiling(device, dtype, channels_last, size=2048, repeats=5):
        measured.append((dtype, channels_last))
        return Ceiling(dtype, channels_last, 1e-6, 1e-6, None)
    monkeypatch.setattr(timers, "measure_ceiling", tiny_ceiling)
    out = tmp_path / "train.json"
    assert main(["time-training", "--record", str(record_path), "--model-spec", '{"name": "ggcnn", "width_mult": 0.25}',
                 "--input-size", "32", "--batch-size", "2", "--steps", "2", "--warmup", "1", "--images", "2",
                 "--threads", "1", "--include-emulated", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert sorted(measured) == sorted({("float32", False), ("float32", True), ("bfloat16", False), ("bfloat16", True)})
    for row in data["rows"]:
        assert row["ceiling"]["dtype"] == ("bfloat16" if row["bf16"] else "float32")
        assert row["ceiling"]["channels_last"] is row["channels_last"] and row["step_fraction_of_ceiling"] > 1
    assert data["valid"] is False and len(data["invalid_reasons"]) == 4
    assert "INVALID" in capsys.readouterr().out
