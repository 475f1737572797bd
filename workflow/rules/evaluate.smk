# Evaluation: the rectangle metric on each run's best and last checkpoints, the centre-grasp baseline
# beside them, then one table of all runs.


rule evaluate:
    input:
        best=wildcards(layout.BEST),
        last=wildcards(layout.LAST),
        splits=wildcards(layout.SPLITS),
        record=result(layout.RECORD, dataset="{eval_dataset}"),
    output:
        summary=wildcards(layout.RUN_SUMMARY),
        per_image=wildcards(layout.RUN_PER_IMAGE),
    params:
        images=lambda wc, input: f"--splits {input.splits} --fold {wc.fold}" if wc.eval_dataset == wc.dataset else "--all-images",
        run=lambda wc, input: os.path.dirname(input.best),
        metric=metric_json(),
    log:
        **job_logs(f"{LOGS}/evaluate", layout.EVALUATE_JOB),
    benchmark:
        job_file(f"{BENCH}/evaluate", layout.EVALUATE_JOB, ".tsv")
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=lambda wc: evaluation_resources("evaluate", wc)["mem_mb"],
        runtime=lambda wc: evaluation_resources("evaluate", wc)["runtime"],
    shell:
        "grasprepro --job-clock {log.clock} evaluate --run {params.run} --record {input.record} {params.images} --metric-json {params.metric}"
        " --per-image {output.per_image} --summary {output.summary} > {log.job} 2>&1"


rule baseline:
    input:
        train_record=wildcards(layout.RECORD),
        splits=wildcards(layout.SPLITS),
        record=result(layout.RECORD, dataset="{eval_dataset}"),
    output:
        summary=wildcards(layout.BASELINE_SUMMARY),
        per_image=wildcards(layout.BASELINE_PER_IMAGE),
    params:
        other=lambda wc, input: "" if wc.eval_dataset == wc.dataset else f"--record {input.record}",
        input_size=C.get("training", "input_size"),
        metric=metric_json(),
    log:
        **job_logs(f"{LOGS}/evaluate", layout.BASELINE_JOB),
    benchmark:
        job_file(f"{BENCH}/evaluate", layout.BASELINE_JOB, ".tsv")
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=lambda wc: evaluation_resources("baseline", wc)["mem_mb"],
        runtime=lambda wc: evaluation_resources("baseline", wc)["runtime"],
    shell:
        "grasprepro --job-clock {log.clock} baseline --train-record {input.train_record} --splits {input.splits} --fold {wildcards.fold}"
        " --input-size {params.input_size} {params.other} --metric-json {params.metric}"
        " --per-image {output.per_image} --summary {output.summary} > {log.job} 2>&1"


rule collect_accuracy:
    input:
        evaluation_summaries(),
    output:
        report(result(layout.ACCURACY), caption="../report/accuracy.rst", category="Evaluation"),
    log:
        f"{LOGS}/evaluate/collect.log",
    benchmark:
        f"{BENCH}/evaluate/collect.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "grasprepro collect-accuracy --out {output} {input} > {log} 2>&1"
