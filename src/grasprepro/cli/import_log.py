"""`grasprepro import-log`: a released training log (its .log or its .csv) as a JSON record the audit reads."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    from grasprepro.report.evidence.log_record import READERS

    p = subparsers.add_parser("import-log", help="read a released training log strictly into a JSON record (epochs, "
                              "sha256, source, device, protocol facts)")
    p.add_argument("--from", dest="reader", required=True, choices=READERS, help="whose log format the file is")
    p.add_argument("file", type=Path, help="the log: train.log or train.csv (the suffix says which)")
    p.add_argument("--source", required=True,
                   help="where the file is public: OWNER/REPO@COMMIT:PATH (PATH's folder names the run's kernels)")
    p.add_argument("--facts", type=Path, default=None,
                   help="what the repository's scripts establish (paper_tables/released/grattnet-scripts.yaml); needs "
                        "--script for each script it pins")
    p.add_argument("--script", action="append", default=[], metavar="NAME=PATH",
                   help="a script of the facts file as it is at the source's commit, e.g. train.py=/tmp/train.py")
    p.add_argument("--listing", type=Path, default=None,
                   help="the repository's file list at the commit (git ls-tree -r --name-only COMMIT): the checkpoints "
                        "the run's folder lists must be ones the log saved")
    p.add_argument("--same-as", type=Path, default=None,
                   help="another record of the same run (its other format): an error unless the epochs agree")
    p.add_argument("--out", type=Path, required=True, help="the JSON record to write")
    p.set_defaults(func=run)


def _scripts(items: list[str]) -> dict[str, Path]:
    from grasprepro import GraspReproError

    scripts = {}
    for item in items:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            raise GraspReproError(f"--script: expected NAME=PATH, got {item!r}")
        scripts[name] = Path(path)
    return scripts


def run(args: argparse.Namespace) -> int:
    from grasprepro.report.evidence.log_record import import_log

    print(import_log(args.reader, args.file, args.source, args.out, args.facts, _scripts(args.script), args.listing,
                     args.same_as))
    return 0
