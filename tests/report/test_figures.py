"""The figures: files written, synthetic data labelled (from provenance), the plotted numbers those of the results."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest
import resultfiles as rf

from grasprepro.paper.claims import load_claims
from grasprepro.report.audit.data_backed import NOT_RUN
from grasprepro.report.figures import (
    FIGURE_NAMES,
    SYNTHETIC_BANNER,
    accuracy_kernels_figure,
    paper_figures,
    save_figure,
    simulation_figure,
    timing_figure,
    training_curves_figure,
)
from grasprepro.report.results import discover_inputs, load_results, load_simulation, load_timing

CLAIMS = Path(__file__).resolve().parents[2] / "paper_tables" / "claims.yaml"


@pytest.fixture(scope="module")
def claims():
    return load_claims(CLAIMS)


def results_in(root: Path, **kwargs):
    return load_results(discover_inputs(rf.write_preset(root, **kwargs)))


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    return results_in(tmp_path_factory.mktemp("real"), synthetic_transfer=False)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return results_in(tmp_path_factory.mktemp("syn"), synthetic=True)


def all_text(fig) -> str:
    parts = [t.get_text() for t in fig.texts]
    if fig._suptitle is not None:
        parts.append(fig._suptitle.get_text())
    for ax in fig.axes:
        parts += [ax.get_title(), *(t.get_text() for t in ax.texts), *(t.get_text() for t in ax.get_xticklabels())]
    return "\n".join(parts)


def test_png_and_pdf_are_written_and_the_pdf_is_reproducible(tmp_path, real, claims):
    png, pdf = save_figure(timing_figure(real, claims), tmp_path, "timing")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and pdf.read_bytes()[:5] == b"%PDF-"
    first = pdf.read_bytes()
    save_figure(timing_figure(real, claims), tmp_path, "timing")  # a rerun writes the same bytes
    assert pdf.read_bytes() == first
    assert sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.*")) == ["figures/timing.pdf",
                                                                                       "figures/timing.png"]


def test_synthetic_figures_say_so_and_real_ones_do_not(real, synthetic, claims):
    for name, fig in paper_figures(synthetic, claims).items():
        if name == "timing":  # timing measures the network; its labels name the device and the weights
            continue
        text = all_text(fig)
        assert "SYNTHETIC DATA" in text and SYNTHETIC_BANNER in text, name
    for name, fig in paper_figures(real, claims).items():
        assert "SYNTHETIC" not in all_text(fig), name
    assert tuple(paper_figures(real, claims)) == FIGURE_NAMES


def test_a_policy_trained_on_synthetic_data_marks_the_simulation_figure(tmp_path, real, claims):
    # every accuracy is real; the policy's provenance alone makes the simulation synthetic
    policy = {"grattnet-3-7": rf.policy_record("grattnet", rf.CORNELL_SYN, "grattnet-3-7")}
    mixed = replace(real, simulation=load_simulation(rf.write_simulation(tmp_path, policy)))
    fig = simulation_figure(mixed, claims)
    assert "SYNTHETIC DATA" in all_text(fig) and SYNTHETIC_BANNER in all_text(fig)
    assert "(synthetic-trained)" in fig.axes[0].get_legend_handles_labels()[1][0]
    assert "SYNTHETIC" not in all_text(simulation_figure(real, claims))


def test_kernel_bars_are_the_protocol_means_with_std_whiskers(real, claims):
    fig = accuracy_kernels_figure(real, claims)
    cornell = fig.axes[0]
    heights = [round(p.get_height(), 6) for p in cornell.patches]
    # grattnet 3x3+7x7 and 5x5+7x7, grouped by protocol: best-on-val val, last-epoch val, best-on-val test
    assert heights == [97.5, 90.0, 85.0, 80.0, 80.0, 70.0]
    stars = [line for line in cornell.lines if line.get_marker() == "*"]
    assert [float(s.get_ydata()[0]) for s in stars] == [98.1]  # only 3x3+7x7 on Cornell has a claim in Table 2
    whisker_lengths = [seg[1][1] - seg[0][1] for coll in cornell.collections for seg in coll.get_segments()]
    assert max(whisker_lengths) == pytest.approx(2 * math.sqrt(12.5))  # std of 100% and 95%
    jacquard = fig.axes[1]
    assert [round(p.get_height(), 6) for p in jacquard.patches] == [96.0, 90.0, 90.0]
    assert [float(s.get_ydata()[0]) for s in jacquard.lines if s.get_marker() == "*"] == [95.1]


def test_training_curves_mark_the_best_epoch_and_the_test_accuracy(real):
    fig = training_curves_figure(real)
    first = fig.axes[0]
    assert "grattnet-3-7" in first.get_title() and "cornell" in first.get_title()
    stars = [(float(l.get_xdata()[0]), float(l.get_ydata()[0])) for l in first.lines if l.get_marker() == "*"]
    assert stars == [(3.0, 100.0), (3.0, 95.0)]
    dashed = [float(l.get_ydata()[0]) for l in first.lines if l.get_linestyle() == "--"]
    assert dashed == [80.0, 80.0]  # the best checkpoint of each fold scores 8 of the 10 test images


def test_timing_bars_are_the_medians_and_untrained_is_labelled(tmp_path, real, claims):
    fig = timing_figure(real, claims)
    ax = fig.axes[0]
    heights = sorted(round(p.get_height(), 6) for p in ax.patches)
    assert heights == sorted([12.0, 140.0, 210.0, 10.0, 120.0, 190.0, 21.0, 230.0, 400.0, 15.0, 170.0, 260.0])
    assert rf.GPU_NAME in ax.get_title() and "(untrained)" not in all_text(fig)
    stars = sorted(float(l.get_ydata()[0]) for l in ax.lines if l.get_marker() == "*")
    assert stars == [20.0, 148.0, 163.0, 200.0]  # kernel 20 and pipeline 200 (grcnn, jacquard), 148, 163
    untrained = replace(real, timing=load_timing([rf.write_timing(tmp_path, "grcnn", 9.0, 99.0, 199.0,
                                                                  images=rf.CORNELL, device="cpu", trained=False)]))
    text = all_text(timing_figure(untrained, claims))
    assert "(untrained)" in text and rf.CPU_NAME in text


def test_missing_inputs_give_a_figure_that_says_not_run(tmp_path, claims):
    results = results_in(tmp_path, timing=False, simulation=False)
    for fig in (timing_figure(results, claims), simulation_figure(results, claims)):
        assert NOT_RUN in all_text(fig)
    no_curves = replace(results, curves=results.curves.iloc[:0])
    assert NOT_RUN in all_text(training_curves_figure(no_curves))


def test_simulation_whiskers_are_the_wilson_interval(real, claims):
    fig = simulation_figure(real, claims)
    ax = fig.axes[0]
    sim = real.simulation
    segments = ax.collections[0].get_segments()
    lows = [seg[0][1] for seg in segments]
    highs = [seg[1][1] for seg in segments]
    assert lows == pytest.approx(sim["ci95_lo_pct"].tolist()) and highs == pytest.approx(sim["ci95_hi_pct"].tolist())
    assert lows[0] == pytest.approx(68.2864, abs=1e-4) and highs[0] == pytest.approx(87.7266, abs=1e-4)  # 51 of 64
    paper = ax.collections[-1].get_segments()  # the paper's printed intervals, beside
    assert [(round(s[0][1], 1), round(s[1][1], 1)) for s in paper] == [(68.1, 87.8), (72.8, 81.7), (63.6, 71.0),
                                                                      (40.4, 45.2)]
