"""The plan of a preset: the preset parsed once (:mod:`grasprepro.plan.preset`) and its job table
(:mod:`grasprepro.plan.jobs`).

``workflow/rules/common.smk`` builds one (``PLAN = Plan.from_config(config, ...)``) and every rule reads its files,
arguments and resources from it; ``grasprepro cost``, ``overheads``, ``job-times``, ``rehearsal`` and ``gpu-check``
read the same plan of the preset they are given. A job is found by its rule and wildcards (:meth:`Plan.job`), as
Snakemake asks for it; a job the preset does not plan is an error naming the rule and the wildcards.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from grasprepro import GraspReproError
from grasprepro.plan.jobs import Job, Rule, build_rules, targets
from grasprepro.plan.preset import Preset
from grasprepro.plan.trace import ConfigReader
from grasprepro.simulation.policy_kinds import policy_kind


@dataclass(frozen=True)
class EvaluationJob:
    """One evaluation job of the table: its name, kind (``model`` or ``baseline``), evaluated dataset, images, model."""

    name: str
    kind: str
    eval_dataset: str
    format: str
    images: int
    model: str | None = None


@dataclass(frozen=True)
class SimulationJob:
    """One simulation chunk of the table: its name, policy, number of objects and trials."""

    name: str
    policy: str
    objects: int
    trials: int

    @property
    def kind(self) -> str:
        return policy_kind(self.policy)


@dataclass(frozen=True)
class Plan:
    """A preset and its job table."""

    preset: Preset
    rules: Mapping[str, Rule]

    @classmethod
    def from_config(cls, config: Mapping[str, Any], manifest: str | Path | None = None) -> "Plan":
        """The plan of `config`; `manifest` (config/datasets.yaml) checks each real dataset's folder. The config is
        read through one :class:`~grasprepro.plan.trace.ConfigReader` (its trace: every key read)."""
        from grasprepro.data.download import load_manifest

        preset = Preset.from_config(config, None if manifest is None else load_manifest(manifest), ConfigReader(config))
        return cls(preset, build_rules(preset))

    @property
    def name(self) -> str:
        return self.preset.name

    def rule(self, name: str) -> Rule:
        if name not in self.rules:
            raise GraspReproError(f"the workflow has no rule {name!r} (it has {', '.join(self.rules)})")
        return self.rules[name]

    @property
    def jobs(self) -> list[Job]:
        """Every job of every rule, in the order of the rule files."""
        return [job for rule in self.rules.values() for job in rule.jobs]

    def job(self, rule: str, wildcards: Mapping[str, Any] | None = None) -> Job:
        """The job of `rule` at `wildcards` (Snakemake's, or a mapping; none for a rule without wildcards)."""
        wanted = {k: str(v) for k, v in dict(wildcards or {}).items()}
        index = self._index()
        key = (rule, tuple(sorted(wanted.items())))
        if key not in index:
            raise GraspReproError(f"preset {self.name!r} plans no {rule} job with wildcards {wanted}")
        return index[key]

    def _index(self) -> dict[tuple, Job]:
        """(rule, sorted wildcards) -> job, built once."""
        cached = self.__dict__.get("_jobs_by_key")
        if cached is None:
            cached = {(job.rule, tuple(sorted(job.wildcards.items()))): job for job in self.jobs}
            object.__setattr__(self, "_jobs_by_key", cached)
        return cached

    @property
    def targets(self) -> list[str]:
        """What the workflow's ``rule all`` asks for."""
        return targets(self.preset)

    def rule_of_benchmark(self, stage: str, name: str) -> str:
        """The rule whose job writes the benchmark file ``<stage>/<name>.tsv``; a file no job of the preset writes is
        an error naming it."""
        by_file = self.__dict__.get("_rules_by_file")
        if by_file is None:
            by_file = {(job.stage, job.name): job.rule for job in self.jobs}
            object.__setattr__(self, "_rules_by_file", by_file)
        if (stage, name) not in by_file:
            raise GraspReproError(f"{stage}/{name}.tsv: no job of preset {self.name!r} writes this benchmark file")
        return by_file[stage, name]

    # ------------------------------------------------------------------ the jobs' sizes, as cost and overheads count them

    def evaluation_jobs(self) -> list[EvaluationJob]:
        """Every model evaluation and centre baseline, sorted by name, with the images each scores."""
        jobs = []
        for job in (*self.rule("evaluate").jobs, *self.rule("baseline").jobs):
            ev = job.wildcards["eval_dataset"]
            model = job.wildcards.get("model")
            jobs.append(EvaluationJob(job.name, "baseline" if model is None else "model", ev,
                                      self.preset.datasets[ev].format, int(job.units), model))
        return sorted(jobs, key=lambda j: j.name)

    def simulation_jobs(self) -> list[SimulationJob]:
        """Every simulation chunk: policy x number of objects x chunk (the last chunk may hold fewer trials)."""
        return [SimulationJob(job.name, job.wildcards["policy"], int(job.wildcards["objects"]), int(job.units))
                for job in self.rule("simulate_chunk").jobs]

    def training_jobs(self) -> list[Job]:
        """Every training job."""
        return list(self.rule("train").jobs)
