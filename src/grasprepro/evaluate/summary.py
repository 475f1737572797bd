"""An evaluation's summary JSON (``eval-<dataset>.json``): one shape, written by evaluate and by the baseline.

``grasprepro evaluate`` writes one per run (or per standalone checkpoint), ``grasprepro baseline`` one
per fold beside them; ``grasprepro collect-accuracy`` and the tables read them back
(:mod:`grasprepro.report.results`). :class:`EvaluationSummary` is that file: :meth:`~EvaluationSummary.as_dict`
gives the JSON object, :meth:`~EvaluationSummary.from_dict` reads one strictly (an unknown or a missing
key is an error naming the file). Importing this module imports nothing beyond the standard library.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from grasprepro import GraspReproError
from grasprepro.evaluate.protocol import PROTOCOLS
from grasprepro.provenance import RunIdentity

#: The model name the centre-grasp baseline's results carry (the baseline command writes it; the tables read it).
BASELINE = "centre-baseline"
#: The scorings of an evaluation: (checkpoint, part) behind each one's columns of the accuracy table; "val_best" is
#: the paper's protocol (the checkpoint chosen on validation, scored on it).
SCORINGS = {"val_best": ("best", "val"), "val_last": ("last", "val"), "test_best": ("best", "test"),
            "test_last": ("last", "test")}
#: The keys of a model's evaluation summary, in the order the file has them.
EVALUATION_KEYS = ("run", "eval_dataset", "checkpoint_path", "model_spec", "description", "parameters",
                   "parameters_full_width", "metric", "protocol", "also_protocols", "view", "post", "width_target",
                   "best_epoch", "epochs", "results", "sensitivity", "provenance")
#: The keys of the centre baseline's summary, in the order its file has them (no checkpoint, so no checkpoint_path;
#: the order is the one the baseline has always written, kept so its files stay the same).
BASELINE_KEYS = ("run", "eval_dataset", "model_spec", "description", "parameters", "parameters_full_width",
                 "best_epoch", "epochs", "metric", "protocol", "also_protocols", "sensitivity", "view", "post",
                 "width_target", "results", "provenance")


@dataclass(frozen=True)
class EvaluationSummary:
    """What one evaluation found, and of what: the run (None for a standalone checkpoint), the evaluated dataset,
    the model and how it was judged, and per checkpoint (``best``/``last``, ``checkpoint``, or the baseline's
    ``none``) the results of each part and its provenance.

    ``results`` holds the headline protocol's ``{checkpoint: {part: accuracy summary}}``; ``sensitivity`` the same
    for each protocol of ``also_protocols``; ``provenance`` each checkpoint's :class:`~grasprepro.provenance.Provenance`
    as a dict. ``checkpoint_path`` is a standalone evaluation's checkpoint (None for a run's; a baseline has none).
    """

    run: RunIdentity | None
    eval_dataset: str
    model_spec: dict | None
    description: str
    parameters: int
    parameters_full_width: int
    metric: dict
    protocol: str
    also_protocols: tuple[str, ...]
    view: dict
    post: dict | None
    width_target: str | None
    best_epoch: int | None
    epochs: int | None
    results: dict
    sensitivity: dict
    provenance: dict
    checkpoint_path: str | None = None

    @property
    def is_baseline(self) -> bool:
        return self.run is not None and self.run.model == BASELINE

    def keys(self) -> tuple[str, ...]:
        """The keys of this summary's file, in order (the baseline's or a model's)."""
        return BASELINE_KEYS if self.is_baseline else EVALUATION_KEYS

    def as_dict(self) -> dict:
        """The JSON object of the summary file."""
        if self.is_baseline and self.checkpoint_path is not None:
            raise GraspReproError("the centre baseline's summary has no checkpoint_path")
        values = {name: getattr(self, name) for name in EVALUATION_KEYS}
        values["run"] = None if self.run is None else self.run.as_dict()
        values["also_protocols"] = list(self.also_protocols)
        return {name: values[name] for name in self.keys()}

    def to_json(self) -> str:
        """The summary file's text."""
        return json.dumps(self.as_dict(), indent=2) + "\n"

    @classmethod
    def from_dict(cls, values: Any, where: str = "evaluation summary") -> "EvaluationSummary":
        """A summary from its JSON object: exactly the keys of a model's or of the baseline's summary (an unknown or a
        missing key is an error naming `where`), a known headline protocol and sensitivity protocols beside it."""
        if not isinstance(values, Mapping):
            raise GraspReproError(f"{where}: evaluation summary must be a JSON object, got {type(values).__name__}")
        run = values.get("run")
        baseline = isinstance(run, Mapping) and run.get("model") == BASELINE
        expected = BASELINE_KEYS if baseline else EVALUATION_KEYS
        missing = [k for k in expected if k not in values]
        unknown = sorted(set(values) - set(expected))
        if missing or unknown:
            found = [f"lacks {missing}" if missing else "", f"has unknown key(s) {unknown}" if unknown else ""]
            raise GraspReproError(f"{where}: {'baseline' if baseline else 'evaluation'} summary "
                                  f"{' and '.join(filter(None, found))} (written by another grasprepro version?)")
        summary = cls(
            run=None if run is None else RunIdentity.from_dict(run, f"{where}: run"),
            **{k: values[k] for k in expected if k not in ("run", "also_protocols")},
            also_protocols=tuple(values["also_protocols"]),
        )
        summary.check_protocols(where)
        return summary

    def check_protocols(self, where: str) -> None:
        """The headline protocol is known, and ``sensitivity`` holds exactly the others of ``also_protocols``."""
        if self.protocol not in PROTOCOLS:
            raise GraspReproError(f"{where}: evaluation summary's protocol must be one of {list(PROTOCOLS)}, "
                                  f"got {self.protocol!r}")
        extra = set(self.sensitivity)
        unknown = sorted(extra - set(PROTOCOLS)) + ([self.protocol] if self.protocol in extra else [])
        if unknown:
            raise GraspReproError(f"{where}: sensitivity names protocol(s) {unknown} (expected others of {list(PROTOCOLS)})")
        if extra != set(self.also_protocols):
            raise GraspReproError(f"{where}: sensitivity holds {sorted(extra)}, also_protocols names "
                                  f"{sorted(self.also_protocols)}")

    def protocol_results(self) -> list[tuple[str, str, dict]]:
        """(protocol, role, results) of the headline protocol, then of each one in ``sensitivity`` (PROTOCOLS order)."""
        return [(self.protocol, "headline", self.results)] + [(p, "sensitivity", self.sensitivity[p])
                                                              for p in PROTOCOLS if p in self.sensitivity]


def load_summary(path: str | Path) -> EvaluationSummary:
    """Read one summary file strictly (every error names the file)."""
    try:
        values = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise GraspReproError(f"{path}: cannot read evaluation summary ({error})") from None
    return EvaluationSummary.from_dict(values, str(path))
