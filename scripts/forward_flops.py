"""Print the forward-pass GFLOP of every model of a preset, at 224 px and at the model's own input size.

    python scripts/forward_flops.py config/paper.yaml > docs/flops/forward-gflop.txt

The figures are those `grasprepro cost` multiplies (grasprepro.models.flops.forward_gflop: torch's flop counter on
the meta device, a multiply-add counted as 2 FLOP, one image), for each model entry of the preset as
`grasprepro cost` builds it (ModelSpec.from_config with the training block's width) and, beside it, the released
variant of each GR-AttNet entry. A training step costs 3 times the forward pass (grasprepro.models.flops.TRAINING_FACTOR).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import torch
import yaml

from grasprepro.models.spec import ModelSpec
from grasprepro.models.flops import TRAINING_FACTOR, forward_gflop

ROOT = Path(__file__).resolve().parents[1]
SIZE = 224


def _commit() -> str:
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("preset", type=Path, help="a preset (config/*.yaml)")
    args = parser.parse_args(argv)
    config = yaml.safe_load(args.preset.read_text(encoding="utf-8"))
    training = config["training"]
    print(f"# python scripts/forward_flops.py {args.preset}")
    print(f"# grasprepro at {_commit()}, torch {torch.__version__}; GFLOP of one forward pass of one image "
          f"(grasprepro.models.flops.forward_gflop); a training step is {TRAINING_FACTOR:g}x")
    print(f"{'model':<32} {'architecture':<52} {'parameters':>11} {'GFLOP at 224':>13} {'input':>6} "
          f"{'GFLOP at input':>15}")
    for key, entry in config["models"].items():
        spec = ModelSpec.from_config(entry, training["width_mult"], f"models.{key}")
        size = entry.get("input_size", training["input_size"])
        print(f"{key:<32} {spec.label + f', width x{spec.width_mult:g}':<52} {spec.parameters():>11,} "
              f"{forward_gflop(spec, SIZE):>13.2f} {size:>6} {forward_gflop(spec, size):>15.2f}")
    released = {key: dict(entry, variant="released") for key, entry in config["models"].items()
                if entry["name"] == "grattnet" and entry.get("variant") != "released"}
    if released:
        print("# the same GR-AttNet entries as the released variant (3 residual blocks, zsliu0304/GR-AttNet's network.py)")
        for key, entry in released.items():
            spec = ModelSpec.from_config(entry, training["width_mult"], f"models.{key}")
            size = entry.get("input_size", training["input_size"])
            print(f"{key + ' (released)':<32} {spec.label + f', width x{spec.width_mult:g}':<52} {spec.parameters():>11,} "
                  f"{forward_gflop(spec, SIZE):>13.2f} {size:>6} {forward_gflop(spec, size):>15.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
