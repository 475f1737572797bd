# Training: one job per dataset x split x model x fold x seed.


rule train:
    input:
        record=wildcards(layout.RECORD),
        splits=wildcards(layout.SPLITS),
    output:
        best=wildcards(layout.BEST),
        last=wildcards(layout.LAST),
        metrics=report(
            wildcards(layout.METRICS),
            caption="../report/training_metrics.rst",
            category="Training",
            subcategory="{dataset} {split}",
            labels={"model": "{model}", "fold": "{fold}", "seed": "{seed}"},
        ),
    params:
        spec=lambda wc: json_arg(model_spec(wc.model).as_dict()),
        recipe=lambda wc: recipe_json(wc.model),
        input_size=lambda wc: model_setting(wc.model, "input_size"),
        peak_distance=C.get("training", "peak_distance"),
        metric=metric_json(),
        out=lambda wc, output: os.path.dirname(output.best),
        cache_mb=lambda wc, resources: train_cache_mb(resources),
        workers=lambda wc, threads: train_workers(threads),
        torch_threads=lambda wc, threads: train_threads(threads),
        device=training_device(C.get("training", "resources")),
    log:
        **job_logs(f"{LOGS}/train", layout.TRAIN_JOB),
    benchmark:
        job_file(f"{BENCH}/train", layout.TRAIN_JOB, ".tsv")
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: C.get("training", "resources", "threads")
    resources:
        mem_mb=C.get("training", "resources", "mem_mb"),
        runtime=C.get("training", "resources", "runtime"),
        gpu=C.get("training", "resources", "gpu"),
    shell:
        "grasprepro --job-clock {log.clock} train --record {input.record} --splits {input.splits} --fold {wildcards.fold}"
        " --model-key {wildcards.model} --model-spec {params.spec} --recipe-json {params.recipe}"
        " --input-size {params.input_size} --peak-distance {params.peak_distance} --metric-json {params.metric}"
        " --device {params.device} --seed {wildcards.seed} --threads {params.torch_threads} --workers {params.workers}"
        " --cache-mb {params.cache_mb}"
        " --out {params.out} > {log.job} 2>&1"
