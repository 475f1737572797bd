# Tables 2-5, the figures and the audit: the paper's claims beside what this preset reproduced.
# The tables read only result files (each carries its provenance), never the config.


rule paper_tables:
    input:
        unpack(inputs("paper_tables")),
    output:
        **outputs("paper_tables"),
    params:
        **params("paper_tables"),
    log:
        **logs("paper_tables"),
    benchmark:
        benchmark("paper_tables")
    conda:
        ENV
    threads: threads("paper_tables")
    resources:
        **resources("paper_tables"),
    shell:
        "grasprepro tables --claims {input.claims} --accuracy {input.accuracy} --per-image {input.per_image}"
        " --metrics {input.metrics} --timing {input.timing} --simulation {input.simulation}"
        " --simulation-paired {input.simulation_paired}"
        " --released-logs {input.released_logs} --object-list {input.object_list}"
        " {params.rehearsal} --out {params.out} > {log.job} 2>&1"
