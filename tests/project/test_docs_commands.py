"""Every command block of the README and of the documentation's home, guide and reference pages is run, dry-run or
parsed, so that no documented command goes stale.

A ```bash block is checked line by line (a line ending in ``\\`` continues on the next). By default a ``grasprepro``,
``python scripts/...`` line runs in a scratch copy of the checkout's inputs and must exit 0, and a ``snakemake`` line is
dry-run there (``-n``). The comment line before a block may say otherwise:

- ``<!-- check: parse; REASON -->``: the block needs a GPU, a cluster, the network, data the repository does not hold,
  or hours. Each ``grasprepro`` line is parsed by the command's own argument parser, each ``snakemake`` line by
  Snakemake's, each script must exist, and every path of the checkout a line names must exist.
- ``<!-- check: ci; REASON -->``: the block is CI's own (the set-up line, the test command, the site's build): every
  line must be in ``.ci/run``.
- ``<!-- check: run -->`` and ``<!-- check: dry-run -->`` say the default.

``pip install -e ".[X]"`` lines must name extras of pyproject.toml. A line of any other program fails: the check would
not know what to do with it.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: The pages whose command blocks are checked: the README, the site's home, every guide and reference page.
PAGES = [ROOT / "README.md", ROOT / "docs" / "index.md", *sorted((ROOT / "docs" / "guides").glob("*.md")),
         *sorted((ROOT / "docs" / "reference").glob("*.md"))]
#: What a scratch copy of the checkout holds: what the documented commands read.
INPUTS = ("Snakefile", "workflow", "config", "profiles", "envs", "paper_tables", "scripts", "docs")
#: The checkout's top-level entries a path in a command may start with (such a path must exist).
CHECKOUT = {p.name for p in ROOT.iterdir()} - {".venv", ".git", "site", "results", "resources", "logs", "benchmarks"}
MARKER = re.compile(r"^<!--\s*check:\s*(?P<mode>run|dry-run|parse|ci)\s*(?:;\s*(?P<reason>.*?))?\s*-->$")
FENCE = re.compile(r"^```(?P<lang>[\w-]*)")
ENV = re.compile(r"^[A-Z_][A-Z0-9_]*=")
#: A line that starts a command (outside a ```bash block it would go unchecked).
COMMAND = re.compile(r"^(?:(?:grasprepro|snakemake|pip|python3?|mkdocs|bash) |scripts/\S+\.(?:sh|py)\b)")


@dataclass(frozen=True)
class Block:
    """One ```bash block: where it is, how it is checked, and its command lines."""

    where: str
    mode: str
    reason: str
    commands: tuple[str, ...]


def _command_lines(lines: list[str]) -> tuple[str, ...]:
    commands, current = [], ""
    for line in lines:
        current += line.rstrip()
        if current.endswith("\\"):
            current = current[:-1] + " "
            continue
        if current.strip() and not current.strip().startswith("#"):
            commands.append(" ".join(current.split()))
        current = ""
    return tuple(commands)


def page_blocks(path: Path) -> list[Block]:
    """The ```bash blocks of one page, each with the mode its marker gives (``run`` without one)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    blocks, i = [], 0
    while i < len(lines):
        fence = FENCE.match(lines[i].strip())
        if not fence:
            i += 1
            continue
        end = next(j for j in range(i + 1, len(lines)) if lines[j].strip().startswith("```"))
        if fence["lang"] == "bash":
            before = next((lines[j].strip() for j in range(i - 1, -1, -1) if lines[j].strip()), "")
            marker = MARKER.match(before)
            mode = marker["mode"] if marker else "run"
            reason = (marker["reason"] or "") if marker else ""
            where = f"{path.relative_to(ROOT)}:{i + 1}"
            blocks.append(Block(where, "run" if mode == "dry-run" else mode, reason, _command_lines(lines[i + 1:end])))
        i = end + 1
    return blocks


def all_blocks() -> dict[tuple[str, tuple[str, ...]], list[Block]]:
    """Every block of every page, those with the same mode and commands together (checked once)."""
    grouped: dict[tuple[str, tuple[str, ...]], list[Block]] = {}
    for page in PAGES:
        for block in page_blocks(page):
            grouped.setdefault((block.mode, block.commands), []).append(block)
    return grouped


