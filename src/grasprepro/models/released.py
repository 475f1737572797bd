"""Released weights: read someone else's weight file without running its code, and import it.

The public releases come in two shapes: a state dict (a mapping of names to tensors) and a
pickle of a whole module (GR-ConvNet's ``trained-models/*``), in torch's zip format or its
legacy (pre-1.6) format. :func:`read_tensors` reads either with a restricted unpickler that
rebuilds tensors and nothing else: tensors, ``OrderedDict``, and module objects as inert records
(their attributes kept, no constructor, no method of theirs called). Any other global a pickle
names (``os.system``, ``builtins.eval``, ...) is refused with an error naming it, before anything
is called.

:func:`import_release` maps the names one to one onto a grasprepro architecture (``--from
grconvnet``: our ``grcnn``; ``--from ggcnn``: our ``ggcnn``; ``--from ggcnn2``: our ``ggcnn2``;
each at the width multiplier its first convolution's channels give), loads them strictly, and
writes a checkpoint whose provenance says ``weights_origin="released"`` with the file, its sha256
and where it came from.
"""

from __future__ import annotations

import io
import os
import pickle
import struct
import zipfile
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import torch

from grasprepro import GraspReproError
from grasprepro.models.configs import scaled_channels
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance, file_sha256

#: torch's legacy serialisation starts with this pickled number.
LEGACY_MAGIC = 0x1950A86A20F9469CFC6C
#: Storage classes a pickle may name, and the dtype of each.
STORAGE_DTYPES = {
    "FloatStorage": torch.float32, "DoubleStorage": torch.float64, "HalfStorage": torch.float16,
    "BFloat16Storage": torch.bfloat16, "LongStorage": torch.int64, "IntStorage": torch.int32,
    "ShortStorage": torch.int16, "CharStorage": torch.int8, "ByteStorage": torch.uint8, "BoolStorage": torch.bool,
}
#: Modules whose classes a whole-module pickle may name; they become inert records.
MODULE_PREFIXES = ("torch.nn.modules.", "inference.models.", "models.")


class ModuleRecord:
    """What a pickled module becomes: its saved attributes, nothing else (no code of its class runs)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:  # REDUCE/NEWOBJ on an allowed class: inert
        self.state: dict = {}

    def __setstate__(self, state: Any) -> None:
        self.state = dict(state) if isinstance(state, dict) else {}


def _record_class(qualified: str) -> type:
    return type(qualified, (ModuleRecord,), {})


def _rebuild_tensor(storage: torch.Tensor, offset: int, size, stride, *rest) -> torch.Tensor:
    return storage.as_strided(tuple(size), tuple(stride), int(offset))


def _rebuild_parameter(data: torch.Tensor, *rest) -> torch.Tensor:
    return data


def _no_backend(*args: Any) -> None:
    """Old modules pickle ``_backend = torch.nn.backends.thnn._get_thnn_function_backend()``: nothing to keep."""
    return None


ALLOWED_CALLS: dict[tuple[str, str], Callable] = {
    ("collections", "OrderedDict"): OrderedDict,
    ("builtins", "set"): set, ("__builtin__", "set"): set,  # a module's _non_persistent_buffers_set
    ("torch._utils", "_rebuild_tensor_v2"): _rebuild_tensor,
    ("torch._utils", "_rebuild_tensor"): _rebuild_tensor,
    ("torch._utils", "_rebuild_parameter"): _rebuild_parameter,
    ("torch.nn.backends.thnn", "_get_thnn_function_backend"): _no_backend,
}


class _StorageType:
    """A storage class named by the pickle: only its dtype is used."""

    def __init__(self, dtype: torch.dtype) -> None:
        self.dtype = dtype


class SafeUnpickler(pickle.Unpickler):
    """Rebuilds tensors, OrderedDicts and inert module records; refuses every other global."""

    def __init__(self, handle, where: str, storage: Callable[[tuple], torch.Tensor]) -> None:
        super().__init__(handle)
        self.where = where
        self.storage = storage

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in ALLOWED_CALLS:
            return ALLOWED_CALLS[(module, name)]
        if module in ("torch", "torch.storage") and name in STORAGE_DTYPES:
            return _StorageType(STORAGE_DTYPES[name])
        if module.startswith(MODULE_PREFIXES) and name[:1].isupper():
            return _record_class(f"{module}.{name}")
        raise GraspReproError(f"{self.where}: refused: the pickle would call {module}.{name} "
                              "(only tensors and module attributes are read from released weights)")

    def persistent_load(self, saved_id: Any) -> Any:
        if not isinstance(saved_id, tuple) or not saved_id:
            raise GraspReproError(f"{self.where}: refused: unknown persistent object {type(saved_id).__name__}")
        if saved_id[0] == "module":  # legacy pickles: (class, source file, source text); the text is never used
            if not (isinstance(saved_id[1], type) and issubclass(saved_id[1], ModuleRecord)):
                raise GraspReproError(f"{self.where}: refused: a module entry that is not a module class")
            return saved_id[1]
        if saved_id[0] == "storage":
            return self.storage(saved_id[1:])
        raise GraspReproError(f"{self.where}: refused: unknown persistent object {saved_id[0]!r}")


def _storage_dtype(storage_type: Any, where: str) -> torch.dtype:
    if not isinstance(storage_type, _StorageType):
        raise GraspReproError(f"{where}: a tensor's storage type is not a known storage class")
    return storage_type.dtype


def _read_zip(path: Path) -> Any:
    """torch's zip format: ``<prefix>/data.pkl`` and one raw file per storage, ``<prefix>/data/<key>``."""
    with zipfile.ZipFile(path) as archive:
        pickles = [n for n in archive.namelist() if n.endswith("/data.pkl") or n == "data.pkl"]
        if len(pickles) != 1:
            raise GraspReproError(f"{path}: not a torch file (a zip without one data.pkl)")
        prefix = pickles[0][: -len("data.pkl")]

        def storage(fields: tuple) -> torch.Tensor:
            storage_type, key, _location, numel = fields[:4]
            dtype = _storage_dtype(storage_type, str(path))
            raw = archive.read(f"{prefix}data/{key}")
            size = torch.empty((), dtype=dtype).element_size()
            if len(raw) != int(numel) * size:
                raise GraspReproError(f"{path}: storage {key} holds {len(raw)} bytes, expected {int(numel) * size}")
            return torch.frombuffer(bytearray(raw), dtype=dtype) if raw else torch.empty(0, dtype=dtype)

        return SafeUnpickler(io.BytesIO(archive.read(pickles[0])), str(path), storage).load()


