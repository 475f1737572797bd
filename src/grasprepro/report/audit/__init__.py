"""The audit: each claim of the paper against what the harness reproduced.

Data-free checks (every preset runs them): parameter counts of the architectures,
Table 5's Wilson intervals recomputed and the number of attempts behind them
back-solved, the "four times the trials" half-width, stated bounds against the
paper's own numbers, and whether a claimed improvement is distinguishable at the paper's
own sample size (:func:`audit_paired`). Data-backed checks (accuracy, timing, simulation,
the paired test on per-image results) live in :mod:`grasprepro.report.audit.data_backed`; they go
through :func:`check_value`, which never lets a synthetic-data number read as a
reproduction (it decides from the result's provenance field, not from any text).

A claim can give several rows, one per hypothesis (e.g. both architecture variants,
or the stated n and the back-solved n); every claim gives at least one row.
"""
