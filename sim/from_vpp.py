"""What the simulator takes from the steady VPP: the force wrapper of a boat, VPP steady states
(the guess an initial steady state is refined from), the beat and run angles of the model the
simulator integrates, and the auto-trim tables (optimum FLAT / REEF / crew against AWA).

Each answer is computed once per boat, wind and sea state in a process (``_VPP_CACHE``); the
beat angle and the trim table are also kept between processes in the user's cache folder
(:mod:`yachtsim.cache`, keyed by the boat's model and files, the wind, sea state,
sail set and package version).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.forces.errors import UserError
from yachtsim.sim.autotrim import (
    TrimRow,
    TrimTable,
    default_table,
    trim_row_from_points,
    trim_table_from_rows,
)

from yachtsim import cache

__all__ = ["TRIM_TWA_DEG", "TRIM_TWS_KN", "beat_angle", "trim_table_for", "vpp_forces"]


_VPP_CACHE: dict[Any, Any] = {}


def vpp_forces(boat: Boat, sea: str = "orc") -> Any:
    """The VPP's force wrapper for ``boat`` in sea state ``sea`` (built once per boat, sea
    and process), or None. The sea reaches the force model here, through
    ``build_hydro(sea=...)``; the simulator's own forces have no added resistance in waves,
    so the sea changes the VPP steady states, trim tables and beat angles only."""
    key = (boat, sea)
    if key not in _VPP_CACHE:
        try:
            from yachtsim.vpp.model import BoatForces

            _VPP_CACHE[key] = BoatForces(boat, sea=sea)
        except ImportError:
            _VPP_CACHE[key] = None
    return _VPP_CACHE[key]


def _vpp_steady_one(boat: Boat, tws_ms: float, twa: float, sail_set: Any,
                    sea: str = "orc") -> Any:
    key = ("steady", boat, round(tws_ms, 9), round(twa, 9), sail_set, sea)
    if key not in _VPP_CACHE:
        bf = vpp_forces(boat, sea)
        res = None
        if bf is not None:
            try:
                from yachtsim.vpp.grids import steady_state as vpp_steady

                res = vpp_steady(bf, tws_ms, twa, mode="balanced", sail_set=sail_set)
            except (ImportError, UserError, ValueError):
                res = None
        _VPP_CACHE[key] = res
    return _VPP_CACHE[key]


@dataclass
class _VppBatch:
    converged: NDArray
    u_ms: NDArray
    v_ms: NDArray
    phi_rad: NDArray
    rudder_rad: NDArray
    flat: NDArray
    reef: NDArray
    crew: NDArray
    sail_set: NDArray
    speed_ms: NDArray
    heel_rad: NDArray
    awa_rad: NDArray


def _vpp_steady(boat: Boat, tws_ms: float, twa: NDArray, sail_set: Any,
                sea: str = "orc") -> _VppBatch | None:
    """VPP ``balanced`` steady states for each (unique) TWA of ``twa``."""
    twa = np.atleast_1d(np.asarray(twa, float))
    key = np.round(twa, 9)
    if np.unique(key).size > 8:  # an ensemble with spread TWAs: VPP guesses on a 2-deg grid
        key = np.round(twa / (2 * DEG)) * (2 * DEG)  # (the simulator's Newton solve refines)
    uniq, inv = np.unique(key, return_inverse=True)
    sols = [_vpp_steady_one(boat, tws_ms, float(a), sail_set, sea) for a in uniq]
    if any(s is None for s in sols):
        return None
    names = ("converged", "u_ms", "v_ms", "phi_rad", "rudder_rad", "flat", "reef", "crew",
             "sail_set", "speed_ms", "heel_rad", "awa_rad")
    cols = {k: np.array([getattr(s, k) for s in sols])[inv] for k in names}
    return _VppBatch(**cols)


def beat_angle(boat: Boat, tws_ms: float, downwind: bool = False,
               sail_set: int | None = None, sea: str = "orc") -> float:
    """Optimum VMG TWA (rad, positive, from the HEADING) of the model the simulator
    integrates: the VPP's ``balanced`` optimum (VMG along the water track, leeway counted) of
    ``sail_set`` (None: the best set) in sea state ``sea``; 42/150 deg without a VPP. The
    optimum's own steady state is kept for both tacks, so a scenario started at "beat" starts
    from it (a fixed-TWA solve of the same point may not converge when pinched)."""
    key = ("beat", boat, round(tws_ms, 9), downwind, sail_set, sea)
    if key in _VPP_CACHE:
        return _VPP_CACHE[key]
    disk = _disk_key(boat, {"kind": "beat", "tws_ms": round(tws_ms, 9), "downwind": downwind,
                            "sail_set": sail_set, "sea": sea})
    hit = cache.load("beat", disk, _beat_entry_ok) if disk is not None else None
    if hit is not None:
        ang, ss = float(hit["angle_rad"]), hit["steady"]
        if ss is not None:
            from yachtsim.vpp.grids import SteadyState

            ss = SteadyState(**ss)
    else:
        ang, ss, ok = _solve_beat(boat, tws_ms, downwind, sail_set, sea)
        if ok and disk is not None:
            cache.store("beat", disk, {"angle_rad": ang, "steady": None if ss is None else
                                       dataclasses.asdict(ss)})
    if ss is not None:  # the optimum's own steady state, for both tacks
        for sg in (1.0, -1.0):
            m = replace(ss, twa_rad=sg * ang, v_ms=sg * ss.v_ms, phi_rad=sg * ss.phi_rad,
                        rudder_rad=sg * ss.rudder_rad, awa_rad=sg * abs(ss.awa_rad))
            for sset in {sail_set, ss.sail_set}:
                _VPP_CACHE[("steady", boat, round(tws_ms, 9), round(sg * ang, 9), sset,
                            sea)] = m
    _VPP_CACHE[key] = ang
    return ang


def _solve_beat(boat: Boat, tws_ms: float, downwind: bool, sail_set: int | None, sea: str
                ) -> tuple[float, Any, bool]:
    """(angle, the optimum's steady state or None, whether the VPP answered)."""
    ang = (150.0 if downwind else 42.0) * DEG
    bf = vpp_forces(boat, sea)
    if bf is None:
        return ang, None, False
    try:
        from yachtsim.vpp.grids import BEAT_START_DEG, RUN_START_DEG
        from yachtsim.vpp.grids import steady_state as vpp_steady

        start = (RUN_START_DEG if downwind else BEAT_START_DEG) * DEG
        ss = vpp_steady(bf, tws_ms, start, mode="balanced", sail_set=sail_set,
                        objective="vmg_down" if downwind else "vmg_up")
        if not (ss.converged and math.isfinite(ss.twa_rad)):
            return _best_vmg_on_grid(bf, tws_ms, downwind, sail_set, ang), None, True
        return abs(ss.twa_rad), ss, True
    except (ImportError, KeyError, ValueError, IndexError, AttributeError, UserError):
        return ang, None, False


def _beat_entry_ok(v: Any) -> bool:
    return (isinstance(v, dict) and isinstance(v.get("angle_rad"), float)
            and 0.0 < v["angle_rad"] <= math.pi
            and (v.get("steady") is None or isinstance(v["steady"], dict)))


_BOAT_INPUTS: dict[Boat, dict[str, Any] | None] = {}


def _boat_inputs(boat: Boat) -> dict[str, Any] | None:
    """What a boat's cached answers depend on: its model (every field), the bytes of its file
    and of the offsets file it names; None when a file it names cannot be read."""
    if boat not in _BOAT_INPUTS:
        from pathlib import Path

        if len(_BOAT_INPUTS) > 256:  # a sweep over many boats: bounded memory
            _BOAT_INPUTS.clear()

        from yachtsim.forces.boat.load import boat_to_dict

        src = boat.source_file or None
        out: dict[str, Any] | None = {"model": boat_to_dict(boat),
                                      "file": cache.file_digest(src)}
        off = boat.hull.offsets_file
        if off:
            p = Path(off)
            if not p.is_absolute() and src:
                p = Path(src).parent / p
            dig = cache.file_digest(p)
            out = None if dig is None else {**out, "offsets_file": dig}
        _BOAT_INPUTS[boat] = out
    return _BOAT_INPUTS[boat]


def _disk_key(boat: Boat, inputs: dict[str, Any]) -> str | None:
    """The user-cache key of an answer about ``boat`` (:func:`yachtsim.cache.entry_key`)."""
    if cache.cache_dir() is None:
        return None
    b = _boat_inputs(boat)
    return None if b is None else cache.entry_key({"boat": b, **inputs})


def _best_vmg_on_grid(bf: Any, tws_ms: float, downwind: bool, sail_set: int | None,
                      default: float) -> float:
    """When the VPP's VMG optimisation does not converge (strong wind: the balanced optimum
    can need more rudder than the blade gives before it stalls), the best VMG among the
    fixed-TWA balanced solutions on a 2.5-deg grid (leeway counted)."""
    from yachtsim.vpp.grids import solve_points
    from yachtsim.vpp.optimise import OBJ_SPEED

    grid = np.arange(130.0, 180.1, 2.5) if downwind else np.arange(30.0, 60.1, 2.5)
    r = solve_points(bf, np.full(grid.size, tws_ms), grid * DEG,
                     np.full(grid.size, OBJ_SPEED), mode="balanced",
                     sail_sets=None if sail_set is None else [int(sail_set)])
    v = r.at_best("speed_ms")
    lee = r.at_best("leeway_rad")
    vmg = v * np.cos(grid * DEG + lee) * (-1.0 if downwind else 1.0)
    vmg = np.where(r.best >= 0, vmg, -np.inf)
    if not np.isfinite(vmg).any():
        return default
    return float(grid[int(np.argmax(vmg))] * DEG)


TRIM_TWS_KN = (4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0, 25.0, 30.0)
TRIM_TWA_DEG = tuple(float(a) for a in range(30, 181, 10))


def _trim_rows(boat: Boat, tws_list: list[float], sail_set: int, sea: str = "orc"
               ) -> dict[float, Any]:
    """Balanced-mode optimum trim rows of one sail set at each TWS (m/s), one batched solve
    for the rows not yet cached: the optimum beat (upwind sets) and the TWA grid."""
    from yachtsim.vpp.grids import solve_points
    from yachtsim.vpp.model import KIND_UPWIND
    from yachtsim.vpp.optimise import OBJ_SPEED, OBJ_VMG_UP

    bf = vpp_forces(boat, sea)
    out: dict[float, Any] = {}
    todo = []
    for t in tws_list:
        key = ("trimrow", boat, round(t, 9), sail_set, sea)
        if key in _VPP_CACHE:
            out[t] = _VPP_CACHE[key]
        else:
            todo.append(t)
    if not todo or bf is None:
        return out
    upwind = bf.kinds[sail_set] == KIND_UPWIND
    grid = np.asarray(TRIM_TWA_DEG) * DEG
    per_row = grid.size + (1 if upwind else 0)
    tws = np.repeat(np.asarray(todo, float), per_row)
    twa = np.tile(np.concatenate([[42.0 * DEG], grid]) if upwind else grid, len(todo))
    kind = np.tile(np.concatenate([[OBJ_VMG_UP], np.full(grid.size, OBJ_SPEED)]) if upwind
                   else np.full(grid.size, OBJ_SPEED), len(todo))
    try:
        r = solve_points(bf, tws, twa, kind, mode="balanced", sail_sets=[sail_set])
    except (KeyError, ValueError, UserError):
        return out
    ok = r.best >= 0
    g = {k: np.where(ok, r.per_set[k][:, 0], np.nan).reshape(len(todo), per_row)
         for k in ("twa_rad", "awa_rad", "flat", "reef", "crew")}
    for i, t in enumerate(todo):
        twa_i = g["twa_rad"][i]
        if upwind and np.isfinite(twa_i[0]):  # closer to the wind than the beat: held
            use = np.concatenate([[True], twa_i[1:] > twa_i[0] + 2.0 * DEG])
        else:
            use = np.ones(per_row, bool)
        row = trim_row_from_points(np.where(use, g["awa_rad"][i], np.nan), g["flat"][i],
                                   g["reef"][i], g["crew"][i])
        _VPP_CACHE[("trimrow", boat, round(t, 9), sail_set, sea)] = row
        out[t] = row
    return out


def trim_table_for(boat: Boat, tws_ms: float, sea: str = "orc", sail_set: int = 0
                   ) -> TrimTable:
    """Auto-trim table of ``sail_set`` (:mod:`sim.autotrim`): the VPP's balanced optimum FLAT
    / REEF / crew against AWA on rows of TWS (``TRIM_TWS_KN`` and the scenario's ``tws_ms``),
    the default full-power table without a VPP."""
    bf = vpp_forces(boat, sea)
    if bf is None or not 0 <= sail_set < len(bf.sail_sets):
        return default_table()
    tws_list = sorted({round(k * KNOT, 9) for k in TRIM_TWS_KN} | {round(float(tws_ms), 9)})
    rows = _cached_rows(boat, tws_list, sail_set, sea)
    return trim_table_from_rows(list(rows), list(rows.values()), "vpp balanced",
                                tws_ref_ms=float(tws_ms))


_ROW_FIELDS = ("awa_rad", "flat", "reef", "crew")


def _cached_rows(boat: Boat, tws_list: list[float], sail_set: int, sea: str
                 ) -> dict[float, TrimRow]:
    """:func:`_trim_rows`, through the user cache (one entry per table)."""
    if all(("trimrow", boat, t, sail_set, sea) in _VPP_CACHE for t in tws_list):
        return _trim_rows(boat, tws_list, sail_set, sea)
    disk = _disk_key(boat, {"kind": "trim", "tws_ms": tws_list, "sail_set": sail_set,
                            "sea": sea})
    hit = cache.load("trim", disk, lambda v: len(v["rows"]) == len(tws_list)) \
        if disk is not None else None
    if hit is not None:
        try:
            rows = {t: TrimRow(**{k: np.asarray(r[k], dtype=float) for k in _ROW_FIELDS})
                    for t, r in zip(tws_list, hit["rows"], strict=True)}
            if all(r.awa_rad.ndim == 1 and all(getattr(r, k).shape == r.awa_rad.shape
                                               for k in _ROW_FIELDS) for r in rows.values()):
                for t, r in rows.items():
                    _VPP_CACHE[("trimrow", boat, t, sail_set, sea)] = r
                return rows
        except (TypeError, ValueError, KeyError):
            pass  # a damaged entry: solve again and rewrite it
    rows = _trim_rows(boat, tws_list, sail_set, sea)
    if disk is not None and len(rows) == len(tws_list):
        cache.store("trim", disk, {"rows": [{k: [float(x) for x in getattr(rows[t], k)]
                                             for k in _ROW_FIELDS} for t in tws_list]})
    return rows
