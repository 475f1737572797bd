"""Table 5, paired: the same scenes for every policy, McNemar on tables cleared (the trial as the unit), the sign-flip
test on per-scene success shares (the scene as the unit), the table and its loader."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
import pybullet as pb
import pytest
import resultfiles as rf

from grasprepro import GraspReproError
from grasprepro.metrics import exact_mcnemar_p
from grasprepro.report.results import load_simulation_paired
from grasprepro.report.tables.simulation import table5_paired
from grasprepro.simulation.paired import NOT_RUN_NEEDS_TWO, PAIRED_COLUMNS, paired_results, policy_pairs
from grasprepro.simulation.policy import HeuristicPolicy
from grasprepro.simulation.trials import ATTEMPT_COLUMNS, TRIAL_COLUMNS, prepare_world, run_trial

RECORDS = {"att": rf.policy_record("grattnet", rf.CORNELL_SYN, "grattnet-3-7"),
           "cnn": rf.policy_record("grcnn", rf.CORNELL_SYN, "grcnn"),
           "heuristic": rf.policy_record("heuristic", None)}


# --------------------------------------------------------------------------- the statistics, by hand


def test_exact_mcnemar_by_hand():
    # b = 5, c = 1: P(X <= 1 or X >= 5), X ~ Bin(6, 1/2) = 2 (1 + 6) / 64 = 0.21875.
    assert exact_mcnemar_p(5, 1) == pytest.approx(0.21875, rel=1e-12)
    assert exact_mcnemar_p(0, 0) == 1.0


# --------------------------------------------------------------------------- hand-made trial and attempt CSVs


def _frames(outcomes: dict[str, list[bool]], attempts: dict[str, list[list[bool]]], n_objects: int = 5):
    """Trials and attempts frames: per policy, each trial's cleared flag and its attempts' successes."""
    trial_rows, attempt_rows = [], []
    for policy, cleared in outcomes.items():
        for trial, (ok, tries) in enumerate(zip(cleared, attempts[policy])):
            trial_rows.append({"n_objects": n_objects, "seed": 7, "trial": trial, "policy": policy, "success": ok,
                               "attempts": len(tries), "successes": sum(tries)})
            attempt_rows += [{"n_objects": n_objects, "seed": 7, "trial": trial, "policy": policy, "attempt": i + 1,
                              "success": s} for i, s in enumerate(tries)]
    return (pd.DataFrame(trial_rows).reindex(columns=TRIAL_COLUMNS),
            pd.DataFrame(attempt_rows).reindex(columns=ATTEMPT_COLUMNS))


def test_paired_rows_from_hand_made_trials():
    # 8 trials: both cleared trial 0; only att trials 1-5 (b = 5); only cnn trial 6 (c = 1); neither trial 7.
    cleared = {"att": [True, True, True, True, True, True, False, False],
               "cnn": [True, False, False, False, False, False, True, False],
               "heuristic": [True] * 8}
    # Attempts: in trials 3-7 cnn made no attempt, so those scenes are skipped (5); scenes 0-2 give shares
    # att 3/4, 2/2, 2/2 and cnn 1/4, 1/3, 3/3: differences +1/2, +2/3, 0.
    tries = {"att": [[True] * 3 + [False], [True, True], [True, True]] + [[True]] * 5,
             "cnn": [[True, False, False, False], [True, False, False], [True, True, True]] + [[]] * 5,
             "heuristic": [[True]] * 8}
    trials, attempts = _frames(cleared, tries)
    frame = paired_results(trials, attempts, RECORDS)
    assert len(frame) == 1 and list(frame.columns) == PAIRED_COLUMNS
    row = frame.iloc[0]
    assert (row.policy_a, row.policy_b) == ("att", "cnn")  # the heuristic is not paired
    assert (row.trials, row.both_cleared, row.only_a, row.only_b, row.neither) == (8, 1, 5, 1, 1)
    assert row.mcnemar_p == pytest.approx(0.21875)
    assert (row.attempts_a, row.successes_a, row.attempts_b, row.successes_b) == (13, 12, 10, 5)
    # the per-scene test: two nonzero differences, both positive; of the 4 sign assignments one reaches their sum
    # 7/6, so p = 2 x 1/4 = 0.5 (exact); the mean over the 3 scenes (1/2 + 2/3 + 0) / 3 = 38.9 points
    assert (row.scenes, row.scenes_skipped, row.scenes_nonzero) == (3, 5, 2)
    assert row.scene_p == 0.5 and row.scene_p_mc_error == 0.0 and "exact over the 4 sign assignments" in row.scene_test
    assert row.scene_difference_pct == pytest.approx(100 * (1 / 2 + 2 / 3) / 3)
    assert row.scene_ci95_lo <= row.scene_difference_pct <= row.scene_ci95_hi
    assert row.scene_interval_method == "bootstrap over scenes, 10,000 draws, seed 0, percentile 95%"
    assert bool(row.prov_synthetic)


def test_pair_order_puts_grattnet_first_and_ignores_the_heuristic():
    records = {"a-cnn": RECORDS["cnn"], "z-att": RECORDS["att"], "heuristic": RECORDS["heuristic"]}
    assert policy_pairs(records) == [("z-att", "a-cnn")]
    assert policy_pairs({"heuristic": RECORDS["heuristic"], "z-att": RECORDS["att"]}) == []


def test_one_cnn_policy_is_not_run(tmp_path):
    trials, attempts = _frames({"att": [True], "heuristic": [False]}, {"att": [[True]], "heuristic": [[False]]})
    frame = paired_results(trials, attempts, RECORDS)
    assert list(frame["status"]) == [NOT_RUN_NEEDS_TWO]
    path = tmp_path / "paired.csv"
    frame.to_csv(path, index=False)
    loaded = load_simulation_paired(path)
    table = table5_paired(replace(_results(), simulation_paired=loaded), [])
    assert table.display()["objects"].tolist() == [NOT_RUN_NEEDS_TWO]


def test_a_policy_without_setup_is_an_error():
    trials, attempts = _frames({"att": [True], "other": [True]}, {"att": [[True]], "other": [[True]]})
    with pytest.raises(GraspReproError, match=r"\['other'\].*no setup JSON"):
        paired_results(trials, attempts, RECORDS)


def _results():
    """A LoadedResults-like object: the table reads only `simulation_paired`."""
    @dataclass(frozen=True)
    class Results:
        simulation_paired: pd.DataFrame | None = None
    return Results()


def test_table_and_loader_round_trip(tmp_path):
    trials, attempts = _frames({"att": [True, True, False], "cnn": [True, False, False]},
                               {"att": [[True], [True, False], [False]], "cnn": [[True], [False, False], [False]]})
    path = tmp_path / "paired.csv"
    paired_results(trials, attempts, RECORDS).to_csv(path, index=False)
    table = table5_paired(replace(_results(), simulation_paired=load_simulation_paired(path)), [])
    shown = table.display()
    assert shown.loc[0, "objects"] == "5" and shown.loc[0, "policy A"] == "att" and shown.loc[0, "only A (synthetic)"] == "1"
    assert shown.loc[0, "McNemar p (synthetic)"] == "1"
    assert table.frame.loc[0, "data"] == "synthetic"
    assert "no simulated comparison of GR-AttNet with GR-CNN" in table.notes[0]
    assert "No test counts attempts as units" in table.notes[0] and "CMH" not in table.latex()
    # three scenes: shares 1 - 1, 1/2 - 0, 0 - 0: one nonzero difference, p = 1
    assert shown.loc[0, "per-scene share, A - B, pp [95%], sign-flip p (synthetic)"].endswith("p = 1 (3 scenes)")
    bad = pd.read_csv(path).assign(mcnemar_p=1.5)
    bad.to_csv(path, index=False)
    with pytest.raises(GraspReproError, match=r"paired.csv: line 2: column 'mcnemar_p'"):
        load_simulation_paired(path)


# --------------------------------------------------------------------------- the same scenes for every policy


@dataclass
class Recorder:
    """Wraps a policy; keeps every frame it was shown."""

    inner: object
    depths: list[np.ndarray] = field(default_factory=list)
    rgbs: list[np.ndarray] = field(default_factory=list)

    def predict(self, rgb, depth, camera):
        self.depths.append(depth.copy())
        self.rgbs.append(rgb.copy())
        return self.inner.predict(rgb, depth, camera)


@dataclass(frozen=True)
class NoGrasp:
    """A policy that never proposes a grasp (its trials fail without touching the scene)."""

    def predict(self, rgb, depth, camera):
        return []


@pytest.fixture(autouse=True)
def robot_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GRASPREPRO_CACHE", str(tmp_path_factory.getbasetemp() / "robot-cache"))


def _poses(n_objects: int, seed: int, trial: int) -> list[tuple]:
    world, lost = prepare_world(n_objects, seed, trial)
    try:
        return [(name, *np.round(pb.getBasePositionAndOrientation(body, physicsClientId=world.client)[0], 9))
                for body, name in sorted(world.objects.items())] + [("lost", *lost)]
    finally:
        world.close()


def test_every_policy_sees_the_same_scene_trial_by_trial():
    """The first frame of trial i is the same whatever the policy (one that grasps, one that never does),
    and differs between trials; the objects' poses after the drop depend on (objects, seed, trial) alone."""
    first_frames = {}
    for name, inner in (("heuristic", HeuristicPolicy()), ("none", NoGrasp())):
        for trial in (0, 1):
            recorder = Recorder(inner)
            run_trial(2, 11, trial, recorder, name)
            first_frames[name, trial] = (recorder.depths[0], recorder.rgbs[0])
    for trial in (0, 1):
        depth_a, rgb_a = first_frames["heuristic", trial]
        depth_b, rgb_b = first_frames["none", trial]
        assert np.array_equal(depth_a, depth_b) and np.array_equal(rgb_a, rgb_b), trial
    assert not np.array_equal(first_frames["none", 0][0], first_frames["none", 1][0])
    assert _poses(2, 11, 0) == _poses(2, 11, 0) != _poses(2, 11, 1)
