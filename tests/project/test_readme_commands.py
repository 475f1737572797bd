"""CI runs the README's own commands: its set-up line and its test command, verbatim."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def section_commands(readme: str, heading: str) -> list[str]:
    """The lines of the first ```bash block after ``## <heading>``."""
    start = readme.index(f"## {heading}\n")
    block = re.search(r"```bash\n(.*?)```", readme[start:], re.S)
    assert block, f"README.md: no bash block under '## {heading}'"
    return [line.strip() for line in block.group(1).splitlines() if line.strip()]


def ci_commands() -> set[str]:
    return {line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
            if line.strip() and not line.lstrip().startswith("#")}


def test_ci_runs_the_readme_set_up_line_and_test_command_verbatim():
    readme = (ROOT / "README.md").read_text()
    set_up, test = section_commands(readme, "Set up"), section_commands(readme, "Test")
    assert set_up == ['python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[dev]"']
    assert test == ["python -m pytest -q"]
    ci = ci_commands()
    # --quiet only shortens the log; nothing else may be added to the newcomer's path
    assert set_up[0].replace("pip install ", "pip install --quiet ") in ci
    assert test[0] in ci
    assert not any("pip install" in line and "upgrade" in line for line in ci)


def test_ci_runs_the_default_workflow():
    assert "snakemake --cores 2" in ci_commands()
