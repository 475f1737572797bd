# Evaluation: the rectangle metric on each run's best and last checkpoints, the centre-grasp baseline
# beside them, then one table of all runs.


rule evaluate:
    input:
        unpack(inputs("evaluate")),
    output:
        **outputs("evaluate"),
    params:
        **params("evaluate"),
    log:
        **logs("evaluate"),
    benchmark:
        benchmark("evaluate")
    conda:
        ENV
    threads: threads("evaluate")
    resources:
        **resources("evaluate"),
    shell:
        "grasprepro --job-clock {log.clock} evaluate --run {params.run} --record {input.record} {params.images} --metric-json {params.metric}"
        " --per-image {output.per_image} --summary {output.summary} > {log.job} 2>&1"


rule baseline:
    input:
        unpack(inputs("baseline")),
    output:
        **outputs("baseline"),
    params:
        **params("baseline"),
    log:
        **logs("baseline"),
    benchmark:
        benchmark("baseline")
    conda:
        ENV
    threads: threads("baseline")
    resources:
        **resources("baseline"),
    shell:
        "grasprepro --job-clock {log.clock} baseline --train-record {input.train_record} --splits {input.splits} --fold {wildcards.fold}"
        " --input-size {params.input_size} {params.other} --metric-json {params.metric}"
        " --per-image {output.per_image} --summary {output.summary} > {log.job} 2>&1"


rule collect_accuracy:
    input:
        unpack(inputs("collect_accuracy")),
    output:
        **outputs("collect_accuracy"),
    log:
        **logs("collect_accuracy"),
    benchmark:
        benchmark("collect_accuracy")
    conda:
        ENV
    threads: threads("collect_accuracy")
    resources:
        **resources("collect_accuracy"),
    shell:
        "grasprepro collect-accuracy --out {output} {input.summaries} > {log.job} 2>&1"
