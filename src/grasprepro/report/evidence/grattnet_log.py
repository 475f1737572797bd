"""A GR-AttNet training log (zsliu0304/GR-AttNet ``checkpoints/<kernels>/train.log`` and ``train.csv``), read strictly.

The log is Python logging output, one event a line, ``<time> | <level> | <message>`` with the time as
``YYYY-MM-DD HH:MM:SS,mmm``. The CSV is the same log converted: a header ``time,level,message`` and one row an event,
the message quoted and ending in a newline inside its quotes. The events, in order: the device ("Using device:
cuda"), "Model built, start training...", then for each epoch its training loss, its validation loss and accuracy
("Val IoU: 0.4494 (40/89)": k of n validation images), whether a checkpoint was saved ("New best IoU: ... -> saved to
PATH") or not (a status line in Chinese, "IoU未提升（当前:x 最佳:y），模型不保存": the accuracy did not improve (current
x, best y), model not saved), and the epoch's duration ("Epoch 01 finished in 14.5s", a message that ends in a
newline, so a blank line follows it in the log). The log closes with the conversion's own line ("日志已转为 CSV ->
PATH": log converted to CSV), which the CSV, written before that line, does not hold.

Every line must be one of these events in this order, epochs numbered 1, 2, 3, ...; the printed accuracy must be k/n
at four decimals and n the same every epoch; a save must name the epoch's accuracy and beat the best so far, a
status line must give the epoch's accuracy and the best so far. Anything else is one error naming the file and the
line: malformed (a line of no known form, a number that disagrees), out of order (an event or a time out of
sequence), missing epoch (a number skipped), or truncated (the file ends inside an epoch, or a log ends without its
closing line). A CSV that ends after a whole epoch is complete as far as its format can tell.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from grasprepro import GraspReproError

#: The two forms of one log, told apart by the file's suffix.
LOG, CSV = "log", "csv"
FORMATS = {".log": LOG, ".csv": CSV}
CSV_HEADER = ["time", "level", "message"]
LEVEL = "INFO"
TIME_FORMAT = "%Y-%m-%d %H:%M:%S,%f"
_TIME = re.compile(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}")
_LOG_LINE = re.compile(r"(?P<time>\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) \| (?P<level>[A-Z]+) \| (?P<message>.*)")
_NUMBER = r"\d+\.\d+"
_ACCURACY = r"\d\.\d{4}"
#: Every event the format has, in the order of an epoch.
EVENTS = {
    "device": re.compile(r"Using device: (?P<device>\S+)"),
    "built": re.compile(r"Model built, start training\.\.\."),
    "train": re.compile(rf"Epoch (?P<epoch>\d+) \| Train Loss: (?P<loss>{_NUMBER})"),
    "val": re.compile(rf"Epoch (?P<epoch>\d+) \| Val Loss: (?P<loss>{_NUMBER}) \| Val IoU: (?P<accuracy>{_ACCURACY}) "
                      r"\((?P<correct>\d+)/(?P<n>\d+)\)"),
    "saved": re.compile(rf"New best IoU: (?P<accuracy>{_ACCURACY}) -> saved to (?P<path>\S+)"),
    "kept": re.compile(rf"IoU未提升（当前:(?P<accuracy>{_ACCURACY}) 最佳:(?P<best>{_ACCURACY})），模型不保存"),
    "finished": re.compile(r"Epoch (?P<epoch>\d+) finished in (?P<seconds>\d+(?:\.\d+)?)s"),
    "closing": re.compile(r"日志已转为 CSV -> (?P<path>\S+)"),
}
WORDS = {"device": "'Using device'", "built": "'Model built'", "train": "training loss", "val": "validation",
         "saved": "checkpoint saved", "kept": "checkpoint not saved", "finished": "epoch finished",
         "closing": "closing ('日志已转为 CSV')"}
#: What may follow each event ("start": the file's first line).
NEXT = {"start": ("device",), "device": ("built",), "built": ("train",), "train": ("val",), "val": ("saved", "kept"),
        "saved": ("finished",), "kept": ("finished",), "finished": ("train", "closing"), "closing": ()}
MALFORMED, OUT_OF_ORDER, MISSING_EPOCH, TRUNCATED = "malformed", "out of order", "missing epoch", "truncated"


@dataclass(frozen=True)
class Entry:
    """One event of the log: its line (the first line of a CSV record), time, level and message."""

    line: int
    time: datetime
    level: str
    message: str


@dataclass(frozen=True)
class Epoch:
    """One epoch as the log records it; the seconds of its two parts come from the lines' times."""

    epoch: int
    train_loss: float
    val_loss: float
    val_accuracy: float  # as printed ("Val IoU"): val_correct / val_n at four decimals
    val_correct: int
    val_n: int
    epoch_seconds: float  # as printed ("finished in 12.3s")
    train_seconds: float  # the previous epoch's last line (or 'Model built') to this epoch's training loss line
    val_seconds: float  # the training loss line to the validation line
    saved: str  # the checkpoint this epoch saved, as its line names it; "" when it saved none
    line: int  # the line of its training loss


