"""A released GR-AttNet training log read strictly (both formats), its record, the scripts' facts, `grasprepro
import-log`. Every log here is hand-made (tests/released_logs.py); the committed records are read at the end."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
import yaml
from released_logs import CLOSING, Made, a_run, csv_text, events, log_text, write

from grasprepro import GraspReproError
from grasprepro.cli import main
from grasprepro.report.evidence.grattnet_log import read_training_log
from grasprepro.report.evidence.log_record import (
    Source,
    epochs_differ,
    kernels_of_run,
    listed_checkpoints,
    load_log_record,
    log_facts,
)
from grasprepro.report.evidence.scripts import script_facts
from grasprepro.layout import RELEASED_LOGS_GLOB
from grasprepro.provenance import file_sha256

ROOT = Path(__file__).resolve().parents[2]
SOURCE = "zsliu0304/GR-AttNet@16b3dde:checkpoints/3377/train.log"


@pytest.fixture
def run() -> list[Made]:
    return a_run()


def test_a_log_reads_into_its_epochs(tmp_path, run):
    log = read_training_log(write(tmp_path / "train.log", log_text(events(run))))
    assert (log.format, log.device, len(log.epochs), log.closing) == ("log", "cuda", 12, "./checkpoints/20251016/train.csv")
    first, fourth = log.epochs[0], log.epochs[3]
    assert (first.epoch, first.train_loss, first.val_loss, first.val_correct, first.val_n) == (1, 0.2, 0.15, 3, 10)
    assert first.val_accuracy == 0.3 and first.saved == "best_iou_0.3000.pth" and log.epochs[2].saved == ""
    assert first.train_seconds == pytest.approx(11.0) and first.val_seconds == pytest.approx(1.4)
    # the epoch's own seconds are printed; its parts come from the lines' times (the previous epoch's end to each line)
    assert fourth.train_seconds == pytest.approx(11.0) and fourth.epoch_seconds == 12.5
    assert [e.epoch for e in log.epochs if e.saved] == [1, 2, 4, 6, 8]  # a tie with the best (9 at epoch 12) is not saved
    assert first.line == 3 and log.epochs[1].line == 8  # four lines and a blank line an epoch


def test_the_csv_holds_the_same_epochs_as_the_log(tmp_path, run):
    lines = events(run)
    log = read_training_log(write(tmp_path / "train.log", log_text(lines)))
    table = read_training_log(write(tmp_path / "train.csv", csv_text(lines)))
    assert table.format == "csv" and table.closing == "" and table.device == "cuda"
    assert epochs_differ(log.epochs, table.epochs) == ""
    assert table.epochs[0].line == 6 and table.epochs[1].line == 14  # a CSV record spans two lines (the quoted newline)
    other = [replace(e, val_correct=e.val_correct - 1) if e.epoch == 5 else e for e in table.epochs]
    assert epochs_differ(log.epochs, other) == "epoch 5: val_correct 6 against 5"


def test_crlf_and_the_chinese_status_lines_read_as_the_format_has_them(tmp_path, run):
    lf = read_training_log(write(tmp_path / "a.log", log_text(events(run))))
    crlf = read_training_log(write(tmp_path / "b.log", log_text(events(run), newline="\r\n")))
    assert crlf.epochs == lf.epochs and crlf.closing == lf.closing
    text = (tmp_path / "b.log").read_bytes()
    assert b"\r\n" in text and "模型不保存".encode() in text and CLOSING.encode() in text
    with_bom = read_training_log(write(tmp_path / "c.csv", "\ufeff" + csv_text(events(run))))
    assert with_bom.epochs[3] == replace(lf.epochs[3], line=with_bom.epochs[3].line)


def _error(path: Path) -> str:
    with pytest.raises(GraspReproError) as caught:
        read_training_log(path)
    message = str(caught.value)
    assert "\n" not in message
    return message


def test_a_truncated_log_names_its_last_line(tmp_path, run):
    text = log_text(events(run))
    lines = text.splitlines(keepends=True)
    cut = write(tmp_path / "cut.log", "".join(lines[:-5]))  # ends after epoch 12's training loss
    message = _error(cut)
    assert message.startswith(f"{cut}:{len(lines) - 5}: truncated: epoch 12 ends without its validation line")
    unclosed = write(tmp_path / "unclosed.log", log_text(events(run), closing=False))
    assert "truncated: the log ends after epoch 12 without its closing ('日志已转为 CSV') line" in _error(unclosed)
    empty = write(tmp_path / "empty.log", log_text(events([]), closing=False))
    assert "truncated: the file ends before its first epoch" in _error(empty)


def test_a_truncated_csv_names_its_line(tmp_path, run):
    text = csv_text(events(run))
    cut = write(tmp_path / "cut.csv", text[: text.index("Epoch 07 | Val Loss") + 10])  # inside a quoted message
    message = _error(cut)
    assert message.startswith(f"{cut}:") and "truncated: not a CSV record" in message
    mid_epoch = write(tmp_path / "mid.csv", text[: text.index('"2025', text.index("Epoch 07 | Train Loss"))])
    assert "truncated: epoch 7 ends without its validation line" in _error(mid_epoch)
    complete = write(tmp_path / "whole.csv", text[: text.index('"2025', text.index("Epoch 07 finished"))])
    assert len(read_training_log(complete).epochs) == 7  # a CSV has no closing line: a whole epoch is as far as it tells


def test_a_missing_epoch_is_an_error_never_skipped(tmp_path, run):
    lines = events(run)
    without_five = [ln for ln in lines if not ln[1].startswith("Epoch 05")]
    without_five = [ln for i, ln in enumerate(without_five)  # the save or status line of epoch 5 goes with it
                    if not (i and without_five[i - 1][1].startswith("Epoch 04 finished") and "IoU" in ln[1]
                            and not ln[1].startswith("Epoch"))]
    path = write(tmp_path / "gap.log", log_text(without_five))
    message = _error(path)
    assert ": missing epoch: epoch 5 is missing (epoch 6 follows epoch 4)" in message
    assert message.startswith(f"{path}:23:")  # epoch 6's training loss: 2 lines, then 4 epochs of 4 lines and a blank


def test_out_of_order_lines_and_times_are_named(tmp_path, run):
    lines = events(run)
    swapped = lines[:2] + [lines[3], lines[2]] + lines[4:]  # validation before the training loss
    message = _error(write(tmp_path / "swap.log", log_text(swapped)))
    assert ":3: out of order: a validation line where training loss was expected" in message
    again = [(at, m.replace("Epoch 02", "Epoch 01")) for at, m in lines]  # epoch 1 twice
    assert ":8: out of order: epoch 1 after epoch 1" in _error(write(tmp_path / "again.log", log_text(again)))
    (at, message_text) = lines[7]
    back = lines[:7] + [(lines[2][0], message_text)] + lines[8:]
    assert ":9: out of order: time" in _error(write(tmp_path / "back.log", log_text(back)))


def test_malformed_lines_are_named(tmp_path, run):
    lines = events(run)
    text = log_text(lines)
    garbage = write(tmp_path / "junk.log", text.replace("Model built, start training...", "Model built, go"))
    assert f"{garbage}:2: malformed: a line of no known form: 'Model built, go'" in _error(garbage)
    wrong = write(tmp_path / "wrong.log", text.replace("Val IoU: 0.3000 (3/10)", "Val IoU: 0.3100 (3/10)"))
    assert ":4: malformed: Val IoU 0.3100 is not 3/10 = 0.3000" in _error(wrong)
    level = write(tmp_path / "level.log", text.replace("| INFO | Epoch 01 | Train", "| DEBUG | Epoch 01 | Train"))
    assert ":3: malformed: level 'DEBUG'" in _error(level)
    blank = write(tmp_path / "blank.log", text.replace("Model built, start training...\n", "Model built, start training...\n\n"))
    assert ":3: malformed: a blank line where none belongs" in _error(blank)
    best = write(tmp_path / "best.log", text.replace("最佳:0.5000", "最佳:0.6000", 1))
    assert "malformed: not saved at 0.4000 (best 0.6000)" in _error(best)
    changed = [(at, m.replace("(8/10)", "(8/11)").replace("0.8000 (8/11)", "0.7273 (8/11)")) for at, m in lines]
    assert "malformed: 11 validation images, the earlier epochs 10" in _error(write(tmp_path / "n.log", log_text(changed)))
    latin = tmp_path / "latin.log"
    latin.write_bytes(text.encode().replace("模型不保存".encode(), "modèle".encode("latin-1"), 1))
    assert f"{latin}:15: malformed: not UTF-8" in _error(latin)
    header = write(tmp_path / "head.csv", csv_text(lines).replace("time,level,message", "when,level,message"))
    assert f"{header}:1: malformed: expected the header time,level,message" in _error(header)
    with pytest.raises(GraspReproError, match="expected a .log or .csv file"):
        read_training_log(write(tmp_path / "train.txt", text))


# --------------------------------------------------------------------------- the record and the CLI


def test_kernels_of_a_run_folder():
    assert kernels_of_run("3377") == (3, 7) and kernels_of_run("11") == (1,) and kernels_of_run("335577") == (3, 5, 7)
    for bad in ("337", "3478", "2244", "", "33x7"):
        with pytest.raises(GraspReproError, match="not a kernel combination"):
            kernels_of_run(bad)


def test_the_source_is_owner_repo_commit_and_path():
    source = Source.parse(SOURCE)
    assert (source.repository, source.commit, source.path) == ("zsliu0304/GR-AttNet", "16b3dde", "checkpoints/3377/train.log")
    assert source.label == "zsliu0304/GR-AttNet@16b3dde checkpoints/3377/train.log"
    for bad in ("zsliu0304/GR-AttNet@16b3dde", "GR-AttNet@16b3dde:a.log", "a/b@main:x.log", "a/b@16b3dde:/abs.log"):
        with pytest.raises(GraspReproError, match="--source: expected OWNER/REPO@COMMIT:PATH"):
            Source.parse(bad)


def test_the_log_states_its_facts(tmp_path, run):
    log = read_training_log(write(tmp_path / "train.log", log_text(events(run))))
    facts = {f.name: f for f in log_facts(log)}
    assert {f.basis for f in facts.values()} == {"stated in the log"}
    assert facts["device"].value == "cuda" and "no GPU model named" in facts["device"].evidence
    assert facts["epochs_run"].value == 12 and facts["validation_images"].value == 10
    assert facts["saved_checkpoints"].value == ["best_iou_0.3000.pth", "best_iou_0.5000.pth", "best_iou_0.6000.pth",
                                                "best_iou_0.8000.pth", "best_iou_0.9000.pth"]
    assert "the last at epoch 8: best_iou_0.9000.pth" in facts["selection"].evidence
    listing = ["README.md", "checkpoints/3377/best_iou_0.8000.pth", "checkpoints/3377/best_iou_0.9000.pth",
               "checkpoints/11/best_iou_0.1234.pth", "checkpoints/3377/train.log"]
    listed = listed_checkpoints(log, listing, Source.parse(SOURCE), "listing.txt")
    assert listed.value == ["best_iou_0.8000.pth", "best_iou_0.9000.pth"] and "epochs 6, 8 of the log's 5" in listed.evidence
    with pytest.raises(GraspReproError, match=r"listing.txt: checkpoints/3377/best_iou_0.7000.pth is listed, but the log "
                                              "saved no such checkpoint"):
        listed_checkpoints(log, listing + ["checkpoints/3377/best_iou_0.7000.pth"], Source.parse(SOURCE), "listing.txt")


SCRIPT = "EPOCHS       = 50\r\nBATCH_SIZE   = 8\r\n\r\n    split   = int(np.floor(0.9 * dataset.length))\r\n"


def facts_file(tmp_path: Path, script: Path, quoted: str = "EPOCHS       = 50") -> Path:
    path = tmp_path / "facts.yaml"
    path.write_text(yaml.safe_dump({
        "repository": "zsliu0304/GR-AttNet", "commit": "16b3dde8f479e5911d644c9ea696086a81e70d5f",
        "scripts": {"train.py": file_sha256(script)},
        "facts": [{"name": "epochs_constant", "value": 50, "file": "train.py", "lines": {1: quoted}, "says": "50 epochs"},
                  {"name": "train_share", "value": 0.9, "file": "train.py",
                   "lines": {4: "    split   = int(np.floor(0.9 * dataset.length))"}, "says": "90% train",
                   "rests_on": "the loader's order"}],
    }, allow_unicode=True))
    return path


def test_script_facts_are_checked_against_the_pinned_script(tmp_path):
    script = write(tmp_path / "train.py", SCRIPT)
    facts = {f.name: f for f in script_facts(facts_file(tmp_path, script), {"train.py": script}, "16b3dde")}
    assert facts["epochs_constant"].value == 50 and facts["epochs_constant"].basis == "read from train.py@16b3dde"
    assert facts["epochs_constant"].evidence == "train.py:1 `EPOCHS       = 50`: 50 epochs"
    assert facts["train_share"].evidence.endswith("90% train (rests on: the loader's order)")
    with pytest.raises(GraspReproError, match=r"fact 'epochs_constant': train.py:1 is 'EPOCHS       = 50', the fact "
                                              r"quotes 'EPOCHS = 100'"):
        script_facts(facts_file(tmp_path, script, "EPOCHS = 100"), {"train.py": script}, "16b3dde")
    edited = write(tmp_path / "edited.py", SCRIPT.replace("50", "100"))
    with pytest.raises(GraspReproError, match=r"edited.py: sha256 [0-9a-f]+, but .*facts.yaml pins train.py"):
        script_facts(facts_file(tmp_path, script), {"train.py": edited}, "16b3dde")
    with pytest.raises(GraspReproError, match="the facts are about 16b3dde8f4.*, the log's source is 20a9137"):
        script_facts(facts_file(tmp_path, script), {"train.py": script}, "20a9137")
    with pytest.raises(GraspReproError, match=r"give each pinned script \(\['train.py'\]\); missing \['train.py'\]"):
        script_facts(facts_file(tmp_path, script), {"network.py": script}, "16b3dde")


def test_import_log_writes_a_record_the_audit_reads_back(tmp_path, run, capsys):
    lines = events(run)
    log = write(tmp_path / "train.log", log_text(lines))
    script = write(tmp_path / "train.py", SCRIPT)
    out = tmp_path / "3377.json"
    code = main(["import-log", "--from", "grattnet", str(log), "--source", SOURCE, "--facts",
                 str(facts_file(tmp_path, script)), "--script", f"train.py={script}", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    assert "12 epochs on cuda, n = 10 validation images, 7 facts" in capsys.readouterr().out
    record = load_log_record(out)
    assert record.run == "3377" and record.kernels == (3, 7) and record.sha256 == file_sha256(log)
    assert record.label == "released log zsliu0304/GR-AttNet@16b3dde checkpoints/3377/train.log"
    assert record.value("train_share") == 0.9 and record.fact("train_share").basis == "read from train.py@16b3dde"
    assert record.epochs == read_training_log(log).epochs
    assert sum(line.startswith('    {"epoch"') for line in out.read_text().splitlines()) == 12  # one epoch a line
    table = write(tmp_path / "train.csv", csv_text(lines))
    assert main(["import-log", "--from", "grattnet", str(table), "--source", SOURCE.replace(".log", ".csv"),
                 "--same-as", str(out), "--out", str(tmp_path / "csv.json")]) == 0
    other = write(tmp_path / "other.csv", csv_text(events(a_run(11))))
    assert main(["import-log", "--from", "grattnet", str(other), "--source", SOURCE, "--same-as", str(out),
                 "--out", str(tmp_path / "x.json")]) == 2
    assert "its epochs differ from" in capsys.readouterr().err and not (tmp_path / "x.json").exists()


def test_import_log_reports_a_bad_log_in_one_line(tmp_path, run, capsys):
    text = log_text(events(run))
    cut = write(tmp_path / "cut.log", text[: text.index("Epoch 09 | Val")])
    assert main(["import-log", "--from", "grattnet", str(cut), "--source", SOURCE, "--out", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"{cut}:" in err and "malformed" in err and not (tmp_path / "r.json").exists()


def test_a_broken_record_names_its_key(tmp_path, run, capsys):
    log = write(tmp_path / "train.log", log_text(events(run)))
    out = tmp_path / "r.json"
    assert main(["import-log", "--from", "grattnet", str(log), "--source", SOURCE, "--out", str(out)]) == 0
    document = json.loads(out.read_text())
    del document["epochs"][3]["val_n"]
    out.write_text(json.dumps(document))
    with pytest.raises(GraspReproError, match=r"r.json: key 'epochs\[3\]': expected the keys"):
        load_log_record(out)
    out.write_text("{}")
    with pytest.raises(GraspReproError, match=r"r.json: expected the keys \['record'"):
        load_log_record(out)
    out.write_text("{")
    with pytest.raises(GraspReproError, match=r"r.json:1: not JSON"):
        load_log_record(out)


def test_the_committed_records_are_the_five_runs():
    """paper_tables/released/logs/: the five released logs, each of 100 epochs on 89 validation images (as committed)."""
    records = [load_log_record(p) for p in sorted(ROOT.glob(RELEASED_LOGS_GLOB))]
    assert sorted(r.run for r in records) == ["11", "1155", "3355", "335577", "3377"]
    assert {(len(r.epochs), r.epochs[0].val_n, r.device, r.source.commit) for r in records} == {(100, 89, "cuda", "16b3dde")}
    assert all(r.value("epochs_constant") == 50 and r.value("split_mode") == "ordered" for r in records)
    best = {r.run: max(e.val_correct for e in r.epochs) for r in records}
    assert best == {"11": 86, "1155": 87, "3355": 85, "335577": 87, "3377": 88}
