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
    from grasprepro import GraspReproError
    from grasprepro.report.evidence.grattnet_log import read_training_log
    from grasprepro.report.evidence.log_record import (
        Source,
        epochs_differ,
        listed_checkpoints,
        load_log_record,
        log_facts,
        record_of,
        write_log_record,
    )
    from grasprepro.report.evidence.scripts import script_facts
    from grasprepro.provenance import file_sha256

    source = Source.parse(args.source)
    if (args.facts is None) != (not args.script):
        raise GraspReproError("--facts and --script go together: the facts are checked against the scripts")
    log = read_training_log(args.file)
    facts = log_facts(log)
    if args.listing is not None:
        try:
            listing = args.listing.read_text(encoding="utf-8").splitlines()
        except OSError as error:
            raise GraspReproError(f"{args.listing}: cannot read the file list ({error.strerror})") from None
        facts.append(listed_checkpoints(log, listing, source, str(args.listing)))
    if args.facts is not None:
        facts += script_facts(args.facts, _scripts(args.script), source.commit)
    record = record_of(log, args.reader, source, file_sha256(args.file), args.file.stat().st_size, facts)
    if args.same_as is not None:
        other = load_log_record(args.same_as)
        differs = epochs_differ(other.epochs, log.epochs)
        if differs:
            raise GraspReproError(f"{args.file}: its epochs differ from {args.same_as} ({other.source.label}): {differs}")
    write_log_record(record, args.out)
    last = log.epochs[-1]
    same = f"; the same epochs as {args.same_as}" if args.same_as is not None else ""
    print(f"import-log: {args.file}: {len(log.epochs)} epochs on {log.device}, n = {last.val_n} validation images, "
          f"{len(facts)} facts{same} -> {args.out}")
    return 0
