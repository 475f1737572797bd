"""Importing released weights: safe reading, one-to-one names and shapes, provenance, and bad files.

Every weight file here is written by the test: state dicts and whole-module pickles under the public
repositories' layer names, in torch's zip and legacy formats, and pickles that would run code.
"""

from __future__ import annotations

import os
import re
import sys
import types

import pytest
import torch
from torch import nn

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.models.checkpoints import load_model
from grasprepro.models.released import import_release, load_release, read_tensors
from grasprepro.models.spec import ModelSpec


def _conv(c_in: int, c_out: int, k: int) -> dict:
    return {"weight": (c_out, c_in, k, k), "bias": (c_out,)}


def _deconv(c_in: int, c_out: int, k: int) -> dict:  # nn.ConvTranspose2d stores (in, out, k, k)
    return {"weight": (c_in, c_out, k, k), "bias": (c_out,)}


def _bn(c: int) -> dict:
    return {"weight": (c,), "bias": (c,), "running_mean": (c,), "running_var": (c,), "num_batches_tracked": ()}


def public_layers(kind: str, width_mult: float) -> dict[str, dict]:
    """The public networks' layers as their code defines them (written out here, not read from the harness):
    GR-ConvNet3 (skumra/robotic-grasping, inference/models/grconvnet3.py: channel_size 32 at full width) and GG-CNN
    (dougsm/ggcnn, models/ggcnn.py: filter sizes 32, 16, 8, 8, 16, 32; kernels 9, 5, 3, 3, 5, 9), at `width_mult`."""
    if kind == "grconvnet":
        c = int(32 * width_mult)
        layers = {"conv1": _conv(4, c, 9), "bn1": _bn(c), "conv2": _conv(c, 2 * c, 4), "bn2": _bn(2 * c),
                  "conv3": _conv(2 * c, 4 * c, 4), "bn3": _bn(4 * c)}
        for i in range(1, 6):  # ResidualBlock: conv1, bn1, conv2, bn2 at 4c, kernel 3
            layers |= {f"res{i}.conv1": _conv(4 * c, 4 * c, 3), f"res{i}.bn1": _bn(4 * c),
                       f"res{i}.conv2": _conv(4 * c, 4 * c, 3), f"res{i}.bn2": _bn(4 * c)}
        layers |= {"conv4": _deconv(4 * c, 2 * c, 4), "bn4": _bn(2 * c), "conv5": _deconv(2 * c, c, 4), "bn5": _bn(c),
                   "conv6": _deconv(c, c, 9)}
    else:
        f = [int(v * width_mult) for v in (32, 16, 8, 8, 16, 32)]
        layers = {"conv1": _conv(1, f[0], 9), "conv2": _conv(f[0], f[1], 5), "conv3": _conv(f[1], f[2], 3),
                  "convt1": _deconv(f[2], f[3], 3), "convt2": _deconv(f[3], f[4], 5), "convt3": _deconv(f[4], f[5], 9)}
    last = layers["conv6" if kind == "grconvnet" else "convt3"]["bias"][0]
    return layers | {f"{head}_output": _conv(last, 1, 2) for head in ("pos", "cos", "sin", "width")}


def public_state(kind: str, width_mult: float, seed: int = 0) -> dict:
    """Random tensors under the public repository's names and shapes (:func:`public_layers`)."""
    generator = torch.Generator().manual_seed(seed)
    state = {}
    for layer, tensors in public_layers(kind, width_mult).items():
        for name, shape in tensors.items():
            state[f"{layer}.{name}"] = (torch.tensor(0, dtype=torch.long) if name == "num_batches_tracked"
                                        else torch.randn(shape, generator=generator))
    return state


def test_the_public_layouts_written_out_here_count_as_the_releases_do():
    # docs/released-weights/import-*.json: GR-ConvNet3 ch16 115 tensors and 479,156 parameters; GG-CNN 20 and 62,420
    for kind, width, tensors, parameters in (("grconvnet", 0.5, 115, 479_156), ("ggcnn", 1.0, 20, 62_420)):
        state = public_state(kind, width)
        assert len(state) == tensors
        counted = sum(v.numel() for k, v in state.items() if not k.endswith(("running_mean", "running_var",
                                                                                 "num_batches_tracked")))
        assert counted == parameters, kind


def save(obj, path, legacy: bool) -> str:
    torch.save(obj, path, _use_new_zipfile_serialization=not legacy)
    return str(path)


