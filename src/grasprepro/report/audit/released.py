"""The audit against the paper's released evidence: the authors' training logs and the Cornell object list.

Every row here has basis ``released`` (:data:`grasprepro.report.audit.rows.RELEASED`): its number is read from a
record of a public file (``grasprepro import-log``, ``grasprepro object-list``), never from synthetic data. Checks:

- ``log_accuracy``: the claim against the log of its kernels on its dataset: the best epoch, the last epoch and the
  mean of the last 10 epochs, each with a Wilson 95% interval at the log's n (unit: image; image sampling only). The
  comparability rule (:func:`grasprepro.report.comparability.mismatches`) sets the log's conditions, read from the
  record's facts, beside the claim's; every difference is named. Beside them: the gap between the best epoch and the
  late-training mean (selection on the images that score it), and whether the claimed number can be a count of the
  log's validation images at all, from one run or as a mean of the claim's runs;
- ``log_ranking``: the logs' kernel combinations ranked by accuracy (best epoch, last epoch, mean of the last 10) or by
  their loss, and whether the top two differ by more than the validation images can separate. The logs give counts,
  not per-image outcomes: no paired test can be computed, but its most favourable case can (every image that differs
  goes one way: exact McNemar with b = the difference, c = 0); any other arrangement of the same counts gives a larger
  p, so a best case at or above 0.05 means no arrangement is significant. The same images score every run and every
  epoch, so an unpaired test of two proportions would take shared images as independent: it is not used;
- ``log_protocol``: a protocol the paper states (folds, runs, the dataset's images) against the logs and the scripts'
  facts, as a finding that quotes both; with it the logs' training throughput against the cost model's assumption;
- ``object_list``: a dataset fact (images, annotations, objects) against the Cornell object list.

A claim no record bears on gets no row here (the summary says which).
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Iterable, Sequence

from grasprepro import GraspReproError
from grasprepro.data.formats.cornell import distributed_ids
from grasprepro.metrics import exact_mcnemar_p, wilson_interval
from grasprepro.models.spec import kernels_label
from grasprepro.paper.claims import CLAIM_FORMATS, RELEASED_CHECKS, Claim
from grasprepro.report.audit.data_backed import judged
from grasprepro.report.audit.data_free import counts_printed_as
from grasprepro.report.audit.rows import (
    CONSISTENT,
    IMAGE,
    INCONSISTENT,
    NOT_CHECKABLE,
    NOT_CLAIMED,
    PAIRED_ALPHA,
    PROTOCOL_CONTRADICTION,
    RELEASED,
    RELEASED_CONTRADICTS,
    SELECTION_EFFECT,
    AuditRow,
    pct,
    pct_interval,
)
from grasprepro.report.comparability import mismatches
from grasprepro.report.evidence.grattnet_log import Epoch
from grasprepro.report.evidence.log_record import LogRecord, load_log_record
from grasprepro.report.evidence.object_list import ObjectListRecord, load_object_list_record

#: The data labels' first words: a row's data names the file its number is read from.
LOG_DATA, OBJECT_LIST_DATA = "released log", "object list"
#: Epochs the late-training mean averages.
LAST_EPOCHS = 10
#: Scorings of a log's epochs, as the comparability rule names them (the last is no scoring of the harness's).
BEST, LAST, MEAN_LAST = "val_best", "val_last", f"val_mean_last{LAST_EPOCHS}"
SCORING_WORDS = {BEST: "best epoch", LAST: "last epoch", MEAN_LAST: f"mean of the last {LAST_EPOCHS} epochs"}
#: The FLOPs of a GR-AttNet at the logs' input size (the variant the record's 'variant' fact names; 'released' without one).
GflopCounter = Callable[[tuple[int, ...], str], "float | None"]
"""(attention kernels, variant) -> GFLOP of one forward pass at the log's input size, None where the harness cannot
build that network (a single branch)."""


@dataclass(frozen=True)
class ReleasedEvidence:
    """The records the audit reads: training logs (one per run) and the object list (or none)."""

    logs: tuple[LogRecord, ...] = ()
    object_list: ObjectListRecord | None = None


def load_evidence(log_paths: Iterable[str | Path] = (), object_list: str | Path | None = None) -> ReleasedEvidence:
    """Read the records; two records of one run (the same source path) are an error."""
    logs = tuple(load_log_record(p) for p in log_paths)
    seen: dict[str, str] = {}
    for path, log in zip(log_paths, logs):
        key = f"{log.source.repository}@{log.source.commit}:{log.source.path}"
        if key in seen:
            raise GraspReproError(f"{path}: a second record of {log.source.label} (the first: {seen[key]})")
        seen[key] = str(path)
    return ReleasedEvidence(logs, None if object_list is None else load_object_list_record(object_list))


def gflop_from_models(input_size: int = 224) -> GflopCounter:
    """GFLOP of the harness's GR-AttNet at `input_size` (torch's counter); None for a single attention branch."""
    from grasprepro.models.flops import forward_gflop
    from grasprepro.models.spec import ModelSpec

    def count(kernels: tuple[int, ...], variant: str) -> float | None:
        if len(kernels) < 2:
            return None
        return forward_gflop(ModelSpec("grattnet", tuple(kernels), variant), input_size)

    return count


# --------------------------------------------------------------------------- the numbers of one log


def wilson_pct(successes: float, n: int) -> tuple[float, float]:
    """Wilson 95% interval in percent; a whole count through scipy, a mean count by the same score formula."""
    if float(successes).is_integer():
        lo, hi = wilson_interval(int(successes), n)
        return 100 * lo, 100 * hi
    from scipy.stats import norm

    z, p = float(norm.ppf(0.975)), successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return 100 * (centre - half), 100 * (centre + half)


def best_epoch(log: LogRecord) -> Epoch:
    """The first epoch of the highest validation count (the one the run saved)."""
    return max(log.epochs, key=lambda e: (e.val_correct, -e.epoch))


def last_counts(log: LogRecord) -> list[int]:
    return [e.val_correct for e in log.epochs[-LAST_EPOCHS:]]


def n_of(log: LogRecord) -> int:
    return log.epochs[0].val_n


def count_of(log: LogRecord, scoring: str) -> float:
    """Correct validation images: at the best epoch, the last, or the mean over the last 10."""
    if scoring == BEST:
        return best_epoch(log).val_correct
    if scoring == LAST:
        return log.epochs[-1].val_correct
    return statistics.fmean(last_counts(log))


def dataset_sizes(n: int, train_share: float) -> list[int]:
    """Every dataset size N whose split keeps n images to validate: N - floor(train_share N) = n."""
    return [size for size in range(n, math.ceil(n / (1 - train_share)) + 2) if size - math.floor(train_share * size) == n]


def dataset_images(log: LogRecord) -> int | None:
    """The images the run's dataset had: Cornell's distributed 885 when the log's n and the script's split allow it."""
    share = log.value("train_share")
    if share is None or log.value("dataset") != "cornell":
        return None
    cornell = len(distributed_ids())
    return cornell if cornell in dataset_sizes(n_of(log), float(share)) else None


def measured_conditions(log: LogRecord, scoring: str) -> dict:
    """The conditions of one log scored one way, read from its record's facts (None: a fact the record lacks)."""
    return {
        "architecture": "grattnet", "variant": log.value("variant"), "kernels": log.kernels, "width": log.value("width"),
        "input_size": log.value("input_size"), "dataset": log.value("dataset"), "dataset_images": dataset_images(log),
        "data_source": "real", "split_mode": log.value("split_mode"), "folds": log.value("folds"),
        "train_share": log.value("train_share"), "protocol": log.value("protocol"),
        "iou_threshold": log.value("iou_threshold"), "angle_limit": log.value("angle_limit"),
        "grasps_scored": log.value("grasps_scored"), "scoring": scoring, "weights": "released", "runs": 1,
    }


