"""The SLURM profile: it parses as Snakemake reads it, names the slurm executor and takes job
status from squeue; every rule that runs something declares threads, mem_mb and runtime (the
GPU rules also gpu), so the same Snakefile runs locally and on SLURM; and a dry run through the
profile hands each job those resources. The real cluster run is .ci/slurm."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from snakemake.profiles import ProfileConfigFileParser

ROOT = Path(__file__).resolve().parents[2]
PROFILE = ROOT / "profiles" / "slurm" / "config.yaml"
RULE_FILES = [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]
ACTIONS = {"shell", "run", "script", "notebook", "wrapper", "cwl", "template_engine"}
# Rules that may use a GPU: they must say how many (`gpu`, 0 where the preset trains on CPU).
GPU_RULES = {"train", "time_inference", "precision"}
SLURM_RUN = ["--profile", "profiles/slurm", "--workflow-profile", "none"]


def rule_blocks(text: str) -> dict[str, list[str]]:
    """The lines of each top-level `rule NAME:` block of a Snakefile, by rule name."""
    blocks: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in text.splitlines():
        match = re.match(r"rule (\w+)\s*:", line)
        if match:
            current = blocks.setdefault(match.group(1), [])
        elif line.strip() and not line[0].isspace():
            current = None
        elif current is not None:
            current.append(line)
    return blocks


def directives(block: list[str]) -> dict[str, list[str]]:
    """Each directive of a rule block (`    name:`) with its lines: the text after the colon and the deeper-indented lines."""
    found: dict[str, list[str]] = {}
    name = None
    for line in block:
        match = re.match(r"    (\w+)\s*:(.*)", line)
        if match:
            name = match.group(1)
            found[name] = [match.group(2)]
        elif name is not None and line.startswith("        "):
            found[name].append(line)
    return found


def all_rules() -> dict[str, dict[str, list[str]]]:
    rules = {}
    for path in RULE_FILES:
        for name, block in rule_blocks(path.read_text()).items():
            rules[name] = directives(block)
    return rules


def workflow_copy(tmp_path: Path) -> Path:
    """The workflow's files in a fresh folder, so that Snakemake runs there without touching the checkout."""
    for part in ("Snakefile", "workflow", "config", "profiles", "envs", "paper_tables"):
        src = ROOT / part
        if src.is_dir():
            shutil.copytree(src, tmp_path / part)
        else:
            shutil.copy2(src, tmp_path / part)
    return tmp_path


def snakemake(cwd: Path, *args: str) -> str:
    result = subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result.stdout + result.stderr


def job_resources(dry_run_output: str) -> list[tuple[str, dict[str, str]]]:
    """(rule, resources and threads) of each job a dry run lists."""
    jobs = []
    for match in re.finditer(r"^rule (\w+):\n(.*?)^Shell command:", dry_run_output, re.M | re.S):
        res = re.search(r"^\s+resources: (.*)$", match.group(2), re.M)
        pairs = dict(p.split("=", 1) for p in res.group(1).split(", ")) if res else {}
        threads = re.search(r"^\s+threads: (\d+)$", match.group(2), re.M)
        pairs["threads"] = threads.group(1) if threads else "1"
        jobs.append((match.group(1), pairs))
    return jobs


def test_profile_parses_as_snakemake_reads_it_and_names_slurm():
    raw = yaml.safe_load(PROFILE.read_text())
    with PROFILE.open() as stream:
        parsed = ProfileConfigFileParser().parse(stream)
    assert parsed["executor"] == raw["executor"] == "slurm"
    assert raw["slurm-status-command"] == "squeue"  # no accounting database: sacct would hang the run
    assert raw["slurm-init-seconds-before-status-checks"] * 3 <= 300  # SLURM's default MinJobAge
    assert isinstance(raw["jobs"], int) and raw["jobs"] > 0
    assert raw["slurm-logdir"] == "logs/slurm"
    assert "cores" not in raw  # it would cap every job's threads (sbatch --cpus-per-task)
    defaults = raw["default-resources"]
    assert {"mem_mb", "runtime", "gpu"} <= defaults.keys()
    assert all(isinstance(defaults[k], int) and defaults[k] > 0 for k in ("mem_mb", "runtime"))
    assert "mem_mb=2000" in parsed["default-resources"]


def test_rule_parser_sees_every_rule_snakemake_sees(tmp_path):
    listed = set(snakemake(workflow_copy(tmp_path), "--list-rules", "--workflow-profile", "none").split())
    assert set(all_rules()) <= listed
    assert {name for name in listed if re.fullmatch(r"\w+", name)} - {"all"} <= set(all_rules())


