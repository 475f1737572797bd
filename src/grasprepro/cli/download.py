"""`grasprepro download`: fetch and verify a dataset of the manifest, or one file by URL."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.data.download import acquire_with_marker, fetch
from grasprepro.layout import MANIFEST_FILE


def _md5(text: str) -> str:
    if not re.fullmatch(r"[0-9a-fA-F]{32}", text):
        raise argparse.ArgumentTypeError(f"not an md5 (32 hex digits): {text!r}")
    return text.lower()


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `download` subcommand."""
    parser = subparsers.add_parser(
        "download",
        help="download and verify a dataset (or one file)",
        description="Download, extract and verify a dataset listed in the manifest, "
        "or download one file by URL and verify its md5.",
    )
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--dataset", metavar="NAME", help="dataset name in the manifest")
    what.add_argument("--url", help="download this one file (needs --md5 and --out)")
    parser.add_argument("--manifest", type=Path, default=Path(MANIFEST_FILE), help="datasets manifest")
    parser.add_argument("--resources", type=Path, default=Path("resources"), help="resources folder")
    parser.add_argument("--md5", type=_md5, help="expected md5 of the file given by --url")
    parser.add_argument("--out", type=Path, help="where to put the file given by --url")
    parser.add_argument("--size", type=int, help="expected size in bytes of the file given by --url")
    parser.add_argument("--timeout", type=float, default=30, help="socket timeout in seconds (default 30)")
    parser.add_argument("--retries", type=int, default=4, help="retries after the first try (default 4)")
    parser.add_argument("--marker", type=Path, help="with --dataset: write this file once the layout is verified")
    parser.add_argument("--subset", action="store_true",
                        help="with --dataset: the preset runs on a subset (datasets.<name>.subset: true): verify the "
                        "layout's structure and companions, not the manifest's counts (the dataset record checks the "
                        "preset's own expected counts)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handle `grasprepro download`; print the resulting path (and, for a dataset, the images found)."""
    if args.url is not None:
        if args.md5 is None or args.out is None:
            raise GraspReproError("--url needs --md5 and --out")
        path = fetch(args.url, args.out, args.md5, size=args.size, timeout=args.timeout, retries=args.retries)
    else:
        path = acquire_with_marker(args.manifest, args.dataset, args.resources, args.timeout, args.retries, args.marker,
                                   args.subset)
    print(path)
    return 0
