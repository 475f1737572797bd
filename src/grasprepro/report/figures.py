"""The paper's figures from the workflow's results (matplotlib, Agg, PNG and PDF).

- ``accuracy_kernels``: GR-AttNet accuracy per kernel pair, per dataset format, for the
  paper's protocol (best-on-val on val), the last epoch and the held-out test part,
  with ± std over runs as error bars and the claimed values as stars;
- ``timing``: time per image per model, forward pass (kernel time) against the whole
  pipeline and the public code's loop, with the claimed times;
- ``simulation``: simulated grasp success per number of objects with Wilson whiskers,
  beside the paper's intervals;
- ``training_curves``: validation accuracy per epoch of every run, its best epoch marked
  (the checkpoint the paper's protocol reports) and that checkpoint's held-out test
  accuracy as a dashed line, so the selection on the validation fold is visible.

Every figure built on synthetic data carries "SYNTHETIC DATA" in its title and a banner.
A figure whose inputs a preset did not produce says "not run in this preset".
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from grasprepro.atomic import atomic_path  # noqa: E402
from grasprepro.data.formats import FORMATS as DATASET_FORMATS  # noqa: E402
from grasprepro.layout import FIGURE, FIGURE_FORMATS, FIGURE_NAMES  # noqa: E402
from grasprepro.models.spec import ModelSpec  # noqa: E402
from grasprepro.paper.claims import (
    CLAIM_FORMATS,  # noqa: E402
    Claim,  # noqa: E402
)
from grasprepro.report.audit.data_backed import NOT_RUN, claim_matches, spec_of  # noqa: E402
from grasprepro.report.results import ARCHITECTURE_ORDER, LoadedResults  # noqa: E402

DATASET_OF_FORMAT = {fmt: name for name, fmt in CLAIM_FORMATS.items()}

SYNTHETIC_BANNER = "SYNTHETIC DATA: shows the pipeline runs; not a reproduction of the paper's numbers"
PROTOCOL_STYLE = {
    "val_best": ("best-on-val, val (paper protocol)", "tab:blue"),
    "val_last": ("last epoch, val", "tab:orange"),
    "test_best": ("best-on-val, held-out test", "tab:green"),
}
TIMING_STYLE = {
    "forward_ms_median": ("forward pass (kernel time)", "tab:blue"),
    "pipeline_ms_median": ("harness pipeline", "tab:orange"),
    "reference_pipeline_ms_median": ("re-implemented public loop", "tab:red"),
    "fast_pipeline_ms_median": ("bf16 pipeline", "tab:green"),
}


REHEARSAL_BANNER = "REHEARSAL (synthetic stand-ins, minimal budgets): it shows the protocol runs, not the paper's numbers"


def _title(text: str, synthetic: bool) -> str:
    return f"SYNTHETIC DATA — {text}" if synthetic else text


def _banner(fig: Figure, synthetic: bool) -> None:
    if synthetic:
        fig.text(0.5, -0.01, SYNTHETIC_BANNER, ha="center", va="top", color="crimson", fontsize=9, weight="bold")


def message_figure(title: str, message: str) -> Figure:
    """A figure that states why there is nothing to plot."""
    fig = Figure(figsize=(6, 3))
    ax = fig.add_subplot()
    ax.axis("off")
    ax.set_title(title)
    ax.text(0.5, 0.5, message, ha="center", va="center", fontsize=12, wrap=True, transform=ax.transAxes)
    return fig


def save_figure(fig: Figure, root: str | Path, name: str) -> list[Path]:
    """Write the figure in each of FIGURE_FORMATS under the results folder `root` (:data:`grasprepro.layout.FIGURE`:
    ``figures/<name>.<format>``), atomically (PDF without a creation date, so reruns match)."""
    paths = []
    for fmt in FIGURE_FORMATS:
        path = Path(root) / FIGURE.format(name=name, format=fmt)
        metadata = {"CreationDate": None} if fmt == "pdf" else None
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=120, bbox_inches="tight", metadata=metadata)
        paths.append(path)
    return paths


def _err(values: pd.Series) -> np.ndarray:
    return np.nan_to_num(values.to_numpy(dtype=float), nan=0.0)


def accuracy_kernels_figure(results: LoadedResults, claims: Sequence[Claim]) -> Figure:
    """Grouped bars per GR-AttNet kernel pair, one panel per dataset format."""
    p = results.protocols
    part = p[(p["architecture"] == "grattnet") & ~p["transfer"]]
    title = "GR-AttNet accuracy per attention kernel pair"
    if part.empty:
        return message_figure(title, f"no GR-AttNet runs: {NOT_RUN}")
    synthetic = bool(part["synthetic"].any())
    formats = [f for f in DATASET_FORMATS if (part["eval_format"] == f).any()]
    fig = Figure(figsize=(5.5 * len(formats), 4.5), layout="constrained")
    axes = fig.subplots(1, len(formats), squeeze=False)[0]
    width = 0.8 / len(PROTOCOL_STYLE)
    for ax, fmt in zip(axes, formats):
        groups = part[part["eval_format"] == fmt].reset_index(drop=True)
        x = np.arange(len(groups))
        for i, (protocol, (label, colour)) in enumerate(PROTOCOL_STYLE.items()):
            ax.bar(x + (i - 1) * width, groups[f"{protocol}_mean_pct"], width, yerr=_err(groups[f"{protocol}_std_pct"]),
                   capsize=3, label=label, color=colour)
        for j, group in groups.iterrows():
            spec = spec_of(group.to_dict())
            for claim in [c for c in claims if "accuracy" in c.checks and c.table == "Table 2"
                          and c.dataset == DATASET_OF_FORMAT[fmt] and claim_matches(c, spec)]:
                if claim.claimed is not None:
                    ax.plot(j - width, claim.claimed, marker="*", color="black", markersize=11, linestyle="none",
                            label="claimed (paper)" if j == 0 else None)
        several = groups["eval_dataset"].nunique() > 1
        kernels = [spec_of(g).kernels_label for g in groups.to_dict("records")]
        ax.set_xticks(x, [f"{k}\n{m} split" + (f"\n{d}" if several else "")
                          for k, d, m in zip(kernels, groups["eval_dataset"], groups["split_mode"])], fontsize=8)
        ax.set_ylim(0, 105)
        ax.set_ylabel("accuracy, % (mean ± std over runs)")
        ax.set_title(f"{fmt} format: {', '.join(sorted(set(groups['eval_dataset'])))}", fontsize=10)
    handles, labels = [], []
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    axes[-1].legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.suptitle(_title(title, synthetic))
    _banner(fig, synthetic)
    return fig


def timing_figure(results: LoadedResults, claims: Sequence[Claim]) -> Figure:
    """Kernel time against pipeline time per model (log scale), claimed times as stars."""
    t = results.timing
    title = "Time per image: forward pass against the whole pipeline"
    if t.empty:
        return message_figure(title, f"no timing files: {NOT_RUN}")
    keys = [k for k in TIMING_STYLE if k in t.columns and t[k].notna().any()]
    fig = Figure(figsize=(max(6.0, 2.2 * len(t)), 4.5), layout="constrained")
    ax = fig.add_subplot()
    x = np.arange(len(t))
    width = 0.8 / len(keys)
    for i, key in enumerate(keys):
        label, colour = TIMING_STYLE[key]
        p90_key = key.replace("_median", "_p90")
        upper = (t[p90_key] - t[key]).clip(lower=0) if p90_key in t.columns else pd.Series(np.nan, index=t.index)
        yerr = None if upper.isna().all() else np.vstack([np.zeros(len(t)), _err(upper)])
        ax.bar(x + (i - (len(keys) - 1) / 2) * width, t[key], width, yerr=yerr, capsize=3, label=label, color=colour)
    starred = False
    for j, (spec_json, images_format) in enumerate(zip(t["model_spec"], t["images_format"])):
        spec = ModelSpec.from_dict(json.loads(spec_json), "timing: model_spec")
        for claim in [c for c in claims if "timing" in c.checks and claim_matches(c, spec)
                      and CLAIM_FORMATS.get(c.dataset, images_format) == images_format]:
            if claim.claimed is None or claim.bound is not None:
                continue
            offset = -(len(keys) - 1) / 2 * width if claim.measures == "kernel" else (len(keys) - 1) / 2 * width
            ax.plot(j + offset, claim.claimed, marker="*", color="black", markersize=11, linestyle="none",
                    label=None if starred else "claimed (paper, other hardware)")
            ax.annotate(f"{claim.claimed:g}", (j + offset, claim.claimed), textcoords="offset points", xytext=(6, 0),
                        fontsize=7)
            starred = True
    devices = ", ".join(sorted(set(t["device_name"] + " (" + t["device"] + ", " + t["dtype"] + ")")))
    ax.set_xticks(x, [f"{m}\n{d or 'bench images'}" + ("" if trained else "\n(untrained)")
                      for m, d, trained in zip(t["model"], t["dataset"], t["trained"])], fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("ms per image (median; whisker to p90)")
    ax.legend(fontsize=7)
    synthetic = bool(t["synthetic"].any())
    ax.set_title(_title(f"{title}\nmeasured on {devices}", synthetic), fontsize=10)
    _banner(fig, synthetic)
    return fig


def simulation_figure(results: LoadedResults, claims: Sequence[Claim]) -> Figure:
    """Success rate per number of objects with Wilson 95% whiskers, and the paper's intervals beside."""
    sim = results.simulation
    title = "Simulated grasp success per number of objects"
    if sim is None or sim.empty:
        return message_figure(title, f"no simulation summary: {NOT_RUN}")
    synthetic = bool(sim["prov_synthetic"].any())
    fig = Figure(figsize=(6.5, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for policy, part in sim.groupby("policy", sort=True):
        rate = part["success_rate_pct"].to_numpy(float)
        yerr = np.vstack([rate - part["ci95_lo_pct"].to_numpy(float), part["ci95_hi_pct"].to_numpy(float) - rate])
        label = f"this run, policy {policy}" + (" (synthetic-trained)" if part["prov_synthetic"].any() else "")
        ax.errorbar(part["objects"], rate, yerr=yerr, fmt="o-", capsize=4, label=label + " (Wilson 95%)")
    claimed = [c for c in claims if "simulation" in c.checks and c.objects and c.interval is not None]
    if claimed:
        objects = np.array([c.objects for c in claimed], dtype=float) + 0.25
        lo = np.array([c.interval[0] for c in claimed])
        hi = np.array([c.interval[1] for c in claimed])
        centre = np.array([c.claimed if c.claimed is not None else (a + b) / 2 for c, a, b in zip(claimed, lo, hi)])
        ax.errorbar(objects, centre, yerr=np.vstack([centre - lo, hi - centre]), fmt="s", color="grey", capsize=4,
                    label="paper's printed 95% CI (midpoint where no rate is printed)")
    ax.set_xlabel("objects per trial")
    ax.set_ylabel("success, %")
    ax.set_ylim(0, 105)
    ax.set_xticks(sorted(set(sim["objects"]) | {c.objects for c in claimed}))
    ax.legend(fontsize=7)
    ax.set_title(_title(title, synthetic), fontsize=10)
    _banner(fig, synthetic)
    return fig


def _test_accuracy(results: LoadedResults, dataset: str, split: str, model: str, fold: int, seed: int) -> float:
    a = results.accuracy
    match = a[(a["train_dataset"] == dataset) & (a["eval_dataset"] == dataset) & (a["split"] == split)
              & (a["model"] == model) & (a["fold"] == fold) & (a["seed"] == seed) & (a["checkpoint"] == "best")
              & (a["part"] == "test")]
    return 100.0 * float(match["accuracy"].iloc[0]) if len(match) else math.nan


def _run_synthetic(results: LoadedResults, dataset: str, split: str, model: str) -> bool | None:
    a = results.accuracy
    rows = a[(a["train_dataset"] == dataset) & (a["split"] == split) & (a["model"] == model)]
    return bool(rows["prov_synthetic"].any()) if len(rows) else None


def _architecture(results: LoadedResults, model: str) -> int:
    rows = results.accuracy[results.accuracy["model"] == model]
    return ARCHITECTURE_ORDER.get(rows["architecture"].iloc[0], 9) if len(rows) else 9


def training_curves_figure(results: LoadedResults) -> Figure:
    """One panel per dataset × split mode × model; a line per fold and seed; best epoch starred; that
    checkpoint's held-out test accuracy dashed."""
    curves = results.curves
    title = "Validation accuracy per epoch (best epoch = the checkpoint the paper's protocol reports)"
    if curves.empty:
        return message_figure(title, f"no training metrics: {NOT_RUN}")
    panels = sorted(curves.groupby(["dataset", "split", "model"], sort=True),
                    key=lambda item: (item[0][0], item[0][1], _architecture(results, item[0][2]), item[0][2]))
    ncols = min(4, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    fig = Figure(figsize=(4.0 * ncols, 3.2 * nrows + 0.8), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    synthetic_any = False
    for ax, ((dataset, mode, model), part) in zip(axes, panels):
        synthetic = _run_synthetic(results, dataset, mode, model)
        synthetic_any |= bool(synthetic)
        for i, ((fold, seed), run) in enumerate(part.groupby(["fold", "seed"], sort=True)):
            run = run.sort_values("epoch")
            colour = f"C{i % 10}"
            acc = 100.0 * run["val_accuracy"]
            ax.plot(run["epoch"], acc, "-o", markersize=3, color=colour, label=f"fold {fold}, seed {seed}")
            best = run.loc[run["val_accuracy"].idxmax()]
            ax.plot(best["epoch"], 100.0 * best["val_accuracy"], marker="*", markersize=13, color=colour,
                    markeredgecolor="black", linestyle="none")
            test = _test_accuracy(results, dataset, mode, model, fold, seed)
            if not math.isnan(test):
                ax.axhline(test, color=colour, linestyle="--", linewidth=1)
        kind = {True: " [synthetic]", False: "", None: " [not evaluated]"}[synthetic]
        ax.set_title(f"{model}\n{dataset}, {mode}{kind}", fontsize=8)
        ax.set_xlabel("epoch", fontsize=8)
        ax.set_ylabel("val accuracy, %", fontsize=8)
        ax.set_ylim(-2, 102)
        ax.legend(fontsize=6, loc="lower right")
    for ax in axes[len(panels):]:
        ax.axis("off")
    fig.suptitle(_title(title, synthetic_any) + "\n★ best epoch on the val fold; dashed: that checkpoint on the held-out "
                 "test split", fontsize=10)
    _banner(fig, synthetic_any)
    return fig


def paper_figures(results: LoadedResults, claims: Sequence[Claim]) -> dict[str, Figure]:
    """Every figure by name, in FIGURE_NAMES order."""
    figures = {
        "accuracy_kernels": accuracy_kernels_figure(results, claims),
        "timing": timing_figure(results, claims),
        "simulation": simulation_figure(results, claims),
        "training_curves": training_curves_figure(results),
    }
    assert tuple(figures) == FIGURE_NAMES
    return figures


def mark_rehearsal(fig: Figure) -> None:
    """A banner above the figure: it comes from a rehearsal (grasprepro rehearsal)."""
    fig.text(0.5, 1.0, REHEARSAL_BANNER, ha="center", va="bottom", color="crimson", fontsize=10, weight="bold")


def write_figures(results: LoadedResults, claims: Sequence[Claim], root: str | Path, rehearsal: bool = False) -> list[Path]:
    """Write every figure as PNG and PDF under the results folder `root` (with the rehearsal banner when `rehearsal`);
    return the paths."""
    paths: list[Path] = []
    for name, fig in paper_figures(results, claims).items():
        if rehearsal:
            mark_rehearsal(fig)
        paths += save_figure(fig, root, name)
    return paths
