"""The ``jsblin`` command: a thin argparse layer that parses, calls, prints and exits.

Each sub-command lives in its own module (``_trim.py``, ``_linearize.py``, ...) with an
``add_parser(subparsers)`` function that registers it and sets ``func``. Command
modules import analysis code inside their functions, so ``jsblin --help`` and the
trim-and-linearize path never pay for python-control or matplotlib.

Exit status: 0 on success, 2 for a usage error (bad flag, unknown name, value out of
range), 1 for a failure of the work itself (a trim that cannot be reached, a JSBSim
model that does not load). Errors are one line on stderr, never a traceback.
"""

from __future__ import annotations

import importlib
import sys

from jsblin.cli._common import ArgumentParser, VersionAction, run_command

__all__ = ["main", "build_parser"]

# Order is the order `jsblin --help` lists them.
_COMMAND_MODULES = (
    "jsblin.cli._conditions",
    "jsblin.cli._trim",
    "jsblin.cli._linearize",
    "jsblin.cli._modes",
    "jsblin.cli._compare",
    "jsblin.cli._response",
    "jsblin.cli._validate",
    "jsblin.cli._report",
    "jsblin.cli._sweep",
    "jsblin.cli._stability",
)


def build_parser() -> ArgumentParser:
    """The full ``jsblin`` argument parser with every sub-command registered."""
    parser = ArgumentParser(
        prog="jsblin",
        description="Trim a JSBSim aircraft, linearize it, name its modes and map its stability.",
    )
    parser.add_argument("--version", action=VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in _COMMAND_MODULES:
        importlib.import_module(name).add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``jsblin`` command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    return run_command(args)
