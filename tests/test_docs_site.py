"""The documentation site: every page in its navigation, the README a short front door, and (with the docs extra) a
strict build with no warning."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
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


def test_the_moved_cpu_preset_page_is_marked_for_its_figures():
    page = (DOCS / "guides" / "cpu-preset-results.md").read_text(encoding="utf-8")
    assert page.startswith("<!-- figures from docs/cpu-preset/, to be regenerated -->")


@pytest.mark.needs_extra("docs")
def test_the_site_builds_strict_with_no_warning(tmp_path):
    site = tmp_path / "site"
    result = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)], cwd=ROOT,
                            capture_output=True, text=True, timeout=300)
    log = result.stdout + result.stderr
    assert result.returncode == 0, log[-4000:]
    warnings = re.findall(r"^WARNING\s+-.*$", log, re.M)  # MkDocs' own log lines (the theme's banner is not one)
    assert not warnings, warnings
    for page in ("index.html", "guides/audit/index.html", "reference/cli/index.html", "cpu-preset-avx2-5ecaca3/index.html"):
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
