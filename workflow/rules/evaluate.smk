# Evaluation: the rectangle metric on each run's best and last checkpoints, the centre-grasp baseline
# beside them, then one table of all runs.


rule evaluate:
    input:
        best=f"{RESULTS}/train/{{dataset}}/{{split}}/{{model}}/fold{{fold}}/seed{{seed}}/best.pt",
        last=f"{RESULTS}/train/{{dataset}}/{{split}}/{{model}}/fold{{fold}}/seed{{seed}}/last.pt",
        splits=f"{RESULTS}/splits/{{dataset}}/{{split}}",
        record=f"{RESULTS}/datasets/{{eval_dataset}}.json",
    output:
        summary=f"{RESULTS}/train/{{dataset}}/{{split}}/{{model}}/fold{{fold}}/seed{{seed}}/eval-{{eval_dataset}}.json",
        per_image=f"{RESULTS}/train/{{dataset}}/{{split}}/{{model}}/fold{{fold}}/seed{{seed}}/eval-{{eval_dataset}}.csv",
    params:
        images=lambda wc, input: f"--splits {input.splits} --fold {wc.fold}" if wc.eval_dataset == wc.dataset else "--all-images",
        run=lambda wc, input: os.path.dirname(input.best),
        metric=metric_json(),
    log:
        f"{LOGS}/evaluate/{{dataset}}_{{split}}_{{model}}_fold{{fold}}_seed{{seed}}_{{eval_dataset}}.log",
    benchmark:
        f"{BENCH}/evaluate/{{dataset}}_{{split}}_{{model}}_fold{{fold}}_seed{{seed}}_{{eval_dataset}}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=lambda wc: evaluation_resources("evaluate", wc)["mem_mb"],
        runtime=lambda wc: evaluation_resources("evaluate", wc)["runtime"],
    shell:
        "grasprepro evaluate --run {params.run} --record {input.record} {params.images} --metric-json {params.metric}"
        " --per-image {output.per_image} --summary {output.summary} > {log} 2>&1"


rule baseline:
    input:
        train_record=f"{RESULTS}/datasets/{{dataset}}.json",
        splits=f"{RESULTS}/splits/{{dataset}}/{{split}}",
        record=f"{RESULTS}/datasets/{{eval_dataset}}.json",
    output:
        summary=f"{RESULTS}/baseline/{{dataset}}/{{split}}/fold{{fold}}/eval-{{eval_dataset}}.json",
        per_image=f"{RESULTS}/baseline/{{dataset}}/{{split}}/fold{{fold}}/eval-{{eval_dataset}}.csv",
    params:
        other=lambda wc, input: "" if wc.eval_dataset == wc.dataset else f"--record {input.record}",
        input_size=C.get("training", "input_size"),
        metric=metric_json(),
    log:
        f"{LOGS}/evaluate/baseline_{{dataset}}_{{split}}_fold{{fold}}_{{eval_dataset}}.log",
    benchmark:
        f"{BENCH}/evaluate/baseline_{{dataset}}_{{split}}_fold{{fold}}_{{eval_dataset}}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=lambda wc: evaluation_resources("baseline", wc)["mem_mb"],
        runtime=lambda wc: evaluation_resources("baseline", wc)["runtime"],
    shell:
        "grasprepro baseline --train-record {input.train_record} --splits {input.splits} --fold {wildcards.fold}"
        " --input-size {params.input_size} {params.other} --metric-json {params.metric}"
        " --per-image {output.per_image} --summary {output.summary} > {log} 2>&1"


rule collect_accuracy:
    input:
        evaluation_summaries(),
    output:
        report(f"{RESULTS}/evaluate/accuracy.csv", caption="../report/accuracy.rst", category="Evaluation"),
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
