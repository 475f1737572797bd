"""The JSON record of one imported training log: its source, sha256, run, device, epochs and protocol facts.

``grasprepro import-log`` writes it (:func:`write_log_record`); the audit reads it back (:func:`load_log_record`),
strictly: every key is required and no other is allowed, an error naming the file and the key. Each fact carries
its basis: ``stated in the log`` (:func:`log_facts`) or ``read from <script>@<commit>``
(:func:`grasprepro.report.evidence.scripts.script_facts`).
"""

from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any, Sequence

from grasprepro import GraspReproError
from grasprepro.atomic import write_text_atomic
from grasprepro.report.evidence.grattnet_log import FORMATS, Epoch, TrainingLog
from grasprepro.report.evidence.scripts import Fact

RECORD = "grasprepro released training log"
VERSION = 1
READERS = ("grattnet",)
STATED_IN_LOG = "stated in the log"
#: The basis of the kernels a run's folder name gives.
KERNELS_BASIS = ("the run's folder name, by checkpoints/readme.txt's convention (two equal digits per attention branch: "
                 "3377 -> [3x3, 7x7])")
_SOURCE = re.compile(r"^(?P<repository>[A-Za-z0-9][\w.-]*/[\w.-]+)@(?P<commit>[0-9a-f]{7,40})$")
RECORD_KEYS = ("record", "version", "reader", "format", "source", "sha256", "bytes", "run", "kernels", "kernels_basis",
               "device", "facts", "epochs")
EPOCH_KEYS = tuple(f.name for f in fields(Epoch))


@dataclass(frozen=True)
class Source:
    """Where a released file is: repository, commit and the path inside it."""

    repository: str
    commit: str
    path: str

    @classmethod
    def parse(cls, text: str) -> "Source":
        """From ``OWNER/REPO@COMMIT:PATH`` (the file's path inside the repository, whose folder names the run)."""
        head, _, path = (text or "").partition(":")
        match = _SOURCE.match(head)
        if match is None or not path or path.startswith("/") or ".." in Path(path).parts:
            raise GraspReproError(f"--source: expected OWNER/REPO@COMMIT:PATH (a hex commit of 7 to 40 digits, the file's "
                                  f"path inside the repository), got {text!r}")
        return cls(match["repository"], match["commit"], path)

    @property
    def label(self) -> str:
        """``zsliu0304/GR-AttNet@16b3dde checkpoints/3377/train.log``."""
        return f"{self.repository}@{self.commit[:7]} {self.path}"


def kernels_of_run(name: str, where: str = "run") -> tuple[int, ...]:
    """The attention kernels a run folder names: two equal odd digits per branch ("3377" -> (3, 7), "11" -> (1,))."""
    pairs = [name[i:i + 2] for i in range(0, len(name), 2)]
    if not name or len(name) % 2 or not name.isdigit() or any(p[0] != p[1] or int(p[0]) % 2 == 0 for p in pairs):
        raise GraspReproError(f"{where}: folder {name!r} is not a kernel combination (two equal odd digits per branch, "
                              "e.g. 3377 for 3x3 + 7x7)")
    return tuple(int(p[0]) for p in pairs)


@dataclass(frozen=True)
class LogRecord:
    """One imported log, as the audit reads it."""

    source: Source
    sha256: str
    format: str
    run: str
    kernels: tuple[int, ...]
    device: str
    facts: tuple[Fact, ...]
    epochs: tuple[Epoch, ...]

    @property
    def label(self) -> str:
        """The audit's data label: ``released log zsliu0304/GR-AttNet@16b3dde checkpoints/3377/train.log``."""
        return f"released log {self.source.label}"

    def fact(self, name: str) -> Fact | None:
        return next((f for f in self.facts if f.name == name), None)

    def value(self, name: str) -> Any:
        """A fact's value (None when the record has no such fact)."""
        found = self.fact(name)
        return None if found is None else found.value


