# grasprepro: reproduce the evidence of GR-AttNet (Zhou et al., PLoS One 2025).
# `snakemake --cores 2` runs the default (smoke, synthetic) preset end to end.
from snakemake.utils import min_version, validate

min_version("9.0")


# The default preset applies only when no --configfile is given, so another preset
# (config/paper.yaml, config/tiny.yaml) replaces it instead of being merged into it.
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"



validate(config, schema="workflow/schemas/config.schema.yaml")


wildcard_constraints:
    dataset="[^/]+",
    eval_dataset="[^/]+",
    folder="[^/]+",
    split="[^/]+",
    model="[^/]+",
    policy="[^/]+",
    fold=r"\d+",
    seed=r"\d+",
    objects=r"\d+",
    chunk=r"\d+",


include: "workflow/rules/common.smk"
include: "workflow/rules/data.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/timing.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/tables.smk"


rule all:
    input:
        PLAN.targets,
    default_target: True
