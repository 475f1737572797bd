"""Options shared by several subcommands: the model spec, JSON blocks of the config, dataset records."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from grasprepro import GraspReproError
from grasprepro.models.spec import ARCHITECTURES, SPEC_KEYS


def add_model_options(parser: argparse.ArgumentParser, required: bool = True) -> None:
    """``--model-spec JSON``: the one way a command is told the architecture (a ModelSpec's keys)."""
    parser.add_argument("--model-spec", default=None, required=required,
                        help=f"the architecture as JSON with keys {', '.join(SPEC_KEYS)} (all but name optional), "
                             f"e.g. '{{\"name\": \"grattnet\", \"kernels\": [3, 7]}}'; name: {', '.join(ARCHITECTURES)}")


def model_spec_from_args(args: argparse.Namespace):
    """The ModelSpec of ``--model-spec``, or None when it is not given (and not required)."""
    from grasprepro.models.spec import ModelSpec

    return None if args.model_spec is None else ModelSpec.from_json(args.model_spec)


def json_block(text: str, option: str) -> Any:
    """A JSON option's value; invalid JSON is an error naming the option."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{option}: not valid JSON ({error})") from None


def add_released_options(parser: argparse.ArgumentParser) -> None:
    """``--released-logs`` and ``--object-list``: the records of the paper's released evidence the audit reads."""
    parser.add_argument("--released-logs", type=Path, nargs="*", default=[],
                        help="records of the authors' released training logs (grasprepro import-log; committed: "
                             "paper_tables/released/logs/*.json)")
    parser.add_argument("--object-list", type=Path, default=None,
                        help="the record of the Cornell object list (grasprepro object-list; committed: "
                             "paper_tables/released/cgd_objects.json)")
