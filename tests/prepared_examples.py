"""Validation-style examples for the tests: un-augmented crops prepared as an evaluation protocol prepares them."""

from __future__ import annotations

from typing import Sequence

from grasprepro.models.checkpoints import CheckpointHeader
from grasprepro.data.formats.sample import GraspSample
from grasprepro.evaluate.evaluation import prepare_examples
from grasprepro.transforms import Example, ViewSettings


def validation_examples(samples: Sequence[GraspSample], header: CheckpointHeader, view: ViewSettings | None = None,
                        protocol: str = "exact") -> list[Example]:
    """Un-augmented crops at `view` (default: the training view) prepared under the evaluation `protocol`
    (:func:`grasprepro.evaluate.evaluation.protocol_preparer`), targets encoded as in training."""
    return prepare_examples(samples, view or header.view, protocol, header.spec.channels, header.width_target)
