"""Tests for the grasp networks (grasprepro.models) and `grasprepro params`."""

from __future__ import annotations

from dataclasses import replace

import pytest
import torch
from torch import nn
from torch.utils.flop_counter import FlopCounterMode

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.models import build_model, count_parameters
from grasprepro.models.blocks import crop_padding, pad_to_multiple
from grasprepro.models.configs import GRATTNET_VARIANTS, GGCNNConfig, GRAttNetConfig, GRConvNetConfig
from grasprepro.models.grattnet import capture_attention
from grasprepro.models.spec import ARCHITECTURES, ModelSpec

GRATTNET_COUNTS = [
    ("paper", (3, 5), 2_471_300),
    ("paper", (3, 7), 2_864_516),
    ("paper", (5, 7), 3_126_660),
    ("paper", (3, 5, 7), 3_278_724),
    ("released", (3, 5), 1_879_940),
    ("released", (3, 7), 2_273_156),
    ("released", (5, 7), 2_535_300),
    ("released", (3, 5, 7), 2_687_364),
]


def build(name: str, **options) -> nn.Module:
    """The untrained network of a spec (options: kernels, variant, gate, width_mult)."""
    return ModelSpec(name, **options).build()


def attention_formula(kernels: tuple[int, ...]) -> int:
    """The reference notes' attention parameter count at width 32."""
    return 16384 * sum(k * k for k in kernels) + 4608 * len(kernels) + 4128


def test_grcnn_has_published_parameter_count() -> None:
    assert count_parameters(build("grcnn")) == 1_900_900


def test_ggcnn_has_published_parameter_count() -> None:
    assert count_parameters(build("ggcnn")) == 62_420


def test_ggcnn2_parameter_count_from_its_layer_list() -> None:
    # dougsm/ggcnn models/ggcnn2.py, filters (16, 16, 32, 16), one depth channel; weights + biases per conv:
    #   11x11  1->16: 1*16*121 + 16 =  1,952     5x5 16->16 (three of them): 3 * (16*16*25 + 16) = 19,248
    #   5x5 dil 2 16->32: 16*32*25 + 32 = 12,832  5x5 dil 4 32->32: 32*32*25 + 32 = 25,632
    #   3x3 32->16: 32*16*9 + 16 = 4,624          3x3 16->16: 16*16*9 + 16 = 2,320
    #   four 1x1 heads 16->1: 4 * (16 + 1) = 68
    # total 66,676.
    expected = 1_952 + 19_248 + 12_832 + 25_632 + 4_624 + 2_320 + 68
    assert expected == 66_676
    assert count_parameters(build("ggcnn2")) == expected


def test_ggcnn2_layers() -> None:
    model = build("ggcnn2")
    convs = [*model.stage1, *model.stage2, *model.dilated, *model.upsampled]
    assert [c.kernel_size[0] for c in convs] == [11, 5, 5, 5, 5, 5, 3, 3]
    assert [c.dilation[0] for c in convs] == [1, 1, 1, 1, 2, 4, 1, 1]
    assert [c.out_channels for c in convs] == [16, 16, 16, 16, 32, 32, 16, 16]
    assert all(c.stride == (1, 1) for c in convs)
    assert all(h.kernel_size == (1, 1) for h in (model.quality, model.cos, model.sin, model.width))


@pytest.mark.parametrize("gate", ["softmax", "sigmoid"])
@pytest.mark.parametrize(("variant", "kernels", "expected"), GRATTNET_COUNTS)
def test_grattnet_parameter_counts(variant: str, kernels: tuple[int, ...], expected: int, gate: str) -> None:
    model = build("grattnet", kernels=kernels, variant=variant, gate=gate)
    assert count_parameters(model) == expected
    assert count_parameters(model.attention) == attention_formula(kernels)


def test_paper_variant_is_grcnn_plus_attention() -> None:
    for kernels in [(3, 7), (5, 7)]:
        total = count_parameters(build("grattnet", kernels=kernels))
        assert total == 1_900_900 + attention_formula(kernels)


def test_count_parameters_skips_frozen_parameters() -> None:
    model = build("ggcnn")
    for p in model.quality.parameters():
        p.requires_grad_(False)
    assert count_parameters(model) == 62_420 - (32 * 4 + 1)


