"""Every variant of a sweep, validated by the same loaders as a file, before anything runs.

A variant's boat is the base boat file's TOML (or the fleet member's) with the sweep's dotted
parameters set, built by :func:`yachtsim.forces.boat.boat_from_dict`; a ``run`` variant's
scenario is the base scenario's TOML with its parameters set, built by
:func:`yachtsim.sim.scenario.scenario_from_dict`, and its boat is that scenario's boat file
with the ``boat.``-prefixed parameters set. A variant carries the built objects (frozen
boat, scenario), so workers read no files (except files a boat or scenario itself refers to,
such as an offsets file, which must be at the same path on the workers).
"""

from __future__ import annotations

import copy
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from yachtsim.forces.boat import Boat, boat_from_dict
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import read_user_toml
from yachtsim.sim.live.start import start_line_from_scenario
from yachtsim.sim.scenario import Scenario, scenario_from_dict
from yachtsim.sim.sweep.design import points
from yachtsim.sim.sweep.names import parse_name, set_value
from yachtsim.sim.sweep.spec import BOAT_TASKS, SweepSpec

MAX_BAD_SHOWN = 20


@dataclass(frozen=True)
class Variant:
    index: int
    params: dict[str, Any]  # name -> value, in the sweep file's order
    sample: int | None  # the draw number (lhs / random designs)
    boat: Boat
    scenario: Scenario | None = None  # run tasks
    warnings: tuple[str, ...] = ()  # the loaders' warnings about this variant (plausibility)


def _read_toml(path: Path, what: str, cache: dict[Path, dict[str, Any]]) -> dict[str, Any]:
    if path not in cache:
        cache[path] = read_user_toml(path, what)
    return cache[path]


def build_variants(spec: SweepSpec) -> list[Variant]:
    """Every variant of ``spec`` in index order. Raises :class:`UserError` with one line per
    bad variant (at most :data:`MAX_BAD_SHOWN`, then a count)."""
    files: dict[Path, dict[str, Any]] = {}
    boats: dict[Path, tuple[Boat, list[Any]]] = {}  # unchanged boat files: built once
    fleet = dict(spec.fleet)
    out: list[Variant] = []
    bad: list[str] = []
    parsed = {name: parse_name(name) for name in spec.parameter_names}
    for i, pt in enumerate(points(list(spec.axes), list(spec.draws), spec.design,
                                  spec.samples, spec.seed)):
        params = {name: pt.params[name] for name in spec.parameter_names}
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                if spec.task in BOAT_TASKS:
                    path = fleet[params["boat"]] if fleet else spec.base
                    assert path is not None
                    boat = _boat(path, {k: v for k, v in params.items() if k != "boat"},
                                 parsed, files, boats)
                    scn = None
                else:
                    scn, boat = _run_variant(spec, params, parsed, fleet, files, boats)
            said = tuple(dict.fromkeys(str(w.message) for w in caught))
            out.append(Variant(i, params, pt.sample, boat, scn, said))
        except UserError as exc:
            shown = ", ".join(f"{k} = {_short(v)}" for k, v in params.items())
            bad.append(f"{spec.path}: variant {i} ({shown}): " + "; ".join(exc.problems))
    if bad:
        lines = bad[:MAX_BAD_SHOWN]
        if len(bad) > MAX_BAD_SHOWN:
            lines.append(f"{spec.path}: ... and {len(bad) - MAX_BAD_SHOWN} more bad variants "
                         f"({len(bad)} of {len(out) + len(bad)})")
        raise UserError(*lines)
    return out


def _short(v: Any) -> str:
    s = repr(v)
    return s if len(s) <= 30 else s[:27] + "..."


def _apply(data: dict[str, Any], values: dict[str, Any], parsed: dict[str, Any],
           skip: int = 0) -> dict[str, Any]:
    """A copy of ``data`` with ``values`` set (the first ``skip`` parts of each name dropped:
    1 for ``boat.``-prefixed names of a run)."""
    d = copy.deepcopy(data)
    for name, value in values.items():
        parts = parsed[name][skip:]
        why = set_value(d, parts, value)
        if why is not None:
            raise UserError(f"{name}: {why}")
    return d


def _boat(path: Path, values: dict[str, Any], parsed: dict[str, Any],
          files: dict[Path, dict[str, Any]], boats: dict[Path, tuple[Boat, list[Any]]],
          skip: int = 0) -> Boat:
    base = _read_toml(path, "boat file", files)
    if not values:  # the file as it is: built once, its warnings repeated for each variant
        if path not in boats:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                boat = boat_from_dict(base, str(path))
            boats[path] = (boat, [w.message for w in caught])
        boat, said = boats[path]
        for message in said:
            warnings.warn(message, stacklevel=2)
        return boat
    return boat_from_dict(_apply(base, values, parsed, skip), str(path))


def _run_variant(spec: SweepSpec, params: dict[str, Any], parsed: dict[str, Any],
                 fleet: dict[str, Path], files: dict[Path, dict[str, Any]],
                 boats: dict[Path, tuple[Boat, list[Any]]]) -> tuple[Scenario, Boat]:
    assert spec.base is not None
    base = _read_toml(spec.base, "scenario file", files)
    own = {k: v for k, v in params.items() if not k.startswith("boat.") and k != "boat"}
    data = _apply(base, own, parsed)
    if "boat" in params:
        data["boat"] = str(fleet[params["boat"]]) if fleet else params["boat"]
    scn = scenario_from_dict(data, spec.base)
    start_line_from_scenario(scn)  # the [start] line's own checks, as yachtsim live makes them
    boat_values = {k: v for k, v in params.items() if k.startswith("boat.")}
    boat = _boat(scn.boat_path, boat_values, parsed, files, boats, skip=1)
    return scn, boat