@dataclass(frozen=True)
class TrainingLog:
    """A whole log: its device, its epochs, where it saved, and the lines it spans."""

    format: str
    device: str
    device_line: int
    started: str
    ended: str
    epochs: tuple[Epoch, ...]
    closing: str  # the CSV the log's closing line names ("" for a CSV, which has no closing line)
    lines: int


class _Reader:
    """Errors of one file, each naming the file and the line."""

    def __init__(self, path: str | Path) -> None:
        self.where = str(path)

    def error(self, line: int, kind: str, problem: str) -> GraspReproError:
        return GraspReproError(f"{self.where}:{line}: {kind}: {problem}")


def format_of(path: str | Path) -> str:
    """``log`` or ``csv``, from the file's suffix; any other suffix is an error naming the file."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise GraspReproError(f"{path}: not a GR-AttNet training log: expected a {' or '.join(FORMATS)} file")
    return FORMATS[suffix]


def read_text(path: str | Path) -> str:
    """The file as UTF-8 text (a byte-order mark is dropped); bytes that are not UTF-8 are an error naming the line."""
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise GraspReproError(f"{path}: cannot read the log ({error.strerror})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise _Reader(path).error(line, MALFORMED, f"not UTF-8 ({error.reason} at byte {error.start})") from None
    return text[1:] if text.startswith("\ufeff") else text


def _time(text: str, reader: _Reader, line: int) -> datetime:
    if not _TIME.fullmatch(text):
        raise reader.error(line, MALFORMED, f"time {text!r} is not YYYY-MM-DD HH:MM:SS,mmm")
    try:
        return datetime.strptime(text, TIME_FORMAT)
    except ValueError as error:
        raise reader.error(line, MALFORMED, f"time {text!r}: {error}") from None


def log_entries(text: str, reader: _Reader) -> list[Entry]:
    """The events of a ``.log``: one a line (LF or CRLF); a blank line only after an 'epoch finished' line."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    entries: list[Entry] = []
    blank_allowed = False
    for number, raw in enumerate(lines, start=1):
        line = raw[:-1] if raw.endswith("\r") else raw
        if not line:
            if not blank_allowed:
                raise reader.error(number, MALFORMED, "a blank line where none belongs (only after 'Epoch NN finished')")
            blank_allowed = False
            continue
        match = _LOG_LINE.fullmatch(line)
        if match is None:
            raise reader.error(number, MALFORMED, f"not '<time> | <level> | <message>': {line[:80]!r}")
        entries.append(Entry(number, _time(match["time"], reader, number), match["level"], match["message"]))
        blank_allowed = EVENTS["finished"].fullmatch(match["message"]) is not None
    return entries


