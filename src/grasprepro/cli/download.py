"""`grasprepro download`: fetch and verify a dataset of the manifest, or one file by URL."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.data.download import acquire_dataset, fetch, load_manifest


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
    parser.add_argument("--manifest", type=Path, default=Path("config/datasets.yaml"), help="datasets manifest")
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


def _marker_text(name: str, target: Path, images: int | None, manual: list[tuple[Path, bool, str]],
                 subset: bool = False) -> str:
    """The marker written once a dataset's layout is verified: name, files and images found, files placed by hand."""
    files = sum(1 for p in Path(target).rglob("*") if p.is_file())
    counted = "not counted (the manifest names no format)" if images is None else str(images)
    verified = "verified (structure only: a subset, counts not checked)" if subset else "verified"
    lines = [f"dataset: {name}", f"layout: {verified}", f"files: {files}", f"images: {counted}"]
    lines += [f"manual file: {path} ({'present' if present else 'absent'})" for path, present, _ in manual]
    return "\n".join(lines) + "\n"


def _dataset(args: argparse.Namespace) -> Path:
    """Acquire one dataset of the manifest; report the images found and the files placed by hand."""
    from grasprepro.data.download import count_images, manual_files

    manifest = load_manifest(args.manifest)
    path = acquire_dataset(manifest, args.dataset, args.resources, timeout=args.timeout, retries=args.retries,
                           subset=args.subset)
    dataset = manifest["datasets"][args.dataset]
    images = count_images(dataset, path)
    manual = manual_files(dataset, path)
    for where, present, instructions in manual:
        if not present:
            print(f"note: {where} is absent (placed by hand; only some steps need it): {instructions}", file=sys.stderr)
    if args.marker is not None:
        from grasprepro.atomic import write_text_atomic

        write_text_atomic(args.marker, _marker_text(args.dataset, path, images, manual, args.subset))
    print(f"images: {'not counted' if images is None else images}", file=sys.stderr)
    return path


def run(args: argparse.Namespace) -> int:
    """Handle `grasprepro download`; print the resulting path (and, for a dataset, the images found)."""
    if args.url is not None:
        if args.md5 is None or args.out is None:
            raise GraspReproError("--url needs --md5 and --out")
        path = fetch(args.url, args.out, args.md5, size=args.size, timeout=args.timeout, retries=args.retries)
    else:
        path = _dataset(args)
    print(path)
    return 0