@pytest.mark.parametrize("legacy", [False, True])
def test_grconvnet_state_dict_imports_with_width_from_shapes(tmp_path, legacy):
    state = public_state("grconvnet", 0.25)
    path = save(state, tmp_path / "w.pt", legacy)
    model, spec = load_release("grconvnet", path)
    assert spec == ModelSpec("grcnn", width_mult=0.25)
    assert torch.equal(model.state_dict()["encoder.0.0.weight"], state["conv1.weight"])
    assert torch.equal(model.state_dict()["heads.quality.bias"], state["pos_output.bias"])
    assert torch.equal(model.state_dict()["residuals.4.bn2.running_var"], state["res5.bn2.running_var"])


def fake_public_module(monkeypatch, module_name: str, class_name: str, layers: dict) -> nn.Module:
    """An instance of a class importable as `module_name.class_name` holding `layers` as attributes."""
    module = types.ModuleType(module_name)
    cls = type(class_name, (nn.Module,), {"__module__": module_name, "forward": lambda self, x: x})
    setattr(module, class_name, cls)
    parts = module_name.split(".")
    for i in range(1, len(parts)):
        monkeypatch.setitem(sys.modules, ".".join(parts[:i]), types.ModuleType(".".join(parts[:i])))
    monkeypatch.setitem(sys.modules, module_name, module)
    net = cls()
    for name, layer in layers.items():
        setattr(net, name, layer)
    return net


def ggcnn_layers(state: dict) -> dict:
    """nn layers under GG-CNN's public names holding `state`."""
    layers = {}
    for name in ("conv1", "conv2", "conv3", "convt1", "convt2", "convt3", "pos_output", "cos_output", "sin_output",
                 "width_output"):
        w = state[f"{name}.weight"]
        if name.startswith("convt"):
            layer = nn.ConvTranspose2d(w.shape[0], w.shape[1], w.shape[2])
        else:
            layer = nn.Conv2d(w.shape[1], w.shape[0], w.shape[2])
        layer.weight.data.copy_(w)
        layer.bias.data.copy_(state[f"{name}.bias"])
        layers[name] = layer
    return layers


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("legacy", [False, True])
def test_whole_module_pickle_is_read_without_its_class(tmp_path, monkeypatch, legacy):
    state = public_state("ggcnn", 0.5)
    net = fake_public_module(monkeypatch, "models.ggcnn", "GGCNN", ggcnn_layers(state))
    path = save(net, tmp_path / "module.pt", legacy)
    monkeypatch.delitem(sys.modules, "models.ggcnn")  # the reader must not need the public class
    tensors = read_tensors(path)
    assert set(tensors) == set(state)
    model, spec = load_release("ggcnn", path)
    assert spec.width_mult == 0.5
    assert torch.equal(model.state_dict()["deconvs.2.weight"], state["convt3.weight"])


class RunsCode:
    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


@pytest.mark.parametrize("legacy", [False, True])
def test_a_file_that_would_run_code_is_refused(tmp_path, legacy):
    marker = tmp_path / "ran"
    state = public_state("ggcnn", 0.5)
    state["conv1.extra"] = RunsCode(str(marker))
    path = save(state, tmp_path / "evil.pt", legacy)
    with pytest.raises(GraspReproError, match=r"evil\.pt: refused: the pickle would call (posix|os)\.system"):
        read_tensors(path)
    assert not marker.exists()
    assert main(["import-weights", "--from", "ggcnn", path, "--out", str(tmp_path / "x.pt")]) == 2
    assert not marker.exists() and not (tmp_path / "x.pt").exists()


def test_import_writes_a_checkpoint_with_released_provenance(tmp_path, capsys):
    state = public_state("ggcnn", 1.0)
    path = save(state, tmp_path / "ggcnn_epoch_23_cornell_statedict.pt", legacy=True)
    out = tmp_path / "ggcnn.pt"
    assert main(["import-weights", "--from", "ggcnn", path, "--out", str(out), "--source", "someone/ggcnn@abc1234"]) == 0
    model, trained = load_model(out)
    prov = trained.provenance
    assert prov.weights_origin == "released" and prov.flat()["prov_weights_origin"] == "released"
    assert prov.weights_source.startswith("someone/ggcnn@abc1234:ggcnn_epoch_23_cornell_statedict.pt sha256:")
    assert prov.weights == "sha256:" + prov.weights_source.rsplit("sha256:", 1)[1]
    assert trained.view.input_size == 300 and trained.width_target == "scale150" and trained.spec.parameters() == 62420
    assert torch.equal(model.state_dict()["width.weight"], state["width_output.weight"])
    assert '"tensors": 20' in capsys.readouterr().out


def test_weights_source_keeps_a_given_path(tmp_path):
    path = save(public_state("grconvnet", 0.5), tmp_path / "epoch_30", legacy=True)
    info = import_release("grconvnet", path, tmp_path / "g.pt", "repo/x@183c6f6:trained-models/a/epoch_30")
    assert info["weights_source"].startswith("repo/x@183c6f6:trained-models/a/epoch_30 sha256:")
    assert info["spec"]["width_mult"] == 0.5 and info["tensors"] == 115 and info["parameters"] == 479156


