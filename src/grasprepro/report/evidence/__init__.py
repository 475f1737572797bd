"""The paper's released evidence, read strictly: the authors' training logs and the Cornell object list.

- :mod:`grasprepro.report.evidence.grattnet_log`: a GR-AttNet training log (its ``train.log`` or its ``train.csv``) read
  into per-epoch records, and the JSON record ``grasprepro import-log`` writes (sha256, source, device, protocol facts
  each with its basis);
- :mod:`grasprepro.report.evidence.scripts`: what the authors' scripts (``train.py``, ``network.py``) establish, as facts
  whose quoted lines are checked against the script file;
- :mod:`grasprepro.report.evidence.object_list`: the Cornell object list's statistics and the object-wise folds computed on
  it, as the JSON record ``grasprepro object-list`` writes.

The audit reads the records (:mod:`grasprepro.report.audit.released`), never the fetched files.
"""
