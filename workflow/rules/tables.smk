# Tables 2-5, the figures and the audit: the paper's claims beside what this preset reproduced.
# The tables read only result files (each carries its provenance), never the config.


def tables_metrics_files():
    """Every training run's per-epoch metrics (the training-curves figure)."""
    return [run_file(layout.METRICS, run) for run in experiment_runs()]


def table_outputs():
    """Each table's CSV (in the report, captioned by workflow/report/<name>.rst) and LaTeX, then every table's notes
    (layout.TABLE_NAMES)."""
    outputs = {}
    for name in layout.TABLE_NAMES:
        outputs[name] = report(result(layout.TABLE_CSV, name=name), caption=f"../report/{name}.rst", category="Paper tables")
        outputs[f"{name}_tex"] = result(layout.TABLE_TEX, name=name)
    return {**outputs, **{f"{name}_notes": result(layout.TABLE_NOTES, name=name) for name in layout.TABLE_NAMES}}


def figure_outputs():
    """Each figure's PNG (in the report, captioned by workflow/report/fig_<name>.rst) and PDF (layout.FIGURE_NAMES)."""
    outputs = {}
    for name in layout.FIGURE_NAMES:
        for fmt in layout.FIGURE_FORMATS:
            path = result(layout.FIGURE, name=name, format=fmt)
            shown = fmt == layout.FIGURE_FORMATS[0]
            outputs[f"{name}_{fmt}"] = report(path, caption=f"../report/fig_{name}.rst", category="Figures") if shown else path
    return outputs


rule paper_tables:
    input:
        accuracy=result(layout.ACCURACY),
        metrics=tables_metrics_files(),
        timing=timing_files(),
        per_image=per_image_files(),
        simulation=result(layout.SIMULATION_SUMMARY),
        simulation_paired=result(layout.SIMULATION_PAIRED),
        claims=CLAIMS,
        released_logs=RELEASED_LOGS,
        object_list=RELEASED_OBJECT_LIST,
    output:
        **table_outputs(),
        **figure_outputs(),
        audit_csv=report(result(layout.AUDIT_CSV), caption="../report/audit.rst", category="Audit"),
        # The audit's own summary is its caption in the HTML report: a file this rule writes, found from the rule file.
        audit_md=report(result(layout.AUDIT_MD), caption=f"../../{result(layout.AUDIT_SUMMARY)}", category="Audit"),
        audit_summary=result(layout.AUDIT_SUMMARY),
    params:
        out=RESULTS,
        rehearsal="--rehearsal" if C.get("rehearsal", default=False) else "",
    log:
        f"{LOGS}/paper_tables.log",
    benchmark:
        f"{BENCH}/paper_tables.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    shell:
        "grasprepro tables --claims {input.claims} --accuracy {input.accuracy} --per-image {input.per_image}"
        " --metrics {input.metrics} --timing {input.timing} --simulation {input.simulation}"
        " --simulation-paired {input.simulation_paired}"
        " --released-logs {input.released_logs} --object-list {input.object_list}"
        " {params.rehearsal} --out {params.out} > {log} 2>&1"
