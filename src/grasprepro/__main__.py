"""`python -m grasprepro` runs the CLI."""

from grasprepro.cli import script

script()
