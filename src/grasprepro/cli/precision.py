"""`grasprepro precision`: what `bf16: auto` chooses on this machine, and the evidence (flags, measured probe)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("precision", help="what bf16: auto chooses here, with the CPU flags and a measured probe",
                              description=__doc__.splitlines()[0])
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    p.add_argument("--probe", action="store_true", help="also time the probe where the flags alone decide (AVX2)")
    p.add_argument("--out", default=None, help="also write the record as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import json

    from grasprepro.atomic import write_text_atomic
    from grasprepro.models.precision import precision_record

    record = precision_record(args.device, args.probe)
    print(f"{record['cpu']}: {record['auto']}")
    if "probe_ratio" in record:
        print(f"probe: bf16 autocast takes {record['probe_ratio']:.1f}x the float32 time of one 32-channel 3x3 convolution")
    if args.out:
        write_text_atomic(args.out, json.dumps(record, indent=2) + "\n")
    return 0
