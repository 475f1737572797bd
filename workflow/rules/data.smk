# Data: synthetic generation or download/placement, Cornell depth conversion, the dataset records, split manifests.


rule synth_dataset:
    output:
        **outputs("synth_dataset"),
    params:
        **params("synth_dataset"),
    log:
        **logs("synth_dataset"),
    benchmark:
        benchmark("synth_dataset")
    conda:
        ENV
    priority: priority("synth_dataset")
    threads: threads("synth_dataset")
    resources:
        **resources("synth_dataset"),
    shell:
        "grasprepro synth {params.args} --workers {threads} --out {params.out} > {log.job} 2>&1"


rule fetch_dataset:
    output:
        **outputs("fetch_dataset"),
    params:
        **params("fetch_dataset"),
    log:
        **logs("fetch_dataset"),
    benchmark:
        benchmark("fetch_dataset")
    conda:
        ENV
    priority: priority("fetch_dataset")
    threads: threads("fetch_dataset")
    resources:
        **resources("fetch_dataset"),
    shell:
        "grasprepro download --dataset {wildcards.folder} --resources resources {params.subset} --marker {output}"
        " > {log.job} 2>&1"


rule convert_cornell_depth:
    input:
        unpack(inputs("convert_cornell_depth")),
    output:
        **outputs("convert_cornell_depth"),
    params:
        **params("convert_cornell_depth"),
    log:
        **logs("convert_cornell_depth"),
    benchmark:
        benchmark("convert_cornell_depth")
    conda:
        ENV
    priority: priority("convert_cornell_depth")
    threads: threads("convert_cornell_depth")
    resources:
        **resources("convert_cornell_depth"),
    shell:
        "grasprepro convert-depth --root {params.root} --workers {threads} --manifest {output} > {log.job} 2>&1"


rule dataset_record:
    input:
        unpack(inputs("dataset_record")),
    output:
        **outputs("dataset_record"),
    params:
        **params("dataset_record"),
    log:
        **logs("dataset_record"),
    benchmark:
        benchmark("dataset_record")
    conda:
        ENV
    priority: priority("dataset_record")
    threads: threads("dataset_record")
    resources:
        **resources("dataset_record"),
    shell:
        "grasprepro dataset-record --name {wildcards.dataset} --config-json {params.block} --root {params.root}"
        " --out {output} > {log.job} 2>&1"


rule splits:
    input:
        unpack(inputs("splits")),
    output:
        **outputs("splits"),
    params:
        **params("splits"),
    log:
        **logs("splits"),
    benchmark:
        benchmark("splits")
    conda:
        ENV
    priority: priority("splits")
    threads: threads("splits")
    resources:
        **resources("splits"),
    shell:
        "grasprepro splits --record {input.record} --name {wildcards.split} --split-json {params.split}"
        " --out {output} > {log.job} 2>&1"