def _logs_of(evidence: ReleasedEvidence, dataset: str) -> list[LogRecord]:
    """The logs of a dataset's format (by the record's 'dataset' fact), in run order."""
    fmt = CLAIM_FORMATS.get(dataset, dataset)
    return [log for log in evidence.logs if log.value("dataset") == fmt]


def logs_label(logs: Sequence[LogRecord]) -> str:
    """One data label for several logs: ``released log zsliu0304/GR-AttNet@16b3dde checkpoints/{11,3377}/train.log``."""
    paths = [Path(log.source.path) for log in logs]
    sources = {(log.source.repository, log.source.commit[:7]) for log in logs}
    if len(logs) > 1 and len(sources) == 1 and len({p.name for p in paths}) == 1 and len({p.parent.parent for p in paths}) == 1:
        repository, commit = sources.pop()
        folders = ",".join(p.parent.name for p in paths)
        return f"{LOG_DATA} {repository}@{commit} {paths[0].parent.parent.as_posix()}/{{{folders}}}/{paths[0].name}"
    return "; ".join(log.label for log in logs)


def _row(claim: Claim, quantity: str, reproduced: float | None, interval: tuple[float, float] | None, verdict: str,
         why: str, data: str, *, of_claim: bool = True, **fields) -> AuditRow:
    """A released row; `of_claim` False for a finding about another quantity than the claim's (no claimed value)."""
    return AuditRow(claim.id, quantity, claim.claimed if of_claim else None, reproduced, interval, verdict, why, data,
                    claim.interval if of_claim else None, synthetic=False, basis=RELEASED, **fields)


