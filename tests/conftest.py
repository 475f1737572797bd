"""Shared fixtures (small synthetic datasets generated once per test session) and the optional extras.

A test that needs an optional extra of the project is marked ``@pytest.mark.needs_extra("slurm")``:
without the extra installed it is skipped with a reason that names the extra and the command that
installs it. With ``GRASPREPRO_REQUIRE_EXTRAS=1`` (what ``.ci/run`` sets when it runs those tests
again after installing every extra) a skip of any test is a failure.
"""

from __future__ import annotations

import importlib.util
import os

import pytest

#: Each optional extra of pyproject.toml and a module only it installs.
EXTRAS = {"slurm": "snakemake_executor_plugin_slurm", "docs": "mkdocs"}
REQUIRE_EXTRAS = os.environ.get("GRASPREPRO_REQUIRE_EXTRAS") == "1"


def pytest_configure(config):
    config.addinivalue_line("markers", "needs_extra(name): the test needs the optional extra `name` of pyproject.toml")


def pytest_runtest_setup(item):
    for marker in item.iter_markers(name="needs_extra"):
        extra = marker.args[0]
        if importlib.util.find_spec(EXTRAS[extra]) is None:
            pytest.skip(f"needs the optional extra '{extra}': pip install -e \".[{extra}]\"")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if REQUIRE_EXTRAS and report.skipped:
        report.outcome = "failed"
        report.longrepr = f"skipped while GRASPREPRO_REQUIRE_EXTRAS=1: {report.longrepr}"

from grasprepro.data.formats.convert import convert_all
from grasprepro.data.synthetic import SynthSettings, generate


@pytest.fixture(scope="session")
def cornell_dir(tmp_path_factory):
    """4 synthetic Cornell images (2 objects), depth converted."""
    root = tmp_path_factory.mktemp("synthetic-cornell")
    generate(SynthSettings("cornell", 4, seed=5, views_per_object=2), root)
    convert_all(root, root / "depth_manifest.csv")
    return root


@pytest.fixture(scope="session")
def jacquard_dir(tmp_path_factory):
    """72 synthetic Jacquard images of 160 px (24 objects), enough to train a tiny model."""
    root = tmp_path_factory.mktemp("synthetic-jacquard")
    generate(SynthSettings("jacquard", 72, seed=6, size=160, views_per_object=3), root)
    return root


@pytest.fixture(scope="session")
def multi_dir(tmp_path_factory):
    """3 synthetic multi-object images."""
    root = tmp_path_factory.mktemp("synthetic-multi")
    generate(SynthSettings("multi", 3, seed=7), root)
    return root
