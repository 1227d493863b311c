"""Shipped example boats, hulls and scenarios (package data), and lookup by name.

``yachtsim run tack`` and ``yachtsim polar yd41`` name shipped things: :func:`find_scenario`
and :func:`find_boat` turn a name into the shipped file (``tack`` -> ``tack.toml``,
``paper/5-zigzag`` or ``5-zigzag`` -> ``paper/5-zigzag.toml``, ``yd41`` -> ``boats/yd41.toml``).
A path that exists always wins over a shipped name. :func:`shipped_scenarios` and
:func:`shipped_boats` list them with the one-line description of each file.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Shipped:
    name: str  # what to type: "tack", "paper/5-zigzag", "yd41"
    path: Path
    title: str  # the file's `name`
    description: str


def _entry(path: Path, name: str) -> Shipped:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):  # a broken shipped file is listed, not fatal
        data = {}
    return Shipped(name, path, str(data.get("name", name)), str(data.get("description", "")))


def shipped_scenarios() -> list[Shipped]:
    """Every shipped scenario (``scenarios/*.toml`` and ``scenarios/paper/*.toml``)."""
    out = [_entry(p, p.stem) for p in sorted(ROOT.glob("*.toml"))]
    out += [_entry(p, f"paper/{p.stem}") for p in sorted((ROOT / "paper").glob("*.toml"))]
    return out


def shipped_boats() -> list[Shipped]:
    """Every shipped boat (``scenarios/boats/*.toml``)."""
    return [_entry(p, p.stem) for p in sorted((ROOT / "boats").glob("*.toml"))]


def _find(text: str, items: list[Shipped]) -> Path | None:
    key = text.removesuffix(".toml").replace("\\", "/")
    for it in items:
        if key in (it.name, it.name.split("/")[-1]):
            return it.path
    return None


def shipped_sweeps() -> list[Shipped]:
    """Every shipped sweep file (``scenarios/sweeps/*.toml``, for ``yachtsim sweep``)."""
    return [_entry(p, p.stem) for p in sorted((ROOT / "sweeps").glob("*.toml"))]


def find_sweep(text: str) -> Path | None:
    """The shipped sweep called ``text`` (``rig-height``, ``fleet``, ``start``), else None."""
    return _find(text, shipped_sweeps())


def find_scenario(text: str) -> Path | None:
    """The shipped scenario called ``text`` (``tack``, ``5-zigzag``), else None."""
    return _find(text, shipped_scenarios())


def find_boat(text: str) -> Path | None:
    """The shipped boat called ``text`` (``yd41``, ``orc40``), else None."""
    return _find(text, shipped_boats())
