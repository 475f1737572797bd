# Helpers shared by the rules: paths and parameters derived from the config.
# Every config value is read through C (grasprepro.workflow.ConfigReader), which records what the rules
# read; tests/test_config_reaches_commands.py fails when a preset holds a key no rule passes on.
import glob
import os

from grasprepro import GraspReproError, layout, preset_jobs
from grasprepro.data.download import load_manifest
from grasprepro.job_resources import AUTO_WORKERS, RESOURCES_KEY, job_resources, loader_workers, main_threads, metric_keys
from grasprepro.job_resources import precision_resources, training_device
from grasprepro.models.spec import ModelSpec
from grasprepro.train.recipe import RECIPE_KEYS
from grasprepro.train.recipe import BF16_AUTO
from grasprepro.data.sample_store import cache_mb
from grasprepro.timing.jobtimes import CLOCK_SUFFIX
from grasprepro.workflow import ConfigReader, json_arg

C = ConfigReader(config)
PRESET = C.get("preset")
RESULTS = f"results/{PRESET}"
LOGS = f"logs/{PRESET}"
BENCH = f"benchmarks/{PRESET}"
MANIFEST = load_manifest("config/datasets.yaml")
CLAIMS = "paper_tables/claims.yaml"
# The paper's released evidence as committed records (the audit's released rows; read offline by every preset).
RELEASED_LOGS = sorted(glob.glob(layout.RELEASED_LOGS_GLOB))
RELEASED_OBJECT_LIST = layout.RELEASED_OBJECT_LIST
# Data and training are the long chain every evaluation, timing and CNN-policy trial waits for: the scheduler starts
# them before jobs that could wait (the heuristic's simulation chunks), which then fill the cores training leaves idle.
CRITICAL_PATH = 10


# ---------------------------------------------------------------- paths (grasprepro.layout owns every pattern)


def result(pattern, **fields):
    """The path of `pattern` (a grasprepro.layout.Pattern) under this preset's results folder, its fields filled in."""
    return f"{RESULTS}/{pattern.format(**fields)}"


def wildcards(pattern):
    """`pattern` under this preset's results folder with its fields left as the rule's wildcards."""
    return f"{RESULTS}/{pattern.template}"


def job_file(folder, pattern, suffix):
    """A job's log or benchmark file: `folder` (LOGS or BENCH, with the rule's subfolder), the job's name as wildcards."""
    return f"{folder}/{pattern.template}{suffix}"


def job_logs(folder, pattern):
    """A job's log (`job`) and its own clock (`clock`, grasprepro --job-clock) under `folder`, as wildcards."""
    return {"job": job_file(folder, pattern, ".log"), "clock": job_file(folder, pattern, CLOCK_SUFFIX)}


# ---------------------------------------------------------------- datasets


def datasets():
    return C.keys("datasets")


def dataset_format(ds):
    return C.get("datasets", ds, "format")


def is_synthetic(ds):
    return C.get("datasets", ds, "source") == "synthetic"


def dataset_folder(ds):
    """The folder name under resources/datasets/: a synthetic set's `folder` (default: its own name), or its manifest entry's."""
    if is_synthetic(ds):
        return C.get("datasets", ds, "folder", default=ds)
    name = C.get("datasets", ds, "manifest_name")
    if name not in MANIFEST["datasets"]:
        raise ValueError(f"config: datasets.{ds}.manifest_name: {name!r} is not in config/datasets.yaml")
    target = MANIFEST["datasets"][name]["target"]
    if target != f"datasets/{name}":
        raise ValueError(f"config/datasets.yaml: datasets.{name}.target must be datasets/{name} for the workflow")
    return name


def dataset_of_folder(folder):
    for ds in datasets():
        if dataset_folder(ds) == folder:
            return ds
    raise ValueError(f"no dataset of the config lives in resources/datasets/{folder}")


def subset_flag(folder):
    """``--subset`` when the preset runs on part of the dataset in this folder (datasets.<name>.subset: true)."""
    return "--subset" if C.get("datasets", dataset_of_folder(folder), "subset", default=False) else ""


def dataset_root(ds):
    return f"resources/datasets/{dataset_folder(ds)}"


