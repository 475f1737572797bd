# Data: synthetic generation or download/placement, Cornell depth conversion, the dataset records, split manifests.


rule synth_dataset:
    output:
        "resources/datasets/{folder}/synthetic.yaml",
    params:
        args=synth_args,
        out=lambda wc: f"resources/datasets/{wc.folder}",
    log:
        "logs/data/synth_{folder}.log",
    benchmark:
        "benchmarks/data/synth_{folder}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: 2
    resources:
        mem_mb=3000,
        runtime=60,
    shell:
        "grasprepro synth {params.args} --workers {threads} --out {params.out} > {log} 2>&1"


rule fetch_dataset:
    output:
        "resources/datasets/{folder}/layout.ok",
    params:
        subset=lambda wc: subset_flag(wc.folder),
    log:
        "logs/data/fetch_{folder}.log",
    benchmark:
        "benchmarks/data/fetch_{folder}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: 1
    resources:
        mem_mb=1000,
        runtime=240,
    shell:
        "grasprepro download --dataset {wildcards.folder} --resources resources {params.subset} --marker {output}"
        " > {log} 2>&1"


rule convert_cornell_depth:
    input:
        lambda wc: source_marker(wc.folder),
    output:
        "resources/datasets/{folder}/depth_manifest.csv",
    params:
        root=lambda wc: f"resources/datasets/{wc.folder}",
    log:
        "logs/data/convert_{folder}.log",
    benchmark:
        "benchmarks/data/convert_{folder}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: 2
    resources:
        mem_mb=2000,
        runtime=60,
    shell:
        "grasprepro convert-depth --root {params.root} --workers {threads} --manifest {output} > {log} 2>&1"


rule dataset_record:
    input:
        lambda wc: dataset_ready(wc.dataset),
    output:
        wildcards(layout.RECORD),
    params:
        block=lambda wc: json_arg(C.get("datasets", wc.dataset)),
        root=lambda wc: dataset_root(wc.dataset),
    log:
        f"{LOGS}/datasets/{{dataset}}.log",
    benchmark:
        f"{BENCH}/datasets/{{dataset}}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "grasprepro dataset-record --name {wildcards.dataset} --config-json {params.block} --root {params.root}"
        " --out {output} > {log} 2>&1"


rule splits:
    input:
        record=wildcards(layout.RECORD),
    output:
        directory(wildcards(layout.SPLITS)),
    params:
        split=lambda wc: json_arg(C.get("splits", wc.split)),
    log:
        f"{LOGS}/splits/{{dataset}}_{{split}}.log",
    benchmark:
        f"{BENCH}/splits/{{dataset}}_{{split}}.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    priority: CRITICAL_PATH
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "grasprepro splits --record {input.record} --name {wildcards.split} --split-json {params.split}"
        " --out {output} > {log} 2>&1"
