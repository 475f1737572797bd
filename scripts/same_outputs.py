"""Compare two results trees of one preset (e.g. before and after a refactor): byte for byte, apart from provenance.

usage: python scripts/same_outputs.py BASE_RESULTS NEW_RESULTS [--allow-part-header]

Masked before comparing: git commits (40 hex, optional ``+dirty``) and weights ids (``sha256:<hex>``: a checkpoint's
bytes hold the commit that wrote it). Skipped, and each skipped file named in the output with its reason: timing files,
benchmarks and logs (exempt: they measure the machine). Checkpoints (``.pt``) are compared by their loaded contents;
figures too: a PNG by its decoded pixels, a PDF by its bytes less its creation and modification dates. A figure drawn
from the timing files (``figures/timing.*``) counts as explained only when a timing-derived table differs too. The tables and the audit read the timing files, so their
timing columns (and the audit's timing rows) may differ; every other difference is reported and makes the exit
status 1. ``--allow-part-header`` accepts per-image CSVs whose only change is the header ``split`` -> ``part``, and
setup JSONs whose only change is their provenance block.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import pandas as pd

MASK = re.compile(rb"[0-9a-f]{40}(\+dirty)?|sha256:[0-9a-f]{8,64}")
PDF_DATES = re.compile(rb"/(CreationDate|ModDate) \(D:[^)]*\)")
SKIPPED = {"timing": "a timing file: it measures the machine", "benchmarks": "a benchmark: it measures the machine",
           "logs": "a log: it holds times and paths", ".snakemake": "the workflow engine's own state"}
#: Figures drawn from the timing files: a difference there is explained when a timing-derived table differs too.
TIMING_FIGURES = ("timing",)
TIMING_COLUMNS = {"timing_status", "timing_device", "timing_weights", "timing_invalid_reasons", "forward_ms",
                  "pipeline_ms", "reference_pipeline_ms", "gflop"}
AUDIT_TIMING_COLUMNS = {"reproduced", "why", "mismatches", "verdict_text"}
#: Files rendered from the CSV beside them (same folder, same name): a difference there counts as explained only
#: when that CSV differs in timing alone.
RENDERED = (".md", ".tex")
FIGURES = (".png", ".pdf")


def masked(data: bytes) -> bytes:
    return MASK.sub(b"X", data)


def skip_reason(rel: Path) -> str | None:
    """Why a file of a results tree is not compared (None: it is). The figures are all compared."""
    if rel.parts[0] == "figures":
        return None
    return next((reason for part in rel.parts for prefix, reason in SKIPPED.items() if part.startswith(prefix)), None)


def files(root: Path) -> tuple[set[Path], dict[Path, str]]:
    """The files of a tree that are compared, and those skipped with the reason for each."""
    compared, skipped = set(), {}
    for p in root.rglob("*"):
        if p.is_file():
            rel = p.relative_to(root)
            reason = skip_reason(rel)
            if reason is None:
                compared.add(rel)
            else:
                skipped[rel] = reason
    return compared, skipped


def same_figure(a: Path, b: Path) -> bool:
    """Two figures equal as pictures: a PNG's decoded pixels, a PDF's bytes less its dates."""
    if a.suffix == ".png":
        import cv2
        import numpy as np

        x, y = (cv2.imread(str(p), cv2.IMREAD_UNCHANGED) for p in (a, b))
        return x is not None and y is not None and x.shape == y.shape and bool(np.array_equal(x, y))
    return PDF_DATES.sub(b"", a.read_bytes()) == PDF_DATES.sub(b"", b.read_bytes())


def same_checkpoint(a: Path, b: Path) -> bool:
    import torch

    def equal(x, y) -> bool:
        if isinstance(x, torch.Tensor):
            return isinstance(y, torch.Tensor) and x.dtype == y.dtype and x.shape == y.shape and torch.equal(x, y)
        if isinstance(x, dict):
            return isinstance(y, dict) and set(x) == set(y) and all(equal(x[k], y[k]) for k in x if k != "git_commit")
        if isinstance(x, (list, tuple)):
            return type(x) is type(y) and len(x) == len(y) and all(map(equal, x, y))
        if isinstance(x, str) and isinstance(y, str):
            return masked(x.encode()) == masked(y.encode())
        return x == y
    return equal(torch.load(a, weights_only=False), torch.load(b, weights_only=False))


def timing_only(rel: Path, a: Path, b: Path) -> bool:
    """A table or the audit whose differences all lie in what it read from the timing files."""
    fa, fb = (pd.read_csv(p, dtype=str).fillna("").map(lambda s: masked(s.encode()).decode()) for p in (a, b))
    if len(fa) != len(fb):
        return False
    shared = [c for c in fa.columns if c in fb.columns]
    changed = {c for c in shared if (fa[c] != fb[c]).any()} | (set(fa.columns) ^ set(fb.columns))
    if rel.name == "audit.csv":
        rows = fa.index[(fa[shared] != fb[shared]).any(axis=1)]
        return changed <= AUDIT_TIMING_COLUMNS and all(".time" in fa["claim_id"][i] or "latency" in fa["claim_id"][i]
                                                       for i in rows)
    return changed <= TIMING_COLUMNS


def part_header_only(a: Path, b: Path) -> bool:
    la, lb = masked(a.read_bytes()).split(b"\n"), masked(b.read_bytes()).split(b"\n")
    return la[1:] == lb[1:] and [b"part" if c == b"split" else c for c in la[0].split(b",")] == lb[0].split(b",")


def provenance_only(a: Path, b: Path) -> bool:
    ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
    for key in ("provenance", "run_provenance"):
        ja.pop(key, None), jb.pop(key, None)
    return ja == jb


def rendered_from(rel: Path, known: set[Path]) -> Path | None:
    """The CSV a Markdown or LaTeX file is rendered from (``audit.md`` from ``audit.csv``), if there is one."""
    source = rel.with_suffix(".csv")
    return source if source in known else None


def compare(base: Path, new: Path, allow_part_header: bool = False) -> list[str]:
    """One line per difference that is not explained by provenance or timing; prints what it skipped and explained."""
    found, explained = [], {"timing-derived": [], "part header": [], "setup provenance": [], "rendered": [],
                            "timing figure": []}
    timing_csvs: set[Path] = set()
    (a, skipped_a), (b, skipped_b) = files(base), files(new)
    found += [f"only in {base}: {rel}" for rel in sorted(a - b)] + [f"only in {new}: {rel}" for rel in sorted(b - a)]
    for rel in sorted(a & b, key=lambda r: (r.suffix in FIGURES, r.suffix in RENDERED, str(r))):  # figures last
        x, y = base / rel, new / rel
        if rel.suffix == ".pt":
            if not same_checkpoint(x, y):
                found.append(f"differs: {rel}")
            continue
        if rel.suffix in FIGURES:
            if same_figure(x, y):
                continue
            if rel.stem in TIMING_FIGURES and timing_csvs:
                explained["timing figure"].append(rel)
            else:
                found.append(f"differs: {rel}")
            continue
        if masked(x.read_bytes()) == masked(y.read_bytes()):
            continue
        if rel.suffix == ".csv" and rel.parts[0] != "train" and rel.parts[0] != "baseline" and timing_only(rel, x, y):
            explained["timing-derived"].append(rel)
            timing_csvs.add(rel)
        elif allow_part_header and rel.suffix == ".csv" and rel.name.startswith("eval-") and part_header_only(x, y):
            explained["part header"].append(rel)
        elif allow_part_header and rel.name.endswith(".setup.json") and provenance_only(x, y):
            explained["setup provenance"].append(rel)
        elif rel.suffix in RENDERED and rendered_from(rel, a & b) in timing_csvs:
            explained["rendered"].append(rel)
        else:
            found.append(f"differs: {rel}")
    n_figures = sum(rel.suffix in FIGURES for rel in a & b)
    print(f"{len(a & b)} files compared ({n_figures} figures); explained: "
          + ", ".join(f"{k} {len(v)}" for k, v in explained.items()))
    for why, rels in explained.items():
        for rel in rels:
            print(f"explained ({why}): {rel}")
    for rel, reason in sorted({**skipped_a, **skipped_b}.items()):
        where = "both" if rel in skipped_a and rel in skipped_b else (str(base) if rel in skipped_a else str(new))
        print(f"skipped ({reason}; in {where}): {rel}")
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--allow-part-header", action="store_true")
    args = parser.parse_args(argv)
    found = compare(args.base, args.new, args.allow_part_header)
    print("\n".join(found) if found else "same outputs (apart from provenance and timing)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
