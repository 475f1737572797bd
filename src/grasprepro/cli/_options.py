"""Options shared by several subcommands: the model spec, JSON blocks of the config, dataset records."""

from __future__ import annotations

import argparse
import json
from typing import Any

from grasprepro import GraspReproError
from grasprepro.models.spec import ARCHITECTURES


def add_model_options(parser: argparse.ArgumentParser, required: bool = True) -> None:
    """``--model-spec JSON`` (what the workflow passes) or ``--model NAME`` with its options (by hand)."""
    group = parser.add_argument_group("model (give --model-spec, or --model with its options)")
    group.add_argument("--model-spec", default=None, help="the architecture as JSON, e.g. the config entry's spec")
    group.add_argument("--model", default=None, help=f"architecture by name: {', '.join(ARCHITECTURES)}")
    group.add_argument("--kernels", default=None, help="GR-AttNet attention kernels, e.g. 3,7 (default 3,7)")
    group.add_argument("--variant", default=None, help="GR-AttNet: paper (default) or released")
    group.add_argument("--gate", default=None, help="GR-AttNet: softmax (default) or sigmoid")
    group.add_argument("--width-mult", default=None, help="scale every channel width (default 1.0)")
    parser.set_defaults(_model_required=required)


def parse_kernels(text: str) -> tuple[int, ...]:
    """"3,7" -> (3, 7); anything that is not comma-separated integers is an error."""
    try:
        return tuple(int(part.strip()) for part in text.split(","))
    except ValueError:
        raise GraspReproError(f"--kernels must be comma-separated integers such as 3,7, got {text!r}") from None


def parse_width_mult(text: str) -> float:
    """"0.25" -> 0.25; a non-number is an error (the spec checks the range)."""
    try:
        return float(text)
    except ValueError:
        raise GraspReproError(f"--width-mult must be a number > 0, got {text!r}") from None


def model_spec_from_args(args: argparse.Namespace):
    """The ModelSpec the options give, or None when none is given and none is required."""
    from grasprepro.models.spec import ModelSpec

    by_hand = [o for o in ("model", "kernels", "variant", "gate", "width_mult") if getattr(args, o) is not None]
    if args.model_spec is not None:
        if by_hand:
            raise GraspReproError(f"--model-spec fixes the architecture: drop --{by_hand[0].replace('_', '-')}")
        return ModelSpec.from_json(args.model_spec)
    if args.model is None:
        if by_hand:
            raise GraspReproError("--kernels/--variant/--gate/--width-mult need --model")
        if args._model_required:
            raise GraspReproError(f"give --model-spec JSON or --model {'|'.join(ARCHITECTURES)}")
        return None
    return ModelSpec(args.model, None if args.kernels is None else parse_kernels(args.kernels), args.variant, args.gate,
                     1.0 if args.width_mult is None else parse_width_mult(args.width_mult))


def json_block(text: str, option: str) -> Any:
    """A JSON option's value; invalid JSON is an error naming the option."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{option}: not valid JSON ({error})") from None
