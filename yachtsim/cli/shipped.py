"""`yachtsim boats` and `yachtsim scenarios`: the shipped boats and scenarios, by name.

Each is listed with the name to type (``yachtsim polar yd41``, ``yachtsim run tack``), the
file it stands for and the one-line description from the file.
"""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    for cmd, what, example in (("boats", "boats", "yachtsim polar yd41"),
                               ("scenarios", "scenarios", "yachtsim run tack")):
        p = sub.add_parser(cmd, help=f"list the shipped {what} (use them by name: {example})",
                           description=f"List the {what} shipped with yachtsim, each with the "
                           f"name to give instead of a path ({example}) and its description. "
                           "A path that exists always wins over a shipped name.")
        p.add_argument("--json", action="store_true", help="print one JSON object")
        p.set_defaults(func=run, listing=cmd)


def run(args: argparse.Namespace) -> int:
    import sys

    from yachtsim.forces.files import to_json_text
    from yachtsim.scenarios import shipped_boats, shipped_scenarios

    items = shipped_boats() if args.listing == "boats" else shipped_scenarios()
    if args.json:
        sys.stdout.write(to_json_text({args.listing: [
            {"name": s.name, "file": str(s.path), "title": s.title,
             "description": s.description} for s in items]}))
        return 0
    width = max(len(s.name) for s in items)
    for s in items:
        text = f"{s.title}: {s.description}" if args.listing == "boats" and s.description \
            else (s.description or s.title)
        print(f"{s.name:<{width}}  {text}")
    example = "yachtsim polar NAME" if args.listing == "boats" else "yachtsim run NAME"
    print(f"({len(items)} shipped {args.listing}; use one by name: {example})")
    return 0


def _hint(kind: str, text: str) -> str:
    """'did you mean 'tack'? (shipped: ...)' for a name that is neither a file nor shipped."""
    import difflib

    from yachtsim.scenarios import shipped_boats, shipped_scenarios

    items: list[Any] = shipped_boats() if kind == "boat" else shipped_scenarios()
    names = [s.name for s in items]
    short = {s.name.split("/")[-1]: s.name for s in items}
    close = difflib.get_close_matches(text, list(short) + names, n=1, cutoff=0.6)
    mean = f"did you mean {short.get(close[0], close[0])!r}? " if close else ""
    return f"{mean}(shipped: {', '.join(names)}; `yachtsim {kind}s` lists them)"


def _shipped_arg(text: str, kind: str) -> str:
    """A path that exists as given; else the shipped file of that name; else (a name that is
    no path) one argparse error with the closest name."""
    from pathlib import Path

    if Path(text).exists():
        return text
    from yachtsim.scenarios import find_boat, find_scenario

    found = (find_boat if kind == "boat" else find_scenario)(text)
    if found is not None:
        return str(found)
    if "/" not in text and "\\" not in text and not text.endswith(".toml"):
        raise argparse.ArgumentTypeError(f"{text!r}: no such {kind} file or shipped {kind}; "
                                         + _hint(kind, text))
    return text


def boat_arg(text: str) -> str:
    """argparse type of a BOAT argument: a path, or the name of a shipped boat."""
    return _shipped_arg(text, "boat")


def scenario_arg(text: str) -> str:
    """argparse type of a SCENARIO argument: a path, or the name of a shipped scenario."""
    return _shipped_arg(text, "scenario")