def _evidence(log: LogRecord, *names: str) -> str:
    """The quoted evidence of the record's facts `names` (those it has)."""
    return "; ".join(f"{fact.basis}: {fact.evidence}" for name in names if (fact := log.fact(name)) is not None)


# --------------------------------------------------------------------------- log_accuracy


def _accuracy_row(claim: Claim, log: LogRecord, scoring: str) -> AuditRow:
    n, count = n_of(log), count_of(log, scoring)
    lo, hi = wilson_pct(count, n)
    where = {BEST: f"epoch {best_epoch(log).epoch} of {len(log.epochs)}, {count:.0f} of {n}",
             LAST: f"epoch {len(log.epochs)}, {count:.0f} of {n}",
             MEAN_LAST: f"epochs {len(log.epochs) - LAST_EPOCHS + 1}-{len(log.epochs)}, a mean of {count:.1f} of {n}"}[scoring]
    spread = (f"; Wilson 95% of one epoch's proportion at n = {n}: the {LAST_EPOCHS} epochs score the same images again"
              if scoring == MEAN_LAST else "; Wilson 95%")
    quantity = (f"{claim.quantity}: the authors' released run {log.run} ({kernels_label(log.kernels)}), "
                f"{SCORING_WORDS[scoring]} ({where} validation images){spread} (unit: image, image sampling only)")
    found = mismatches(claim, "accuracy", measured_conditions(log, scoring))
    row = judged(claim, "accuracy", found, 100.0 * count / n, (lo, hi), log.label, synthetic=False, quantity=quantity)
    inside = lo <= claim.claimed <= hi
    note = (f"; as numbers alone, the claimed {claim.claimed:g} lies {'inside' if inside else 'outside'} "
            f"{pct_interval(lo, hi)}" if found else "")
    facts = _evidence(log, "split_mode", "protocol") if found else ""
    method = (f"Wilson 95% of one epoch's proportion at n = {n}, image sampling only" if scoring == MEAN_LAST
              else f"Wilson 95% at n = {n}, image sampling only")
    return replace(row, basis=RELEASED, why=row.why + note + (f". The log's conditions: {facts}" if facts else ""),
                   unit=IMAGE, interval_method=method)


def _selection_row(claim: Claim, log: LogRecord) -> AuditRow:
    n, best = n_of(log), best_epoch(log)
    top, late = 100.0 * best.val_correct / n, 100.0 * count_of(log, MEAN_LAST) / n
    gap = top - late
    finding = (f"the best epoch ({pct(top)}, epoch {best.epoch}) is {gap:.1f} points above the mean of the last "
               f"{LAST_EPOCHS} epochs ({pct(late)}); the paper's {claim.claimed:g}% lies {top - claim.claimed:.1f} below the "
               f"first and {claim.claimed - late:.1f} above the second")
    listed = _evidence(log, "released_checkpoints")
    why = (f"{finding}. The run keeps the weights of its highest validation score ({_evidence(log, 'selection')}"
           + (f"; {listed}" if listed else "") + "), "
           f"scored on the same {n} images that select them, with no held-out part ({_evidence(log, 'checkpoint_kept')}); "
           f"each epoch scores them at a new random rotation and zoom ({_evidence(log, 'augmentation')}), so the best of "
           f"{len(log.epochs)} scores is the largest of {len(log.epochs)} noisy draws, biased upwards as an estimate of "
           "the trained network's accuracy. The late-training mean is the less selected number; neither is a score on "
           "images no selection looked at")
    return _row(claim, f"{claim.quantity}: selection on the evaluation set in the released run {log.run}: best epoch "
                f"minus the mean of the last {LAST_EPOCHS} (points; unit: image, n = {n})", gap, None, NOT_CLAIMED, why,
                log.label, finding=finding, kind=SELECTION_EFFECT, unit=IMAGE)


