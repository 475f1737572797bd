# Local runs (used automatically by `snakemake` in this folder).
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: false
# The greedy scheduler: the ILP one solves a linear program before every round of jobs, which costs more than it
# saves on a few cores and a DAG of a thousand jobs (config/paper.yaml).
scheduler: greedy
show-failed-logs: true
default-resources:
  mem_mb: 2000
  runtime: 30
  gpu: 0
resources:
  gpu: 0