@pytest.mark.parametrize("name", ARCHITECTURES)
@pytest.mark.parametrize("size", [(96, 96), (128, 128), (224, 224), (300, 300), (96, 128), (98, 101)])
@pytest.mark.parametrize("batch", [1, 3])
def test_output_shapes_match_input(name: str, size: tuple[int, int], batch: int) -> None:
    model = build(name, width_mult=0.25).eval()
    channels = model.config.in_channels
    with torch.no_grad():
        maps = model(torch.randn(batch, channels, *size))
    assert isinstance(maps, tuple) and len(maps) == 4
    for m in maps:
        assert m.shape == (batch, 1, *size)


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_full_width_models_run_and_outputs_are_raw(name: str) -> None:
    torch.manual_seed(0)
    model = build(name).eval()
    channels = model.config.in_channels
    heads = getattr(model, "heads", model)  # GG-CNN and GG-CNN2 hold their heads themselves
    x = torch.randn(2, channels, 96, 96)
    for bias, inside in [(-50.0, lambda m: m < -1), (50.0, lambda m: m > 1)]:
        # A head bias far from 0 shows through unchanged: no sigmoid, tanh or ReLU on the heads.
        with torch.no_grad():
            for head in (heads.quality, heads.cos, heads.sin, heads.width):
                head.bias.fill_(bias)
            maps = model(x)
        assert all(m.shape == (2, 1, 96, 96) for m in maps)
        assert all(inside(m).float().mean() > 0.99 for m in maps)


def test_default_input_channels() -> None:
    assert build("grcnn").config.in_channels == 4
    assert build("grattnet").config.in_channels == 4
    assert build("ggcnn").config.in_channels == 1
    assert build("ggcnn2").config.in_channels == 1
    rgbd_ggcnn = build_model(replace(ModelSpec("ggcnn").config(), in_channels=4))
    assert rgbd_ggcnn.convs[0].in_channels == 4
    assert count_parameters(rgbd_ggcnn) == 62_420 + 3 * 32 * 81
    depth_grcnn = build_model(replace(ModelSpec("grcnn").config(), in_channels=1))
    assert count_parameters(depth_grcnn) == 1_900_900 - 3 * 32 * 81


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_width_mult_reduces_count_and_runs(name: str) -> None:
    counts = [count_parameters(build(name, width_mult=w)) for w in (0.25, 0.5, 1.0)]
    assert counts[0] < counts[1] < counts[2]
    model = build(name, width_mult=0.25).eval()
    with torch.no_grad():
        maps = model(torch.randn(1, model.config.in_channels, 48, 48))
    assert maps[3].shape == (1, 1, 48, 48)


def test_width_mult_rounding() -> None:
    grcnn = build("grcnn", width_mult=0.25)
    assert grcnn.config.width == 8
    assert grcnn.encoder[2][0].out_channels == 32
    tiny = build("grcnn", width_mult=0.001)  # rounds to 0, kept at 1 channel
    assert tiny.config.width == 1
    att = build("grattnet", width_mult=0.25)
    assert att.attention.squeeze.out_features == 8  # max(round(32 * 0.25), 32 // 16)
    assert build("grattnet").attention.squeeze.out_features == 32
    gg = build("ggcnn", width_mult=0.5)
    assert [c.out_channels for c in gg.convs] == [16, 8, 4]
    assert build("ggcnn2", width_mult=0.5).config.filters == (8, 8, 16, 8)


def test_variants_residual_blocks_and_dropout() -> None:
    paper = build("grattnet", variant="paper")
    released = build("grattnet", variant="released")
    assert len(paper.residuals) == 5 and len(released.residuals) == 3
    paper_drops = [m.p for m in paper.modules() if isinstance(m, nn.Dropout)]
    assert paper_drops == [0.1] * 4
    assert not any(isinstance(m, nn.Dropout) for m in released.modules())
    assert [m.p for m in build("grcnn").modules() if isinstance(m, nn.Dropout)] == [0.1] * 4


def test_gate_changes_outputs_not_counts() -> None:
    torch.manual_seed(1)
    softmax = build("grattnet", gate="softmax", width_mult=0.25).eval()
    sigmoid = build("grattnet", gate="sigmoid", width_mult=0.25).eval()
    assert count_parameters(softmax) == count_parameters(sigmoid)
    sigmoid.load_state_dict(softmax.state_dict())
    x = torch.randn(2, 4, 64, 64)
    with torch.no_grad():
        out_softmax = softmax(x)
        out_sigmoid = sigmoid(x)
    assert not torch.allclose(out_softmax[0], out_sigmoid[0])
    w_softmax = softmax.attention.last_weights
    w_sigmoid = sigmoid.attention.last_weights
    assert w_softmax.shape == w_sigmoid.shape == (2, 2, 32)
    assert torch.allclose(w_softmax.sum(dim=1), torch.ones(2, 32))
    assert ((w_sigmoid > 0) & (w_sigmoid < 1)).all()
    assert not torch.allclose(w_sigmoid.sum(dim=1), torch.ones(2, 32))