def csv_entries(text: str, reader: _Reader) -> list[Entry]:
    """The events of a ``.csv``: header ``time,level,message``, then one record an event (a record's message may end
    in one newline inside its quotes, as the converter writes it)."""
    rows = csv.reader(io.StringIO(text, newline=""), strict=True)
    entries: list[Entry] = []
    try:
        header = next(rows, None)
        if header != CSV_HEADER:
            raise reader.error(1, MALFORMED, f"expected the header {','.join(CSV_HEADER)}, got {header!r}")
        start = rows.line_num + 1
        for row in rows:
            if len(row) != len(CSV_HEADER):
                raise reader.error(start, MALFORMED, f"expected 3 fields time,level,message, got {len(row)}: {row!r}")
            when, level, message = row
            for ending in ("\r\n", "\n"):
                if message.endswith(ending):
                    message = message[: -len(ending)]
                    break
            if "\n" in message or "\r" in message:
                raise reader.error(start, MALFORMED, f"a message of more than one line: {message[:80]!r}")
            entries.append(Entry(start, _time(when, reader, start), level, message))
            start = rows.line_num + 1
    except csv.Error as error:
        raise reader.error(rows.line_num, TRUNCATED if "end of data" in str(error) else MALFORMED,
                           f"not a CSV record ({error})") from None
    return entries


def _event(entry: Entry, reader: _Reader) -> tuple[str, re.Match]:
    if entry.level != LEVEL:
        raise reader.error(entry.line, MALFORMED, f"level {entry.level!r}, the format logs {LEVEL} only")
    for kind, pattern in EVENTS.items():
        match = pattern.fullmatch(entry.message)
        if match is not None:
            return kind, match
    raise reader.error(entry.line, MALFORMED, f"a line of no known form: {entry.message[:80]!r}")


@dataclass
class _Epoch:
    """An epoch being read."""

    number: int
    line: int
    start: datetime
    train_at: datetime
    train_loss: float
    val: dict | None = None
    saved: str = ""
    seconds: float | None = None


