"""The kinds of grasp policy a preset's simulation names (torch- and PyBullet-free).

A policy of ``simulation.policies`` is the geometric heuristic (:data:`HEURISTIC`,
:class:`grasprepro.simulation.policy.HeuristicPolicy`) or a model the preset trains (a trained network). The plan of
a preset reads these names while the workflow builds its DAG, so importing this module imports nothing beyond the
standard library.
"""

from __future__ import annotations

#: The policy of simulation trials that runs no network.
HEURISTIC = "heuristic"
#: The kind of every other policy (a trained network of the preset).
NETWORK = "network"


def policy_kind(policy: str) -> str:
    """``heuristic`` or ``network``."""
    return HEURISTIC if policy == HEURISTIC else NETWORK
