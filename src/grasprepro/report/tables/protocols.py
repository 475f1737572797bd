"""The protocol sensitivity table: each model under every evaluation protocol, the label-free crop beside the crops
that know the labels."""

from __future__ import annotations

import pandas as pd

from grasprepro.report.results import LoadedResults
from grasprepro.report.tables.rows import LABEL_FREE, SENSITIVITY_KEYS, accuracy_columns, accuracy_row, dataset_cell
from grasprepro.report.tables.table import Column, PaperTable, not_run_row, rows_frame, status_or


PROTOCOL_WORDS = {"public": "public (crop on the ground truth)", "exact": "exact (crop on the ground truth)",
                  LABEL_FREE: "foreground (label-free crop)"}


def protocol_sensitivity_table(results: LoadedResults) -> PaperTable:
    """Every group under its headline evaluation protocol and under each protocol reported beside it."""
    rows = []
    extra = results.sensitivity_protocols
    for group in results.protocols.to_dict("records"):
        rows.append(dict(accuracy_row(group), role="headline"))
        if extra.empty:
            continue
        same = (extra[SENSITIVITY_KEYS] == pd.Series({k: group[k] for k in SENSITIVITY_KEYS})).all(axis=1)
        rows += [dict(accuracy_row(g), role="sensitivity") for g in extra[same].to_dict("records")]
    if not rows:
        rows = [not_run_row(protocol="", role="no evaluation")]
    columns = [
        Column("data", lambda r: r["data"]),
        Column("scored on", status_or(dataset_cell)),
        Column("split", lambda r: r.get("split", "")),
        Column("model", lambda r: r.get("architecture", "")),
        Column("protocol", lambda r: PROTOCOL_WORDS.get(r["protocol"], r["protocol"])),
        Column("role", lambda r: r["role"]),
        *[Column(c.header, status_or(c.render), c.reproduced) for c in accuracy_columns(["val_best", "test_best"])],
    ]
    note = ("Evaluation protocols: 'public' reproduces the public loaders (scikit-image's anti-aliased resize, ground-truth "
            "corners cast to int, the raster IoU); 'exact' is float geometry with the exact polygon IoU; both centre "
            "the crop on the ground truth. 'foreground' is 'exact' with a label-free crop: centred on the depth "
            "foreground's centroid, or the image centre when none. The headline protocol is the one every other table shows."
            + ("" if not extra.empty else " This preset evaluates one protocol only (evaluation.also_protocols is empty)."))
    return PaperTable("protocol_sensitivity", "Protocol sensitivity: the same checkpoints under each evaluation protocol.",
                      rows_frame(rows), tuple(columns), (note,))