BLOCKS = all_blocks()


def _words(command: str) -> tuple[dict[str, str], list[str]]:
    """A command line's environment assignments and its words (as bash splits them, before globbing)."""
    words = shlex.split(command, comments=True)
    env = {}
    while words and ENV.match(words[0]):
        name, value = words.pop(0).split("=", 1)
        env[name] = value
    return env, words


def _checkout_paths(words: list[str]) -> list[str]:
    """The words that name a path of the checkout (its first part a top-level entry; globs expanded)."""
    paths = []
    for word in words:
        value = word.split("=", 1)[-1]
        if "/" in value and value.split("/")[0] in CHECKOUT:
            paths.append(value)
    return paths


def _check_paths_exist(words: list[str], where: str) -> None:
    for path in _checkout_paths(words):
        found = list(ROOT.glob(path)) if any(c in path for c in "*?[") else [ROOT / path]
        assert found and all(p.exists() for p in found), f"{where}: the checkout has no {path}"


def _parse_grasprepro(words: list[str], where: str) -> None:
    from grasprepro.cli import build_parser, command_of

    args = words[1:]
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            build_parser(command_of(args)).parse_args(args)
    except SystemExit as stop:
        pytest.fail(f"{where}: `{shlex.join(words)}` does not parse (exit {stop.code}): {err.getvalue().strip()}")


def _parse_snakemake(words: list[str], where: str, files_exist: bool) -> None:
    from snakemake.cli import get_argument_parser

    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            get_argument_parser().parse_args(words[1:])
    except SystemExit as stop:
        pytest.fail(f"{where}: `{shlex.join(words)}` does not parse (exit {stop.code}): {err.getvalue().strip()}")
    for option in ("--profile", "--configfile", "--configfiles", "-s", "--snakefile"):
        if files_exist and option in words:
            value = words[words.index(option) + 1]
            assert (ROOT / value).exists(), f"{where}: {option} {value}: not in the checkout"


def _extras() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    return set(project["optional-dependencies"])


def _pip_extras(words: list[str], where: str) -> set[str]:
    assert words[:2] == ["pip", "install"], f"{where}: `{shlex.join(words)}`: only `pip install -e \".[extra]\"`"
    target = next((w for w in words[2:] if w.startswith(".[")), None)
    assert target and "-e" in words, f"{where}: `{shlex.join(words)}`: only `pip install -e \".[extra]\"`"
    return set(target[2:-1].split(","))


def ci_lines() -> list[str]:
    return [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
            if line.strip() and not line.lstrip().startswith("#")]


def _check_in_ci(command: str, where: str) -> None:
    env, words = _words(command)
    ci = ci_lines()
    if words[:2] == ["pip", "install"] and not command.startswith("python3 -m venv"):
        wanted = _pip_extras(words, where)
        installed = [_pip_extras(_words(line)[1], ".ci/run") for line in ci
                     if line.startswith("pip install") and ".[" in line]
        assert any(wanted <= extras for extras in installed), f"{where}: .ci/run installs no {wanted}: `{command}`"
        return
    quiet = command.replace("pip install ", "pip install --quiet ")
    assert command in ci or quiet in ci, f"{where}: `{command}` is not in .ci/run"


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    """A copy of the checkout's inputs, where the documented commands run (what they write stays there)."""
    root = tmp_path_factory.mktemp("docs-commands")
    for part in INPUTS:
        src = ROOT / part
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, root / part)
    return root


def _run(command: str, cwd: Path, where: str) -> None:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, (f"{where}: `{command}` exited {result.returncode}\n"
                                    f"{result.stdout[-3000:]}\n{result.stderr[-3000:]}")


