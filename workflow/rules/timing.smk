# Timing: the trained best-on-validation checkpoint of each model, on the evaluated dataset's own images at
# its own preprocessing: kernel (forward) time against the full Python pipeline, in one run each.


rule time_inference:
    input:
        unpack(inputs("time_inference")),
    output:
        **outputs("time_inference"),
    params:
        **params("time_inference"),
    log:
        **logs("time_inference"),
    benchmark:
        benchmark("time_inference")
    conda:
        ENV
    threads: threads("time_inference")
    resources:
        **resources("time_inference"),
    shell:
        "grasprepro time-inference --checkpoint {input.checkpoint} --record {input.record} --device {params.device}"
        " --repeats {params.repeats} --threads {threads} --targets-json {params.targets} --claims {input.claims}"
        " --label {wildcards.model} --precision {input.precision} --out {output} > {log.job} 2>&1"
