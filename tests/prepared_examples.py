"""Validation-style examples for the tests: un-augmented crops prepared as an evaluation protocol prepares them."""

from __future__ import annotations

from typing import Sequence

import pandas as pd

from grasprepro.data.formats.sample import GraspSample
from grasprepro.data.transforms import Example, ViewSettings
from grasprepro.evaluate.evaluation import centre_grasp, protocol_preparer
from grasprepro.evaluate.metric import MetricSettings
from grasprepro.models.checkpoints import CheckpointHeader


def validation_examples(samples: Sequence[GraspSample], header: CheckpointHeader, view: ViewSettings | None = None,
                        protocol: str = "exact") -> list[Example]:
    """Un-augmented crops at `view` (default: the training view) prepared under the evaluation `protocol`
    (:func:`grasprepro.evaluate.evaluation.protocol_preparer`), targets encoded as in training."""
    return prepare_examples(samples, view or header.view, protocol, header.spec.channels, header.width_target)


def prepare_examples(samples: Sequence[GraspSample], view: ViewSettings, protocol: str, channels: str = "rgbd",
                     width_encoding: str = "scale150") -> list[Example]:
    """Un-augmented examples of `samples` at `view`, prepared under `protocol` (:func:`protocol_preparer`)."""
    prepare = protocol_preparer(protocol)
    return [prepare(s, view, channels, width_encoding=width_encoding) for s in samples]


def centre_baseline(examples: Sequence[Example], length: float, metric: MetricSettings = MetricSettings()) -> pd.DataFrame:
    """Per-image results of a trivial policy: one horizontal grasp of opening `length` at the crop centre
    (jaw size half the opening, as a decoded grasp)."""
    return pd.DataFrame([centre_grasp(e, length, metric) for e in examples])