@pytest.mark.parametrize("name", sorted(all_rules()))
def test_every_rule_declares_threads_and_resources(name):
    """Each rule that runs something takes its threads and resources from the plan, which gives every job of it
    mem_mb and runtime (and gpu where it may use one)."""
    from grasprepro.plan.plan import Plan

    rule = all_rules()[name]
    if not ACTIONS & rule.keys():
        return  # a target rule such as `all` runs nothing and is never submitted
    assert "threads" in rule and f'threads("{name}")' in rule["threads"][0], f"rule {name} declares no threads"
    assert "resources" in rule and f'**resources("{name}")' in " ".join(rule["resources"]), f"rule {name}: no resources"
    needed = {"mem_mb", "runtime"} | ({"gpu"} if name in GPU_RULES else set())
    for preset in ("tiny.yaml", "paper.yaml"):
        planned = Plan.from_config(yaml.safe_load((ROOT / "config" / preset).read_text())).rule(name)
        missing = needed - set(planned.resources)
        assert not missing, f"rule {name} lacks resources {sorted(missing)}"
        assert all(needed <= set(job.resources) for job in planned.jobs), name


def test_gpu_rules_exist():
    assert GPU_RULES <= set(all_rules())


@pytest.mark.needs_extra("slurm")
def test_paper_preset_dry_run_hands_every_job_its_resources_and_gpu(tmp_path):
    training = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())["training"]["resources"]
    # A dry run caps threads at --cores (1 unless given); a SLURM run caps them at nothing.
    out = snakemake(workflow_copy(tmp_path), "-n", *SLURM_RUN, "--configfile", "config/paper.yaml", "--cores", "64")
    assert "Using profile profiles/slurm " in out and "profiles/default" not in out
    jobs = job_resources(out)
    assert {rule for rule, _ in jobs} >= {"fetch_dataset", "dataset_record", "splits", "train", "evaluate", "baseline",
                                          "collect_accuracy", "time_inference"}
    for rule, res in jobs:
        assert int(res["mem_mb"]) > 0 and int(res["runtime"]) > 0, (rule, res)
        if rule == "train":
            assert res["gpu"] == str(training["gpu"]) and int(res["gpu"]) >= 1, (rule, res)
        elif rule == "time_inference":  # the paper preset times on CUDA
            assert res["gpu"] == "1", (rule, res)
        else:
            assert res["gpu"] == "0", (rule, res)
    train = [res for rule, res in jobs if rule == "train"]
    assert train
    for res in train:
        assert (res["threads"], res["mem_mb"], res["runtime"]) == tuple(str(training[k]) for k in ("threads", "mem_mb", "runtime"))
    # the GPU it asks for is where it trains: on a node without one, an error, never a CPU run
    commands = [job["shell"] for job in dry_run_jobs(out) if job["rule"] == "train"]
    assert len(commands) == len(train) and all(" --device cuda " in c for c in commands)


def dry_run_jobs(out: str) -> list[dict]:
    """Each job a dry run lists: its rule, wildcards, resources and shell command."""
    jobs = []
    for match in re.finditer(r"^(?:local)?rule (\w+):\n(.*?)^Shell command: (.*?)$", out, re.M | re.S):
        fields = {k: re.search(rf"^\s+{k}: (.*)$", match.group(2), re.M) for k in ("wildcards", "resources")}
        pairs = {k: dict(p.split("=", 1) for p in m.group(1).split(", ")) if m else {} for k, m in fields.items()}
        jobs.append({"rule": match.group(1), **pairs, "shell": match.group(3)})
    return jobs


def evaluation_targets(preset: str, config: dict) -> list[str]:
    """A model evaluation and a baseline of each experiment and transfer of the preset (first split, model, fold, seed)."""
    targets = []
    for exp in config["experiments"]:
        ds, split, model, fold, seed = exp["dataset"], exp["splits"][0], exp["models"][0], exp["folds"][0], exp["seeds"][0]
        targets += [f"results/{preset}/train/{ds}/{split}/{model}/fold{fold}/seed{seed}/eval-{ds}.json",
                    f"results/{preset}/baseline/{ds}/{split}/fold{fold}/eval-{ds}.json"]
    for exp in config.get("transfer") or []:
        ds, split, model, fold, seed, ev = (exp["train_dataset"], exp["split"], exp["models"][0], exp["folds"][0],
                                            exp["seeds"][0], exp["evaluate_dataset"])
        targets += [f"results/{preset}/train/{ds}/{split}/{model}/fold{fold}/seed{seed}/eval-{ev}.json",
                    f"results/{preset}/baseline/{ds}/{split}/fold{fold}/eval-{ev}.json"]
    return targets


