"""How the plan writes a job's typed arguments on a command line (one shell word each).

Every rule's command takes its values from the plan's jobs (:mod:`grasprepro.plan.jobs`), formatted here: a
structure as one shell-quoted JSON word (the commands parse it strictly: :meth:`grasprepro.models.spec.ModelSpec.from_json`,
:meth:`grasprepro.evaluate.metric.MetricSettings.from_json`, ...), a flag as its option or nothing, a boolean as
``true`` | ``false``.
"""

from __future__ import annotations

import json
import shlex
from typing import Any


def json_arg(value: Any) -> str:
    """A value as one shell-quoted JSON argument (keys sorted, no spaces)."""
    return shlex.quote(json.dumps(value, sort_keys=True, separators=(",", ":")))


def flag(option: str, on: bool) -> str:
    """`option` when `on`, else nothing."""
    return option if on else ""


def boolean(value: bool) -> str:
    """A boolean as a command's ``true`` | ``false``."""
    return "true" if value else "false"
