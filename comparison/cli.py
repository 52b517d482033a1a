"""The ``crosscheck`` command line.

Each subcommand lives in its own module ``comparison.commands.<name>`` that defines
``add_parser(subparsers)`` and ``run(args) -> int``; the registry below maps names to
modules, so a subcommand can be added without touching the others.

Exit status: 0 success (``run``: every tolerance met), 1 solvers disagree beyond the scene's
tolerances, 2 bad input (one-line message naming the field), 3 a solver detected that it
cannot deliver a trustworthy result (message names the step/cause).
"""

from __future__ import annotations

import argparse
import importlib
import sys

import bie_solver.errors
import fem_reference.errors
from comparison.errors import SceneError

#: subcommand name -> module under ``comparison.commands``
COMMANDS: dict[str, str] = {
    "run": "run",
    "bie": "bie",
    "fem": "fem",
    "scenes": "scenes",
    "converge": "converge",
    "bench": "bench",
    "map": "map",
    "verify": "verify",
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad options as one line and exit status 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="crosscheck",
        description="Cross-check BIE and FE solvers of frictionally heated contact.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for modname in COMMANDS.values():
        mod = importlib.import_module(f"comparison.commands.{modname}")
        p = mod.add_parser(sub)
        p.set_defaults(_run=mod.run)
    return parser


#: bad input of any package: exit status 2, one line
INPUT_ERRORS = (SceneError, bie_solver.errors.InputError, fem_reference.errors.InputError)
#: a solver cannot deliver a trustworthy result: exit status 3, one line
SOLVER_ERRORS = (bie_solver.errors.SolverError, fem_reference.errors.SolverError)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except INPUT_ERRORS as exc:
        print(f"crosscheck {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except SOLVER_ERRORS as exc:
        print(f"crosscheck {args.command}: solver failed: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("crosscheck: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
