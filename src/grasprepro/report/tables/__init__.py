"""Tables 2–5 of the paper, rebuilt from the loaded results, with the claimed values beside, and the report's other
tables (selection bias, paired tests, protocol sensitivity, seeds): one module per table or family of tables, the
cells' formatting in :mod:`~grasprepro.report.tables.format`, the table object and its files in
:mod:`~grasprepro.report.tables.table`, every table written by :mod:`~grasprepro.report.tables.write`.

Every table row that rests on a dataset carries that dataset's name, source and image count,
and ``data`` (synthetic | real; none for a simulation policy no dataset fed) from the results'
provenance fields (:mod:`grasprepro.report.results`); the centre-grasp baseline is a row of every accuracy table.
Accuracies are in percent: mean ± std of the per-run accuracy and a pooled Wilson 95% interval (image sampling
only); the verdict interval beside it counts runs (:class:`grasprepro.report.seeds.RunVerdict`).
The paper's protocol reports the best-on-validation checkpoint scored on the validation fold
that selected it; the tables also show the last epoch and the held-out test part.

Notes that state a finding are generated from the audit rows they summarise (and name them);
notes that describe a setting are read from the results (the metric each evaluation used, the
device each timing ran on). Groups a preset did not run appear as rows whose ``status`` is
"not run in this preset".

:data:`~grasprepro.report.tables.table.PAPER_ROW_FIELDS` and :data:`~grasprepro.report.tables.table.PAPER_COLUMNS`
say where a table's CSV holds the rows and columns of the paper's own tables (``paper_tables/structure.yaml``;
:mod:`grasprepro.report.paper_structure` compares the two).
"""
