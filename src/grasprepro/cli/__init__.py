"""The `grasprepro` command line.

Each module in this package defines one subcommand, named as the module with ``-`` for ``_``
(``time_inference`` defines ``time-inference``), through two functions: ``register(subparsers)``
adds its parser and sets ``func`` to a handler ``(args) -> int``. Modules are discovered, so adding
a subcommand touches one file; modules whose name starts with ``_`` hold options shared by several
subcommands. A command line that names a subcommand imports and registers that module alone, so a
workflow job pays for its own imports only (``--help`` and unknown commands build the full parser).
``--job-clock FILE`` before the subcommand writes the job's own clock (:mod:`grasprepro.machine.jobclock`) to FILE
when the subcommand succeeds.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from grasprepro import GraspReproError, __version__


def command_modules() -> dict[str, str]:
    """Subcommand name -> module name, one per module of this package (``_`` modules excluded)."""
    return {info.name.replace("_", "-"): info.name for info in pkgutil.iter_modules(__path__)
            if not info.name.startswith("_")}


#: The option, before the subcommand, that writes the job's clock.
JOB_CLOCK = "--job-clock"


def command_of(argv: list[str]) -> str | None:
    """The subcommand `argv` names: its first word that is neither an option nor the value of ``--job-clock``."""
    words = iter(argv)
    for word in words:
        if word == JOB_CLOCK:
            next(words, None)
        elif not word.startswith("-"):
            return word
    return None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser: with every subcommand, or with ``command``'s alone when it names one."""
    parser = argparse.ArgumentParser(prog="grasprepro", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"grasprepro {__version__}")
    parser.add_argument(JOB_CLOCK, metavar="FILE", default=None, help="when the command succeeds, write its CPU and "
                        "wall seconds to the end of its set-up and of each phase of its work (JSON)")
    subparsers = parser.add_subparsers(dest="command", required=True)
    modules = command_modules()
    names = [modules[command]] if command in modules else sorted(modules.values())
    for name in names:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand; a GraspReproError becomes one line on stderr and exit code 2."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(command_of(argv)).parse_args(argv)
    try:
        code = int(args.func(args) or 0)
        if code == 0 and args.job_clock:
            from grasprepro.machine.jobclock import write_clock

            write_clock(args.job_clock, args.command)
        return code
    except GraspReproError as error:
        print(f"grasprepro {args.command}: error: {error}", file=sys.stderr)
        return 2


def script() -> None:
    """The ``grasprepro`` console script and ``python -m grasprepro``: :func:`main`, then exit with its code.

    Before the interpreter shuts down, every object is moved out of the garbage collector's reach (``gc.freeze``):
    its final collections then skip the millions of objects torch's modules made, which cost a workflow job about
    0.9 CPU s more on the 2-core AVX2 EPYC (``docs/rehearsal/README.md``). The shutdown is otherwise the usual one
    (exit handlers, files flushed and closed). Not in :func:`main`, which tests call in their own process.
    """
    import gc

    code = main()
    gc.freeze()
    raise SystemExit(code)

