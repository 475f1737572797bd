"""`grasprepro object-list`: the Cornell object list's counts and a preset's splits on it, as a JSON record."""

from __future__ import annotations

import argparse
from pathlib import Path

from grasprepro.layout import MANIFEST_FILE


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("object-list", help="read a Cornell object list (cgd_objects.txt) strictly: images, "
                              "objects, rectangles, and a preset's splits computed on it")
    p.add_argument("file", type=Path, help="the object list (cgd_objects.txt)")
    p.add_argument("--source", required=True, help="where the file is public: OWNER/REPO@COMMIT:PATH")
    p.add_argument("--manifest", type=Path, default=Path(MANIFEST_FILE),
                   help="datasets manifest that pins the file's sha256 (a file entry of the same name)")
    p.add_argument("--config", type=Path, required=True, help="the preset whose splits to compute (its 'splits' block)")
    p.add_argument("--split", action="append", required=True, help="a split of the preset, e.g. object-5fold (repeat)")
    p.add_argument("--out", type=Path, required=True, help="the JSON record to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from grasprepro.report.evidence.object_list import import_object_list

    print("\n".join(import_object_list(args.file, args.source, args.manifest, args.config, args.split, args.out)))
    return 0
