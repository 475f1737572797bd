"""What the authors' scripts establish about a released run, as facts whose quoted lines are checked against the file.

A facts file (``paper_tables/released/grattnet-scripts.yaml``) names a repository and commit, pins the sha256 of each
script it reads (``train.py``, ``network.py``) and lists facts::

    repository: zsliu0304/GR-AttNet
    commit: 16b3dde
    scripts: {train.py: <sha256>, network.py: <sha256>}
    facts:
      - name: epochs_constant          # one of FACT_NAMES
        value: 50
        file: train.py
        lines: {27: "EPOCHS       = 50"}   # line number: the line as the script has it (trailing blanks aside)
        says: "the script's epoch count"   # what the lines establish, in words
        rests_on: "..."                    # optional: what beyond the quoted lines the fact needs

:func:`script_facts` checks each script against its pinned sha256 and each quoted line against the script, and
returns the facts with their basis ``read from <file>@<commit>``; any difference is an error naming the facts
file and the fact. The facts are a reading of the scripts (the project's), checked, not parsed out of the code.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from grasprepro import GraspReproError
from grasprepro.provenance import file_sha256
from grasprepro.yamlfile import read_yaml

#: The facts the audit reads by name (grasprepro.report.audit.released), with what each holds.
FACT_NAMES = {
    # stated in the log (grasprepro.report.evidence.log_record.log_facts)
    "device": "the device the log names",
    "epochs_run": "the epochs the log holds",
    "validation_images": "the validation images each epoch scores (n of 'Val IoU: x (k/n)')",
    "selection": "which checkpoint the run keeps, as its save lines show",
    "saved_checkpoints": "the checkpoint files the run saved, in order",
    "released_checkpoints": "the checkpoint files the run's folder lists at the commit (each one the log saved)",
    # read from the scripts
    "dataset": "the dataset the script trains on",
    "split_mode": "how the script splits the dataset (a mode of grasprepro.data.splits)",
    "folds": "the folds the split makes",
    "train_share": "the share of the dataset the run trains on",
    "train_sampler": "how the training images are drawn",
    "val_sampler": "how the validation images are drawn",
    "augmentation": "which images are augmented at random",
    "protocol": "the evaluation protocol of the validation score",
    "checkpoint_kept": "which checkpoints the script saves",
    "epochs_constant": "the script's epoch count",
    "batch_size": "the training batch size",
    "learning_rate": "the optimiser's learning rate",
    "input_size": "the network input size",
    "iou_threshold": "the IoU a match needs",
    "angle_limit": "the angle difference a match allows, degrees",
    "grasps_scored": "the predicted grasps scored per image",
    "val_accuracy": "what 'Val IoU' counts",
    "val_loss": "what 'Val Loss' averages",
    "loss": "the training loss",
    "variant": "the GR-AttNet variant the network file builds (a variant of grasprepro.models.spec)",
    "width": "the network's width multiplier",
}
FACT_KEYS = {"name", "value", "file", "lines", "says"}
OPTIONAL_FACT_KEYS = {"rests_on"}


@dataclass(frozen=True)
class Fact:
    """One thing a released file establishes, with its basis ("stated in the log", "read from train.py@16b3dde") and
    the evidence (the lines, quoted)."""

    name: str
    value: Any
    basis: str
    evidence: str

    def as_dict(self) -> dict:
        return {"name": self.name, "value": self.value, "basis": self.basis, "evidence": self.evidence}

    @classmethod
    def from_dict(cls, entry: Any, where: str) -> "Fact":
        if not isinstance(entry, Mapping) or set(entry) != {"name", "value", "basis", "evidence"}:
            raise GraspReproError(f"{where}: expected a fact {{name, value, basis, evidence}}, got {entry!r}")
        if entry["name"] not in FACT_NAMES:
            raise GraspReproError(f"{where}: unknown fact {entry['name']!r} (known: {sorted(FACT_NAMES)})")
        return cls(entry["name"], entry["value"], str(entry["basis"]), str(entry["evidence"]))


def _checked_fact(entry: Any, index: int, path: Path, scripts: Mapping[str, str], commit: str) -> Fact:
    where = f"{path}: facts[{index}]"
    if not isinstance(entry, dict) or not FACT_KEYS <= set(entry) or set(entry) - FACT_KEYS - OPTIONAL_FACT_KEYS:
        raise GraspReproError(f"{where}: expected keys {sorted(FACT_KEYS)} (and optionally {sorted(OPTIONAL_FACT_KEYS)}), "
                              f"got {sorted(entry) if isinstance(entry, dict) else entry!r}")
    name, file, lines = entry["name"], entry["file"], entry["lines"]
    where = f"{path}: fact {name!r}"
    if name not in FACT_NAMES:
        raise GraspReproError(f"{where}: unknown fact (known: {sorted(FACT_NAMES)})")
    if file not in scripts:
        raise GraspReproError(f"{where}: key 'file': {file!r} is not a script of this facts file ({sorted(scripts)})")
    if not isinstance(lines, dict) or not lines or not all(isinstance(k, int) and isinstance(v, str) for k, v in lines.items()):
        raise GraspReproError(f"{where}: key 'lines': expected {{line number: quoted line}}, got {lines!r}")
    text = scripts[file].splitlines()
    for number, quoted in sorted(lines.items()):
        actual = text[number - 1].rstrip() if 1 <= number <= len(text) else None
        if actual != quoted.rstrip():
            raise GraspReproError(f"{where}: {file}:{number} is {actual!r}, the fact quotes {quoted!r}")
    span = ",".join(str(n) for n in sorted(lines))
    quotes = " / ".join(f"`{q.strip()}`" for _, q in sorted(lines.items()))
    evidence = f"{file}:{span} {quotes}: {entry['says']}" + (f" (rests on: {entry['rests_on']})" if "rests_on" in entry else "")
    return Fact(name, entry["value"], f"read from {file}@{commit[:7]}", evidence)


def script_facts(facts_path: str | Path, scripts: Mapping[str, str | Path], commit: str) -> list[Fact]:
    """The facts of `facts_path`, each checked against its script (`scripts`: file name -> path of that file at
    `commit`, e.g. {"train.py": "/tmp/train.py"}); the facts file must be about `commit` and every script it pins given."""
    path = Path(facts_path)
    document = read_yaml(path, "script facts file")
    if not isinstance(document, dict) or set(document) != {"repository", "commit", "scripts", "facts"}:
        raise GraspReproError(f"{path}: expected the keys repository, commit, scripts, facts")
    if not str(commit).startswith(str(document["commit"])) and not str(document["commit"]).startswith(str(commit)):
        raise GraspReproError(f"{path}: key 'commit': the facts are about {document['commit']}, the log's source is {commit}")
    pinned = document["scripts"]
    if not isinstance(pinned, dict) or not pinned:
        raise GraspReproError(f"{path}: key 'scripts': expected {{file name: sha256}}")
    missing = sorted(set(pinned) - set(scripts))
    unknown = sorted(set(scripts) - set(pinned))
    if missing or unknown:
        raise GraspReproError(f"{path}: key 'scripts': give each pinned script ({sorted(pinned)}); "
                              f"missing {missing}, not pinned {unknown}")
    texts = {}
    for name, given in scripts.items():
        digest = file_sha256(given)
        if digest != pinned[name]:
            raise GraspReproError(f"{given}: sha256 {digest}, but {path} pins {name} at {pinned[name]} "
                                  f"({document['repository']}@{document['commit']})")
        texts[name] = Path(given).read_text(encoding="utf-8")
    facts = document["facts"]
    if not isinstance(facts, list) or not facts:
        raise GraspReproError(f"{path}: key 'facts': expected a non-empty list")
    found = [_checked_fact(entry, i, path, texts, str(document["commit"])) for i, entry in enumerate(facts)]
    names = [f.name for f in found]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise GraspReproError(f"{path}: facts {repeated} are given more than once")
    return found
