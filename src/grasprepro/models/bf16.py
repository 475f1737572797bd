"""The ``bf16`` setting of a recipe or a bench: its values and their parsing (torch-free).

``auto`` is decided once per run (:mod:`grasprepro.train.precision_decision`; by hand, per job, by
:func:`grasprepro.models.precision.choose_bf16`), ``true`` and ``false`` are forced. Importing this module imports
nothing beyond the standard library: the plan of a preset reads it while the workflow builds its DAG.
"""

from __future__ import annotations

from grasprepro import GraspReproError

#: The values of the recipe's ``bf16``, as :func:`parse_bf16_setting` spells them.
BF16_AUTO = "auto"
BF16_SETTINGS = (BF16_AUTO, "true", "false")


def parse_bf16_setting(value: object, where: str = "training.bf16") -> str:
    """The setting as ``auto`` | ``true`` | ``false``; anything else is an error naming `where`."""
    if value is True or value is False:
        return "true" if value else "false"
    if value == BF16_AUTO:
        return BF16_AUTO
    raise GraspReproError(f"{where}: expected true, false or auto, got {value!r}")
