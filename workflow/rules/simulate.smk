# Simulation: PyBullet UR5 grasp trials, one job per policy x number of objects x chunk of trials, then a summary.


rule simulate_chunk:
    input:
        lambda wc: policy_inputs(wc.policy),
    output:
        trials=wildcards(layout.CHUNK_TRIALS),
        attempts=wildcards(layout.CHUNK_ATTEMPTS),
        setup=wildcards(layout.CHUNK_SETUP),
    params:
        policy=lambda wc: policy_arg(wc.policy),
        scale=C.get("simulation", "policy_scale"),
        seed=C.get("simulation", "seed"),
        trials=lambda wc: chunk_trials(int(wc.chunk)),
        first=lambda wc: int(wc.chunk) * C.get("simulation", "chunk"),
    log:
        **job_logs(f"{LOGS}/simulation", layout.SIMULATE_JOB),
    benchmark:
        job_file(f"{BENCH}/simulation", layout.SIMULATE_JOB, ".tsv")
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    shell:
        "grasprepro --job-clock {log.clock} simulate --objects {wildcards.objects} --trials {params.trials} --first-trial {params.first}"
        " --seed {params.seed} --policy {params.policy} --policy-scale {params.scale} --policy-name {wildcards.policy}"
        " --out {output.trials} --attempts-out {output.attempts} --setup-out {output.setup} > {log.job} 2>&1"


rule simulate_summary:
    input:
        checkpoints=[c for p in policies() for c in policy_inputs(p)],
        trials=simulation_chunks(layout.CHUNK_TRIALS),
        attempts=simulation_chunks(layout.CHUNK_ATTEMPTS),
        setups=simulation_chunks(layout.CHUNK_SETUP),
    output:
        summary=report(result(layout.SIMULATION_SUMMARY), caption="../report/simulation.rst", category="Simulation"),
        figures=report(
            directory(result(layout.SIMULATION_SCENES)),
            patterns=["{name}.png"],
            caption="../report/simulation_scene.rst",
            category="Simulation",
        ),
    log:
        f"{LOGS}/simulation/summary.log",
    benchmark:
        f"{BENCH}/simulation/summary.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    shell:
        "grasprepro simulate-summary --inputs {input.trials} --attempts {input.attempts} --setups {input.setups}"
        " --out {output.summary} --figure-dir {output.figures} > {log} 2>&1"


rule simulate_paired:
    input:
        trials=simulation_chunks(layout.CHUNK_TRIALS),
        attempts=simulation_chunks(layout.CHUNK_ATTEMPTS),
        setups=simulation_chunks(layout.CHUNK_SETUP),
    output:
        paired=result(layout.SIMULATION_PAIRED),
    log:
        f"{LOGS}/simulation/paired.log",
    benchmark:
        f"{BENCH}/simulation/paired.tsv"
    conda:
        "../../envs/grasprepro.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    shell:
        "grasprepro simulate-paired --inputs {input.trials} --attempts {input.attempts} --setups {input.setups}"
        " --out {output.paired} > {log} 2>&1"