def _runs_of(claim: Claim) -> int | None:
    runs = claim.condition("runs")
    return int(runs.values[0]) if runs is not None and runs.stated else None


def _count_row(claim: Claim, log: LogRecord) -> AuditRow:
    """Can the claimed number be k of the log's n, or a mean of the claim's runs on those n images?"""
    n, d = n_of(log), claim.decimals
    runs = _runs_of(claim) or 1
    scored = n * runs
    fits = counts_printed_as(claim.claimed, scored, d)
    near = sorted(range(scored + 1), key=lambda k: abs(100.0 * k / scored - claim.claimed))[:2]
    once = counts_printed_as(claim.claimed, n, d)
    neighbours = sorted(range(n + 1), key=lambda k: abs(100.0 * k / n - claim.claimed))[:2]
    allowing = [m for m in range(1, 11) if counts_printed_as(claim.claimed, n * m, d)]
    whole = dataset_images(log)
    whole_text = ""
    if whole:
        ks = counts_printed_as(claim.claimed, whole, d)
        whole_text = (f"; of the dataset's {whole} images each scored once (five folds) it is "
                      + (f"{ks[0]}/{whole} = {100.0 * ks[0] / whole:.2f}%" if ks else "no count either"))
    closest = min(near, key=lambda k: abs(100.0 * k / scored - claim.claimed))
    why = (f"one run on the {n} validation images gives k/{n}: "
           + ", ".join(f"{k}/{n} = {100.0 * k / n:.2f}%" for k in sorted(neighbours))
           + (f" ({once[0]}/{n} prints as {claim.claimed:g}%)" if once else f", none prints as {claim.claimed:g}%")
           + f"; a mean of {runs} runs on them is S/{scored}: "
           + ", ".join(f"{k}/{scored} = {100.0 * k / scored:.2f}%" for k in sorted(near))
           + (f", and {fits[0]}/{scored} prints as {claim.claimed:g}%" if fits else f", none prints as {claim.claimed:g}%")
           + f". Numbers of such runs (1 to 10) whose mean can print as {claim.claimed:g}%: "
           + (", ".join(map(str, allowing)) or "none") + whole_text)
    return _row(claim, f"{claim.quantity}: the claimed {claim.claimed:g}% as a count of the released runs' {n} validation "
                f"images, one run or the mean of {runs} (unit: image)", 100.0 * closest / scored, None,
                CONSISTENT if fits else INCONSISTENT, why, log.label,
                rests_on=(f"the paper's runs scored on the released runs' validation images (n = {n})",),
                kind="" if fits else RELEASED_CONTRADICTS, unit=IMAGE)


def audit_log_accuracy(claim: Claim, evidence: ReleasedEvidence) -> list[AuditRow]:
    rows = []
    for log in _logs_of(evidence, claim.dataset):
        if tuple(sorted(log.kernels)) != tuple(sorted(claim.kernels)):
            continue
        rows += [_accuracy_row(claim, log, s) for s in (BEST, LAST, MEAN_LAST)]
        rows += [_selection_row(claim, log), _count_row(claim, log)]
    return rows


# --------------------------------------------------------------------------- log_ranking


def best_case_p(difference: int) -> float:
    """The smallest exact McNemar p any per-image outcomes with this difference of counts can give (b = d, c = 0)."""
    return exact_mcnemar_p(abs(difference), 0)


def _ranked(values: dict[str, float], highest_first: bool) -> list[tuple[str, float]]:
    return sorted(values.items(), key=lambda kv: -kv[1] if highest_first else kv[1])


def _rank_of(ordered: list[tuple[str, float]], run: str, highest_first: bool) -> int:
    value = dict(ordered)[run]
    return 1 + sum((v > value) if highest_first else (v < value) for _, v in ordered)