@pytest.mark.parametrize("change, message", [
    (lambda s: s.update({"conv2.weight": torch.zeros(3, 3, 3, 3)}), r"tensor 'conv2\.weight' has shape \(3, 3, 3, 3\)"),
    (lambda s: s.update({"fc9.weight": torch.zeros(2)}), r"tensor 'fc9\.weight' has no counterpart"),
    (lambda s: s.pop("convt2.bias"), r"lacks tensor 'convt2\.bias'"),
    (lambda s: s.update({"conv1.weight": torch.zeros(32, 4, 9, 9)}), r"takes 4 input channel\(s\); grasprepro's ggcnn takes 1"),
])
def test_structure_mismatch_is_an_error_naming_the_tensor(tmp_path, change, message):
    state = public_state("ggcnn", 1.0)
    change(state)
    path = save(state, tmp_path / "bad.pt", legacy=False)
    with pytest.raises(GraspReproError, match=r"bad\.pt: .*" + message):
        load_release("ggcnn", path)


def test_wrong_architecture_is_refused(tmp_path, capsys):
    path = save(public_state("ggcnn", 1.0), tmp_path / "ggcnn.pt", legacy=True)
    assert main(["import-weights", "--from", "grconvnet", path, "--out", str(tmp_path / "o.pt")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "ggcnn.pt" in err and "grcnn takes 4" in err


@pytest.mark.parametrize("legacy", [False, True])
def test_truncated_file_is_one_line_naming_it(tmp_path, capsys, legacy):
    path = save(public_state("ggcnn", 0.5), tmp_path / "cut.pt", legacy)
    data = open(path, "rb").read()
    with open(path, "wb") as handle:
        handle.write(data[: len(data) * 2 // 3])
    assert main(["import-weights", "--from", "ggcnn", path, "--out", str(tmp_path / "o.pt")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cut.pt" in err


def test_missing_file_and_non_tensor_content(tmp_path):
    with pytest.raises(GraspReproError, match="nothere.pt: weight file missing"):
        read_tensors(tmp_path / "nothere.pt")
    path = save({"conv1.weight": torch.zeros(1), "epoch": 3}, tmp_path / "mixed.pt", legacy=False)
    with pytest.raises(GraspReproError, match="mixed.pt: entry 'epoch' is a int, not a tensor"):
        read_tensors(path)


# --------------------------------------------------------------------------- GG-CNN2 (dougsm/ggcnn models/ggcnn2.py)

#: dougsm's GG-CNN2 convs as (index in its ``features`` nn.Sequential, input, output, kernel, dilation), written from
#: its layer list: conv11, ReLU, conv5, ReLU, pool, conv5, ReLU, conv5, ReLU, pool, dilated conv5 (2), ReLU,
#: dilated conv5 (4), ReLU, upsample, conv3, ReLU, upsample, conv3, ReLU; filters f = (16, 16, 32, 16).
def dougsm_ggcnn2_convs(f: tuple[int, int, int, int]) -> list[tuple[int, int, int, int, int]]:
    return [(0, 1, f[0], 11, 1), (2, f[0], f[0], 5, 1), (5, f[0], f[1], 5, 1), (7, f[1], f[1], 5, 1),
            (10, f[1], f[2], 5, 2), (12, f[2], f[2], 5, 4), (15, f[2], f[3], 3, 1), (18, f[3], f[3], 3, 1)]


GGCNN2_HEADS = ("pos_output", "cos_output", "sin_output", "width_output")


def dougsm_ggcnn2_state(f: tuple[int, int, int, int], seed: int = 0) -> dict:
    """A random GG-CNN2 state dict under dougsm's names and shapes (no grasprepro model involved)."""
    torch.manual_seed(seed)
    state = {}
    for index, c_in, c_out, kernel, _ in dougsm_ggcnn2_convs(f):
        state[f"features.{index}.weight"] = torch.randn(c_out, c_in, kernel, kernel) * 0.2
        state[f"features.{index}.bias"] = torch.randn(c_out) * 0.1
    for head in GGCNN2_HEADS:
        state[f"{head}.weight"] = torch.randn(1, f[3], 1, 1) * 0.2
        state[f"{head}.bias"] = torch.randn(1) * 0.1
    return state


def dougsm_ggcnn2_forward(state: dict, f: tuple[int, int, int, int], x: torch.Tensor) -> list[torch.Tensor]:
    """GG-CNN2's forward restated with torch.nn.functional from the layer list above (pools after the 2nd and 4th
    conv, x2 bilinear upsampling with aligned corners before the 7th and 8th, ReLU after every trunk conv)."""
    import torch.nn.functional as F

    for index, _, _, kernel, dilation in dougsm_ggcnn2_convs(f):
        if index in (15, 18):
            x = F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=True)
        w, b = state[f"features.{index}.weight"], state[f"features.{index}.bias"]
        x = F.relu(F.conv2d(x, w, b, padding=kernel // 2 * dilation, dilation=dilation))
        if index in (2, 7):
            x = F.max_pool2d(x, 2)
    return [F.conv2d(x, state[f"{h}.weight"], state[f"{h}.bias"]) for h in GGCNN2_HEADS]


@pytest.mark.parametrize("legacy", [False, True])
def test_ggcnn2_state_dict_imports_strictly_and_computes_dougsms_forward(tmp_path, legacy):
    filters = (4, 4, 8, 4)  # width 0.25 of (16, 16, 32, 16)
    state = dougsm_ggcnn2_state(filters)
    path = save(state, tmp_path / "epoch_50_cornell_statedict.pt", legacy)
    model, spec = load_release("ggcnn2", path)
    assert spec == ModelSpec("ggcnn2", width_mult=0.25) and spec.channels == "depth"
    assert len(model.state_dict()) == len(state) == 24
    assert torch.equal(model.state_dict()["dilated.1.weight"], state["features.12.weight"])
    assert torch.equal(model.state_dict()["quality.bias"], state["pos_output.bias"])
    x = torch.rand(2, 1, 40, 40)
    with torch.no_grad():
        ours, theirs = model(x), dougsm_ggcnn2_forward(state, filters, x)
    for mine, ref in zip(ours, theirs):
        assert mine.shape == ref.shape == (2, 1, 40, 40)
        assert torch.allclose(mine, ref, atol=1e-5, rtol=0)


def test_ggcnn2_import_writes_checkpoint_at_300_px_scale150(tmp_path, capsys):
    path = save(dougsm_ggcnn2_state((16, 16, 32, 16)), tmp_path / "epoch_50_cornell", legacy=True)
    out = tmp_path / "ggcnn2.pt"
    assert main(["import-weights", "--from", "ggcnn2", path, "--out", str(out),
                 "--source", "SteveHao74/ggcnn_shahao@37da810:ggcnn2_weights_cornell/epoch_50_cornell"]) == 0
    _, trained = load_model(out)
    assert trained.spec == ModelSpec("ggcnn2") and trained.spec.parameters() == 66_676
    assert trained.view.input_size == 300 and trained.width_target == "scale150"
    assert trained.provenance.weights_origin == "released"
    assert trained.provenance.weights_source.startswith(
        "SteveHao74/ggcnn_shahao@37da810:ggcnn2_weights_cornell/epoch_50_cornell sha256:")
    assert '"tensors": 24' in capsys.readouterr().out


def _rename(state: dict, old: str, new: str) -> None:
    state[new] = state.pop(old)


@pytest.mark.parametrize("change, message", [
    (lambda s: _rename(s, "features.12.weight", "features.13.weight"), "tensor 'features.13.weight' has no counterpart"),
    (lambda s: s.update({"features.10.weight": torch.zeros(32, 16, 3, 3)}),
     r"tensor 'features.10.weight' has shape \(32, 16, 3, 3\), GG-CNN2 at width 1 needs \(32, 16, 5, 5\)"),
    (lambda s: s.update({"width_output.weight": torch.zeros(1, 16, 2, 2)}), "tensor 'width_output.weight' has shape"),
    (lambda s: s.pop("features.18.bias"), "lacks tensor 'features.18.bias'"),
    (lambda s: _rename(s, "features.0.weight", "conv1.weight"), "no 4-D tensor 'features.0.weight'"),
])
def test_ggcnn2_renamed_or_reshaped_tensor_is_one_line_naming_it(tmp_path, capsys, change, message):
    state = dougsm_ggcnn2_state((16, 16, 32, 16))
    change(state)
    path = save(state, tmp_path / "bad2.pt", legacy=False)
    assert main(["import-weights", "--from", "ggcnn2", path, "--out", str(tmp_path / "o.pt")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad2.pt" in err
    assert re.search(message, err), err
    assert not (tmp_path / "o.pt").exists()


def test_ggcnn_weights_are_not_ggcnn2(tmp_path):
    path = save(public_state("ggcnn", 1.0), tmp_path / "ggcnn.pt", legacy=False)
    with pytest.raises(GraspReproError, match=r"ggcnn\.pt: no 4-D tensor 'features\.0\.weight': not a ggcnn2 release"):
        load_release("ggcnn2", path)