def test_capture_attention_returns_map_and_weights() -> None:
    model = build("grattnet", kernels=(3, 5, 7), width_mult=0.25).eval()
    output, weights = capture_attention(model, torch.randn(2, 4, 64, 48))
    assert output.shape == (2, 32, 16, 12)
    assert weights.shape == (2, 3, 32)
    assert not output.requires_grad
    assert not model.attention._forward_hooks  # the hook is removed again


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"name": "resnet"}, ["resnet", "grcnn", "grattnet", "ggcnn"]),
        ({"name": "grattnet", "kernels": (3, 6)}, ["6", "odd"]),
        ({"name": "grattnet", "kernels": (0, 3)}, ["0", "positive"]),
        ({"name": "grattnet", "kernels": (-3, 3)}, ["-3", "positive"]),
        ({"name": "grattnet", "kernels": (7,)}, ["at least 2", "(7,)"]),
        ({"name": "grattnet", "variant": "v2"}, ["v2", "paper", "released"]),
        ({"name": "grattnet", "gate": "tanh"}, ["tanh", "softmax", "sigmoid"]),
        ({"name": "grcnn", "kernels": (3, 7)}, ["kernels", "grattnet only", "grcnn"]),
        ({"name": "ggcnn", "gate": "softmax"}, ["gate", "grattnet only"]),
        ({"name": "grcnn", "width_mult": 0.0}, ["width_mult", "0.0"]),
        ({"name": "grcnn", "width_mult": float("nan")}, ["width_mult"]),
    ],
)
def test_bad_options_raise_clear_errors(kwargs: dict, words: list[str]) -> None:
    name = kwargs.pop("name")
    with pytest.raises(GraspReproError) as info:
        ModelSpec(name, **kwargs)
    for word in words:
        assert word in str(info.value)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: GGCNNConfig(in_channels=0), ["in_channels", "0"]),
        (lambda: GRAttNetConfig(kernels=(3, 4)), ["4", "odd"]),
        (lambda: GRAttNetConfig(gate="tanh"), ["tanh", "softmax"]),
        (lambda: GRAttNetConfig(squeeze_activation="gelu"), ["gelu", "relu", "none"]),
    ],
)
def test_configs_refuse_bad_values(make, words: list[str]) -> None:
    with pytest.raises(GraspReproError) as info:
        make()
    for word in words:
        assert word in str(info.value)


def test_build_model_takes_a_config() -> None:
    with pytest.raises(GraspReproError, match="not a model config"):
        build_model({"name": "grcnn"})  # type: ignore[arg-type]
    assert isinstance(build_model(GRConvNetConfig(width=8)), nn.Module)


def test_spec_config_is_the_variant_preset_with_its_options() -> None:
    spec = ModelSpec("grattnet", (5, 7), "released", "sigmoid", 0.5)
    assert spec.config() == replace(GRATTNET_VARIANTS["released"], kernels=(5, 7), gate="sigmoid", width=16,
                                    squeeze_min=16)
    assert ModelSpec("grattnet").config() == GRAttNetConfig() == GRATTNET_VARIANTS["paper"]
    assert ModelSpec("grcnn", width_mult=0.25).config() == GRConvNetConfig(width=8)
    assert ModelSpec("ggcnn", width_mult=0.5).config() == GGCNNConfig(filters=(16, 8, 4))
    assert {name: ModelSpec(name).config().in_channels for name in ARCHITECTURES} == {
        "grcnn": 4, "grattnet": 4, "ggcnn": 1, "ggcnn2": 1}


def test_model_spec_labels() -> None:
    from grasprepro.models.spec import ModelSpec

    def model_description(name, kernels=None, variant=None, gate=None):
        return ModelSpec(name, kernels, variant, gate).label

    assert model_description("grattnet", (3, 7), "paper", "softmax") == "GR-AttNet-paper 3x3+7x7 (softmax)"
    assert model_description("grattnet", (3, 5, 7), "released", "sigmoid") == (
        "GR-AttNet-released 3x3+5x5+7x7 (sigmoid)"
    )
    assert model_description("grattnet") == "GR-AttNet-paper 3x3+7x7 (softmax)"
    assert model_description("grcnn") == "GR-CNN"
    assert model_description("ggcnn") == "GG-CNN"
    assert model_description("ggcnn2") == "GG-CNN2"
    with pytest.raises(GraspReproError):
        model_description("grattnet", (4, 7))