def _accuracy_ranking_row(claim: Claim, logs: list[LogRecord], scoring: str, own: LogRecord) -> AuditRow:
    n = n_of(own)
    summed = {log.run: float(sum(last_counts(log)) if scoring == MEAN_LAST else count_of(log, scoring)) for log in logs}
    ordered = _ranked(summed, highest_first=True)
    rank = _rank_of(ordered, own.run, True)
    ties = [r for r, v in ordered if v == summed[own.run] and r != own.run]
    rival = ordered[1] if ordered[0][0] == own.run else ordered[0]
    difference = int(summed[own.run] - rival[1])
    p = best_case_p(difference)
    per = LAST_EPOCHS * n if scoring == MEAN_LAST else n
    shown = ", ".join(f"{kernels_label(_kernels(logs, r))} {v:.0f}/{per}" for r, v in ordered)
    pooled = (f" The {LAST_EPOCHS} epochs score the same {n} images again (at new random augmentations), so their {per} "
              "scorings are not independent images: pooled as if they were, the best case overstates what they can show"
              if scoring == MEAN_LAST else "")
    separable = ("below" if p < PAIRED_ALPHA else "not below")
    why = (f"by the {SCORING_WORDS[scoring]}, the combinations rank {shown}: {kernels_label(own.kernels)} is "
           f"{'first' if rank == 1 else f'number {rank}'}{' (tied with ' + ', '.join(ties) + ')' if ties else ''}. Against "
           f"{kernels_label(_kernels(logs, rival[0]))} the difference is {difference:+d} of {per}. The logs give counts of "
           f"the same {n} validation images in every run, not per-image outcomes, so no paired test can be computed; its "
           f"most favourable case (every image that differs goes one way: exact McNemar, b = {abs(difference)}, c = 0) "
           f"gives p = {p:.3g}, {separable} {PAIRED_ALPHA:g}; every other arrangement of the same counts gives a larger p"
           + (f", so no arrangement makes the difference significant: {n} images cannot separate them" if p >= PAIRED_ALPHA
              else ", so a difference this large could be significant if the outcomes fall that way") + f".{pooled}")
    quantity = (f"{claim.quantity}, by the {SCORING_WORDS[scoring]} in the {len(logs)} released runs "
                f"(unit: image, the same {n} images in every run)")
    separated = rank > 1 and p < PAIRED_ALPHA  # a finding only where the images could tell the two apart
    return _row(claim, quantity, float(rank), None, CONSISTENT if rank == 1 else INCONSISTENT, why, logs_label(logs),
                kind=RELEASED_CONTRADICTS if separated else "", unit=IMAGE)


LOSS_STATISTICS = {"lowest over the epochs": lambda log: min(e.val_loss for e in log.epochs),
                   "last epoch": lambda log: log.epochs[-1].val_loss,
                   f"mean of the last {LAST_EPOCHS} epochs": lambda log: statistics.fmean(
                       e.val_loss for e in log.epochs[-LAST_EPOCHS:])}


def _kernels(logs: Sequence[LogRecord], run: str) -> tuple[int, ...]:
    return next(log.kernels for log in logs if log.run == run)


def _loss_ranking_row(claim: Claim, logs: list[LogRecord], statistic: str, own: LogRecord) -> AuditRow:
    values = {log.run: LOSS_STATISTICS[statistic](log) for log in logs}
    ordered = _ranked(values, highest_first=False)
    rank = _rank_of(ordered, own.run, False)
    shown = ", ".join(f"{kernels_label(_kernels(logs, r))} {v:.4f}" for r, v in ordered)
    why = (f"the logs record no mean squared error: {_evidence(own, 'val_loss', 'loss')}. By that validation loss "
           f"({statistic}) the combinations rank {shown}: {kernels_label(own.kernels)} is "
           f"{'the lowest' if rank == 1 else f'number {rank}'}. A mean loss per epoch gives no per-image losses, so "
           "whether the differences exceed the spread over images cannot be said from the logs")
    quantity = f"{claim.quantity}: the validation loss ({statistic}) in the {len(logs)} released runs, not an MSE"
    return _row(claim, quantity, float(rank), None, NOT_CHECKABLE, why, logs_label(logs))


def audit_log_ranking(claim: Claim, evidence: ReleasedEvidence) -> list[AuditRow]:
    logs = _logs_of(evidence, claim.dataset)
    own = [log for log in logs if tuple(sorted(log.kernels)) == tuple(sorted(claim.kernels))]
    if len(logs) < 2 or len(own) != 1:
        return []
    if claim.fact == "accuracy":
        return [_accuracy_ranking_row(claim, logs, s, own[0]) for s in (BEST, LAST, MEAN_LAST)]
    return [_loss_ranking_row(claim, logs, s, own[0]) for s in LOSS_STATISTICS]