def source_marker(folder):
    """The file that says a dataset folder holds its data: synthetic.yaml (generated) or layout.ok (verified)."""
    ds = dataset_of_folder(folder)
    return f"resources/datasets/{folder}/synthetic.yaml" if is_synthetic(ds) else f"resources/datasets/{folder}/layout.ok"


def dataset_ready(ds):
    """Converted depth for Cornell-format sets, else the source marker."""
    folder = dataset_folder(ds)
    return f"resources/datasets/{folder}/depth_manifest.csv" if dataset_format(ds) == "cornell" else source_marker(folder)


def synth_args(wildcards):
    """`grasprepro synth` options from the dataset's `synthetic` block (the whole block is passed on)."""
    ds = dataset_of_folder(wildcards.folder)
    block = C.get("datasets", ds, "synthetic")
    opts = [f"--format {dataset_format(ds)}", f"--n {block['n_images']}", f"--seed {block['seed']}"]
    for key in ("size", "views_per_object", "min_objects", "max_objects"):
        if key in block:
            opts.append(f"--{key.replace('_', '-')} {block[key]}")
    return " ".join(opts)


# ---------------------------------------------------------------- splits, models, runs


def split_folds(split):
    return 1 if C.get("splits", split, "mode") == "ordered" else C.get("splits", split, "k")


def model_spec(key):
    """The model's spec: its config entry, with training.width_mult unless the entry sets its own."""
    if key not in C.keys("models"):
        raise ValueError(f"config: unknown model {key!r}")
    return ModelSpec.from_config(C.get("models", key), C.get("training", "width_mult"), f"models.{key}")


def model_setting(key, name):
    """A per-model setting (MODEL_SETTINGS: input_size, width_target): the model entry's own, else training's."""
    if C.has("models", key, name):
        return C.get("models", key, name)
    return C.get("training", name)


def recipe_json(key):
    """The training recipe of model `key` (its own width_target when its entry sets one)."""
    recipe = {k: C.get("training", k) for k in RECIPE_KEYS if k != "width_target"}
    return json_arg({**recipe, "width_target": model_setting(key, "width_target")})


def precision_models_json():
    """The models the preset trains, as `grasprepro decide-precision --models-json` times them: each one's spec, input
    size and number of trainings (its weight in the decision)."""
    trainings = {}
    for run in experiment_runs():
        trainings[run[2]] = trainings.get(run[2], 0) + 1
    return json_arg([{"key": key, "spec": model_spec(key).as_dict(), "input_size": model_setting(key, "input_size"),
                      "trainings": count} for key, count in sorted(trainings.items())])


def precision_job():
    """The precision rule's threads, GPU, memory and runtime (grasprepro.job_resources.precision_resources)."""
    return precision_resources(C.get("training", "bf16"), C.get("training", "resources"))


def metric_json():
    """The evaluation block as the commands parse it: the metric and protocols (its `resources` go to the scheduler)."""
    return json_arg({key: C.get("evaluation", key) for key in metric_keys(C.keys("evaluation"))})


def evaluation_resources(rule, wc):
    """mem_mb and runtime (minutes) of one `evaluate` or `baseline` job: evaluation.resources, the runtime growing
    with the images the job reads (grasprepro.job_resources)."""
    block = C.get("evaluation", RESOURCES_KEY, default=None)
    return job_resources(config, block, rule, wc.dataset, wc.split, int(wc.fold), wc.eval_dataset)


def train_cache_mb(resources):
    """`grasprepro train --cache-mb`: the share of the job's mem_mb its image cache may hold (grasprepro.data.sample_store)."""
    return cache_mb(resources.mem_mb)


def train_workers(threads):
    """`grasprepro train --workers`: training.loader_workers, by default auto (the job's threads less the main
    process's one; grasprepro.job_resources.loader_workers)."""
    return loader_workers(C.get("training", "loader_workers", default=AUTO_WORKERS), threads)


def train_threads(threads):
    """`grasprepro train --threads`: torch's threads in the main process, the job's threads its workers leave."""
    return main_threads(threads, train_workers(threads))


def run_file(pattern, run):
    """A file of one training run (dataset, split, model, fold, seed): a pattern under layout.RUN_DIR."""
    ds, split, model, fold, seed = run
    return result(pattern, dataset=ds, split=split, model=model, fold=fold, seed=seed)


def experiments():
    """Each experiment as a dict (every key read)."""
    return [C.get("experiments", i) for i in range(C.length("experiments"))]