def _read_legacy(path: Path, handle) -> Any:
    """torch's legacy format: magic number, protocol, system info, the object, its storage keys, then the storages."""
    where = str(path)
    storages: dict[str, torch.Tensor] = {}

    def storage(fields: tuple) -> torch.Tensor:
        storage_type, key, _location, numel, view = fields
        if view is not None:
            raise GraspReproError(f"{where}: storage views are not supported")
        if key not in storages:
            storages[key] = torch.empty(int(numel), dtype=_storage_dtype(storage_type, where))
        return storages[key]

    def header() -> Any:
        return SafeUnpickler(handle, where, storage).load()

    if header() != LEGACY_MAGIC:
        raise GraspReproError(f"{path}: not a torch file (no legacy magic number)")
    header()  # protocol version
    header()  # system info
    result = header()
    keys = header()
    for key in keys:
        target = storages.get(str(key))
        if target is None:
            raise GraspReproError(f"{path}: storage {key} is listed but no tensor uses it")
        count = handle.read(8)
        if len(count) != 8 or struct.unpack("<q", count)[0] != target.numel():
            raise GraspReproError(f"{path}: truncated or damaged at storage {key}")
        nbytes = target.numel() * target.element_size()
        raw = handle.read(nbytes)
        if len(raw) != nbytes:
            raise GraspReproError(f"{path}: truncated: storage {key} has {len(raw)} of {nbytes} bytes")
        if nbytes:
            target.copy_(torch.frombuffer(bytearray(raw), dtype=target.dtype))
    return result


def _tensors_of(obj: Any, where: str, prefix: str = "") -> "OrderedDict[str, torch.Tensor]":
    """A state dict from what the pickle held: a mapping of tensors, or a module record's parameters and buffers."""
    found: OrderedDict[str, torch.Tensor] = OrderedDict()
    if isinstance(obj, ModuleRecord):
        for group in ("_parameters", "_buffers"):
            for name, tensor in (obj.state.get(group) or {}).items():
                if tensor is not None:
                    found[prefix + name] = tensor
        for name, child in (obj.state.get("_modules") or {}).items():
            if child is not None:
                found.update(_tensors_of(child, where, f"{prefix}{name}."))
        return found
    if isinstance(obj, dict):
        if "state_dict" in obj and isinstance(obj["state_dict"], dict):
            return _tensors_of(obj["state_dict"], where)
        for name, value in obj.items():
            if not isinstance(value, torch.Tensor):
                raise GraspReproError(f"{where}: entry {name!r} is a {type(value).__name__}, not a tensor")
            found[str(name)] = value
        return found
    raise GraspReproError(f"{where}: holds a {type(obj).__name__}, neither a state dict nor a module")