def log_facts(log: TrainingLog) -> list[Fact]:
    """What the log itself states about its run: device, epochs, validation images, the checkpoints it kept."""
    epochs = log.epochs
    saves = [e for e in epochs if e.saved]
    last = saves[-1] if saves else None
    selection = ("a checkpoint is saved whenever the validation accuracy exceeds the best so far: the best-on-validation "
                 f"weights ({len(saves)} saves" + (f", the last at epoch {last.epoch}: {last.saved}" if last else "") + ")")
    return [
        Fact("device", log.device, STATED_IN_LOG, f"line {log.device_line}: 'Using device: {log.device}' (no GPU model named)"),
        Fact("epochs_run", len(epochs), STATED_IN_LOG, f"epochs 1 to {len(epochs)}, lines {epochs[0].line}-{epochs[-1].line}"),
        Fact("validation_images", epochs[0].val_n, STATED_IN_LOG,
             f"every epoch's 'Val IoU: x (k/{epochs[0].val_n})', lines {epochs[0].line}-{epochs[-1].line}"),
        Fact("selection", "best-on-validation", STATED_IN_LOG, selection),
        Fact("saved_checkpoints", [e.saved for e in saves], STATED_IN_LOG,
             f"the 'New best IoU ... saved to' lines of epochs {', '.join(str(e.epoch) for e in saves)}"),
    ]


LISTED = "listed in the repository's tree"


def listed_checkpoints(log: TrainingLog, listing: Sequence[str], source: Source, where: str) -> Fact:
    """The checkpoint files the run's folder lists (`listing`: the repository's file paths at the commit, one a line as
    ``git ls-tree -r --name-only`` prints them): each must be one the log saved, or the log is not that folder's run."""
    folder = Path(source.path).parent.as_posix()
    names = [Path(p).name for p in listing if Path(p).parent.as_posix() == folder and p.endswith(".pth")]
    saved = [e.saved for e in log.epochs if e.saved]
    strangers = [n for n in names if n not in saved]
    if strangers:
        raise GraspReproError(f"{where}: {folder}/{strangers[0]} is listed, but the log saved no such checkpoint "
                              f"(it saved {', '.join(saved) or 'none'})")
    epochs = [next(e.epoch for e in log.epochs if e.saved == n) for n in names]
    return Fact("released_checkpoints", names, f"{LISTED} at {source.commit[:7]}",
                f"{folder}/ lists {', '.join(names) or 'no checkpoint'} (names only: the weights were not available): the "
                f"saves of epochs "
                f"{', '.join(map(str, epochs)) or 'none'} of the log's {len(saved)}")


def record_of(log: TrainingLog, reader: str, source: Source, sha256: str, size: int, facts: Sequence[Fact]) -> dict:
    """The record's content (what :func:`write_log_record` writes)."""
    if reader not in READERS:
        raise GraspReproError(f"--from: unknown reader {reader!r} (known: {', '.join(READERS)})")
    run = Path(source.path).parent.name
    return {
        "record": RECORD, "version": VERSION, "reader": reader, "format": log.format, "source": asdict(source),
        "sha256": sha256, "bytes": size, "run": run, "kernels": list(kernels_of_run(run, f"--source {source.path}")),
        "kernels_basis": KERNELS_BASIS, "device": log.device, "facts": [f.as_dict() for f in facts],
        "epochs": [asdict(e) for e in log.epochs],
    }


def record_text(record: dict) -> str:
    """JSON with one epoch a line (a diff of two records shows the epochs that differ)."""
    head = json.dumps({k: v for k, v in record.items() if k != "epochs"}, indent=2, ensure_ascii=False)
    epochs = ",\n".join("    " + json.dumps(e, ensure_ascii=False) for e in record["epochs"])
    return head[:-2] + ',\n  "epochs": [\n' + epochs + "\n  ]\n}\n"


def write_log_record(record: dict, out: str | Path) -> Path:
    out = Path(out)
    write_text_atomic(out, record_text(record))
    return out


def _required(document: Any, keys: Sequence[str], where: str) -> dict:
    if not isinstance(document, dict) or set(document) != set(keys):
        got = sorted(document) if isinstance(document, dict) else type(document).__name__
        raise GraspReproError(f"{where}: expected the keys {list(keys)}, got {got}")
    return document


