# Training: the run's one precision (training.bf16 decided once, read by every training and timing job), then one
# job per dataset x split x model x fold x seed. A training's loader workers, torch threads and image cache follow
# the threads and memory the job is granted (the plan says how).


rule precision:
    output:
        **outputs("precision"),
    params:
        **params("precision"),
        # torch's threads in a training's main process: the steps are timed as the trainings will run them
        torch_threads=lambda wildcards, threads: PLAN.preset.training.torch_threads(threads),
    log:
        **logs("precision"),
    benchmark:
        benchmark("precision")
    conda:
        ENV
    priority: priority("precision")
    threads: threads("precision")
    resources:
        **resources("precision"),
    shell:
        "grasprepro decide-precision --bf16 {params.bf16} --models-json {params.models} --batch-size {params.batch_size}"
        " --channels-last {params.channels_last} --device {params.device} --threads {params.torch_threads} --out {output}"
        " > {log.job} 2>&1"


# A forced training.bf16 is written without timing: on a cluster it runs where Snakemake runs, never queued as a job.
if PLAN.rule("precision").local:

    localrules:
        precision,


rule train:
    input:
        unpack(inputs("train")),
    output:
        **outputs("train"),
    params:
        **params("train"),
        cache_mb=lambda wildcards, resources: PLAN.preset.training.cache_mb(resources.mem_mb),
        workers=lambda wildcards, threads: PLAN.preset.training.loader_workers(threads),
        torch_threads=lambda wildcards, threads: PLAN.preset.training.torch_threads(threads),
    log:
        **logs("train"),
    benchmark:
        benchmark("train")
    conda:
        ENV
    priority: priority("train")
    threads: threads("train")
    resources:
        **resources("train"),
    shell:
        "grasprepro --job-clock {log.clock} train --record {input.record} --splits {input.splits} --fold {wildcards.fold}"
        " --model-key {wildcards.model} --model-spec {params.spec} --recipe-json {params.recipe}"
        " --input-size {params.input_size} --peak-distance {params.peak_distance} --metric-json {params.metric}"
        " --device {params.device} --precision {input.precision} --seed {wildcards.seed} --threads {params.torch_threads} --workers {params.workers}"
        " --cache-mb {params.cache_mb}"
        " --out {params.out} > {log.job} 2>&1"
