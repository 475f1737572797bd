# Local runs (used automatically by `snakemake` in this folder).
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: false
# The greedy scheduler: the ILP one solves a linear program before every round of jobs, which costs more than it
# saves on a few cores and a DAG of a thousand jobs (config/paper.yaml).
scheduler: greedy
# Before each round Snakemake looks up the input files of every ready job; with hundreds ready (config/paper.yaml
# readies its 430 trainings at once) that kept the main process busy most of a core. It considers a random 20 of
# them instead, the highest priority first among those; the jobs and their results are the same.
scheduler-subsample: 20
# Snakemake's default rate limit (100 jobs a second) re-runs the scheduler a second after every round, and every job
# that finishes starts one more such chain of rounds: after a few hundred jobs its main process spent most of a core
# on them (config/paper.yaml's rehearsal). Over 10 seconds, with a limit no local run reaches, the chains run ten
# times less often. Snakemake waits for the last of them before it exits, so at most 10 s after the last job (over a
# day, as first tried, it waited for a day).
max-jobs-per-timespan: 100000/10s
show-failed-logs: true
default-resources:
  mem_mb: 2000
  runtime: 30
  gpu: 0
resources:
  gpu: 0