def check_block(block: Block, where: str, cwd: Path) -> None:
    if block.mode == "ci":
        for command in block.commands:
            _check_in_ci(command, where)
        return
    for command in block.commands:
        env, words = _words(command)
        assert words, f"{where}: an empty command"
        program = words[0]
        if program == "pip":
            unknown = _pip_extras(words, where) - _extras()
            assert not unknown, f"{where}: pyproject.toml has no extra {unknown}"
        elif program == "grasprepro":
            _check_paths_exist(words, where)
            _parse_grasprepro(words, where)
            if block.mode == "run":
                _run(command, cwd, where)
        elif program == "snakemake":
            _check_paths_exist(words, where)
            _parse_snakemake(words, where, files_exist=block.mode == "parse")  # a dry run reads them itself
            if block.mode == "run":
                _run(command.replace("snakemake", "snakemake -n", 1), cwd, where)
        elif program in ("python", "python3") and len(words) > 1 and words[1].startswith("scripts/"):
            assert (ROOT / words[1]).is_file(), f"{where}: no {words[1]}"
            _check_paths_exist(words, where)
            _run(command if block.mode == "run" else f"{program} {words[1]} --help", cwd, where)
        elif program.startswith("scripts/") or program == "bash":
            script = words[1] if program == "bash" else program
            assert (ROOT / script).is_file(), f"{where}: no {script}"
            assert block.mode == "parse", f"{where}: `{command}` runs a shell script: mark the block parse, with why"
            assert program == "bash" or os.access(ROOT / script, os.X_OK), f"{where}: {script} is not executable"
        else:
            pytest.fail(f"{where}: `{command}`: no check for {program!r} (use ci, or add a check here)")


@pytest.mark.slow
@pytest.mark.parametrize("key", list(BLOCKS), ids=[" ".join(b.where for b in v) for v in BLOCKS.values()])
def test_every_command_block_runs_or_parses(key, scratch):
    blocks = BLOCKS[key]
    block = blocks[0]
    where = ", ".join(b.where for b in blocks)
    if block.mode == "parse":
        assert all(b.reason for b in blocks), f"{where}: a block checked by parsing only must say why"
    check_block(block, where, scratch)


def test_the_pages_hold_command_blocks():
    pages = {b.where.split(":")[0] for blocks in BLOCKS.values() for b in blocks}
    assert {"README.md", "docs/guides/cpu.md", "docs/guides/gpu-cluster.md", "docs/guides/audit.md",
            "docs/guides/released-weights.md"} <= pages


def test_no_command_hides_in_an_untagged_or_indented_block():
    """A command outside a ```bash block would go unchecked."""
    for page in PAGES:
        in_fence, lang = False, ""
        for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
            fence = FENCE.match(line.strip())
            if fence:
                in_fence, lang = (not in_fence), fence["lang"]
                if in_fence:
                    assert lang in ("bash", ""), f"{page.relative_to(ROOT)}:{number}: a ```{lang} block: use ```bash"
                continue
            looks_like_command = bool(COMMAND.match(line.strip()))
            if in_fence and lang == "" and looks_like_command:
                pytest.fail(f"{page.relative_to(ROOT)}:{number}: a command in an untagged block: tag it ```bash")
            if not in_fence and line.startswith("    ") and looks_like_command:
                pytest.fail(f"{page.relative_to(ROOT)}:{number}: an indented command: put it in a ```bash block")


def test_a_marker_that_is_misspelt_fails():
    assert MARKER.match("<!-- check: parse; needs a GPU -->")["mode"] == "parse"
    assert MARKER.match("<!-- check: prase; needs a GPU -->") is None


def test_a_command_that_does_not_parse_fails(tmp_path):
    block = Block("here", "parse", "why", ("grasprepro cost config/paper.yaml --no-such-option",))
    with pytest.raises(pytest.fail.Exception, match="does not parse"):
        check_block(block, "here", tmp_path)
    block = Block("here", "parse", "why", ("grasprepro cost config/no-such-preset.yaml",))
    with pytest.raises(AssertionError, match="the checkout has no config/no-such-preset.yaml"):
        check_block(block, "here", tmp_path)
    block = Block("here", "ci", "why", ("python -m pytest -q -k nothing",))
    with pytest.raises(AssertionError, match="not in .ci/run"):
        check_block(block, "here", tmp_path)