def test_pad_and_crop_round_trip() -> None:
    x = torch.randn(1, 1, 300, 224)
    padded, pads = pad_to_multiple(x, 12)
    assert padded.shape[-2:] == (300, 228) and pads == (2, 2, 0, 0)
    assert torch.equal(crop_padding(padded, pads), x)


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (['{"name": "grcnn"}'], 1_900_900),
        (['{"name": "ggcnn"}'], 62_420),
        (['{"name": "ggcnn2"}'], 66_676),
        (['{"name": "grattnet"}'], 2_864_516),
        (['{"name": "grattnet", "kernels": [3, 5], "variant": "released"}'], 1_879_940),
        (['{"name": "grattnet", "kernels": [5, 7], "gate": "sigmoid"}'], 3_126_660),
        (['{"name": "grcnn", "width_mult": 0.25}'], count_parameters(build("grcnn", width_mult=0.25))),
    ],
)
def test_cli_params_prints_count_last(argv: list[str], expected: int, capsys: pytest.CaptureFixture) -> None:
    assert main(["params", "--model-spec", *argv]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 2
    assert lines[-1] == str(expected)


def test_cli_params_description_line(capsys: pytest.CaptureFixture) -> None:
    main(["params", "--model-spec", '{"name": "grattnet", "kernels": [3, 7], "variant": "released"}'])
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("GR-AttNet-released 3x3+7x7 (softmax)")


@pytest.mark.parametrize(
    ("argv", "word"),
    [
        (['{"name": "alexnet"}'], "alexnet"),
        (['{"name": "grattnet", "kernels": [3, 4]}'], "4"),
        (['{"name": "grattnet", "kernels": [7]}'], "at least 2"),
        (['{"name": "grattnet", "kernels": [3, "x"]}'], "'x'"),
        (['{"name": "grattnet", "variant": "v9"}'], "v9"),
        (['{"name": "grattnet", "gate": "relu"}'], "relu"),
        (['{"name": "grcnn", "width_mult": -1}'], "-1"),
        (['{"name": "grcnn", "width_mult": "wide"}'], "wide"),
        (['{"name": "grcnn", "kernels": [3, 7]}'], "grattnet only"),
        (['{"name": "grcnn", "depth": 3}'], "depth"),
        (['{"name": "grcnn"'], "not valid JSON"),
        (['["grcnn"]'], "JSON object"),
    ],
)
def test_cli_params_bad_input_exits_2(argv: list[str], word: str, capsys: pytest.CaptureFixture) -> None:
    assert main(["params", "--model-spec", *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "grasprepro params: error:" in captured.err and word in captured.err


def forward_gflop(model: nn.Module, channels: int, size: int) -> float:
    """GFLOP (2 per multiply-add) of one forward pass on a 1 x channels x size x size input."""
    counter = FlopCounterMode(display=False)
    with counter, torch.no_grad():
        model.eval()(torch.zeros(1, channels, size, size))
    return counter.get_total_flops() / 1e9


@pytest.mark.parametrize(("name", "kernels", "expected"), [("grcnn", None, 22.0), ("grattnet", (3, 7), 28.0)])
def test_flops_at_224_match_reference(name: str, kernels: tuple[int, ...] | None, expected: float) -> None:
    gflop = forward_gflop(build(name, kernels=kernels), 4, 224)
    assert gflop == pytest.approx(expected, rel=0.03)


def test_preset_cost_counts_trainings_and_their_flops():
    from grasprepro.plan.cost import preset_cost

    from hand_made import plan_of

    config = {"preset": "p", "models": {"g": {"name": "grcnn"}},
              "training": {"epochs": 2, "batches_per_epoch": 3, "batch_size": 4, "width_mult": 1.0, "input_size": 224},
              "experiments": [{"dataset": "d", "splits": ["s"], "models": ["g"], "folds": [0, 1], "seeds": [0]}],
              "transfer": [{"train_dataset": "d", "split": "s", "evaluate_dataset": "m", "models": ["g"], "folds": [0], "seeds": [0]}]}
    cost = preset_cost(plan_of(config), tflops=1.0)
    assert cost.trainings == 2 and cost.per_model == {"g": 2}  # the transfer reuses fold 0's training
    flop = 2 * 3 * 22.04e9 * 24  # two runs, backward = 2 x forward, 24 samples each
    assert cost.training_pflop == pytest.approx(flop / 1e15, rel=1e-3)
    assert cost.gpu_hours == pytest.approx(flop / 1e12 / 3600, rel=1e-3)


def test_a_recorded_spec_needs_every_key_and_a_written_one_takes_defaults() -> None:
    recorded = ModelSpec("grattnet", (3, 7), "paper", "softmax", 0.5).as_dict()
    assert ModelSpec.from_dict(recorded).width_mult == 0.5
    # a recorded spec without its width is an error, never read as width 1.0 (the paper's width)
    with pytest.raises(GraspReproError, match=r"accuracy.csv: not a recorded model spec"):
        ModelSpec.from_dict({k: v for k, v in recorded.items() if k != "width_mult"}, "accuracy.csv")
    assert ModelSpec.from_json('{"name": "grattnet"}') == ModelSpec("grattnet", (3, 7), "paper", "softmax", 1.0)
