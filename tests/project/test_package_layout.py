"""The library's layout: one package per stage of the workflow, and the layout page (docs/reference/layout.md) maps
every module."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "src" / "grasprepro"
#: Each stage package and the rule file it serves.
STAGES = {"data": "data.smk", "train": "train.smk", "evaluate": "evaluate.smk", "timing": "timing.smk",
          "simulation": "simulate.smk", "report": "tables.smk"}


def _modules() -> list[str]:
    """Every module of the library as a path under src/grasprepro (``__init__`` and ``__main__`` left out)."""
    return sorted(str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py") if p.name not in ("__init__.py", "__main__.py"))


#: The reference page that maps the repository and the library.
LAYOUT_PAGE = ROOT / "docs" / "reference" / "layout.md"


def _readme_layout() -> str:
    return LAYOUT_PAGE.read_text()


def test_every_stage_has_its_package_and_its_rule_file():
    for package, rules in STAGES.items():
        assert (PACKAGE / package / "__init__.py").is_file(), package
        assert (ROOT / "workflow" / "rules" / rules).is_file(), rules


def test_the_top_level_holds_only_shared_geometry_and_infrastructure():
    top = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert top == ["atomic", "grasp", "layout", "metrics", "provenance", "uncertainty", "yamlfile"], top
    assert len(top) <= 8


def test_the_readme_maps_every_module_in_one_line():
    layout = _readme_layout()
    # the commands' modules (cli/) are named by their commands; every other module is named in its package's line
    named = [m for m in _modules() if not m.startswith("cli/")]
    missing = [m for m in named if not re.search(r"(?<![\w.])" + re.escape(Path(m).stem) + r"(?![\w])", layout)]
    assert not missing, f"modules {LAYOUT_PAGE.relative_to(ROOT)} does not name: {missing}"
    for package, rules in STAGES.items():
        line = next((l for l in layout.splitlines() if l.lstrip().startswith(f"{package}/")), "")
        assert rules in line, f"the layout line of {package}/ should name {rules}: {line!r}"


def test_every_module_has_a_docstring():
    bare = [m for m in _modules() if not ast.get_docstring(ast.parse((PACKAGE / m).read_text()))]
    assert not bare, bare


def test_building_the_dag_does_not_import_torch():
    """What common.smk imports from the library stays torch-free (a dry run must not pay torch's import)."""
    common = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    imports = [line.strip() for line in common.splitlines() if re.match(r"\s*(from grasprepro|import grasprepro)", line)]
    assert imports
    code = "\n".join(imports) + "\nimport sys\nprint('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "False", imports


#: Test folders beside the library's rooms: the workflow's rules and presets, the CLI, the scripts, and the project
#: as a whole (its layout, its owners, its documentation).
TEST_FOLDERS_BESIDE = {"workflow", "cli", "scripts", "project"}
TESTS = ROOT / "tests"


def test_the_tests_mirror_the_library_one_folder_per_room():
    """Every test file lies in a folder named after a room of src/grasprepro (``base``: its top-level modules) or
    one of the folders beside them; none at the top of tests/, and no two share a name (pytest imports them by name)."""
    rooms = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()} | {"base"}
    tests = sorted(TESTS.rglob("test_*.py"))
    assert [p.name for p in tests if p.parent == TESTS] == []
    folders = {p.relative_to(TESTS).parts[0] for p in tests}
    assert folders <= rooms | TEST_FOLDERS_BESIDE, sorted(folders - rooms - TEST_FOLDERS_BESIDE)
    names = [p.name for p in tests]
    assert len(names) == len(set(names)), sorted({n for n in names if names.count(n) > 1})
    assert all(len(p.relative_to(TESTS).parts) == 2 for p in tests), "one level of folders"