# --------------------------------------------------------------------------- log_protocol


def _agreed(logs: Sequence[LogRecord], name: str):
    values = {repr(log.value(name)) for log in logs}
    if len(values) != 1:
        raise GraspReproError(f"the released logs disagree on {name}: {sorted(values)}")
    return logs[0].value(name)


def _folds_rows(claim: Claim, logs: list[LogRecord], evidence: ReleasedEvidence) -> list[AuditRow]:
    folds, n = _agreed(logs, "folds"), _agreed(logs, "validation_images")
    if folds is None:
        return []
    whole = dataset_images(logs[0])
    fifth = f", where five folds of the {whole} images would score about {whole / 5:.0f} each" if whole else ""
    why = (f"one training/validation cut per run, no folds: every epoch of all {len(logs)} released runs scores the same "
           f"{n} images{fifth}. The paper: \"{claim.source}\" The released runs: "
           f"{_evidence(logs[0], 'split_mode', 'validation_images')}")
    rows = [_row(claim, f"{claim.quantity}: the released runs' split", float(folds), None,
                 CONSISTENT if folds == claim.claimed else INCONSISTENT, why, logs_label(logs),
                 rests_on=("the released runs are the paper's kernel-comparison runs",),
                 kind="" if folds == claim.claimed else PROTOCOL_CONTRADICTION)]
    record = evidence.object_list
    cut = _ordered_split(record, logs[0].value("train_share")) if record is not None else None
    if cut is not None:
        fold = record.parts(cut)
        images, objects, shared = fold["images"], fold["objects"], fold["shared_objects"]["train-val"]
        ids = distributed_ids()
        train = int(math.floor(float(logs[0].value("train_share")) * len(ids)))
        finding = (f"the script's cut of the {len(ids)} images, sorted (the first {train} train, the last {len(ids) - train} "
                   f"validate: {ids[train]}-{ids[-1]} with the gap 0950-0999), gives validation images of "
                   f"{objects['val']} objects, {shared} of them also among the {objects['train']} training objects: "
                   "close to an object-wise cut, not an image-wise one")
        rows.append(_row(claim, f"{claim.quantity}: the objects of the released runs' validation images, by the object "
                         f"list (unit: object)", float(objects["val"]), None, NOT_CLAIMED,
                         f"{finding} (by the object list's index reading: {record.reading}; images "
                         f"{images['train']}/{images['val']})", f"{logs_label(logs)}; {record.label}", of_claim=False,
                         finding=finding))
    return rows


def _ordered_split(record: ObjectListRecord, share) -> str | None:
    """The record's split that cuts as the script does (mode 'ordered' at the script's train share)."""
    for name, split in record.splits.items():
        if split["split"]["mode"] == "ordered" and share is not None and math.isclose(split["split"]["train_fraction"],
                                                                                      float(share)):
            return name
    return None


def _throughput_row(claim: Claim, log: LogRecord, gflop: GflopCounter) -> AuditRow:
    from grasprepro.models.flops import ASSUMED_TFLOPS, TRAINING_FACTOR

    whole, share = dataset_images(log), log.value("train_share")
    seconds = statistics.median(e.train_seconds for e in log.epochs)
    if whole is None or share is None:
        samples, rate = None, None
        count = "the training images of an epoch are not established"
    else:
        samples = int(math.floor(float(share) * whole))
        rate = samples / seconds
        count = f"{samples} = floor({float(share):g} x {whole}) training images an epoch"
    variant = log.value("variant") or "released"
    flops = gflop(log.kernels, variant) if rate is not None else None
    if rate is None:
        finding = f"median {seconds:.2f} s of training an epoch; {count}"
    elif flops is None:
        finding = (f"{rate:.0f} training samples/s (median {seconds:.2f} s for {count}); the harness builds no "
                   f"{kernels_label(log.kernels)} attention, so no FLOPs")
    else:
        sustained = TRAINING_FACTOR * flops * rate / 1000.0
        finding = (f"{rate:.0f} training samples/s (median {seconds:.2f} s for {count}): {sustained:.1f} TFLOP/s at "
                   f"{TRAINING_FACTOR:g} x {flops:.1f} GFLOP a sample, {100 * sustained / ASSUMED_TFLOPS:.0f}% of the "
                   f"{ASSUMED_TFLOPS:g} TFLOP/s the cost model assumes")
    why = (f"{finding}. The device: {_evidence(log, 'device')}: the GPU model is not named, so the rate is of an unknown "
           "GPU. An epoch's training seconds are the time from the previous epoch's last line to its training loss line "
           f"(validation apart: median {statistics.median(e.val_seconds for e in log.epochs):.2f} s for {n_of(log)} "
           "images one at a time); they include data loading, which builds each batch on the CPU "
           f"({_evidence(log, 'train_sampler')}). The FLOPs are the harness's {variant} variant at the run's input "
           "size (its attention body is a reconstruction); the cost model counts the training steps only")
    return _row(claim, f"training throughput of the released run {log.run} ({kernels_label(log.kernels)}) on the "
                "authors' GPU, against the cost model's assumed sustained rate (grasprepro cost)",
                rate, None, NOT_CLAIMED, why, log.label, of_claim=False, finding=finding)


