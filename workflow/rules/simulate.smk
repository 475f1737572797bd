# Simulation: PyBullet UR5 grasp trials, one job per policy x number of objects x chunk of trials, then a summary.


rule simulate_chunk:
    input:
        unpack(inputs("simulate_chunk")),
    output:
        **outputs("simulate_chunk"),
    params:
        **params("simulate_chunk"),
    log:
        **logs("simulate_chunk"),
    benchmark:
        benchmark("simulate_chunk")
    conda:
        ENV
    threads: threads("simulate_chunk")
    resources:
        **resources("simulate_chunk"),
    shell:
        "grasprepro --job-clock {log.clock} simulate --objects {wildcards.objects} --trials {params.trials} --first-trial {params.first}"
        " --seed {params.seed} --policy {params.policy} --policy-scale {params.scale} --policy-name {wildcards.policy}"
        " --out {output.trials} --attempts-out {output.attempts} --setup-out {output.setup} > {log.job} 2>&1"


rule simulate_summary:
    input:
        unpack(inputs("simulate_summary")),
    output:
        **outputs("simulate_summary"),
    log:
        **logs("simulate_summary"),
    benchmark:
        benchmark("simulate_summary")
    conda:
        ENV
    threads: threads("simulate_summary")
    resources:
        **resources("simulate_summary"),
    shell:
        "grasprepro simulate-summary --inputs {input.trials} --attempts {input.attempts} --setups {input.setups}"
        " --out {output.summary} --figure-dir {output.figures} > {log.job} 2>&1"


rule simulate_paired:
    input:
        unpack(inputs("simulate_paired")),
    output:
        **outputs("simulate_paired"),
    log:
        **logs("simulate_paired"),
    benchmark:
        benchmark("simulate_paired")
    conda:
        ENV
    threads: threads("simulate_paired")
    resources:
        **resources("simulate_paired"),
    shell:
        "grasprepro simulate-paired --inputs {input.trials} --attempts {input.attempts} --setups {input.setups}"
        " --out {output.paired} > {log.job} 2>&1"