def transfers():
    """Each transfer evaluation as a dict (every key read; an empty list is read as such)."""
    return list(C.get("transfer")) if C.has("transfer") else []


def check_config_references():
    """Every dataset, split and model an experiment names must be defined (the error names the key)."""
    for where, exp in [(f"experiments[{i}]", e) for i, e in enumerate(experiments())] + \
                      [(f"transfer[{i}]", e) for i, e in enumerate(transfers())]:
        for key in ("dataset", "train_dataset", "evaluate_dataset"):
            if key in exp and exp[key] not in datasets():
                raise ValueError(f"config: {where}.{key}: unknown dataset {exp[key]!r}")
        for split in exp.get("splits", []) + ([exp["split"]] if "split" in exp else []):
            if split not in C.keys("splits"):
                raise ValueError(f"config: {where}: unknown split {split!r}")
            for fold in exp["folds"]:
                if fold >= split_folds(split):
                    raise ValueError(f"config: {where}.folds: fold {fold} >= the {split_folds(split)} fold(s) of split {split!r}")
        for model in exp["models"]:
            model_spec(model)


check_config_references()


def runs_config():
    """The experiments and transfers as grasprepro.preset_jobs lists their runs (each read through C)."""
    return {"experiments": experiments(), "transfer": transfers()}


def experiment_runs():
    """(dataset, split, model, fold, seed) of every training run the config asks for."""
    return preset_jobs.training_runs(runs_config())


def evaluation_summaries():
    """Summary files of every evaluation: in-dataset runs, transfers, and the centre baseline beside them."""
    files = [result(layout.RUN_SUMMARY, dataset=ds, split=split, model=model, fold=fold, seed=seed, eval_dataset=ev)
             for ds, split, model, fold, seed, ev in preset_jobs.model_evaluations(runs_config())]
    files += [result(layout.BASELINE_SUMMARY, dataset=ds, split=split, fold=fold, eval_dataset=ev)
              for ds, split, fold, ev in preset_jobs.baseline_evaluations(runs_config())]
    return sorted(set(files))


def per_image_files():
    return [str(layout.per_image_of(f)) for f in evaluation_summaries()]


def first_run(model, dataset=None):
    """The first run of `model` (on `dataset` when given), as grasprepro.preset_jobs.first_run finds it."""
    return preset_jobs.first_run(runs_config(), model, dataset)


# ---------------------------------------------------------------- timing


def timing_cases():
    cases = []
    for i in range(C.length("timing", "cases")):
        ds = C.get("timing", "cases", i, "dataset")
        for model in C.get("timing", "cases", i, "models"):
            first_run(model, ds)  # errors early when no run exists
            cases.append((ds, model))
    return cases


def timing_files():
    return [result(layout.TIMING, dataset=ds, model=model) for ds, model in timing_cases()]


# ---------------------------------------------------------------- simulation


def policies():
    return C.get("simulation", "policies")


def policy_checkpoint(policy):
    """The checkpoint a CNN policy uses: best.pt of the first run of that model."""
    if policy == "heuristic":
        return None
    try:
        return run_file(layout.BEST, first_run(policy))
    except GraspReproError:
        raise ValueError(f"config: simulation.policies: {policy!r} is neither 'heuristic' nor a model trained by an experiment")


def policy_inputs(policy):
    return [] if policy == "heuristic" else [policy_checkpoint(policy)]


def policy_arg(policy):
    return "heuristic" if policy == "heuristic" else policy_checkpoint(policy)


def n_chunks():
    return -(-C.get("simulation", "trials") // C.get("simulation", "chunk"))


def chunk_trials(chunk):
    """Trials in one chunk (the last may be shorter)."""
    size = C.get("simulation", "chunk")
    return min(size, C.get("simulation", "trials") - chunk * size)


def simulation_chunks(pattern):
    """Every chunk's file of `pattern` (layout.CHUNK_TRIALS, CHUNK_ATTEMPTS or CHUNK_SETUP)."""
    return expand(wildcards(pattern), policy=policies(), objects=C.get("simulation", "objects"), chunk=range(n_chunks()))


# ---------------------------------------------------------------- targets


def all_targets():
    return [result(layout.ACCURACY), result(layout.SIMULATION_SUMMARY), *timing_files(), result(layout.AUDIT_MD)]
