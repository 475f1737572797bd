"""The grasp networks: GR-CNN, GR-AttNet, GG-CNN and GG-CNN2, each built from its config.

Every model maps (B, C, H, W) to raw (quality, cos 2θ, sin 2θ, width) maps of shape
(B, 1, H, W). A :class:`~grasprepro.models.spec.ModelSpec` (torch-free, like this package's
``__init__``) gives the config (:meth:`ModelSpec.config`): one config dataclass per
architecture, defined in :mod:`grasprepro.models.configs`; :func:`build_model` turns it into the
network. Importing :mod:`grasprepro.models` or :mod:`grasprepro.models.spec` does not import
torch: the workflow builds its DAG from specs alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from grasprepro import GraspReproError
from grasprepro.models.configs import ModelConfig

if TYPE_CHECKING:
    from torch import nn

__all__ = ["build_model", "count_parameters"]


def network_classes() -> dict[type, type]:
    """Each config dataclass and the network it builds (importing them imports torch)."""
    from grasprepro.models.ggcnn import GGCNN, GGCNNConfig
    from grasprepro.models.ggcnn2 import GGCNN2, GGCNN2Config
    from grasprepro.models.grattnet import GRAttNet, GRAttNetConfig
    from grasprepro.models.grcnn import GRConvNet, GRConvNetConfig

    return {GRConvNetConfig: GRConvNet, GRAttNetConfig: GRAttNet, GGCNNConfig: GGCNN, GGCNN2Config: GGCNN2}


def build_model(config: ModelConfig) -> "nn.Module":
    """The untrained network of `config` (GRConvNetConfig, GRAttNetConfig, GGCNNConfig or GGCNN2Config)."""
    network = network_classes().get(type(config))
    if network is None:
        raise GraspReproError(f"not a model config: {config!r}")
    return network(config)


def count_parameters(model: "nn.Module") -> int:
    """Number of trainable parameters (BatchNorm running statistics are buffers, not counted)."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