def _runs_rows(claim: Claim, logs: list[LogRecord], gflop: GflopCounter) -> list[AuditRow]:
    per_combination: dict[tuple[int, ...], int] = {}
    for log in logs:
        per_combination[tuple(sorted(log.kernels))] = per_combination.get(tuple(sorted(log.kernels)), 0) + 1
    runs = max(per_combination.values())
    listed = ", ".join(f"{kernels_label(k)}: {v}" for k, v in per_combination.items())
    why = (f"the paper: \"{claim.source}\" The repository releases {len(logs)} runs, one log each ({listed} per "
           f"combination), each keeping its best-on-validation weights ({_evidence(logs[0], 'selection')}); "
           f"{claim.claimed:g} runs a combination and their average cannot be recomputed from what is released")
    speed = [_throughput_row(claim, log, gflop) for log in logs]
    rates = [r.reproduced for r in speed if r.reproduced is not None]
    flops = [f for log in logs if (f := gflop(log.kernels, log.value("variant") or "released")) is not None]
    if len(rates) > 1 and len(flops) > 1:
        why += (f". Their training rates span {min(rates):.1f}-{max(rates):.1f} samples/s for networks of {min(flops):.1f}-"
                f"{max(flops):.1f} GFLOP (the throughput rows): an epoch's time hardly follows the network's FLOPs, so "
                "something other than the network's arithmetic bounds it (the data loading on the CPU is one candidate; "
                "the logs cannot tell), and each run's TFLOP/s is what it sustained, not what its GPU can")
    rows = [_row(claim, f"{claim.quantity}: runs per kernel combination released", float(runs), None, NOT_CHECKABLE, why,
                 logs_label(logs))]
    return rows + _script_rows(claim, logs) + speed


def _script_rows(claim: Claim, logs: list[LogRecord]) -> list[AuditRow]:
    """Whether the committed script can have written the logs: its epoch count against theirs."""
    constant, run = logs[0].value("epochs_constant"), _agreed(logs, "epochs_run")
    if constant is None or constant == run:
        return []
    finding = (f"the released runs trained {run} epochs, the committed script sets {constant}: the logs come from another "
               "version of it, so what its lines establish (the split, the samplers, the augmentation, the checkpoint "
               "kept) holds for the runs only as far as that version kept them")
    why = (f"{finding}. {_evidence(logs[0], 'epochs_run')} ({logs[0].fact('epochs_run').basis}); "
           f"{_evidence(logs[0], 'epochs_constant', 'checkpoint_kept')}; the logs save best_iou_<accuracy>.pth "
           f"({_evidence(logs[0], 'saved_checkpoints')}), a name the committed script never writes")
    return [_row(claim, f"{claim.quantity}: the script that wrote the released logs", float(run), None, NOT_CLAIMED, why,
                 logs_label(logs), of_claim=False, finding=finding)]


def _images_row(claim: Claim, logs: list[LogRecord]) -> list[AuditRow]:
    n, share = _agreed(logs, "validation_images"), _agreed(logs, "train_share")
    if share is None:
        return []
    sizes = dataset_sizes(n, float(share))
    whole = dataset_images(logs[0])
    finding = (f"the released runs trained and validated on {sizes[0]}-{sizes[-1]} images (n = {n} = N - "
               f"floor({float(share):g} N)): " + (f"Cornell's {whole} distributed images" if whole else "not")
               + f", not the {claim.claimed:,.0f} the sentence describes")
    why = (f"the paper: \"{claim.source}\" The released runs: {_evidence(logs[0], 'validation_images')}; "
           f"{_evidence(logs[0], 'split_mode')}")
    return [_row(claim, f"{claim.quantity}: the images the released runs used", float(whole or sizes[0]),
                 (float(sizes[0]), float(sizes[-1])), NOT_CLAIMED, why, logs_label(logs), finding=finding,
                 kind=PROTOCOL_CONTRADICTION)]


