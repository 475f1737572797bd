"""The generated reference pages (every CLI command, every config key) are what scripts/docs_reference.py writes now."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _generator():
    spec = importlib.util.spec_from_file_location("docs_reference", ROOT / "scripts" / "docs_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_generated_reference_pages_are_up_to_date():
    for path, text in _generator().pages().items():
        page = path.relative_to(ROOT)
        assert path.is_file(), f"{page} is missing: run python scripts/docs_reference.py"
        assert path.read_text(encoding="utf-8") == text, f"{page} is out of date: run python scripts/docs_reference.py"


def test_the_cli_page_names_every_command_and_option():
    from grasprepro.cli import build_parser, command_modules

    page = (ROOT / "docs" / "reference" / "cli.md").read_text(encoding="utf-8")
    for command in command_modules():
        assert f"\n## {command}\n" in page, command
    parser = build_parser("evaluate")
    sub = next(a for a in parser._actions if hasattr(a, "choices") and isinstance(a.choices, dict))
    for action in sub.choices["evaluate"]._actions:
        for option in action.option_strings:
            if option not in ("-h", "--help"):
                assert f"`{option}`" in page, option


def test_the_config_page_names_every_key_of_every_preset():
    import re

    import yaml

    generator = _generator()
    page = (ROOT / "docs" / "reference" / "config.md").read_text(encoding="utf-8")
    keys = re.findall(r"^\| `([^`]+)` \|", page, re.M)
    patterns = [generator._pattern(key) for key in keys]
    for preset in sorted((ROOT / "config").glob("*.yaml")):
        if preset.name == "datasets.yaml":
            continue
        for key in generator._preset_leaves(yaml.safe_load(preset.read_text(encoding="utf-8"))):
            assert any(p.match(key) for p in patterns), f"{preset.name}: {key} is not on the config page"


def test_a_comment_of_the_schema_reaches_its_key():
    comments = _generator().schema_comments(
        "properties:\n  a:\n    # above b\n    b: {type: string}\n    c: {type: integer}  # beside c\n")
    assert comments == {("properties", "a", "b"): "above b", ("properties", "a", "c"): "beside c"}