def read_tensors(path: str | os.PathLike) -> "OrderedDict[str, torch.Tensor]":
    """The named tensors of a released weight file (state dict or whole-module pickle), read without running its code."""
    path = Path(path)
    if not path.is_file():
        raise GraspReproError(f"{path}: weight file missing")
    try:
        if zipfile.is_zipfile(path):
            obj = _read_zip(path)
        else:
            with open(path, "rb") as handle:
                obj = _read_legacy(path, handle)
    except GraspReproError:
        raise
    except (pickle.UnpicklingError, EOFError, zipfile.BadZipFile, ValueError, TypeError, KeyError,
            AttributeError, IndexError, struct.error, RuntimeError) as error:
        raise GraspReproError(f"{path}: not a readable torch weight file ({type(error).__name__}: "
                              f"{str(error).splitlines()[0][:160] if str(error) else 'truncated?'})") from None
    tensors = _tensors_of(obj, str(path))
    if not tensors:
        raise GraspReproError(f"{path}: holds no tensors")
    return OrderedDict((k, v.clone()) for k, v in tensors.items())


# ---------------------------------------------------------------------------- the releases


_GRCONVNET_LAYERS = {
    "conv1": "encoder.0.0", "bn1": "encoder.0.1", "conv2": "encoder.1.0", "bn2": "encoder.1.1",
    "conv3": "encoder.2.0", "bn3": "encoder.2.1", "conv4": "decoder.0.0", "bn4": "decoder.0.1",
    "conv5": "decoder.1.0", "bn5": "decoder.1.1", "conv6": "decoder.2", "pos_output": "heads.quality",
    "cos_output": "heads.cos", "sin_output": "heads.sin", "width_output": "heads.width",
    **{f"res{i}": f"residuals.{i - 1}" for i in range(1, 6)},
}
_GGCNN_LAYERS = {
    "conv1": "convs.0", "conv2": "convs.1", "conv3": "convs.2", "convt1": "deconvs.0", "convt2": "deconvs.1",
    "convt3": "deconvs.2", "pos_output": "quality", "cos_output": "cos", "sin_output": "sin", "width_output": "width",
}
#: dougsm/ggcnn's GG-CNN2 keeps its trunk in one nn.Sequential, ``features``: its convs sit at these indices
#: (the others are ReLUs, max pools and upsamplings, which hold no tensors).
_GGCNN2_LAYERS = {
    "features.0": "stage1.0", "features.2": "stage1.1", "features.5": "stage2.0", "features.7": "stage2.1",
    "features.10": "dilated.0", "features.12": "dilated.1", "features.15": "upsampled.0", "features.18": "upsampled.1",
    "pos_output": "quality", "cos_output": "cos", "sin_output": "sin", "width_output": "width",
}


@dataclass(frozen=True)
class Release:
    """One public network family: its layer names in ours, our architecture, how it was trained and decoded."""

    name: str
    architecture: str
    layers: dict
    base_channels: int  # the first convolution's output channels at width_mult 1
    input_channels: int
    input_size: int  # what its public code trains and evaluates at
    width_target: str  # how its public data code encodes the opening (grasprepro.grasp.WIDTH_TARGETS)
    first_layer: str = "conv1"  # the public name of its first convolution (whose shape gives the width)


RELEASES = {
    # GR-ConvNet (skumra/robotic-grasping): 224 px, width target clip(0, 112)/112 ("public"), x150 decode
    "grconvnet": Release("grconvnet", "grcnn", _GRCONVNET_LAYERS, 32, 4, 224, "public"),
    # GG-CNN (dougsm/ggcnn): 300 px, depth only, width target clip(0, 150)/150 ("scale150")
    "ggcnn": Release("ggcnn", "ggcnn", _GGCNN_LAYERS, 32, 1, 300, "scale150"),
    # GG-CNN2 (dougsm/ggcnn, models/ggcnn2.py): trained by the same train_ggcnn.py and data code as GG-CNN
    "ggcnn2": Release("ggcnn2", "ggcnn2", _GGCNN2_LAYERS, 16, 1, 300, "scale150", first_layer="features.0"),
}