def audit_log_protocol(claim: Claim, evidence: ReleasedEvidence, gflop: GflopCounter) -> list[AuditRow]:
    logs = list(evidence.logs) if claim.dataset == "-" else _logs_of(evidence, claim.dataset)
    if not logs:
        return []
    if claim.fact == "folds":
        return _folds_rows(claim, logs, evidence)
    if claim.fact == "runs":
        return _runs_rows(claim, logs, gflop)
    return _images_row(claim, logs)


# --------------------------------------------------------------------------- object_list


def audit_object_list(claim: Claim, record: ObjectListRecord | None) -> list[AuditRow]:
    if record is None:
        return []
    every, shipped = record.all, record.distributed
    reading = f"the index reading: {record.reading}"
    if claim.fact == "images":
        ok = every["images"] == claim.claimed
        why = (f"the list's image indices run {every['first_index']:04d}-{every['last_index']:04d} with "
               f"{every['missing_indices']} missing: {every['images']:,} images; {shipped['images']} of them are the "
               "images Cornell distributes (0100-0949, 1000-1034), the ones public code reads")
        return [_row(claim, f"{claim.quantity}: image indices in the object list", float(every["images"]), None,
                     CONSISTENT if ok else INCONSISTENT, why, record.label, rests_on=("an index is an image",))]
    if claim.fact == "annotations":
        why = (f"the list has {every['lines']:,} lines (one a rectangle, {every['lines_per_image']['min']}-"
               f"{every['lines_per_image']['max']} an image), {shipped['lines']:,} of them on the {shipped['images']} "
               f"distributed images ({reading}); neither is {claim.claimed:,.0f}. Which rectangles a line stands for (all "
               "labelled, or some) is not stated in the file, so the list does not check the count: the rectangle files "
               "(pcd*cpos.txt, pcd*cneg.txt) would")
        return [_row(claim, f"{claim.quantity}: lines of the object list", float(every["lines"]), None, NOT_CHECKABLE,
                     why, record.label)]
    rows = []
    for block, words, basis in ((every, f"over all {every['images']:,} images of the list", ()),
                                (shipped, f"over the {shipped['images']} distributed images", (reading,))):
        ok = block["objects"] == claim.claimed
        why = (f"{block['objects']} distinct object ids {words} ({block['names']} distinct names, several ids "
               f"sharing one; {block['images_per_object']['min']}-{block['images_per_object']['max']} images an "
               f"object), not {claim.claimed:,.0f}")
        rows.append(_row(claim, f"{claim.quantity}: object ids in the object list, {words}", float(block["objects"]),
                         None, CONSISTENT if ok else INCONSISTENT, why, record.label,
                         rests_on=("an object is one object id of the list",) + basis,
                         kind="" if ok else RELEASED_CONTRADICTS))
    return rows


# --------------------------------------------------------------------------- everything


def audit_released(claims: Sequence[Claim], evidence: ReleasedEvidence,
                   gflop: GflopCounter | None = None) -> list[AuditRow]:
    """Rows for every released check of every claim that a record bears on."""
    count = gflop or gflop_from_models()
    rows: list[AuditRow] = []
    for claim in claims:
        for check in (c for c in claim.checks if c in RELEASED_CHECKS):
            if check == "log_accuracy":
                rows += audit_log_accuracy(claim, evidence)
            elif check == "log_ranking":
                rows += audit_log_ranking(claim, evidence)
            elif check == "log_protocol":
                rows += audit_log_protocol(claim, evidence, count)
            else:
                rows += audit_object_list(claim, evidence.object_list)
    return rows


def released_source(row: AuditRow) -> str:
    """Which released file a row reads: the logs or the object list (from its data label's owned first words)."""
    if row.basis != RELEASED:
        return ""
    return LOG_DATA if row.data.startswith(LOG_DATA) else OBJECT_LIST_DATA
