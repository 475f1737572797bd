"""An audit row and the audit's vocabulary: verdicts, bases, hypotheses; the numbers as the rows print them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from grasprepro.models.configs import GRATTNET_VARIANTS

CONSISTENT = "consistent"
INCONSISTENT = "inconsistent"
NOT_CHECKABLE = "not checkable on this data"
#: Measured, but under conditions other than the claim's (device, weights, images): shown beside it, no verdict.
NOT_COMPARABLE = "not comparable"
#: Arithmetic on the paper's numbers about something the paper does not claim (the significance of a difference):
#: the row states what the arithmetic shows (its `finding`), never a verdict on the paper.
NOT_CLAIMED = "not claimed"
VERDICTS = (CONSISTENT, INCONSISTENT, NOT_CHECKABLE, NOT_COMPARABLE, NOT_CLAIMED)

SYNTHETIC_WHY = "reproduced on synthetic data: shows the pipeline runs, not a reproduction of the paper's number"
DATA_BACKED_CHECKS = ("accuracy", "timing", "simulation")
PARAM_ROUNDING_RULES = ("nearest", "truncate")
#: Residual blocks of each GR-AttNet variant (its preset in grasprepro.models.spec).
VARIANT_BLOCKS = {variant: preset.residual_blocks for variant, preset in GRATTNET_VARIANTS.items()}
PAIRED_ALPHA = 0.05
#: An audit row's basis: counted from the model definition, recomputed from the paper's printed numbers,
#: measured by this run (data, timing, simulation), none (nothing was run), or read from a public file of real
#: evidence (the authors' released training logs, the Cornell object list: :mod:`grasprepro.report.audit.released`).
ARCHITECTURE, ARITHMETIC, MEASURED, NO_BASIS = "architecture", "arithmetic", "measured", "none"
RELEASED = "released"
BASES = (ARCHITECTURE, ARITHMETIC, MEASURED, NO_BASIS, RELEASED)
#: What a finding is, for the ranking at the top of the audit (grasprepro.report.audit.summary): a claim the paper's own
#: numbers contradict, one its released evidence contradicts, a protocol the paper states against the one its released
#: runs followed, a number raised by selecting on the set it is scored on; "" for every other row.
PAPER_CONTRADICTS_ITSELF = "paper_contradicts_itself"
RELEASED_CONTRADICTS = "released_contradicts"
PROTOCOL_CONTRADICTION = "protocol_contradiction"
SELECTION_EFFECT = "selection_effect"
KINDS = ("", PAPER_CONTRADICTS_ITSELF, RELEASED_CONTRADICTS, PROTOCOL_CONTRADICTION, SELECTION_EFFECT)
STATED_N, BACK_SOLVED = "stated_n", "back_solved"
#: Paired rows: each image scored once (the data-free reading; on data, one run pair's McNemar table, descriptive), or
#: the scorings of the claim's runs pooled (the data-free best case; on data, the image-level test that decides).
SCORED_ONCE, RUNS_POOLED = "scored_once", "runs_pooled"
HYPOTHESES = ("", STATED_N, BACK_SOLVED, SCORED_ONCE, RUNS_POOLED)
#: What a row's interval or test counts: an image, a run (seed), a simulated trial, a scene; "" for none (architecture,
#: arithmetic).
IMAGE, RUN_UNIT, TRIAL, SCENE = "image", "run", "trial", "scene"
UNITS = ("", IMAGE, RUN_UNIT, TRIAL, SCENE)

ParamCounter = Callable[[str, tuple[int, ...], str], int]
"""(architecture name as in claims.yaml, attention kernel sizes, variant) -> number of parameters."""


@dataclass(frozen=True)
class AuditRow:
    """One verdict on one claim (under one hypothesis)."""

    claim_id: str
    quantity: str
    claimed: float | None
    reproduced: float | None
    interval: tuple[float, float] | None
    verdict: str
    why: str
    data: str
    claimed_interval: tuple[float, float] | None = None
    synthetic: bool = False  # the reproduced value rests on synthetic data (from its provenance)
    basis: str = "measured"  # where the reproduced value comes from: one of BASES (what tables select rows by)
    hypothesis: str = ""  # Wilson rows: "stated_n" (the paper's stated trials) or "back_solved"; else ""
    mismatches: tuple[str, ...] = ()  # not comparable: the conditions that differ (grasprepro.report.comparability names)
    rests_on: tuple[str, ...] = ()  # what the row rests on beyond the paper: reconstructions, assumptions, open conditions
    finding: str = ""  # not claimed: what the arithmetic shows
    detectable_pct: float | None = None  # image-level paired rows: minimum detectable difference (report.paired_images)
    unit: str = ""  # what the interval or test counts: one of UNITS
    interval_method: str = ""  # how `interval` was computed, in words a reader can check
    prov_dtype: str = ""  # the reproduced value's own dtype (the evaluation's, the timing's main rows); "" where none
    prov_train_dtype: str = ""  # the dtype its networks trained in (from their checkpoints); "" where none trained here
    prov_train_precision: str = ""  # how that was chosen (the checkpoints' precision records)
    kind: str = ""  # one of KINDS: what the finding is, for the summary's ranking; "" for the other rows

    @property
    def verdict_text(self) -> str:
        """The verdict in words, carrying what it rests on: "consistent (reconstructed architecture)"."""
        if self.verdict == NOT_CLAIMED:
            return self.finding
        if self.verdict == NOT_COMPARABLE and self.mismatches:
            from grasprepro.report.comparability import CONDITION_WORDS

            return f"{NOT_COMPARABLE} ({', '.join(CONDITION_WORDS.get(m, m) for m in self.mismatches)})"
        if self.verdict in (CONSISTENT, INCONSISTENT) and self.rests_on:
            return f"{self.verdict} ({'; '.join(self.rests_on)})"
        return self.verdict

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        if self.basis not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got {self.basis!r}")
        if self.hypothesis not in HYPOTHESES:
            raise ValueError(f"hypothesis must be one of {HYPOTHESES}, got {self.hypothesis!r}")
        if self.unit not in UNITS:
            raise ValueError(f"unit must be one of {UNITS}, got {self.unit!r}")
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        if (self.verdict == NOT_CLAIMED) != bool(self.finding):
            raise ValueError("a 'not claimed' row states its finding, and only such a row has one")


def pct(value: float) -> str:
    return f"{value:.1f}%"


def pct_interval(lo: float, hi: float) -> str:
    return f"[{lo:.1f}%, {hi:.1f}%]"


def count_text(value: float) -> str:
    return f"{value:,.0f}"
