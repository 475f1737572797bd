"""The audit against released evidence (basis 'released'), its summary, and the committed records' findings.

Logs are hand-made (tests/released_logs.py) and turned into records in memory; facts stand for what a script
states. The last tests read the committed records (paper_tables/released/), the project's own files."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from released_logs import Made, events, log_text, write
from resultfiles import wilson_pct

from grasprepro.cli import main
from grasprepro.data.formats.cornell import distributed_ids, parse_object_list
from grasprepro.data.splits import SplitSettings
from grasprepro.layout import RELEASED_LOGS_GLOB, RELEASED_OBJECT_LIST
from grasprepro.metrics import exact_mcnemar_p
from grasprepro.paper.claims import load_claims
from grasprepro.report.audit.released import (
    ReleasedEvidence,
    audit_released,
    best_case_p,
    dataset_sizes,
    load_evidence,
    wilson_pct as released_wilson,
)
from grasprepro.report.audit.report import audit_markdown, merge_audit_rows
from grasprepro.report.audit.rows import (
    CONSISTENT,
    INCONSISTENT,
    NOT_CHECKABLE,
    NOT_CLAIMED,
    NOT_COMPARABLE,
    PROTOCOL_CONTRADICTION,
    RELEASED,
    RELEASED_CONTRADICTS,
    SELECTION_EFFECT,
    AuditRow,
)
from grasprepro.report.audit.summary import PER_SECTION, finding_kind, row_ids, rst_text, summary_markdown, summary_rst
from grasprepro.report.evidence.grattnet_log import read_training_log
from grasprepro.report.evidence.log_record import LogRecord, Source, log_facts
from grasprepro.report.evidence.object_list import ObjectListRecord, object_list_record
from grasprepro.report.evidence.scripts import Fact

ROOT = Path(__file__).resolve().parents[2]
CLAIMS = {c.id: c for c in load_claims(ROOT / "paper_tables" / "claims.yaml")}
GFLOP = {(3, 7): 24.3, (3, 5): 21.8}
SCRIPT = "read from train.py@16b3dde"
#: What train.py states, as the facts file gives it (the values the audit compares).
SCRIPT_FACTS = {"dataset": "cornell", "split_mode": "ordered", "folds": 1, "train_share": 0.9,
                "protocol": "public, validation images rotated and zoomed at random each epoch", "input_size": 224,
                "iou_threshold": 0.25, "angle_limit": 30, "grasps_scored": 1, "variant": "released", "width": 1.0,
                "selection": "best-on-validation"}


def gflop(kernels, variant):
    return GFLOP.get(tuple(kernels))


def record(tmp_path: Path, run: str, counts: list[int], n: int = 89, facts: dict | None = None,
           losses: list[float] | None = None) -> LogRecord:
    """A record of a hand-made log: one epoch a count (of n), 10.0 s of training and 1.5 s of validation each."""
    made = [Made(0.1, (losses or [0.07] * len(counts))[i], k, n, 10.0, 1.5) for i, k in enumerate(counts)]
    log = read_training_log(write(tmp_path / run / "train.log", log_text(events(made))))
    stated = log_facts(log)
    given = SCRIPT_FACTS if facts is None else facts
    scripts = [Fact(name, value, SCRIPT, f"train.py:1 `{name}`: stands for the script") for name, value in given.items()]
    source = Source("zsliu0304/GR-AttNet", "16b3dde", f"checkpoints/{run}/train.log")
    from grasprepro.report.evidence.log_record import kernels_of_run

    return LogRecord(source, "0" * 64, "log", run, kernels_of_run(run), "cuda", tuple(stated + scripts), log.epochs)


# 12 epochs: best 88 (epoch 4), last 84, the last 10 average 82.7
COUNTS = [40, 60, 70, 88, 80, 85, 84, 83, 82, 85, 86, 84]


@pytest.fixture
def own(tmp_path) -> LogRecord:
    return record(tmp_path, "3377", COUNTS)


def rows_for(claim_id: str, evidence: ReleasedEvidence) -> list[AuditRow]:
    return audit_released([CLAIMS[claim_id]], evidence, gflop)


# --------------------------------------------------------------------------- log_accuracy


def test_the_accuracy_claim_against_its_log_under_the_comparability_rule(own):
    best, last, late, selection, count = rows_for("t2.grattnet.k3-7.cornell.acc", ReleasedEvidence((own,)))
    assert {r.basis for r in (best, last, late)} == {RELEASED} and not any(r.synthetic for r in (best, last, late))
    assert best.reproduced == pytest.approx(100 * 88 / 89) and best.interval == pytest.approx(wilson_pct(88, 89))
    assert last.reproduced == pytest.approx(100 * 84 / 89) and late.reproduced == pytest.approx(100 * 82.7 / 89)
    assert best.verdict == NOT_COMPARABLE and best.mismatches == ("split_mode", "folds", "train_share", "protocol", "runs")
    assert last.mismatches == ("split_mode", "folds", "train_share", "protocol", "scoring", "runs")
    assert "scoring: val_mean_last10, the claim: val_best" in late.why
    assert "epoch 4 of 12, 88 of 89" in best.quantity and "unit: image" in best.quantity
    assert "as numbers alone, the claimed 98.1 lies inside" in best.why
    assert best.data == "released log zsliu0304/GR-AttNet@16b3dde checkpoints/3377/train.log"
    # the unit each interval counts, in the audit's own field: one run's validation images
    assert {r.unit for r in (best, last, late, selection, count)} == {"image"}
    assert best.interval_method == "Wilson 95% at n = 89, image sampling only"
    assert late.interval_method == "Wilson 95% of one epoch's proportion at n = 89, image sampling only"
    # a mean count's interval: the same score formula as scipy's for a whole count
    assert released_wilson(82.7, 89) == pytest.approx(wilson_pct(82.7, 89))
    assert selection.verdict == NOT_CLAIMED and selection.kind == SELECTION_EFFECT
    assert selection.reproduced == pytest.approx(100 * (88 - 82.7) / 89)
    assert selection.finding == ("the best epoch (98.9%, epoch 4) is 6.0 points above the mean of the last 10 epochs "
                                 "(92.9%); the paper's 98.1% lies 0.8 below the first and 5.2 above the second")


def test_a_log_that_matches_every_condition_gets_a_verdict(tmp_path):
    matching = dict(SCRIPT_FACTS, split_mode="image", folds=5, train_share=0.8, protocol="public")
    log = record(tmp_path, "3377", [2 * k for k in COUNTS], n=177, facts=matching)  # 885 - floor(0.8 x 885) = 177
    claim = CLAIMS["t2.grattnet.k3-7.cornell.acc"]
    one_run = replace(claim, conditions=tuple(c for c in claim.conditions if c.name != "runs"))
    best = audit_released([one_run], ReleasedEvidence((log,)), gflop)[0]
    assert best.verdict == CONSISTENT and "claimed 98.1 lies inside" in best.why and best.basis == RELEASED
    bare = record(tmp_path / "bare", "3377", COUNTS, facts={"dataset": "cornell"})  # the log's own facts and its dataset
    row = audit_released([one_run], ReleasedEvidence((bare,)), gflop)[0]
    assert row.verdict == NOT_COMPARABLE and "split mode not recorded" in row.why and "dataset size not recorded" in row.why


def test_the_claimed_number_as_a_count_of_the_logs_images(own):
    *_, count = rows_for("t2.grattnet.k3-7.cornell.acc", ReleasedEvidence((own,)))
    assert count.verdict == INCONSISTENT and count.kind == RELEASED_CONTRADICTS  # 98.1%: no k/89, no S/445
    assert "87/89 = 97.75%, 88/89 = 98.88%, none prints as 98.1%" in count.why
    assert "436/445 = 97.98%, 437/445 = 98.20%, none prints as 98.1%" in count.why
    assert "(1 to 10) whose mean can print as 98.1%: 3, 6, 7, 9, 10" in count.why and "868/885 = 98.08%" in count.why
    assert count.rests_on == ("the paper's runs scored on the released runs' validation images (n = 89)",)
    printable = replace(CLAIMS["t2.grattnet.k3-7.cornell.acc"], claimed=97.8)  # 87/89 = 97.75% prints as 97.8%
    *_, fits = audit_released([printable], ReleasedEvidence((own,)), gflop)
    assert fits.verdict == CONSISTENT and fits.kind == ""


def test_a_claim_no_log_bears_on_gets_no_released_row(own):
    assert rows_for("t2.grattnet.k5-7.jacquard.acc", ReleasedEvidence((own,))) == []
    assert rows_for("t2.grattnet.k3-7.cornell.acc", ReleasedEvidence()) == []


# --------------------------------------------------------------------------- log_ranking


def test_ranking_by_accuracy_and_what_89_images_can_separate(tmp_path, own):
    close = record(tmp_path, "3355", COUNTS[:-1] + [85])  # best 88 (tie), last 85: one image above 3377's last 84
    far = record(tmp_path, "11", [30] * 11 + [74])  # last 74: ten images below
    best, last, late = rows_for("t2.grattnet.k3-7.rank.accuracy", ReleasedEvidence((own, close, far)))
    assert best.reproduced == 1 and best.verdict == CONSISTENT and "tied with 3355" in best.why
    assert last.reproduced == 2 and last.verdict == INCONSISTENT and last.kind == ""  # one image: p = 1, not a finding
    assert "difference is -1 of 89" in last.why and "p = 1, not below 0.05" in last.why
    assert "89 images cannot separate them" in last.why and "the same 89 images in every run" in last.quantity
    assert late.reproduced == 2 and "827/890" in late.why and "not independent images" in late.why
    lower = record(tmp_path / "a", "3377", COUNTS[:-1] + [80])
    beaten = record(tmp_path / "b", "3355", COUNTS[:-1] + [89])
    _, apart, _ = rows_for("t2.grattnet.k3-7.rank.accuracy", ReleasedEvidence((lower, beaten)))
    assert apart.verdict == INCONSISTENT and apart.kind == RELEASED_CONTRADICTS  # nine images: p = 2 / 2^9
    assert f"p = {2 * 0.5 ** 9:.3g}, below 0.05" in apart.why
    assert rows_for("t2.grattnet.k3-7.rank.accuracy", ReleasedEvidence((own,))) == []  # nothing to rank against


def test_the_best_case_p_bounds_every_arrangement_of_the_counts():
    """Seeded simulation (unit: image, n = 89 shared by both runs): for counts k1, k2, every per-image arrangement with
    those margins gives an exact McNemar p at least best_case_p(k1 - k2)."""
    rng = np.random.default_rng(34)
    n = 89
    for _ in range(200):
        k1, k2 = sorted(rng.integers(60, n + 1, size=2))[::-1]
        first = np.zeros(n, bool)
        first[rng.choice(n, k1, replace=False)] = True
        second = np.zeros(n, bool)
        second[rng.choice(n, k2, replace=False)] = True
        b, c = int((first & ~second).sum()), int((~first & second).sum())
        assert b - c == k1 - k2 and exact_mcnemar_p(b, c) >= best_case_p(int(k1 - k2)) - 1e-12
    assert best_case_p(1) == 1.0 and best_case_p(6) == pytest.approx(2 / 64)


def test_the_loss_ranking_is_no_mse(tmp_path, own):
    lower = record(tmp_path, "3355", COUNTS, losses=[0.05] * 12)
    rows = rows_for("t2.grattnet.k3-7.rank.mse", ReleasedEvidence((own, lower)))
    assert [r.reproduced for r in rows] == [2, 2, 2] and {r.verdict for r in rows} == {NOT_CHECKABLE}
    assert "the logs record no mean squared error" in rows[0].why and "not an MSE" in rows[0].quantity


# --------------------------------------------------------------------------- log_protocol


def hand_made_list() -> str:
    """Indices 0000-1034, four images an object, two or three lines an image, names repeating every 7 objects."""
    lines = []
    for index in range(1035):
        obj = index // 4
        for _ in range(2 + index % 2):
            lines.append(f"{index:04d} {obj} Thing_{obj % 7} pcdb_{obj % 3:04d}")
    return "\n".join(lines) + "\n"


@pytest.fixture
def object_list() -> ObjectListRecord:
    settings = [SplitSettings("object-5fold", "object", 5, 0, 0.0), SplitSettings("public-order", "ordered", train_fraction=0.9)]
    data = object_list_record(parse_object_list(hand_made_list()), Source("o/r", "2de3eed", "cgd_objects.txt"), "0" * 64,
                              10, settings)
    return ObjectListRecord(Source("o/r", "2de3eed", "cgd_objects.txt"), "0" * 64, data["reading"], data["all"],
                            data["distributed"], data["splits"])


def test_folds_contradict_the_five_fold_sentence(tmp_path, own, object_list):
    other = record(tmp_path, "3355", COUNTS)
    folds, objects = rows_for("t3.cornell.folds", ReleasedEvidence((own, other), object_list))
    assert folds.verdict == INCONSISTENT and folds.kind == PROTOCOL_CONTRADICTION and folds.reproduced == 1
    assert folds.why.startswith("one training/validation cut per run, no folds: every epoch of all 2 released runs scores "
                                "the same 89 images, where five folds of the 885 images would score about 177 each")
    assert '"Due to the relatively small size of the Cornell dataset, five-fold cross-validation' in folds.why
    assert folds.data == "released log zsliu0304/GR-AttNet@16b3dde checkpoints/{3377,3355}/train.log"
    # the script's cut (the last 89 of the sorted 885) on the hand-made list: pcd0896-1034, objects 224..258
    assert objects.verdict == NOT_CLAIMED and objects.reproduced == 23  # 0896-0949: objects 224-237; 1000-1034: 250-258
    assert "23 objects, 0 of them also among the 199 training objects" in objects.finding


def test_runs_and_throughput(tmp_path, own):
    single = record(tmp_path, "11", COUNTS)
    runs, *speed = rows_for("t2.grattnet.runs", ReleasedEvidence((own, single)))
    assert runs.verdict == NOT_CHECKABLE and runs.reproduced == 1  # the facts here give no epochs_constant: no script row
    fast, alone = speed
    rate = 796 / 10.0  # floor(0.9 x 885) training images in 10.0 s
    assert fast.reproduced == pytest.approx(rate) and fast.verdict == NOT_CLAIMED
    assert f"{3 * 24.3 * rate / 1000:.1f} TFLOP/s" in fast.finding and f"{100 * 3 * 24.3 * rate / 1000 / 7.8:.0f}%" in fast.finding
    assert "the GPU model is not named" in fast.why and "no FLOPs" in alone.finding


def test_a_script_whose_epochs_differ_from_the_logs_is_named(tmp_path):
    logs = tuple(record(tmp_path, run, COUNTS, facts=dict(SCRIPT_FACTS, epochs_constant=50)) for run in ("3377", "11"))
    _, script, *_ = rows_for("t2.grattnet.runs", ReleasedEvidence(logs))
    assert script.verdict == NOT_CLAIMED and script.reproduced == 12 and script.claimed is None
    assert script.finding.startswith("the released runs trained 12 epochs, the committed script sets 50")


def test_the_images_the_runs_used(own):
    assert dataset_sizes(89, 0.9) == list(range(881, 891))
    (images,) = [r for r in rows_for("t1.cornell.images", ReleasedEvidence((own,))) if r.data.startswith("released log")]
    assert images.kind == PROTOCOL_CONTRADICTION and images.interval == (881, 890) and images.reproduced == 885
    assert "not the 1,035 the sentence describes" in images.finding


# --------------------------------------------------------------------------- object_list


def test_the_dataset_counts_against_the_object_list(object_list):
    evidence = ReleasedEvidence((), object_list)
    (images,) = rows_for("t1.cornell.images", evidence)
    assert images.verdict == CONSISTENT and images.reproduced == 1035 and images.data.startswith("object list o/r@2de3eed")
    (annotations,) = rows_for("t1.cornell.annotations", evidence)
    assert annotations.verdict == NOT_CHECKABLE and annotations.reproduced == 1035 * 2.5 - 0.5
    every, shipped = rows_for("t1.cornell.objects", evidence)
    assert every.reproduced == 259 and every.verdict == INCONSISTENT and every.kind == RELEASED_CONTRADICTS
    assert shipped.reproduced == len({int(i[3:]) // 4 for i in distributed_ids()}) and "index reading" in shipped.rests_on[1]
    assert "7 distinct names" in every.why


# --------------------------------------------------------------------------- the summary


def test_the_summary_ranks_findings_by_kind_and_names_rows(own, object_list):
    claims = list(CLAIMS.values())
    released = audit_released(claims, ReleasedEvidence((own,), object_list), gflop)
    arithmetic = AuditRow("t5.sim.1obj.success", "Wilson 95% interval", 79.7, 80.0, (66.9, 88.8), INCONSISTENT, "why",
                          "arithmetic", basis="arithmetic")
    rows = merge_audit_rows(claims, [arithmetic], [], released)
    assert finding_kind(arithmetic) == "paper_contradicts_itself" and finding_kind(replace(arithmetic, verdict=CONSISTENT)) == ""
    ids = row_ids(rows)
    assert ids[0] == "t1.cornell.images#1" and len(set(ids)) == len(ids)
    text = summary_markdown(rows, claims)
    order = [text.index(t) for t in ("paper's own numbers contradict", "released evidence contradicts",
                                     "Protocols the paper states", "Selection effects", "**Verdicts.**", "**Data sources.**")]
    assert order == sorted(order)
    assert "t5.sim.1obj.success (#1): Wilson 95% interval: claimed 79.7, the paper's own numbers give 80 [66.9, 88.8]" in text
    assert "t3.cornell.folds (#1): folds of the cross-validation on Cornell: the released runs' split: one " in text
    assert "no released log bears on the accuracy claims t2.grattnet.k5-7.jacquard.acc" in text
    assert len(text.splitlines()) <= 45  # one screen
    markdown = audit_markdown(rows, claims)
    assert markdown.startswith("# Audit of the paper's claims\n\n## Summary\n") and "| claim | # | quantity |" in markdown
    assert markdown.index("## Summary") < markdown.index("## How to read the table") < markdown.index("| claim |")


def test_a_section_shows_at_most_its_share_of_claims():
    rows = [AuditRow(f"c{i}", "q", 1.0, 2.0, None, INCONSISTENT, "w", "arithmetic", basis="arithmetic")
            for i in range(PER_SECTION + 3)]
    text = summary_markdown(rows)
    assert f"and 3 more claims: c{PER_SECTION}, c{PER_SECTION + 1}, c{PER_SECTION + 2}" in text
    assert text.count("   - c") == PER_SECTION


def test_the_reports_summary_is_safe_rst():
    assert rst_text("a *b* `c` |d| val_best test_") == "a \\*b\\* \\`c\\` \\|d\\| val_best test\\_"
    row = AuditRow("c", "{{ not jinja }} {% neither %}", 1.0, 2.0, None, INCONSISTENT, "w", "arithmetic", basis="arithmetic")
    rst = summary_rst([row])
    assert rst.startswith("{% raw %}\n") and rst.rstrip().endswith("{% endraw %}")
    from docutils.core import publish_parts
    from jinja2 import Environment

    html = publish_parts(Environment().from_string(rst).render(), writer="html")["body"]
    assert "{{ not jinja }}" in html and "Claims the paper" in html


# --------------------------------------------------------------------------- the committed records


@pytest.fixture(scope="module")
def committed():
    evidence = load_evidence(sorted(ROOT.glob(RELEASED_LOGS_GLOB)), ROOT / RELEASED_OBJECT_LIST)
    return audit_released(list(CLAIMS.values()), evidence, gflop)


def test_the_committed_evidence_on_table_2(committed):
    by_claim: dict[str, list[AuditRow]] = {}
    for row in committed:
        by_claim.setdefault(row.claim_id, []).append(row)
    best, last, late, selection, count = by_claim["t2.grattnet.k3-7.cornell.acc"]
    assert (round(best.reproduced, 2), round(last.reproduced, 2), round(late.reproduced, 2)) == (98.88, 95.51, 92.70)
    assert best.verdict == NOT_COMPARABLE and round(selection.reproduced, 1) == 6.2 and count.verdict == INCONSISTENT
    ranked = by_claim["t2.grattnet.k3-7.rank.accuracy"]
    assert [(r.reproduced, r.verdict, r.kind) for r in ranked] == [(1, CONSISTENT, ""), (2, INCONSISTENT, ""),
                                                                   (1, CONSISTENT, "")]
    assert [r.reproduced for r in by_claim["t2.grattnet.k3-7.rank.mse"]] == [2, 2, 1]
    assert by_claim["t3.cornell.folds"][0].verdict == INCONSISTENT
    assert by_claim["t3.cornell.folds"][1].reproduced == 28  # the validation images' objects, by the index reading
    assert [r.reproduced for r in by_claim["t1.cornell.objects"]] == [282, 244]
    assert by_claim["t1.cornell.annotations"][0].reproduced == 7037
    assert "t2.grattnet.k5-7.jacquard.acc" not in by_claim  # no released log of 5x5+7x7 or of Jacquard
    assert by_claim["t2.grattnet.runs"][1].finding.startswith("the released runs trained 100 epochs, the committed script sets 50")
    speeds = [r.reproduced for r in by_claim["t2.grattnet.runs"][2:]]  # training samples/s, one row a run
    assert len(speeds) == 5 and all(math.isclose(v, 75, abs_tol=1.5) for v in speeds)


def test_the_audit_command_reads_the_records(tmp_path, capsys):
    out = tmp_path / "a"
    code = main(["audit", "--out", str(out), "--n-max", "200", "--released-logs", *map(str, sorted(ROOT.glob(RELEASED_LOGS_GLOB))),
                 "--object-list", str(ROOT / RELEASED_OBJECT_LIST)])
    assert code == 0, capsys.readouterr().err
    markdown = (out / "audit.md").read_text()
    assert markdown.startswith("# Audit of the paper's claims\n\n## Summary")
    assert "t3.cornell.folds (#1)" in markdown and "t2.grattnet.k3-7.cornell.acc (#5)" in markdown
    assert (out / "audit_summary.rst").read_text().startswith("{% raw %}")