def load_log_record(path: str | Path) -> LogRecord:
    """A record written by :func:`write_log_record`; anything else is an error naming the file and the key."""
    path = Path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise GraspReproError(f"{path}: cannot read the log record ({error.strerror})") from None
    except json.JSONDecodeError as error:
        raise GraspReproError(f"{path}:{error.lineno}: not JSON ({error.msg})") from None
    record = _required(document, RECORD_KEYS, str(path))
    if record["record"] != RECORD or record["version"] != VERSION:
        raise GraspReproError(f"{path}: key 'record'/'version': not a {RECORD} of version {VERSION}")
    if record["format"] not in FORMATS.values() or record["reader"] not in READERS:
        raise GraspReproError(f"{path}: key 'format'/'reader': {record['format']!r}/{record['reader']!r}")
    source = Source(**_required(record["source"], ("repository", "commit", "path"), f"{path}: key 'source'"))
    epochs = []
    for i, row in enumerate(record["epochs"]):
        epochs.append(Epoch(**_required(row, EPOCH_KEYS, f"{path}: key 'epochs[{i}]'")))
    if [e.epoch for e in epochs] != list(range(1, len(epochs) + 1)) or not epochs:
        raise GraspReproError(f"{path}: key 'epochs': expected epochs 1, 2, ... in order")
    kernels = tuple(record["kernels"])
    if kernels != kernels_of_run(record["run"], f"{path}: key 'run'"):
        raise GraspReproError(f"{path}: key 'kernels': {list(kernels)} is not what run {record['run']!r} names")
    facts = tuple(Fact.from_dict(f, f"{path}: key 'facts[{i}]'") for i, f in enumerate(record["facts"]))
    return LogRecord(source, record["sha256"], record["format"], record["run"], kernels, record["device"], facts,
                     tuple(epochs))


def epochs_differ(first: Sequence[Epoch], second: Sequence[Epoch]) -> str:
    """Where two logs' epochs differ (their line numbers aside: a CSV record spans two lines), or "" when they agree."""
    if len(first) != len(second):
        return f"{len(first)} epochs against {len(second)}"
    for a, b in zip(first, second):
        if replace(a, line=0) != replace(b, line=0):
            changed = [f.name for f in fields(Epoch) if f.name != "line" and getattr(a, f.name) != getattr(b, f.name)]
            return f"epoch {a.epoch}: {', '.join(f'{n} {getattr(a, n)!r} against {getattr(b, n)!r}' for n in changed)}"
    return ""


def import_log(reader: str, file: Path, source_text: str, out: Path, facts_file: Path | None = None,
               scripts: dict[str, Path] | None = None, listing: Path | None = None, same_as: Path | None = None) -> str:
    """``grasprepro import-log``: a released training log read strictly into its record, with the facts of the
    repository's scripts (`facts_file`, checked against `scripts`), the run folder's checkpoints against the
    repository's `listing`, and its epochs against another record of the same run (`same_as`); returns the line to
    report."""
    from grasprepro.provenance import file_sha256
    from grasprepro.report.evidence.grattnet_log import read_training_log
    from grasprepro.report.evidence.scripts import script_facts

    source = Source.parse(source_text)
    if (facts_file is None) != (not scripts):
        raise GraspReproError("--facts and --script go together: the facts are checked against the scripts")
    log = read_training_log(file)
    facts = log_facts(log)
    if listing is not None:
        try:
            lines = listing.read_text(encoding="utf-8").splitlines()
        except OSError as error:
            raise GraspReproError(f"{listing}: cannot read the file list ({error.strerror})") from None
        facts.append(listed_checkpoints(log, lines, source, str(listing)))
    if facts_file is not None:
        facts += script_facts(facts_file, scripts, source.commit)
    record = record_of(log, reader, source, file_sha256(file), file.stat().st_size, facts)
    if same_as is not None:
        other = load_log_record(same_as)
        differs = epochs_differ(other.epochs, log.epochs)
        if differs:
            raise GraspReproError(f"{file}: its epochs differ from {same_as} ({other.source.label}): {differs}")
    write_log_record(record, out)
    last = log.epochs[-1]
    same = f"; the same epochs as {same_as}" if same_as is not None else ""
    return (f"import-log: {file}: {len(log.epochs)} epochs on {log.device}, n = {last.val_n} validation images, "
            f"{len(facts)} facts{same} -> {out}")
