"""The documentation site: every page in its navigation, the README a short front door, and (with the docs extra) a
strict build with no warning."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
#: Copies of a run's own audit, kept as data beside the page that quotes them (reached by links, not the navigation).
DATA_PAGES = re.compile(r"(^|/|_)audit\.md$")


def _nav_pages(entries) -> set[str]:
    pages = set()
    for entry in entries:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        if isinstance(value, list):
            pages |= _nav_pages(value)
        else:
            pages.add(value)
    return pages


def nav_pages() -> set[str]:
    return _nav_pages(yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))["nav"])


def test_every_page_is_in_the_navigation_and_every_entry_exists():
    pages = {str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md")}
    missing = sorted(p for p in pages - nav_pages() if not DATA_PAGES.search(p))
    assert not missing, f"pages the navigation of mkdocs.yml does not reach: {missing}"
    absent = sorted(nav_pages() - pages)
    assert not absent, f"mkdocs.yml names pages that do not exist: {absent}"


def test_the_readme_is_a_front_door_one_click_from_each_guide():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 150
    linked = set(re.findall(r"\]\((docs/guides/[\w-]+\.md)", readme))
    guides = {str(p.relative_to(ROOT)) for p in (DOCS / "guides").glob("*.md")}
    reached = set(linked)
    for guide in linked:  # a guide's own sub-pages, one click from the guide the README links
        text = (ROOT / guide).read_text(encoding="utf-8")
        reached |= {f"docs/guides/{name}" for name in re.findall(r"\]\(([\w-]+\.md)", text)}
    assert guides <= reached, f"guides the README does not reach: {sorted(guides - reached)}"
    assert len(linked) >= 4


#: The page that quotes the CPU preset's recorded run (docs/cpu-preset/).
CPU_PRESET_PAGE = DOCS / "guides" / "cpu-preset-results.md"
#: A number as a page writes it (commas between thousands, an optional decimal part), never part of a word or a name:
#: a commit such as 2d6924a, 3x3, p10 or AVX512 holds none.
PAGE_NUMBER = re.compile(r"(?<![\w.,])(\d{1,3}(?:,\d{3})+|\d+)(\.\d+)?(?!\w|[.,]\d)")
#: A number as a data file writes it: plain or with an exponent, and (in prose, as "2,864,516") with commas between
#: thousands; a CSV's "3,160" is read both ways (3 and 160, and 3160).
FILE_NUMBERS = (re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?!\w)"),
                re.compile(r"(?<![\w.,])\d{1,3}(?:,\d{3})+(?:\.\d+)?(?!\w)"))
#: The files a number may be read from: the run's own data files (a README is prose, not a source).
DATA_SUFFIXES = {".csv", ".txt", ".json", ".yaml", ".rst"}


def _file_numbers(path: Path) -> list[float]:
    text = path.read_text(encoding="utf-8")
    return [float(m.group().replace(",", "")) for pattern in FILE_NUMBERS for m in pattern.finditer(text)]


def unsourced_numbers(block: str, page: Path, caption: str = "") -> list[str]:
    """The numbers of one block (paragraph, list or table) of `page` that no data file the block or its `caption` (the
    paragraph before a table) links holds, as the page rounds it (a value within half a unit of the page's last
    digit); a block with a number and no linked data file returns all its numbers. Inline code (commands, column
    names) is not read."""
    links = [(page.parent / target).resolve() for target in re.findall(r"\]\(([^)#\s]+)", caption + "\n" + block)]
    sources = [p for p in links if p.is_file() and DOCS in p.parents
               and (p.suffix in DATA_SUFFIXES or p.name == "audit.md")]
    values = [v for p in sources for v in _file_numbers(p)]
    prose = re.sub(r"`[^`]*`", "", re.sub(r"\]\([^)]*\)", "]", block))
    missing = []
    for m in PAGE_NUMBER.finditer(prose):
        number = float((m.group(1) + (m.group(2) or "")).replace(",", ""))
        half_unit = 0.5 * 10.0 ** -(len(m.group(2)) - 1 if m.group(2) else 0) + 1e-9
        if not any(abs(v - number) <= half_unit for v in values):
            missing.append(m.group())
    return missing


def test_every_number_of_the_cpu_preset_page_is_in_a_file_it_links():
    """Each number of 'What the CPU preset shows' is read from a data file that its own paragraph or table links."""
    text = CPU_PRESET_PAGE.read_text(encoding="utf-8")
    blocks = [b.strip() for b in re.split(r"\n\s*\n", text)
              if not b.lstrip().startswith(("#", "!["))]  # headings and figures carry no figure of their own
    unsourced = {}
    for previous, block in zip(["", *blocks], blocks):
        caption = previous if block.startswith("|") else ""  # a table's sources are linked by the paragraph above it
        if missing := unsourced_numbers(block, CPU_PRESET_PAGE, caption):
            unsourced[block[:70]] = missing
    assert not unsourced, unsourced
    assert "docs/cpu-preset/" in text


def test_the_number_check_finds_a_number_no_linked_file_holds():
    page = CPU_PRESET_PAGE
    assert unsourced_numbers("GR-CNN 95.1% ([`t`](../cpu-preset/table3.csv))", page) == []
    assert unsourced_numbers("GR-CNN 95.13% ([`t`](../cpu-preset/table3.csv))", page) == ["95.13"]
    assert unsourced_numbers("| GR-CNN | 96.2% |", page, caption="([`t`](../cpu-preset/table3.csv))") == ["96.2"]
    assert unsourced_numbers("| GR-CNN | 95.1% |", page, caption="([`t`](../cpu-preset/table3.csv))") == []
    assert unsourced_numbers("GR-CNN 95.1%, no file linked", page) == ["95.1"]
    assert unsourced_numbers("GR-CNN 95.1% ([the page](../cpu-preset/README.md))", page) == ["95.1"]


@pytest.mark.needs_extra("docs")
def test_the_site_builds_strict_with_no_warning(tmp_path):
    site = tmp_path / "site"
    result = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)], cwd=ROOT,
                            capture_output=True, text=True, timeout=300)
    log = result.stdout + result.stderr
    assert result.returncode == 0, log[-4000:]
    warnings = re.findall(r"^WARNING\s+-.*$", log, re.M)  # MkDocs' own log lines (the theme's banner is not one)
    assert not warnings, warnings
    for page in ("index.html", "guides/audit/index.html", "reference/cli/index.html", "cpu-preset/index.html"):
        assert (site / page).is_file(), page


#: The pages that describe today's code (the measurement pages describe the code of their commits).
CURRENT_PAGES = [ROOT / "README.md", DOCS / "index.md", *sorted((DOCS / "guides").glob("*.md")),
                 *sorted((DOCS / "reference").glob("*.md"))]


def _resolves(dotted: str) -> bool:
    """Whether `dotted` names a module of the library, or an attribute of one."""
    import importlib

    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            if not hasattr(target, name):
                return False
            target = getattr(target, name)
        return True
    return False


def test_every_module_the_pages_name_exists():
    """A page that names `grasprepro.x.y` names a module or attribute that exists (a moved module fails here)."""
    stale = []
    for page in CURRENT_PAGES:
        for dotted in sorted(set(re.findall(r"`(grasprepro(?:\.\w+)+)`", page.read_text(encoding="utf-8")))):
            if not _resolves(dotted):
                stale.append(f"{page.relative_to(ROOT)}: {dotted}")
    assert not stale, stale