class _Parser:
    """The format's order as a state machine over the events."""

    def __init__(self, reader: _Reader, fmt: str) -> None:
        self.reader, self.format = reader, fmt
        self.state, self.previous = "start", None
        self.device, self.device_line, self.closing = "", 0, ""
        self.boundary: datetime | None = None  # when the current epoch began: the last line before it
        self.epochs: list[Epoch] = []
        self.current: _Epoch | None = None
        self.best = 0.0
        self.n: int | None = None

    def feed(self, entry: Entry) -> None:
        kind, match = _event(entry, self.reader)
        if self.previous is not None and entry.time < self.previous:
            raise self.reader.error(entry.line, OUT_OF_ORDER, f"time {entry.time:%H:%M:%S,%f} is before the previous "
                                    f"line's {self.previous:%H:%M:%S,%f}")
        self.previous = entry.time
        if kind not in NEXT[self.state]:
            wanted = " or ".join(WORDS[k] for k in NEXT[self.state]) or "nothing (after the closing line)"
            raise self.reader.error(entry.line, OUT_OF_ORDER, f"a {WORDS[kind]} line where {wanted} was expected")
        getattr(self, f"_{kind}")(entry, match)
        self.state = kind

    def _check_epoch(self, entry: Entry, match: re.Match) -> None:
        number = int(match["epoch"])
        if number != self.current.number:
            raise self.reader.error(entry.line, OUT_OF_ORDER, f"a line of epoch {number} inside epoch {self.current.number}")

    def _device(self, entry: Entry, match: re.Match) -> None:
        self.device, self.device_line = match["device"], entry.line

    def _built(self, entry: Entry, match: re.Match) -> None:
        self.boundary = entry.time

    def _train(self, entry: Entry, match: re.Match) -> None:
        number, expected = int(match["epoch"]), len(self.epochs) + 1
        if number > expected:
            raise self.reader.error(entry.line, MISSING_EPOCH, f"epoch {expected} is missing (epoch {number} follows "
                                    f"{f'epoch {expected - 1}' if expected > 1 else 'the start'})")
        if number < expected:
            raise self.reader.error(entry.line, OUT_OF_ORDER, f"epoch {number} after epoch {expected - 1}")
        self.current = _Epoch(number, entry.line, self.boundary, entry.time, float(match["loss"]))

    def _val(self, entry: Entry, match: re.Match) -> None:
        self._check_epoch(entry, match)
        correct, n = int(match["correct"]), int(match["n"])
        if n < 1 or correct > n:
            raise self.reader.error(entry.line, MALFORMED, f"{correct} correct of {n} validation images")
        if match["accuracy"] != f"{correct / n:.4f}":
            raise self.reader.error(entry.line, MALFORMED, f"Val IoU {match['accuracy']} is not {correct}/{n} = "
                                    f"{correct / n:.4f}")
        if self.n is not None and n != self.n:
            raise self.reader.error(entry.line, MALFORMED, f"{n} validation images, the earlier epochs {self.n}")
        self.n = n
        self.current.val = {"loss": float(match["loss"]), "accuracy": float(match["accuracy"]), "correct": correct,
                            "n": n, "at": entry.time}

    def _saved(self, entry: Entry, match: re.Match) -> None:
        accuracy = float(match["accuracy"])
        if accuracy != self.current.val["accuracy"] or accuracy <= self.best:
            raise self.reader.error(entry.line, MALFORMED, f"a new best of {match['accuracy']} where the epoch's accuracy "
                                    f"is {self.current.val['accuracy']:.4f} and the best so far {self.best:.4f}")
        self.best = accuracy
        self.current.saved = match["path"].replace("\\", "/").rsplit("/", 1)[-1]

    def _kept(self, entry: Entry, match: re.Match) -> None:
        accuracy, best = float(match["accuracy"]), float(match["best"])
        if accuracy != self.current.val["accuracy"] or best != self.best or accuracy > best:
            raise self.reader.error(entry.line, MALFORMED, f"not saved at {match['accuracy']} (best {match['best']}) where "
                                    f"the epoch's accuracy is {self.current.val['accuracy']:.4f} and the best so far "
                                    f"{self.best:.4f}")

    def _finished(self, entry: Entry, match: re.Match) -> None:
        self._check_epoch(entry, match)
        e, val = self.current, self.current.val
        self.epochs.append(Epoch(e.number, e.train_loss, val["loss"], val["accuracy"], val["correct"], val["n"],
                                 float(match["seconds"]), (e.train_at - e.start).total_seconds(),
                                 (val["at"] - e.train_at).total_seconds(), e.saved, e.line))
        self.boundary, self.current = entry.time, None

    def _closing(self, entry: Entry, match: re.Match) -> None:
        self.closing = match["path"]

    def finish(self, last_line: int) -> None:
        if self.state in ("start", "device", "built"):
            raise self.reader.error(last_line, TRUNCATED, f"the file ends before its first epoch (after "
                                    f"{WORDS.get(self.state, 'no line')})")
        if self.state not in ("finished", "closing"):
            wanted = " or ".join(WORDS[k] for k in NEXT[self.state])
            raise self.reader.error(last_line, TRUNCATED, f"epoch {self.current.number} ends without its {wanted} line "
                                    f"(the file ends at line {last_line})")
        if self.format == LOG and self.state != "closing":
            raise self.reader.error(last_line, TRUNCATED, f"the log ends after epoch {len(self.epochs)} without its "
                                    f"{WORDS['closing']} line")


def parse_entries(entries: list[Entry], reader: _Reader, fmt: str, last_line: int) -> TrainingLog:
    """The log the events make, in the format's order (errors name the file and the line)."""
    parser = _Parser(reader, fmt)
    for entry in entries:
        parser.feed(entry)
    parser.finish(last_line)
    return TrainingLog(fmt, parser.device, parser.device_line, f"{entries[0].time:%Y-%m-%d %H:%M:%S}",
                       f"{entries[-1].time:%Y-%m-%d %H:%M:%S}", tuple(parser.epochs), parser.closing, last_line)


def read_training_log(path: str | Path) -> TrainingLog:
    """Read a GR-AttNet ``train.log`` or ``train.csv`` (its suffix says which) strictly."""
    fmt = format_of(path)
    text = read_text(path)
    reader = _Reader(path)
    entries = log_entries(text, reader) if fmt == LOG else csv_entries(text, reader)
    last_line = max(1, text.count("\n") + (0 if text.endswith("\n") else 1))
    if not entries:
        raise reader.error(last_line, TRUNCATED, "no log lines")
    return parse_entries(entries, reader, fmt, last_line)
