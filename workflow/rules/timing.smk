# Timing: the trained best-on-validation checkpoint of each model, on the evaluated dataset's own images at
# its own preprocessing: kernel (forward) time against the full Python pipeline, in one run each.


rule time_inference:
    input:
        checkpoint=lambda wc: run_file(layout.BEST, first_run(wc.model, wc.dataset)),
        record=wildcards(layout.RECORD),
        precision=result(layout.PRECISION),
        claims=CLAIMS,
    output:
        report(wildcards(layout.TIMING), caption="../report/timing.rst", category="Timing",
               labels={"dataset": "{dataset}", "model": "{model}"}),
    params:
        repeats=C.get("timing", "repeats"),
        device=C.get("timing", "device"),
        targets=json_arg(C.get("timing", "targets")),
    log:
        f"{LOGS}/timing/{{dataset}}_{{model}}.log",
    benchmark:
        f"{BENCH}/timing/{{dataset}}_{{model}}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=30,
        gpu=1 if C.get("timing", "device") == "cuda" else 0,
    shell:
        "grasprepro time-inference --checkpoint {input.checkpoint} --record {input.record} --device {params.device}"
        " --repeats {params.repeats} --threads {threads} --targets-json {params.targets} --claims {input.claims}"
        " --label {wildcards.model} --precision {input.precision} --out {output} > {log} 2>&1"
