"""The command line: one subcommand per module, and a command line imports only its subcommand's module."""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys

import pytest

from grasprepro.cli import build_parser, command_modules


def _registered(module_name: str) -> list[str]:
    parser = argparse.ArgumentParser()
    subparsers = parser.add_subparsers()
    importlib.import_module(f"grasprepro.cli.{module_name}").register(subparsers)
    return list(subparsers.choices)


@pytest.mark.parametrize("command, module_name", sorted(command_modules().items()))
def test_each_module_registers_the_one_command_named_after_it(command, module_name):
    assert _registered(module_name) == [command]


def test_the_full_parser_has_every_command():
    choices = build_parser()._subparsers._group_actions[0].choices
    assert sorted(choices) == sorted(command_modules())
    assert {"train", "evaluate", "simulate", "simulate-summary", "simulate-paired", "time-inference"} <= set(choices)


def _imported_after(code: str) -> dict:
    probe = (f"import sys\n{code}\n"
             "print(sorted(m for m in sys.modules if m.startswith('grasprepro.cli.')))\n"
             "print('torch' in sys.modules, 'scipy.stats' in sys.modules, 'pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout.splitlines()
    return {"cli": eval(out[0]), "heavy": out[1]}


def test_a_command_line_builds_only_its_own_subcommand():
    """What a workflow job pays before its handler runs: its own module's parser, not every subcommand's imports."""
    seen = _imported_after("from grasprepro.cli import build_parser\n"
                           "build_parser('simulate-paired').parse_args(['simulate-paired', '--inputs', 'a', '--setups', 'b', '--out', 'c'])")
    assert seen["cli"] == ["grasprepro.cli.simulate_paired"]
    assert seen["heavy"] == "False False False"


def test_training_does_not_import_scipy_stats():
    """scipy.stats (the intervals and tests) costs a job about a second; training and evaluation never need it."""
    seen = _imported_after("import grasprepro.train.training, grasprepro.evaluate.evaluation")
    assert seen["heavy"] == "True False True"


def test_an_unknown_command_is_refused_with_every_choice(capsys):
    with pytest.raises(SystemExit):
        build_parser("no-such-command").parse_args(["no-such-command"])
    err = capsys.readouterr().err
    assert "invalid choice: 'no-such-command'" in err and "simulate-summary" in err and "train" in err


def test_the_console_script_exits_with_the_commands_code_and_keeps_its_output(tmp_path):
    """`python -m grasprepro` (what the `grasprepro` script runs) exits with main's code after gc.freeze: the
    output a command wrote is whole, a failure still exits 2 with its message, and an exit handler still runs."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    clock = tmp_path / "clock.json"
    ok = subprocess.run([sys.executable, "-m", "grasprepro", "--job-clock", str(clock), "cost", "config/tiny.yaml",
                         "--overheads", "none"], cwd=root, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.splitlines()[1].split()[0] == "tiny" and clock.read_text().endswith("}\n")
    bad = subprocess.run([sys.executable, "-m", "grasprepro", "cost", str(tmp_path / "none.yaml")], cwd=root,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "grasprepro cost: error:" in bad.stderr
    marker = tmp_path / "atexit.txt"
    code = (f"import atexit, sys; atexit.register(lambda: open({str(marker)!r}, 'w').write('ran')); "
            "sys.argv = ['grasprepro', 'cost', 'config/tiny.yaml', '--overheads', 'none']; "
            "from grasprepro.cli import script; script()")
    handler = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True)
    assert handler.returncode == 0 and marker.read_text() == "ran"
