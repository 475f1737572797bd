# Training: the run's one precision (training.bf16 decided once, read by every training and timing job), then one
# job per dataset x split x model x fold x seed.


rule precision:
    output:
        result(layout.PRECISION),
    params:
        bf16=str(C.get("training", "bf16")).lower(),
        models=lambda wc: precision_models_json(),
        batch_size=C.get("training", "batch_size"),
        channels_last=str(C.get("training", "channels_last")).lower(),
        device=training_device(C.get("training", "resources")),
        # torch's threads in a training's main process: the steps are timed as the trainings will run them
        torch_threads=lambda wc, threads: train_threads(threads),
    log:
        f"{LOGS}/precision.log",
    benchmark:
        f"{BENCH}/precision.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: precision_job()["threads"]
    resources:
        mem_mb=precision_job()["mem_mb"],
        runtime=precision_job()["runtime"],
        gpu=precision_job()["gpu"],
    shell:
        "grasprepro decide-precision --bf16 {params.bf16} --models-json {params.models} --batch-size {params.batch_size}"
        " --channels-last {params.channels_last} --device {params.device} --threads {params.torch_threads} --out {output}"
        " > {log} 2>&1"


# A forced training.bf16 is written without timing: on a cluster it runs where Snakemake runs, never queued as a job.
if C.get("training", "bf16") != BF16_AUTO:

    localrules:
        precision,


rule train:
    input:
        record=wildcards(layout.RECORD),
        splits=wildcards(layout.SPLITS),
        precision=result(layout.PRECISION),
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
        " --device {params.device} --precision {input.precision} --seed {wildcards.seed} --threads {params.torch_threads} --workers {params.workers}"
        " --cache-mb {params.cache_mb}"
        " --out {params.out} > {log.job} 2>&1"
