"""Polar grids: the ORC certificate grid (ORC 8.1.1) or any user grid, every sail set, the
best per point, in one batched solve; plus the simulator's steady state and trim table.

:func:`solve_points` is the engine: for P base points (TWS, TWA, objective) it builds the
P x n_sets batch, optimises FLAT / REEF / crew (and the TWA for the beat and run) with
:func:`vpp.optimise.optimise`, and picks the best converged sail set per point. In
``balanced`` mode the orc optimum is the start of a second optimisation with the
4-equation equilibrium (sway and yaw included).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.forces.errors import UserError
from yachtsim.vpp.equilibrium import (
    CONVERGED,
    NO_EQUILIBRIUM,
    STATUS_NAMES,
    Equilibrium,
    heel_lee_rad,
    leeway_from_body,
    speed_ms,
)
from yachtsim.vpp.model import KIND_JIB_DOWNWIND, KIND_SPINNAKER, KIND_UPWIND, BoatForces, VPPModel
from yachtsim.vpp.optimise import (
    DEFAULT_STARTS,
    H0,
    N_CONTROLS,
    OBJ_SPEED,
    OBJ_VMG_DOWN,
    OBJ_VMG_UP,
    optimality_gain,
    optimise,
)
from yachtsim.vpp.polar import Polar

Arr = NDArray[np.float64]

DEFAULT_TWS_KN = (6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0)
DEFAULT_TWA_DEG = (52.0, 60.0, 75.0, 90.0, 110.0, 120.0, 135.0, 150.0)
BEAT_RANGE_DEG = (25.0, 80.0)
RUN_RANGE_DEG = (100.0, 180.0)
BEAT_START_DEG = 42.0
RUN_START_DEG = 160.0
BEAT_ALT_DEG = (36.0, 48.0, np.nan)  # other starting angles (the VMG curve may have 2 humps)
RUN_ALT_DEG = (140.0, 150.0, 174.0)


def as_model(boat: Any, sea: str | None = None, rr_method: str | None = None) -> VPPModel:
    """A :class:`VPPModel` from a model, a ``Boat`` or a boat-file path, in sea state ``sea``
    ("orc" | "flat"; None: the model's own, else "orc") with the residuary route
    ``rr_method`` (None: the model's own, else the boat file's ``hull.rr_method``). A built
    :class:`BoatForces` with another sea state or route is rebuilt (its aero model reused)."""
    if hasattr(boat, "orc") and hasattr(boat, "sail_sets"):
        same = (sea is None or getattr(boat, "sea", "orc") == sea) and (
            rr_method is None or getattr(boat, "rr_method", "orc") == rr_method)
        if same or not isinstance(boat, BoatForces):
            return boat
        return BoatForces(boat.boat, aero=boat.aero, sea=sea or boat.sea,
                          rr_method=rr_method or boat.rr_method)
    if isinstance(boat, str | Path):
        from yachtsim.forces.boat import load_boat

        boat = load_boat(boat)
    return BoatForces(boat, sea=sea or "orc", rr_method=rr_method)


def default_sail_sets(model: VPPModel) -> list[int]:
    """Every sail set, except "jib downwind" on a boat that carries a spinnaker (the issue's
    rule: the jib downwind is for boats without spinnaker)."""
    kinds = list(model.kinds)
    has_spin = KIND_SPINNAKER in kinds
    return [i for i, k in enumerate(kinds) if not (has_spin and k == KIND_JIB_DOWNWIND)]


@dataclass
class PointResults:
    """Solved base points: per (point, sail set) arrays (P, S) and the best set per point."""

    sail_sets: tuple[str, ...]
    tws_ms: Arr  # (P,)
    objective_kind: NDArray[np.int64]  # (P,)
    per_set: dict[str, Arr]  # (P, S): speed_ms, heel_rad, leeway_rad, rudder_rad, flat, reef,
    # crew, twa_rad, aws_ms, awa_rad, objective, residual_rel, iterations, status, gain
    best: NDArray[np.int64]  # (P,) best sail-set index (-1: none converged)
    x: Arr  # (P, S, n) unknowns of the mode
    residual_vec: Arr  # (P, S, n) each equation's residual / reference
    mode: str
    compute_s: float
    stats: dict[str, Any]

    def at_best(self, key: str) -> Arr:
        a = self.per_set[key]
        idx = np.maximum(self.best, 0)
        out = a[np.arange(a.shape[0]), idx].astype(float)
        return np.where(self.best >= 0, out, np.nan)

    @property
    def converged(self) -> NDArray[np.bool_]:
        return self.best >= 0


def flat8(model: VPPModel) -> float:
    """Flat8 of ORC 5.1.3: the optimal FLAT of the jib (upwind set) at TWS 8 kn, TWA 52 deg,
    so that Flat_MIN = 0.42 Flat8 for the upwind sets. Solved once and cached on the model."""
    cached = getattr(model, "_vpp_flat8", None)
    if cached is not None:
        return float(cached)
    ups = [i for i, k in enumerate(model.kinds) if k == KIND_UPWIND]
    val = 1.0
    if ups:
        s = np.array(ups[:1])
        c0, lo, hi, free = _bounds(model, s, np.array([52 * DEG]), np.array([OBJ_SPEED]),
                                   use_flat8=False)
        eq = _equilibrium(model, "orc", use_flat8=False)
        r = optimise(eq, s, np.array([8 * KNOT]), c0, lo, hi, free, np.array([OBJ_SPEED]),
                     starts=DEFAULT_STARTS)
        if r.solution.status[0] == CONVERGED:
            val = float(eq.trim(r.controls, s)[0][0])
    try:
        model._vpp_flat8 = val  # type: ignore[attr-defined]
    except AttributeError:
        pass
    return val


def path_flat_min(model: VPPModel, use_flat8: bool = True) -> Arr:
    """Flat_MIN per sail set for the sets that follow ORC's de-powering sequence with a jib
    (5.1.3: FLAT to Flat_MIN = 0.42 Flat8 first, then the jib, then the main;
    :meth:`vpp.equilibrium.Equilibrium.trim`), NaN for the others (FLAT and REEF free)."""
    fmin = np.asarray(model.flat_min, dtype=float).copy()
    up = np.array([k == KIND_UPWIND for k in model.kinds])
    if use_flat8:
        fmin = np.where(up, fmin * flat8(model), fmin)
    return np.where(up, fmin, np.nan)


def _equilibrium(model: VPPModel, mode: str, use_flat8: bool = True) -> Equilibrium:
    eq = Equilibrium(model, mode)
    eq.path_fmin = path_flat_min(model, use_flat8)
    return eq


def _bounds(model: VPPModel, s: NDArray[np.int64], twa0: Arr, kind: NDArray[np.int64],
            use_flat8: bool = True) -> tuple[Arr, Arr, Arr, NDArray[np.bool_]]:
    p = s.size
    lo = np.empty((p, N_CONTROLS))
    hi = np.empty((p, N_CONTROLS))
    fmin = np.asarray(model.flat_min, dtype=float).copy()
    if use_flat8:
        up = np.array([k == KIND_UPWIND for k in model.kinds])
        fmin = np.where(up, fmin * flat8(model), fmin)
    rmin = np.asarray(model.reef_min, dtype=float)[s]
    path = np.isfinite(path_flat_min(model, use_flat8))[s]
    # the de-powering sequence (jib sets): control 0 runs from 1 (full power) through
    # Flat_MIN down to Flat_MIN - (1 - REEF_MIN) (minimum jib, then mainsail reduced)
    lo[:, 0] = np.where(path, fmin[s] - (1.0 - rmin), fmin[s])
    hi[:, 0] = 1.0
    lo[:, 1] = np.where(path, 1.0, rmin)
    hi[:, 1] = 1.0
    lo[:, 2], hi[:, 2] = -1.0, 1.0
    lo[:, 3] = np.where(kind == OBJ_VMG_UP, BEAT_RANGE_DEG[0] * DEG,
                        np.where(kind == OBJ_VMG_DOWN, RUN_RANGE_DEG[0] * DEG, twa0))
    hi[:, 3] = np.where(kind == OBJ_VMG_UP, BEAT_RANGE_DEG[1] * DEG,
                        np.where(kind == OBJ_VMG_DOWN, RUN_RANGE_DEG[1] * DEG, twa0))
    free = np.ones((p, N_CONTROLS), dtype=bool)
    free[:, 1] = ~path
    free[:, 3] = kind != OBJ_SPEED
    c0 = np.stack([np.ones(p), np.ones(p), np.zeros(p), twa0], axis=1)
    return c0, lo, hi, free


BALANCED_WINDOW = 0.03
"""balanced mode re-optimises the sail sets within 3 % of the point's best orc objective;
the others are reported as ``skipped`` (they cannot be the best)."""


def _merge_skipped(rb: Any, kidx: NDArray[np.int64], n: int, c_all: Arr, x_all: Arr) -> Any:
    """Full-size optimisation result with the points not in ``kidx`` marked skipped."""
    from yachtsim.vpp.equilibrium import SKIPPED, Solution
    from yachtsim.vpp.optimise import OptResult

    c = c_all.copy()
    x = x_all.copy()
    obj = np.full(n, -np.inf)
    rr = np.zeros(n, dtype=np.int64)
    st = np.ones(n, dtype=bool)
    status = np.full(n, SKIPPED, dtype=np.int64)
    res_rel = np.full((n, x.shape[1]), np.nan)
    iters = np.zeros(n, dtype=np.int64)
    jac = np.zeros((n, x.shape[1], x.shape[1]))
    c[kidx], x[kidx], obj[kidx], rr[kidx], st[kidx] = (rb.controls, rb.x, rb.objective,
                                                       rb.rounds, rb.stopped)
    status[kidx], res_rel[kidx] = rb.solution.status, rb.solution.residual_rel
    iters[kidx], jac[kidx] = rb.solution.iterations, rb.solution.jac
    sol = Solution(x=x, residual_rel=res_rel, iterations=iters, status=status, jac=jac)
    return OptResult(controls=c, x=x, objective=obj, solution=sol, rounds=rr, stopped=st,
                     stats=rb.stats)


def solve_points(model: VPPModel, tws_ms: Arr, twa_rad: Arr, kind: NDArray[np.int64],
                 mode: str = "orc", sail_sets: Sequence[int] | None = None,
                 check_optimality: bool = False) -> PointResults:
    """Optimised equilibrium at P base points for every sail set (or ``sail_sets``).

    ``twa_rad`` is the TWA (the start for beat / run points); in ``balanced`` mode its sign
    selects the tack (positive: starboard). ``kind`` per point: OBJ_SPEED (fixed TWA,
    highest speed), OBJ_VMG_UP / OBJ_VMG_DOWN (optimum beat / run angle for VMG).
    """
    t0 = time.process_time()
    tws_ms = np.asarray(tws_ms, dtype=float).reshape(-1)
    twa_rad = np.asarray(twa_rad, dtype=float).reshape(-1)
    kind = np.asarray(kind, dtype=np.int64).reshape(-1)
    if sail_sets is None:
        sail_sets = default_sail_sets(model)
    sets = np.asarray(sail_sets, dtype=np.int64)
    npts, nset = tws_ms.size, sets.size
    s = np.tile(sets, npts)
    pt = np.repeat(np.arange(npts), nset)
    tws = tws_ms[pt]
    twa0 = np.where(kind == OBJ_VMG_UP, BEAT_START_DEG * DEG,
                    np.where(kind == OBJ_VMG_DOWN, RUN_START_DEG * DEG, np.abs(twa_rad)))
    tack = np.where(twa_rad < 0.0, -1.0, 1.0)
    c0, lo, hi, free = _bounds(model, s, twa0[pt], kind[pt])
    # a set is not used below its smallest TWA (aero.twa_min_rad, e.g. jib downwind: 60 deg)
    tmin = np.asarray(getattr(model, "twa_min_rad", np.zeros(len(model.sail_sets))),
                      dtype=float).reshape(-1)
    if tmin.size != len(model.sail_sets):
        tmin = np.zeros(len(model.sail_sets))
    lo[:, 3] = np.where(free[:, 3], np.maximum(lo[:, 3], tmin[s]), lo[:, 3])
    c0[:, 3] = np.clip(c0[:, 3], lo[:, 3], hi[:, 3])
    use = np.where(free[:, 3], lo[:, 3] <= hi[:, 3], np.abs(c0[:, 3]) >= tmin[s] - 1e-12)
    kidx = np.flatnonzero(use)
    eq = _equilibrium(model, "orc")
    kk = kind[pt]
    tstarts = np.full((s.size, len(BEAT_ALT_DEG)), np.nan)
    tstarts[kk == OBJ_VMG_UP] = np.asarray(BEAT_ALT_DEG) * DEG
    tstarts[kk == OBJ_VMG_DOWN] = np.asarray(RUN_ALT_DEG) * DEG
    r0 = optimise(eq, s[kidx], tws[kidx], c0[kidx], lo[kidx], hi[kidx], free[kidx],
                  kk[kidx], starts=DEFAULT_STARTS, group=pt[kidx], twa_starts=tstarts[kidx])
    x_all = eq.initial_guess(c0, tws)
    res = r0 if kidx.size == s.size else _merge_skipped(r0, kidx, s.size, c0, x_all)
    # points where no sail set converged: does a steady state exist (vpp.feasibility)? Where
    # it does the solver starts again on it; where not, the point is no_equilibrium
    margin, n_rescued = _rescue(eq, res, s, tws, kk, lo, hi, free, pt, use, npts)
    stats: dict[str, Any] = {"flat8": flat8(model),
                             "orc_rounds_max": int(r0.rounds.max(initial=0)),
                             "orc_candidates": r0.stats["candidates"],
                             "orc_unfinished": int((~r0.stopped).sum()),
                             "orc_pruned": res.stats["pruned"],
                             "below_twa_min": int(s.size - kidx.size),
                             "rescued": n_rescued}
    gain = np.full(s.size, np.nan)
    eq_final = eq
    if mode == "balanced":
        eqb = _equilibrium(model, "balanced")
        cb = res.controls.copy()
        cb[:, 3] *= tack[pt]
        lob, hib = lo.copy(), hi.copy()
        lob[:, 3], hib[:, 3] = np.where(tack[pt] > 0, lo[:, 3], -hi[:, 3]), \
            np.where(tack[pt] > 0, hi[:, 3], -lo[:, 3])
        fb, rb_ = eq.trim(cb, s)
        t = model.orc(s, tws, np.abs(cb[:, 3]), res.x[:, 0], res.x[:, 1], fb, rb_, cb[:, 2])
        xb0 = eqb.orc_to_balanced_guess(res.x, cb, np.asarray(t.leeway_rad, dtype=float))
        # only the sail sets within BALANCED_WINDOW of the point's best orc objective
        ob = res.objective.reshape(npts, nset)
        bo = np.max(np.where(np.isfinite(ob), ob, -np.inf), axis=1, keepdims=True)
        keep = (np.isfinite(ob) & (ob >= bo - BALANCED_WINDOW * np.abs(bo))).reshape(-1)
        kidx = np.flatnonzero(keep)
        rb = optimise(eqb, s[kidx], tws[kidx], cb[kidx], lob[kidx], hib[kidx], free[kidx],
                      kind[pt][kidx], x0=xb0[kidx], h0=H0 / 8.0, max_rounds=40)
        res = _merge_skipped(rb, kidx, s.size, cb, xb0)
        stats["balanced_rounds_max"] = int(rb.rounds.max(initial=0))
        stats["balanced_candidates"] = rb.stats["candidates"]
        stats["balanced_unfinished"] = int((~rb.stopped).sum())
        stats["balanced_skipped"] = int(s.size - kidx.size)
        lo, hi = lob, hib
        eq_final = eqb
        if check_optimality and kidx.size:
            gain[kidx] = optimality_gain(eqb, rb, s[kidx], tws[kidx], lob[kidx], hib[kidx],
                                         free[kidx], kind[pt][kidx])
    elif check_optimality:
        gain = optimality_gain(eq_final, res, s, tws, lo, hi, free, kind[pt])
    stats["model_calls"] = eq.calls + (eq_final.calls if eq_final is not eq else 0)
    stats["model_points"] = eq.points + (eq_final.points if eq_final is not eq else 0)
    x = res.x
    c = res.controls
    sol = res.solution
    v = speed_ms(mode, x)
    heel = heel_lee_rad(mode, x, c[:, 3])
    orc_heel = np.maximum(heel, 0.0)
    flat, reef = eq.trim(c, s)
    t = model.orc(s, tws, np.abs(c[:, 3]), v, orc_heel, flat, reef, c[:, 2])
    if mode == "orc":
        leeway = np.asarray(t.leeway_rad, dtype=float)
        rudder = np.full(s.size, np.nan)
    else:
        leeway = leeway_from_body(x, c[:, 3])
        # report the rudder as weather helm (> 0: rudder turns the bow to leeward)
        rudder = -np.where(c[:, 3] >= 0.0, 1.0, -1.0) * x[:, 3]
    conv = sol.status == CONVERGED
    obj = np.where(conv, res.objective, -np.inf)
    per = {
        "speed_ms": v, "heel_rad": heel, "leeway_rad": leeway, "rudder_rad": rudder,
        "flat": flat, "reef": reef, "crew": c[:, 2], "twa_rad": np.abs(c[:, 3]),
        "aws_ms": np.asarray(t.aws_ms, dtype=float), "awa_rad": np.asarray(t.awa_rad, float),
        "objective": obj, "residual_rel": np.max(np.abs(sol.residual_rel), axis=1),
        "iterations": sol.iterations.astype(float), "status": sol.status.astype(float),
        "gain": gain, "rounds": res.rounds.astype(float), "margin": margin,
    }
    per = {k: np.asarray(a, dtype=float).reshape(npts, nset) for k, a in per.items()}
    ob = per["objective"]
    best = np.where(np.any(np.isfinite(ob), axis=1), np.argmax(ob, axis=1), -1)
    # a sail set whose best drive falls short of drag at every trim and speed has no
    # equilibrium; a point is no_equilibrium when every set it may use has none
    noeq_set = np.isfinite(per["margin"]) & (per["margin"] <= 0.0) \
        & (per["objective"] == -np.inf) & (kk == OBJ_SPEED).reshape(npts, nset)
    per["status"] = np.where(noeq_set, float(NO_EQUILIBRIUM), per["status"])
    usable = use.reshape(npts, nset)
    noeq = (best < 0) & np.all(noeq_set | ~usable, axis=1) & np.any(usable, axis=1)
    stats["no_equilibrium"] = int(noeq.sum())
    names = tuple(model.sail_sets[i] for i in sets)
    return PointResults(sail_sets=names, tws_ms=tws_ms, objective_kind=kind, per_set=per,
                        best=best, x=x.reshape(npts, nset, -1), mode=mode,
                        residual_vec=np.asarray(sol.residual_rel).reshape(npts, nset, -1),
                        compute_s=time.process_time() - t0, stats=stats)


def _rescue(eq: Equilibrium, res: Any, s: NDArray[np.int64], tws: Arr, kind: NDArray[np.int64],
            lo: Arr, hi: Arr, free: NDArray[np.bool_], pt: NDArray[np.int64],
            use: NDArray[np.bool_], npts: int) -> tuple[Arr, int]:
    """For the points where no sail set converged: the best drive margin of each usable set
    (:func:`vpp.feasibility.best_margin`, at the point's TWA); where it is positive an
    equilibrium exists, and the set is solved again from a start on it
    (:func:`vpp.feasibility.speed_root`) and optimised from there; ``res`` is updated in place.
    Returns the margins (NaN where not computed) and the number of sets rescued."""
    from yachtsim.vpp.feasibility import best_margin, speed_root

    margin = np.full(s.size, np.nan)
    conv = res.solution.status == CONVERGED
    point_conv = np.zeros(npts, dtype=bool)
    np.logical_or.at(point_conv, pt, conv)
    cand = np.flatnonzero(~point_conv[pt] & use)
    if cand.size == 0:
        return margin, 0
    twa = np.abs(res.controls[cand, 3])
    fz = best_margin(eq, s[cand], tws[cand], twa, lo[cand], hi[cand], free[cand])
    margin[cand] = fz.margin
    ok = np.flatnonzero(fz.margin > 0.0)
    if ok.size == 0:
        return margin, 0
    sel = cand[ok]
    x0, found = speed_root(eq, fz.controls[ok], s[sel], tws[sel], fz.v_ms[ok])
    sel, x0, cz = sel[found], x0[found], fz.controls[ok][found]
    if sel.size == 0:
        return margin, 0
    rr = optimise(eq, s[sel], tws[sel], cz, lo[sel], hi[sel], free[sel], kind[sel], x0=x0)
    good = rr.solution.status == CONVERGED
    k, g = sel[good], np.flatnonzero(good)
    res.controls[k], res.x[k], res.objective[k] = rr.controls[g], rr.x[g], rr.objective[g]
    res.rounds[k], res.stopped[k] = rr.rounds[g], rr.stopped[g]
    sol, rs = res.solution, rr.solution
    sol.x[k], sol.status[k], sol.residual_rel[k] = rs.x[g], rs.status[g], rs.residual_rel[g]
    sol.iterations[k], sol.jac[k] = rs.iterations[g], rs.jac[g]
    return margin, int(good.sum())


def solve_polar(boat: Any, tws_kn: Sequence[float] = DEFAULT_TWS_KN,
                twa_deg: Sequence[float] = DEFAULT_TWA_DEG, mode: str = "orc",
                check_optimality: bool = False,
                progress: Callable[[int, int], None] | None = None,
                chunk_points: int = 400, sea: str | None = None,
                rr_method: str | None = None) -> Polar:
    """Polar of ``boat`` on a TWS x TWA grid plus the optimum beat and run per TWS, in sea
    state ``sea`` ("orc" | "flat") with the residuary route ``rr_method`` (:func:`as_model`).

    Grids larger than ``chunk_points`` base points are solved in chunks of whole TWS rows
    (``progress(done, total)`` is called after each).
    """
    model = as_model(boat, sea, rr_method)
    tws_kn = np.asarray(tws_kn, dtype=float).reshape(-1)
    twa_deg = np.asarray(twa_deg, dtype=float).reshape(-1)
    _check_grid(tws_kn, twa_deg)
    nt, na = tws_kn.size, twa_deg.size
    nang = na + 2
    rows_per_chunk = max(1, chunk_points // nang)
    parts: list[PointResults] = []
    t0 = time.process_time()
    for r0 in range(0, nt, rows_per_chunk):
        rows = np.arange(r0, min(nt, r0 + rows_per_chunk))
        tws = np.repeat(tws_kn[rows] * KNOT, nang)
        twa = np.tile(np.r_[np.abs(twa_deg) * DEG, BEAT_START_DEG * DEG, RUN_START_DEG * DEG],
                      rows.size)
        kind = np.tile(np.r_[np.full(na, OBJ_SPEED), OBJ_VMG_UP, OBJ_VMG_DOWN], rows.size)
        parts.append(solve_points(model, tws, twa, kind, mode=mode,
                                  check_optimality=check_optimality))
        if progress is not None:
            progress(int(rows[-1]) + 1, nt)
    compute = time.process_time() - t0
    return _to_polar(model, parts, tws_kn, twa_deg, mode, compute)


def _check_grid(tws_kn: Arr, twa_deg: Arr) -> None:
    problems = []
    if tws_kn.size == 0 or not np.all(np.isfinite(tws_kn)) or np.any(tws_kn <= 0) \
            or np.any(tws_kn > 60):
        problems.append(f"--tws-kn = {tws_kn.tolist()}: true wind speeds must be in (0, 60] kn")
    if twa_deg.size == 0 or not np.all(np.isfinite(twa_deg)) or np.any(twa_deg < 20) \
            or np.any(twa_deg > 180):
        problems.append(f"--twa-deg = {twa_deg.tolist()}: true wind angles must be "
                        "between 20 and 180 deg")
    if not problems:
        for name, a in (("--tws-kn", tws_kn), ("--twa-deg", twa_deg)):
            if np.any(np.diff(a) <= 0):
                problems.append(f"{name} = {a.tolist()}: give the values in increasing order, "
                                "each once")
    if problems:
        raise UserError(*problems)


def _to_polar(model: VPPModel, parts: list[PointResults], tws_kn: Arr, twa_deg: Arr,
              mode: str, compute_s: float) -> Polar:
    nt, na = tws_kn.size, twa_deg.size
    nang = na + 2
    names = parts[0].sail_sets
    per = {k: np.concatenate([p.per_set[k] for p in parts]).reshape(nt, nang, len(names))
           for k in parts[0].per_set}
    best = np.concatenate([p.best for p in parts]).reshape(nt, nang)
    ok = best >= 0
    bi = np.maximum(best, 0)

    def pick(key: str) -> Arr:
        a = np.take_along_axis(per[key], bi[..., None], axis=2)[..., 0]
        return np.where(ok, a, np.nan)

    kn = 1.0 / KNOT
    conv_rows = {
        "speed_kn": pick("speed_ms") * kn, "heel_deg": pick("heel_rad") / DEG,
        "leeway_deg": pick("leeway_rad") / DEG, "rudder_deg": pick("rudder_rad") / DEG,
        "flat": pick("flat"), "reef": pick("reef"), "crew": pick("crew"),
        "aws_kn": pick("aws_ms") * kn, "awa_deg": pick("awa_rad") / DEG,
        "residual_rel": pick("residual_rel"), "optimality_gain": pick("gain"),
        "angle_deg": pick("twa_rad") / DEG,
    }
    rvec = np.concatenate([p.residual_vec for p in parts]).reshape(nt, nang, len(names), -1)
    rvec = np.take_along_axis(rvec, bi[..., None, None], axis=2)[:, :, 0, :]
    rvec = np.where(ok[..., None], rvec, np.nan)
    rounds = np.take_along_axis(per["rounds"], bi[..., None], axis=2)[..., 0]
    status_best = np.take_along_axis(per["status"], bi[..., None], axis=2)[..., 0]
    iters = np.take_along_axis(per["iterations"], bi[..., None], axis=2)[..., 0]
    sail_name = [[names[bi[i, j]] if ok[i, j] else None for j in range(nang)]
                 for i in range(nt)]
    # a non-converged point reports the status of its least-bad sail set
    status_any = np.min(per["status"], axis=2)
    status = [[STATUS_NAMES[int(status_best[i, j] if ok[i, j] else max(status_any[i, j], 1))]
               for j in range(na)] for i in range(nt)]
    grid = {k: conv_rows[k][:, :na] for k in ("speed_kn", "heel_deg", "leeway_deg", "rudder_deg",
                                             "flat", "reef", "crew", "aws_kn", "awa_deg",
                                             "residual_rel", "optimality_gain")}
    if mode == "orc":
        grid.pop("rudder_deg")
    vmg = {}
    for name, col in (("beat", na), ("run", na + 1)):
        d = {k: conv_rows[k][:, col] for k in ("angle_deg", "speed_kn", "heel_deg",
                                                "leeway_deg", "rudder_deg", "flat", "reef",
                                                "crew", "aws_kn", "awa_deg", "residual_rel")}
        # balanced: the angle is from the heading, the track is `leeway` further off the wind
        track = d["angle_deg"] + (np.nan_to_num(d["leeway_deg"]) if mode != "orc" else 0.0)
        d["vmg_kn"] = np.abs(d["speed_kn"] * np.cos(track * DEG))
        if mode == "orc":
            d.pop("rudder_deg")
        vmg[name] = d
    sp = np.where(np.isfinite(per["objective"]), per["speed_ms"] * kn, np.nan)
    vm = np.where(np.isfinite(per["objective"]), per["objective"] * kn, np.nan)
    stats = {k: v for p in parts for k, v in p.stats.items()}
    eqs = ["drive_minus_drag", "heeling_minus_righting"] if mode == "orc" else \
        ["surge", "sway", "roll", "yaw"]
    meta: dict[str, Any] = {"sea": str(getattr(model, "sea", "orc")),
                            "rr_method": str(getattr(model, "rr_method", "orc")),
                            "solver": {"mode": mode, **stats},
                            "residual_equations": eqs,
                            "residuals_rel": rvec[:, :na, :].tolist(),
                            "beat_residuals_rel": rvec[:, na, :].tolist(),
                            "run_residuals_rel": rvec[:, na + 1, :].tolist(),
                            "rounds": np.where(ok, rounds, np.nan)[:, :na].tolist()}
    mg = per["margin"]
    has = np.isfinite(mg).any(axis=2) & ~ok
    if np.any(has[:, :na]):
        # the best (FRA - FRW) / FRW over trims and speeds at the non-converged points
        # (vpp.feasibility): <= 0 is why a point is no_equilibrium
        best_mg = np.max(np.where(np.isfinite(mg), mg, -np.inf), axis=2)
        meta["drive_margin"] = np.where(has, best_mg, np.nan)[:, :na].tolist()
    hin = handicap_inputs(model)
    if hin:
        meta["handicap_inputs"] = hin
    pt = particulars(model)
    if pt:
        meta["particulars"] = pt
    return Polar(
        tws_kn=tws_kn, twa_deg=twa_deg, grid=grid, converged=ok[:, :na], sail=[r[:na] for r in
                                                                              sail_name],
        status=status, iterations=iters[:, :na].astype(np.int64), beat=vmg["beat"],
        run=vmg["run"], beat_converged=ok[:, na], run_converged=ok[:, na + 1],
        beat_sail=[r[na] for r in sail_name], run_sail=[r[na + 1] for r in sail_name],
        sail_sets=list(names), speed_by_sail_kn=np.moveaxis(sp[:, :na, :], 2, 0),
        beat_vmg_by_sail_kn=vm[:, na, :].T, run_vmg_by_sail_kn=vm[:, na + 1, :].T,
        boat=str(getattr(getattr(model, "boat", None), "name", "") or ""), mode=mode,
        compute_s=compute_s, meta=meta)


def particulars(model: VPPModel) -> dict[str, Any]:
    """The boat's particulars an ORC certificate heads with: LOA, displacement, crew weight,
    limit of positive stability and the rated sail areas (IMS L is in ``handicap_inputs``)."""
    hp = getattr(model, "hp", None)
    hydro = getattr(model, "hydro", None)
    aero = getattr(model, "aero", None)
    if hp is None or hydro is None:
        return {}
    from yachtsim.forces.stability.righting import limit_of_positive_stability_deg

    st = getattr(hydro, "stability", None)
    sails = {}
    info = getattr(aero, "info", {}) or {}
    for row in info.get("sails", []):
        if row.get("rated", True) and row.get("area_m2") is not None:
            sails[str(row["name"])] = float(row["area_m2"])
    return {"loa_m": float(hp.loa_m), "lwl_m": float(hp.lwl_m),
            "displacement_kg": float(hp.displacement_kg),
            "crew_kg": float(st.crew_kg) if st is not None else None,
            "lps_deg": limit_of_positive_stability_deg(st) if st is not None else None,
            "sail_areas_m2": sails}


def handicap_inputs(model: VPPModel) -> dict[str, Any]:
    """What chapter 8 needs beyond the speeds (DA, non-manual power), from the boat."""
    boat = getattr(model, "boat", None)
    hp = getattr(model, "hp", None)
    if boat is None or hp is None:
        return {}
    from yachtsim.vpp.handicap import boat_handicap_inputs

    return boat_handicap_inputs(boat, hp, getattr(model, "aero", None))


# ---------------------------------------------------------------------------------------------
# The simulator's entry points
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SteadyState:
    """Steady sailing state at one (TWS, TWA), in the simulator's conventions.

    ``phi_rad``, ``v_ms``, ``rudder_rad`` are signed (body axes, ``docs/conventions.md``):
    starboard tack (TWA > 0) heels to port (phi < 0) and drifts to port (v < 0).
    """

    tws_ms: float
    twa_rad: float
    mode: str
    converged: bool
    status: str
    speed_ms: float
    u_ms: float
    v_ms: float
    phi_rad: float
    heel_rad: float  # to leeward, >= 0
    leeway_rad: float
    rudder_rad: float  # signed, body convention (nan in orc mode)
    flat: float
    reef: float
    crew: float
    sail_set: int
    sail_set_name: str
    aws_ms: float
    awa_rad: float
    residual_rel: float
    iterations: int

    def nu(self) -> NDArray[np.float64]:
        """(u, v, w, p, q, r) water-relative body velocities."""
        return np.array([self.u_ms, self.v_ms, 0.0, 0.0, 0.0, 0.0])

    def euler(self, heading_rad: float = 0.0) -> NDArray[np.float64]:
        return np.array([self.phi_rad, 0.0, heading_rad])


def steady_state(boat: Any, tws_ms: float, twa_rad: float, mode: str = "balanced",
                 sail_set: int | str | None = None, sea: str | None = None,
                 objective: str = "speed") -> SteadyState:
    """Optimised steady state at (TWS, TWA): the best sail set (or the one given), the
    optimal FLAT / REEF / crew. Never raises on non-convergence: check ``converged``.
    ``objective`` "vmg_up" / "vmg_down": the optimum beat / run instead (``twa_rad`` only
    gives the tack by its sign; the state's ``twa_rad`` is the optimum angle)."""
    kinds = {"speed": OBJ_SPEED, "vmg_up": OBJ_VMG_UP, "vmg_down": OBJ_VMG_DOWN}
    if objective not in kinds:
        raise ValueError(f"objective {objective!r}: allowed {tuple(kinds)}")
    model = as_model(boat, sea)
    sets = None
    if sail_set is not None:
        idx = model.sail_sets.index(sail_set) if isinstance(sail_set, str) else int(sail_set)
        sets = [idx]
    twa = float(twa_rad)
    if abs(twa) < 1e-9:
        twa = 1e-9
    r = solve_points(model, np.array([tws_ms]), np.array([twa]),
                     np.array([kinds[objective]]), mode=mode, sail_sets=sets)
    b = int(r.best[0])
    j = max(b, 0)
    tack = 1.0 if twa >= 0 else -1.0
    ps = {k: float(v[0, j]) for k, v in r.per_set.items()}
    if objective != "speed":
        twa_rad = tack * ps["twa_rad"]
    x = r.x[0, j]
    if mode == "orc":
        u = ps["speed_ms"] * np.cos(ps["leeway_rad"])
        v = -tack * ps["speed_ms"] * np.sin(ps["leeway_rad"])
        rudder = float("nan")
    else:
        u, v, rudder = float(x[0]), float(x[1]), float(x[3])
    gidx = int((sets or range(len(model.sail_sets)))[j])
    return SteadyState(
        tws_ms=float(tws_ms), twa_rad=float(twa_rad), mode=mode, converged=b >= 0,
        status=STATUS_NAMES[int(ps["status"])], speed_ms=ps["speed_ms"], u_ms=float(u),
        v_ms=float(v), phi_rad=-tack * ps["heel_rad"], heel_rad=ps["heel_rad"],
        leeway_rad=ps["leeway_rad"], rudder_rad=rudder, flat=ps["flat"], reef=ps["reef"],
        crew=ps["crew"], sail_set=gidx, sail_set_name=model.sail_sets[gidx],
        aws_ms=ps["aws_ms"], awa_rad=tack * abs(ps["awa_rad"]),
        residual_rel=ps["residual_rel"], iterations=int(ps["iterations"]))


@dataclass(frozen=True)
class TrimTable:
    """Optimal trim vs apparent wind, from an orc solve on a TWS x TWA grid.

    Arrays are (n_tws, n_twa). ``lookup(aws_ms, awa_rad)`` returns the trim of the nearest
    solved point in (AWS, |AWA|) (distance in knots and 2 deg units), vectorised.
    """

    tws_ms: Arr
    twa_rad: Arr
    aws_ms: Arr
    awa_rad: Arr
    flat: Arr
    reef: Arr
    crew: Arr
    sail_set: NDArray[np.int64]
    sail_sets: tuple[str, ...]
    converged: NDArray[np.bool_]

    def lookup(self, aws_ms: Any, awa_rad: Any) -> dict[str, Arr]:
        ok = self.converged.reshape(-1)
        a_s = self.aws_ms.reshape(-1)[ok] / KNOT
        a_a = np.abs(self.awa_rad.reshape(-1)[ok]) / (2 * DEG)
        q_s = np.asarray(aws_ms, dtype=float)[..., None] / KNOT
        q_a = np.abs(np.asarray(awa_rad, dtype=float))[..., None] / (2 * DEG)
        i = np.argmin((q_s - a_s) ** 2 + (q_a - a_a) ** 2, axis=-1)
        return {"flat": self.flat.reshape(-1)[ok][i], "reef": self.reef.reshape(-1)[ok][i],
                "crew": self.crew.reshape(-1)[ok][i],
                "sail_set": self.sail_set.reshape(-1)[ok][i]}


def trim_table(boat: Any, tws_kn: Sequence[float] = (4, 6, 8, 10, 12, 14, 16, 20, 25),
               twa_deg: Sequence[float] = tuple(range(30, 181, 10)),
               mode: str = "orc", sea: str | None = None) -> TrimTable:
    """Auto-trim table for the simulator: optimal FLAT, REEF, crew and sail set per (TWS,
    TWA) with the apparent wind of each solved point."""
    model = as_model(boat, sea)
    tws = np.asarray(tws_kn, dtype=float) * KNOT
    twa = np.asarray(twa_deg, dtype=float) * DEG
    tt, aa = np.meshgrid(tws, twa, indexing="ij")
    r = solve_points(model, tt.reshape(-1), aa.reshape(-1),
                     np.full(tt.size, OBJ_SPEED), mode=mode)
    shp = tt.shape
    return TrimTable(tws_ms=tt, twa_rad=aa, aws_ms=r.at_best("aws_ms").reshape(shp),
                     awa_rad=r.at_best("awa_rad").reshape(shp),
                     flat=r.at_best("flat").reshape(shp), reef=r.at_best("reef").reshape(shp),
                     crew=r.at_best("crew").reshape(shp),
                     sail_set=np.maximum(r.best, 0).reshape(shp), sail_sets=r.sail_sets,
                     converged=r.converged.reshape(shp))


def optimum_vmg(boat: Any, tws_ms: float, downwind: bool = False, mode: str = "orc",
                sea: str | None = None) -> dict[str, Any]:
    """Optimum beat (or run) at one TWS: angle and VMG with the trim (one small solve)."""
    model = as_model(boat, sea)
    kind = OBJ_VMG_DOWN if downwind else OBJ_VMG_UP
    start = (RUN_START_DEG if downwind else BEAT_START_DEG) * DEG
    r = solve_points(model, np.array([tws_ms]), np.array([start]), np.array([kind]), mode=mode)
    b = int(r.best[0])
    j = max(b, 0)
    ps = {k: float(v[0, j]) for k, v in r.per_set.items()}
    return {"converged": b >= 0, "angle_rad": ps["twa_rad"], "vmg_ms": abs(ps["objective"]),
            "speed_ms": ps["speed_ms"], "heel_rad": ps["heel_rad"], "flat": ps["flat"],
            "reef": ps["reef"], "crew": ps["crew"], "sail_set": r.sail_sets[j],
            "status": STATUS_NAMES[int(ps["status"])]}
