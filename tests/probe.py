"""Run a command line in a fresh interpreter and report which modules it imported: what a workflow job pays."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Sequence


def modules_after_main(argv: Sequence[str], modules: Sequence[str]) -> dict[str, bool]:
    """``grasprepro <argv>`` run in a new interpreter (it must exit 0); for each of ``modules``, was it imported."""
    probe = ("import json, sys\nfrom grasprepro.cli import main\n"
             f"assert main({list(argv)!r}) == 0\n"
             f"print(json.dumps({{m: m in sys.modules for m in {list(modules)!r}}}))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.splitlines()[-1])
