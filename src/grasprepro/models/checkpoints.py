"""Checkpoints: weights with everything needed to use them as they were trained.

A checkpoint is a dict saved with ``torch.save``:

- ``spec``: the :class:`~grasprepro.models.spec.ModelSpec` (architecture);
- ``view``: the :class:`~grasprepro.data.transforms.ViewSettings` it was trained at (crop, input size,
  metric crop when known);
- ``post``: the :class:`~grasprepro.models.postprocess.PostSettings` every decoder of its maps uses
  (evaluation, the simulation policy, timing);
- ``width_target``: how the width map was encoded in training (``public`` | ``scale150``);
- ``provenance``: the :class:`~grasprepro.provenance.Provenance` of the training (its
  datasets with their split manifests' sha256, device, torch, harness, commit);
- ``identity``: the :class:`~grasprepro.provenance.RunIdentity` (dataset, split, fold, seed, model key);
- ``model``: the state dict; ``epoch``; training checkpoints also ``optimizer``, RNG states, ``settings``.

It is loaded with ``weights_only=True``; a corrupted file or one whose weights do not fit its
spec raises :class:`GraspReproError` naming the file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import torch

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path
from grasprepro.data.transforms import ViewSettings
from grasprepro.grasp import WIDTH_TARGETS
from grasprepro.models.postprocess import PostSettings
from grasprepro.models.spec import ModelSpec
from grasprepro.provenance import Provenance, RunIdentity, weights_id

CHECKPOINT_FORMAT = 2
REQUIRED = ("format", "spec", "view", "post", "width_target", "provenance", "model")


@dataclass(frozen=True)
class CheckpointHeader:
    """What a checkpoint says about its weights, everything but the tensors: the recipe a training run is given
    (spec, view, decoder, width target, provenance, identity) and, once read back, its epoch, path and sha256."""

    spec: ModelSpec
    view: ViewSettings
    post: PostSettings
    width_target: str
    provenance: Provenance
    identity: RunIdentity | None = None
    epoch: int | None = None
    path: str = ""
    weights: str = ""  # sha256:<hex> of the checkpoint file

    def as_dict(self) -> dict:
        """The entries saved beside the state dict."""
        return {
            "format": CHECKPOINT_FORMAT, "spec": self.spec.as_dict(), "view": self.view.as_dict(),
            "post": self.post.as_dict(), "width_target": self.width_target, "provenance": self.provenance.as_dict(),
            "identity": self.identity.as_dict() if self.identity else None,
        }


def save_checkpoint(path: str | os.PathLike, trained: CheckpointHeader, model: torch.nn.Module, **extra) -> None:
    """Save the header, the weights and any extra entries (epoch, optimizer state, RNG) atomically."""
    if trained.width_target not in WIDTH_TARGETS:
        raise GraspReproError(f"{path}: width_target must be one of {WIDTH_TARGETS}, got {trained.width_target!r}")
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        # saving to a handle keeps the temporary file's name out of the archive: same weights, same bytes
        torch.save({**trained.as_dict(), "model": model.state_dict(), **extra}, handle)


def load_checkpoint(path: str | os.PathLike, map_location: str | torch.device = "cpu") -> dict:
    """Load a checkpoint dict safely (``weights_only=True``); errors name the file."""
    path = Path(path)
    if not path.exists():
        raise GraspReproError(f"{path}: checkpoint missing")
    try:
        data = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as error:  # torch raises many types for a damaged file
        raise GraspReproError(f"{path}: not a readable checkpoint ({type(error).__name__}: {str(error).splitlines()[0][:200]})") from None
    if not isinstance(data, dict):
        raise GraspReproError(f"{path}: not a grasprepro checkpoint")
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise GraspReproError(f"{path}: checkpoint lacks {missing} (written by an older grasprepro? retrain it)")
    if data["format"] != CHECKPOINT_FORMAT:
        raise GraspReproError(f"{path}: checkpoint format {data['format']}, this grasprepro reads {CHECKPOINT_FORMAT}")
    return data


def read_header(data: dict, path: str | os.PathLike) -> CheckpointHeader:
    """The header of a loaded checkpoint dict as a :class:`CheckpointHeader`."""
    where = str(path)
    identity = data.get("identity")
    return CheckpointHeader(
        spec=ModelSpec.from_dict(data["spec"], where),
        view=ViewSettings.from_dict(data["view"], where),
        post=PostSettings.from_dict(data["post"], where),
        width_target=str(data["width_target"]),
        provenance=Provenance.from_dict(data["provenance"], where),
        identity=RunIdentity.from_dict(identity, where) if identity else None,
        epoch=int(data["epoch"]) if data.get("epoch") is not None else None,
        path=where,
        weights=weights_id(path),
    )


def load_model(path: str | os.PathLike, map_location: str | torch.device = "cpu") -> tuple[torch.nn.Module, CheckpointHeader]:
    """Rebuild the model of a checkpoint and load its weights; a mismatch is an error naming the file."""
    data = load_checkpoint(path, map_location)
    trained = read_header(data, path)
    model = trained.spec.build()
    try:
        model.load_state_dict(data["model"])
    except RuntimeError as error:
        raise GraspReproError(f"{path}: weights do not fit a {trained.spec.label} model ({str(error).splitlines()[0][:200]})") from None
    model.eval()
    return model, trained
