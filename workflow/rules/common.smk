# The plan of the preset: the config parsed once into typed jobs (grasprepro.plan). Every rule reads its files,
# arguments and resources from PLAN's job table; nothing is derived here. The plan reads the config through one
# reader whose trace tests/workflow/test_config_reaches_commands.py checks: no key of a preset goes unread.
from grasprepro.layout import MANIFEST_FILE
from grasprepro.plan.plan import Plan

PLAN = Plan.from_config(config, MANIFEST_FILE)
ENV = "../../envs/grasprepro.yaml"


def _of_job(rule, field, name=None):
    """A function of a job's wildcards: the field of PLAN's job of `rule` (one item of it when `name` is given)."""

    def value(wildcards):
        got = getattr(PLAN.job(rule, wildcards), field)
        return got if name is None else got[name]

    return value


def inputs(rule):
    """The rule's inputs (for unpack()): its job's, lists as Snakemake takes them."""

    def named(wildcards):
        return {k: list(v) if isinstance(v, tuple) else v for k, v in PLAN.job(rule, wildcards).inputs.items()}

    return named


def _output(output):
    """One output pattern: a folder as directory(), one the HTML report shows as report()."""
    path = directory(output.path) if output.directory else output.path
    if output.shown is None:
        return path
    return report(path, caption=f"../../{output.shown.caption}", category=output.shown.category, **output.shown.options())


def outputs(rule):
    return {name: _output(output) for name, output in PLAN.rule(rule).outputs.items()}


def params(rule):
    """The typed arguments of the rule's command, formatted by the plan."""
    return {name: _of_job(rule, "params", name) for name in PLAN.rule(rule).params}


def resources(rule):
    return {name: _of_job(rule, "resources", name) for name in PLAN.rule(rule).resources}


def logs(rule):
    return dict(PLAN.rule(rule).log)


def benchmark(rule):
    return PLAN.rule(rule).benchmark


def threads(rule):
    return PLAN.rule(rule).threads


def priority(rule):
    return PLAN.rule(rule).priority
