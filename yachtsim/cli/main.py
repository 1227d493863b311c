"""`yachtsim` entry point.

Each subcommand lives in its own module ``yachtsim.cli.<module>`` exposing
``register(subparsers)`` (cheap: argparse only) and ``run(args) -> int``. Heavy imports
(scipy.optimize, rerun, foxglove) happen inside ``run`` so `yachtsim --help` stays fast.

Exit status: 0 success, 1 a failed run (for example a quality gate or a solver that did not
converge where the command requires it), 2 a user error (printed as one line per problem).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from yachtsim import __version__

# (command name, module name); order is the order shown by --help.
COMMANDS: tuple[tuple[str, str], ...] = (
    ("boat", "boat"),
    ("sails", "sails"),
    ("forces", "forces_cmd"),
    ("hydrostatics", "hydrostatics"),
    ("polar", "polar"),
    ("certificate", "certificate"),
    ("handicap", "handicap"),
    ("run", "run"),
    ("view", "view"),
    ("replay", "replay"),
    ("live", "live"),
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="yachtsim",
        description="Sailing-yacht simulator: 6-DOF time-domain runs and steady VPP polars "
        "on the ORC force model.",
    )
    parser.add_argument("--version", action="version", version=f"yachtsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for _name, module in COMMANDS:
        try:
            mod = importlib.import_module(f"yachtsim.cli.{module}")
        except ModuleNotFoundError as exc:  # a command not built yet
            if exc.name == f"yachtsim.cli.{module}":
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from yachtsim.forces.errors import UserError

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None) or not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as err:
        for line in err.problems:
            print(f"yachtsim: error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("yachtsim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
