"""Figures of the grasp trials: the rendered scene with the predicted grasp drawn."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from grasprepro.atomic import atomic_path  # noqa: E402
from grasprepro.grasp import GraspRectangle  # noqa: E402
from grasprepro.simulation.mapping import jaw_endpoints  # noqa: E402


def draw_grasp(ax, rect: GraspRectangle, color: str = "lime", label: str | None = None) -> None:
    """Draw a grasp rectangle: its outline, and the jaw opening as a thicker line."""
    corners = np.vstack([rect.corners(), rect.corners()[:1]])
    ax.plot(corners[:, 0], corners[:, 1], color=color, linewidth=1.2, label=label)
    (x0, y0), (x1, y1) = jaw_endpoints(rect)
    ax.plot([x0, x1], [y0, y1], color=color, linewidth=2.2, alpha=0.6)
    ax.plot([rect.x], [rect.y], marker="+", color=color, markersize=8)


def scene_figure(rgb: np.ndarray, grasps: list[GraspRectangle], out: str | os.PathLike, title: str = "",
                 depth: np.ndarray | None = None, max_drawn: int = 1) -> None:
    """Write a PNG of the rendered scene (and depth, if given) with the best `max_drawn` grasps drawn."""
    panels = 2 if depth is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(5.2 * panels, 4.2), squeeze=False)
    axes[0, 0].imshow(rgb)
    if depth is not None:
        shown = axes[0, 1].imshow(depth, cmap="viridis")
        fig.colorbar(shown, ax=axes[0, 1], fraction=0.046, label="z-depth (m)")
    for ax in axes[0]:
        for i, rect in enumerate(grasps[:max_drawn]):
            draw_grasp(ax, rect, color="lime" if i == 0 else "orange")
        ax.set_axis_off()
    if not grasps:
        axes[0, 0].text(5, 15, "no grasp predicted", color="red")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def trial_scene_figure(n_objects: int, seed: int, trial: int, policy, out: str | os.PathLike, title: str = "") -> None:
    """Rebuild a trial's first scene, predict with `policy` and write the PNG with the best grasp drawn."""
    from grasprepro.simulation.trials import first_attempt_view

    frame, grasps = first_attempt_view(n_objects, seed, trial, policy)
    scene_figure(frame.rgb, grasps, out, title=title or f"{n_objects} objects, seed {seed}, trial {trial}", depth=frame.depth)


def figure_name(policy: str, n_objects: int) -> str:
    """The file name of a policy's scene figure at `n_objects` objects."""
    return f"{policy}_n{int(n_objects)}.png"


def first_trial_figures(trials, attempts, records: dict[str, dict], out_dir: str | os.PathLike) -> list[Path]:
    """One PNG per policy and number of objects in `out_dir` (:func:`figure_name`): the scene of its first listed
    trial with the policy's grasp, titled with that trial's first attempt's outcome; `records` are the chunks' setups
    (:func:`grasprepro.simulation.summary.policy_records`)."""
    from grasprepro.simulation.policy import make_policy

    written = []
    for policy_name, group in trials.groupby("policy", sort=True):
        setup = records[policy_name]
        policy = make_policy(setup["policy_source"], setup.get("policy_scale") or "metric")
        for n_objects, rows in group.groupby("n_objects", sort=True):
            first = rows.iloc[0]
            outcome = attempts[
                (attempts["policy"] == policy_name) & (attempts["n_objects"] == n_objects)
                & (attempts["seed"] == first.seed) & (attempts["trial"] == first.trial) & (attempts["attempt"] == 1)
            ].iloc[0]
            result = "success" if outcome["success"] else f"failed: {outcome['failure_type']} ({outcome['failure_rule']})"
            title = f"{policy_name}, {n_objects} objects (seed {first.seed}, trial {first.trial}): first attempt {result}"
            path = Path(out_dir) / figure_name(policy_name, n_objects)
            trial_scene_figure(int(n_objects), int(first.seed), int(first.trial), policy, path, title)
            written.append(path)
    return written
