"""`yachtsim` entry point.

Each subcommand lives in its own module ``yachtsim.cli.<module>`` exposing
``register(subparsers)`` (cheap: argparse only) and ``run(args) -> int``. Heavy imports
(scipy.optimize, rerun, foxglove) happen inside ``run`` so `yachtsim --help` stays fast.

Exit status: 0 success, 1 a failed run (for example a quality gate or a solver that did not
converge where the command requires it), 2 a user error (printed as one line per problem),
130 after Ctrl-C and 128 + N after signal N (SIGTERM, SIGHUP), which are handled like Ctrl-C:
every output being written is closed and left valid (a run log keeps what was simulated).

Around every command: an input guard (``yachtsim.files``: no output replaces a file the
command reads), warnings about the user's input printed as ``yachtsim: warning: ...`` lines,
and no traceback ever: an unexpected exception is one ``yachtsim: internal error`` line (exit
1; ``YACHTSIM_TRACEBACK=1`` shows the traceback).
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import signal
import sys
import warnings
from typing import Any

from yachtsim import __version__

# (command name, module name); order is the order shown by --help.
COMMANDS: tuple[tuple[str, str], ...] = (
    ("boats", "shipped"),
    ("scenarios", "shipped"),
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
    ("recover", "recover"),
    ("sweep", "sweep"),
)


class Terminated(KeyboardInterrupt):
    """SIGTERM / SIGHUP, handled like Ctrl-C (a service manager, CI runner or `timeout`)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _on_signal(signum: int, _frame: Any) -> None:
    raise Terminated(signum)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="yachtsim",
        description="Sailing-yacht simulator: 6-DOF time-domain runs and steady VPP polars "
        "on the ORC force model.",
    )
    parser.add_argument("--version", action="version", version=f"yachtsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    done: set[str] = set()
    for _name, module in COMMANDS:
        if module in done:
            continue
        try:
            mod = importlib.import_module(f"yachtsim.cli.{module}")
        except ModuleNotFoundError as exc:  # a command not built yet
            if exc.name == f"yachtsim.cli.{module}":
                continue
            raise
        mod.register(sub)
        done.add(module)
    return parser


def _subparser(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.ArgumentParser:
    """The deepest sub-command parser named by ``argv`` (``boat check`` -> its parser)."""
    current = parser
    for word in argv:
        subs = [a for a in current._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs or word not in subs[0].choices:
            if word.startswith("-") or not subs:
                continue
            break
        current = subs[0].choices[word]
    return current


def _parse(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace:
    """parse_args, but a misspelled option shows its sub-command's usage and the closest
    option, and a misspelled command the closest command."""
    words = [w for w in argv if not w.startswith("-")]
    names = [c for c, _m in COMMANDS]
    if words and argv and not argv[0].startswith("-") and words[0] not in names:
        close = difflib.get_close_matches(words[0], names, n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        parser.error(f"unknown command {words[0]!r}{hint} (commands: {', '.join(names)})")
    args, extras = parser.parse_known_args(argv)
    if extras:
        sp = _subparser(parser, argv)
        bad = next((e for e in extras if e.startswith("-")), extras[0])
        if bad.startswith("-"):
            name = bad.split("=", 1)[0]
            opts = [o for a in sp._actions for o in a.option_strings if o.startswith("--")]
            close = difflib.get_close_matches(name, opts, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]}?" if close else ""
            sp.error(f"unknown option {name}{hint}")
        sp.error(f"unexpected argument(s): {' '.join(extras)}")
    return args


class _WarningPrinter:
    """Print warnings about the user's input as one line each (once per message)."""

    def __init__(self) -> None:
        self.seen: set[str] = set()

    def __call__(self, message: Any, category: type, filename: str, lineno: int,
                 file: Any = None, line: str | None = None) -> None:
        from yachtsim.forces.errors import InputWarning

        text = str(message)
        if text in self.seen:
            return
        self.seen.add(text)
        if issubclass(category, InputWarning):
            print(f"yachtsim: warning: {text}", file=sys.stderr)
        else:  # a numerical warning from a library: still one line, no source dump
            print(f"yachtsim: warning: {category.__name__}: {text}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    from yachtsim import files
    from yachtsim.forces.errors import UserError

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = _parse(parser, argv)
    if not getattr(args, "command", None) or not hasattr(args, "func"):
        parser.print_help()
        return 2
    handlers = {}
    for name in ("SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is not None:
            try:
                handlers[sig] = signal.signal(sig, _on_signal)
            except (ValueError, OSError):  # not the main thread, or not supported here
                pass
    try:
        with files.input_guard(), warnings.catch_warnings():
            warnings.showwarning = _WarningPrinter()
            warnings.simplefilter("default")
            return int(args.func(args) or 0)
    except UserError as err:
        for line in err.problems:
            print(f"yachtsim: error: {line}", file=sys.stderr)
        return 2
    except Terminated as exc:
        name = signal.Signals(exc.signum).name
        print(f"yachtsim: stopped by {name}", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("yachtsim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except MemoryError:
        print("yachtsim: error: out of memory (make the run smaller: fewer members, a "
              "coarser grid or a shorter duration)", file=sys.stderr)
        return 1
    except Exception as exc:
        from yachtsim.logs.errors import LogFormatError

        if isinstance(exc, LogFormatError) or type(exc).__name__ == "ImportSetupError":
            for line in getattr(exc, "problems", None) or str(exc).splitlines():
                print(f"yachtsim: error: {line}", file=sys.stderr)
            return 2
        if os.environ.get("YACHTSIM_TRACEBACK"):
            raise
        where = ""
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        if tb is not None:
            where = f" at {os.path.basename(tb.tb_frame.f_code.co_filename)}:{tb.tb_lineno}"
        print(f"yachtsim: internal error: {type(exc).__name__}: {str(exc)[:300]}{where} (a "
              "bug in yachtsim: please report it with the command line; YACHTSIM_TRACEBACK=1 "
              "shows the traceback)", file=sys.stderr)
        return 1
    finally:
        for sig, h in handlers.items():
            try:
                signal.signal(sig, h)
            except (ValueError, OSError):
                pass