def scheduled(tmp_path: Path, preset_file: str) -> tuple[dict, list[dict]]:
    config = yaml.safe_load((ROOT / "config" / preset_file).read_text())
    out = snakemake(workflow_copy(tmp_path), *evaluation_targets(config["preset"], config), "-n", "-p", "--workflow-profile",
                    "none", "--cores", "1", "--configfile", f"config/{preset_file}")
    return config, dry_run_jobs(out)


def test_jacquard_evaluation_of_the_paper_preset_asks_for_time_for_all_its_images(tmp_path):
    """SLURM kills a job at its runtime: the paper preset's Jacquard evaluation scores 5,350 images at up to the measured
    CPU seconds per image (docs/rehearsal/overheads.json), its baseline reads all 53,500; both must be given that long."""
    from grasprepro.data.sample_store import cache_mb
    from grasprepro.plan.plan import Plan

    config, jobs = scheduled(tmp_path, "paper.yaml")
    plan = Plan.from_config(config)
    measured = json.loads((ROOT / "docs" / "rehearsal" / "overheads.json").read_text())
    rss = pd.read_csv(ROOT / "docs" / "rehearsal" / "paper-core-rehearsal_jobs.csv")
    seen = set()
    for job in jobs:
        wc, res = job["wildcards"], job["resources"]
        if job["rule"] == "train":
            assert f"--cache-mb {cache_mb(int(res['mem_mb']))} " in job["shell"]
        if job["rule"] not in ("evaluate", "baseline"):
            continue
        fmt = config["datasets"][wc["eval_dataset"]]["format"]
        images = plan.preset.evaluated_images(wc["dataset"], wc["split"], int(wc["fold"]), wc["eval_dataset"])
        expected = plan.job(job["rule"], wc).resources  # what the plan's job table asks for, the scheduler is given
        assert (int(res["runtime"]), int(res["mem_mb"])) == (expected["runtime"], expected["mem_mb"]), job
        figure = measured["evaluation_image_s" if job["rule"] == "evaluate" else "baseline_image_s"][fmt]
        assert int(res["runtime"]) * 60 >= 1.2 * images * figure["high"], (job, figure)
        jobs_rss = rss.loc[rss["stage"] == "evaluate", "max_rss_mb"]
        assert int(res["mem_mb"]) >= 2 * jobs_rss.max()  # its memory does not grow with the images (one batch at a time)
        seen.add((job["rule"], wc["eval_dataset"]))
        if (job["rule"], wc["eval_dataset"]) == ("evaluate", "jacquard"):
            assert images == 5350 and int(res["runtime"]) >= 5350 * 3.1 / 60
    assert {("evaluate", "jacquard"), ("baseline", "jacquard"), ("evaluate", "cornell"), ("evaluate", "multi-cornell")} <= seen


def test_the_small_presets_keep_their_evaluation_resources(tmp_path):
    """Without an evaluation.resources block an evaluation asks for 2000 MB and 30 minutes, a baseline 10, as before."""
    config, jobs = scheduled(tmp_path, "tiny.yaml")
    assert "resources" not in config["evaluation"]
    got = {job["rule"]: (job["resources"]["mem_mb"], job["resources"]["runtime"]) for job in jobs}
    assert (got["evaluate"], got["baseline"]) == (("2000", "30"), ("2000", "10"))
    assert "--cache-mb 500 " in next(job["shell"] for job in jobs if job["rule"] == "train")  # half of its 1000 MB


def test_evaluation_resources_name_a_bad_key_and_grow_with_the_images():
    import jsonschema

    from grasprepro.plan.plan import Plan
    from grasprepro.plan.resources import job_resources

    config = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    preset = Plan.from_config(config).preset
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    for bad, word in [({"evaluate": {"seconds": 3}}, "'seconds'"), ({"bench": {}}, "'bench'"),
                      ({"evaluate": {"mem_mb": 10}}, "100")]:  # the schema checks the block where the workflow starts
        with pytest.raises(jsonschema.ValidationError, match=word):
            jsonschema.validate({**config, "evaluation": {**config["evaluation"], "resources": bad}}, schema)
    block = {"evaluate": {"runtime": 30, "s_per_image": 6.0}}
    cornell = job_resources(block, "evaluate", preset.evaluated_images("cornell", "image-5fold", 0, "cornell"))
    jacquard = job_resources(block, "evaluate", preset.evaluated_images("jacquard", "public-order", 0, "jacquard"))
    assert cornell == {"mem_mb": 2000, "runtime": 30 + 177 * 6 // 60 + 1}  # 177 images of 885 in fold 0: 17.7 min
    assert jacquard == {"mem_mb": 2000, "runtime": 30 + 5350 * 6 // 60}
