"""Hand-made GR-AttNet training logs in both formats (the .log and its .csv), written from a list of epochs.

Nothing here comes from the released files: the lines follow the format that grasprepro.report.evidence.grattnet_log
describes (times, messages, the status line in Chinese, the blank line after each epoch, the CSV's quoted messages
ending in a newline, CRLF rows).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

START = datetime(2025, 10, 16, 22, 38, 22, 12000)
KEPT = "IoU未提升（当前:{current:.4f} 最佳:{best:.4f}），模型不保存"
CLOSING = "日志已转为 CSV -> ./checkpoints/20251016/train.csv"


@dataclass(frozen=True)
class Made:
    """One epoch to write: training loss, validation loss, k of n correct, its train and validation seconds."""

    train_loss: float
    val_loss: float
    correct: int
    n: int = 10
    train_s: float = 11.5
    val_s: float = 1.5


def events(epochs: list[Made], device: str = "cuda", folder: str = "./checkpoints/20251016") -> list[tuple[datetime, str]]:
    """(time, message) of every line, as the training script logs them; the 'finished' messages end in a newline."""
    at = START
    out = [(at, f"Using device: {device}")]
    at += timedelta(seconds=0.931)
    out.append((at, "Model built, start training..."))
    best = 0.0
    for number, e in enumerate(epochs, start=1):
        begin = at
        at += timedelta(seconds=e.train_s)
        out.append((at, f"Epoch {number:02d} | Train Loss: {e.train_loss:.4f}"))
        at += timedelta(seconds=e.val_s)
        accuracy = e.correct / e.n
        out.append((at, f"Epoch {number:02d} | Val Loss: {e.val_loss:.4f} | Val IoU: {accuracy:.4f} ({e.correct}/{e.n})"))
        at += timedelta(milliseconds=11)
        if accuracy > best:
            best = accuracy
            out.append((at, f"New best IoU: {accuracy:.4f} -> saved to {folder}/best_iou_{accuracy:.4f}.pth"))
        else:
            out.append((at, KEPT.format(current=accuracy, best=best)))
        out.append((at, f"Epoch {number:02d} finished in {(at - begin).total_seconds():.1f}s\n"))
    return out


def _stamp(at: datetime) -> str:
    return at.strftime("%Y-%m-%d %H:%M:%S,") + f"{at.microsecond // 1000:03d}"


def log_text(lines: list[tuple[datetime, str]], closing: bool = True, newline: str = "\n") -> str:
    """The .log: `<time> | INFO | <message>` a line (a message's own newline makes the blank line after it)."""
    if closing:
        lines = lines + [(lines[-1][0], CLOSING)]
    return "".join(f"{_stamp(at)} | INFO | {message}\n" for at, message in lines).replace("\n", newline)


def csv_text(lines: list[tuple[datetime, str]]) -> str:
    """The .csv the converter writes: header, then each message quoted with a newline inside the quotes, CRLF rows."""
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer, quoting=csv.QUOTE_MINIMAL, lineterminator="\r\n")
    writer.writerow(["time", "level", "message"])
    for at, message in lines:
        writer.writerow([_stamp(at), "INFO", message.rstrip("\n") + "\n"])
    return buffer.getvalue()


def a_run(count: int = 12, n: int = 10) -> list[Made]:
    """A run of `count` epochs whose validation counts rise, dip and recover (a save, a status line, ties)."""
    counts = [3, 5, 4, 6, 6, 8, 7, 9, 8, 8, 7, 9, 8, 6, 9, 8][:count]
    return [Made(round(0.2 - 0.01 * i, 4), round(0.15 - 0.005 * i, 4), k, n, 11.0 + 0.1 * (i % 3), 1.4 + 0.05 * (i % 2))
            for i, k in enumerate(counts)]


def write(path: Path, text: str, encoding: str = "utf-8") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(text.encode(encoding))
    return path