def our_name(release: Release, name: str, where: str) -> str:
    """Our state-dict name of a public tensor name (its longest known layer prefix mapped); an unknown
    layer is an error naming the tensor."""
    layer = max((p for p in release.layers if name.startswith(p + ".")), key=len, default=None)
    rest = name[len(layer) + 1:] if layer is not None else ""
    if layer is None or not rest:
        raise GraspReproError(f"{where}: tensor {name!r} has no counterpart in {release.name}'s network "
                              f"(is this a {release.name} release?)")
    return f"{release.layers[layer]}.{rest}"


def release_spec(release: Release, tensors: dict, where: str) -> ModelSpec:
    """Our spec for the tensors: the width multiplier from the first convolution's shape."""
    key = f"{release.first_layer}.weight"
    first = tensors.get(key)
    if first is None or first.dim() != 4:
        raise GraspReproError(f"{where}: no 4-D tensor {key!r}: not a {release.name} release")
    channels, inputs = int(first.shape[0]), int(first.shape[1])
    if inputs != release.input_channels:
        raise GraspReproError(f"{where}: tensor {key!r} takes {inputs} input channel(s); grasprepro's "
                              f"{release.architecture} takes {release.input_channels}")
    width_mult = channels / release.base_channels
    if scaled_channels(release.base_channels, width_mult) != channels:
        raise GraspReproError(f"{where}: tensor {key!r} has {channels} channels: no width multiplier gives it")
    return ModelSpec(release.architecture, width_mult=width_mult)


def load_release(kind: str, path: str | os.PathLike) -> tuple[torch.nn.Module, ModelSpec]:
    """Our network holding a release's weights: names mapped one to one, shapes checked, loaded strictly."""
    if kind not in RELEASES:
        raise GraspReproError(f"unknown release kind {kind!r}; choose one of {', '.join(RELEASES)}")
    release, where = RELEASES[kind], str(path)
    tensors = read_tensors(path)
    spec = release_spec(release, tensors, where)
    model = spec.build()
    expected = model.state_dict()
    mapped: OrderedDict[str, torch.Tensor] = OrderedDict()
    for name, tensor in tensors.items():
        ours = our_name(release, name, where)
        if ours not in expected:
            raise GraspReproError(f"{where}: tensor {name!r} has no counterpart in {spec.label} ({ours!r})")
        if tuple(tensor.shape) != tuple(expected[ours].shape):
            raise GraspReproError(f"{where}: tensor {name!r} has shape {tuple(tensor.shape)}, "
                                  f"{spec.label} at width {spec.width_mult:g} needs {tuple(expected[ours].shape)}")
        mapped[ours] = tensor.to(expected[ours].dtype)
    missing = [k for k in expected if k not in mapped]
    if missing:
        public = {v: k for k, v in release.layers.items()}
        layer, _, rest = missing[0].rpartition(".")
        shown = next((f"{p}.{rest}" for o, p in public.items() if o == layer), missing[0])
        raise GraspReproError(f"{where}: lacks tensor {shown!r} ({len(missing)} of {len(expected)} missing)")
    model.load_state_dict(mapped, strict=True)
    return model.eval(), spec


def weights_source(path: str | os.PathLike, source: str | None, digest: str) -> str:
    """``<repository>@<commit>:<path> sha256:<hex>``; `source` without a path gets the file's name."""
    name = Path(path).name
    where = name if not source else (source if ":" in source else f"{source}:{name}")
    return f"{where} sha256:{digest}"


def import_release(kind: str, path: str | os.PathLike, out: str | os.PathLike, source: str | None = None) -> dict:
    """Write a grasprepro checkpoint from a released weight file; returns what was imported."""
    from grasprepro.data.transforms import ViewSettings
    from grasprepro.models.checkpoints import CheckpointHeader, save_checkpoint

    model, spec = load_release(kind, path)
    release = RELEASES[kind]
    digest = file_sha256(path)
    provenance = Provenance.here(weights=f"sha256:{digest}", weights_origin="released",
                                 weights_source=weights_source(path, source, digest))
    view = ViewSettings(release.input_size, release.input_size)
    trained = CheckpointHeader(spec, view, PostSettings(), release.width_target, provenance)
    save_checkpoint(out, trained, model)
    return {"kind": kind, "spec": spec.as_dict(), "parameters": spec.parameters(), "tensors": len(model.state_dict()),
            "input_size": release.input_size, "width_target": release.width_target,
            "weights_source": provenance.weights_source}


__all__ = ["RELEASES", "Release", "ModuleRecord", "SafeUnpickler", "read_tensors", "load_release", "import_release",
           "weights_source", "our_name", "release_spec"]
