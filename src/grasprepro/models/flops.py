"""FLOPs of a network: a forward pass at an input size (torch's counter, on the meta device), a training sample, and
the sustained throughput the cost estimate assumes.

A training sample costs :data:`TRAINING_FACTOR` forward passes (the forward pass and a backward pass of about twice
its FLOPs). ``grasprepro cost`` (:mod:`grasprepro.plan.cost`) divides a preset's training FLOPs by
:data:`ASSUMED_TFLOPS`; the audit sets the authors' logged training rate beside the same figures.
"""

from __future__ import annotations

from functools import lru_cache

from grasprepro.models.spec import ModelSpec

#: The assumed sustained training throughput: 40% of an NVIDIA A100's 19.5 TFLOP/s (float32).
ASSUMED_TFLOPS = 7.8
#: Forward passes' FLOPs one training sample costs (forward + backward, about twice the forward).
TRAINING_FACTOR = 3.0


@lru_cache(maxsize=None)
def forward_gflop(spec: ModelSpec, input_size: int) -> float:
    """GFLOP of one forward pass at `input_size` (torch's flop counter on the meta device)."""
    import torch
    from torch.utils.flop_counter import FlopCounterMode

    model = spec.build().to("meta").eval()
    channels = 1 if spec.channels == "depth" else 4
    with FlopCounterMode(display=False) as counter, torch.no_grad():
        model(torch.empty(1, channels, input_size, input_size, device="meta"))
    return counter.get_total_flops() / 1e9


def training_gflop(spec: ModelSpec, input_size: int) -> float:
    """GFLOP of one training sample at `input_size`: :data:`TRAINING_FACTOR` forward passes."""
    return TRAINING_FACTOR * forward_gflop(spec, input_size)
