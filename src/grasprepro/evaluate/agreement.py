"""Image-by-image agreement of two per-image verdict files (e.g. grasprepro's and another code's).

`ours` is a per-image CSV written by ``grasprepro evaluate`` (columns ``image_id``, ``protocol``,
``correct``); `theirs` any CSV with ``image_id`` and a boolean verdict column. Both must name the same
images; each protocol in `ours` is compared with `theirs` on every image.
"""

from __future__ import annotations

import os

import pandas as pd

from grasprepro import GraspReproError

BOOLEANS = {"true": True, "false": False, "1": True, "0": False}


def _verdicts(frame: pd.DataFrame, column: str, path: str) -> pd.Series:
    for needed in ("image_id", column):
        if needed not in frame.columns:
            raise GraspReproError(f"{path}: no column {needed!r}")
    values = frame[column].map(lambda v: BOOLEANS.get(str(v).strip().lower()))
    if values.isna().any():
        i = int(values.isna().to_numpy().argmax())
        raise GraspReproError(f"{path}: line {i + 2}: column {column!r}: expected True or False, got {frame[column].iloc[i]!r}")
    if frame["image_id"].duplicated().any():
        raise GraspReproError(f"{path}: image {frame['image_id'][frame['image_id'].duplicated()].iloc[0]!r} appears twice")
    return pd.Series(values.to_numpy(dtype=bool), index=frame["image_id"].astype(str))


def compare_verdicts(ours: str | os.PathLike, theirs: str | os.PathLike, their_column: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(per protocol: n, ours correct, theirs correct, images that differ; the per-image table of both verdicts)."""
    mine = pd.read_csv(ours, keep_default_na=False)
    other = _verdicts(pd.read_csv(theirs, keep_default_na=False), their_column, str(theirs))
    if "protocol" not in mine.columns:
        raise GraspReproError(f"{ours}: no column 'protocol' (not written by `grasprepro evaluate`?)")
    rows, images = [], []
    for protocol, group in mine.groupby("protocol", sort=False):
        verdict = _verdicts(group.reset_index(drop=True), "correct", f"{ours} (protocol {protocol})")
        missing = sorted(set(other.index) ^ set(verdict.index))
        if missing:
            raise GraspReproError(f"{ours} and {theirs} name different images, e.g. {missing[0]!r}")
        other_aligned = other.reindex(verdict.index)
        differ = verdict != other_aligned
        rows.append({"protocol": protocol, "n": len(verdict), "correct_ours": int(verdict.sum()),
                     "correct_theirs": int(other_aligned.sum()), "differ": int(differ.sum())})
        images.append(pd.DataFrame({"image_id": verdict.index, "protocol": protocol, "ours": verdict.to_numpy(),
                                    "theirs": other_aligned.to_numpy(), "same": ~differ.to_numpy()}))
    return pd.DataFrame(rows), pd.concat(images, ignore_index=True)


def agreement_report(ours: str | os.PathLike, theirs: str | os.PathLike, their_column: str,
                     out: str | os.PathLike | None = None) -> str:
    """``grasprepro agreement``: :func:`compare_verdicts`, both verdicts per image written to `out` when given; returns
    the summary as text."""
    from grasprepro.atomic import atomic_path

    summary, images = compare_verdicts(ours, theirs, their_column)
    if out:
        with atomic_path(out) as tmp:
            images.to_csv(tmp, index=False)
    return summary.to_string(index=False)
