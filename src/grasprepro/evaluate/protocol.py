"""The evaluation protocols' names, and which IoU decides an image's verdict under each (one owner).

:mod:`grasprepro.evaluate.evaluation` says how each protocol prepares and judges an image; the config schema,
:mod:`grasprepro.paper.claims` (a claim's ``protocol``) and :mod:`grasprepro.report.results` (the accuracy table's
``protocol`` column) use these names. Importing this module imports nothing beyond the standard library.
"""

from __future__ import annotations

#: The evaluation protocols, by name (the config's ``evaluation.protocol`` and ``also_protocols``; the schema is
#: tested against them).
PROTOCOLS = ("public", "exact", "foreground")
#: Which IoU decides an image's verdict under each protocol (keys of :func:`grasprepro.evaluate.evaluation.accuracy_summary`).
PROTOCOL_IOU = {"public": "raster", "exact": "exact", "foreground": "exact"}
