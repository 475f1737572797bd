# Tables 2-5, the figures and the audit: the paper's claims beside what this preset reproduced.
# The tables read only result files (each carries its provenance), never the config.


def tables_metrics_files():
    """Every training run's per-epoch metrics (the training-curves figure)."""
    return [f"{run_dir(*run)}/metrics.csv" for run in experiment_runs()]


rule paper_tables:
    input:
        accuracy=f"{RESULTS}/evaluate/accuracy.csv",
        metrics=tables_metrics_files(),
        timing=timing_files(),
        per_image=per_image_files(),
        simulation=f"{RESULTS}/simulation/summary.csv",
        simulation_paired=f"{RESULTS}/simulation/paired.csv",
        claims=CLAIMS,
    output:
        table2=report(f"{RESULTS}/paper_tables/table2.csv", caption="../report/table2.rst", category="Paper tables"),
        table2_tex=f"{RESULTS}/paper_tables/table2.tex",
        table3=report(f"{RESULTS}/paper_tables/table3.csv", caption="../report/table3.rst", category="Paper tables"),
        table3_tex=f"{RESULTS}/paper_tables/table3.tex",
        table3_multi=report(
            f"{RESULTS}/paper_tables/table3_multi.csv", caption="../report/table3_multi.rst", category="Paper tables"
        ),
        table3_multi_tex=f"{RESULTS}/paper_tables/table3_multi.tex",
        table4=report(f"{RESULTS}/paper_tables/table4.csv", caption="../report/table4.rst", category="Paper tables"),
        table4_tex=f"{RESULTS}/paper_tables/table4.tex",
        table5=report(f"{RESULTS}/paper_tables/table5.csv", caption="../report/table5.rst", category="Paper tables"),
        table5_tex=f"{RESULTS}/paper_tables/table5.tex",
        table5_paired=report(
            f"{RESULTS}/paper_tables/table5_paired.csv", caption="../report/table5_paired.rst", category="Paper tables"
        ),
        table5_paired_tex=f"{RESULTS}/paper_tables/table5_paired.tex",
        selection_bias=report(
            f"{RESULTS}/paper_tables/selection_bias.csv", caption="../report/selection_bias.rst", category="Paper tables"
        ),
        selection_bias_tex=f"{RESULTS}/paper_tables/selection_bias.tex",
        paired=report(f"{RESULTS}/paper_tables/paired_tests.csv", caption="../report/paired_tests.rst", category="Paper tables"),
        paired_tex=f"{RESULTS}/paper_tables/paired_tests.tex",
        sensitivity=report(
            f"{RESULTS}/paper_tables/protocol_sensitivity.csv", caption="../report/protocol_sensitivity.rst",
            category="Paper tables",
        ),
        sensitivity_tex=f"{RESULTS}/paper_tables/protocol_sensitivity.tex",
        seeds=report(f"{RESULTS}/paper_tables/seeds.csv", caption="../report/seeds.rst", category="Paper tables"),
        seeds_tex=f"{RESULTS}/paper_tables/seeds.tex",
        notes=expand(f"{RESULTS}/paper_tables/{{name}}.notes.txt", name=TABLE_NAMES),
        accuracy_kernels=report(
            f"{RESULTS}/figures/accuracy_kernels.png", caption="../report/fig_accuracy_kernels.rst", category="Figures"
        ),
        accuracy_kernels_pdf=f"{RESULTS}/figures/accuracy_kernels.pdf",
        timing=report(f"{RESULTS}/figures/timing.png", caption="../report/fig_timing.rst", category="Figures"),
        timing_pdf=f"{RESULTS}/figures/timing.pdf",
        simulation=report(f"{RESULTS}/figures/simulation.png", caption="../report/fig_simulation.rst", category="Figures"),
        simulation_pdf=f"{RESULTS}/figures/simulation.pdf",
        training_curves=report(
            f"{RESULTS}/figures/training_curves.png", caption="../report/fig_training_curves.rst", category="Figures"
        ),
        training_curves_pdf=f"{RESULTS}/figures/training_curves.pdf",
        audit_csv=report(f"{RESULTS}/audit.csv", caption="../report/audit.rst", category="Audit"),
        audit_md=report(f"{RESULTS}/audit.md", caption="../report/audit.rst", category="Audit"),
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
        " {params.rehearsal} --out {params.out} > {log} 2>&1"
