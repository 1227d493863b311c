"""ORC VPP run sequences for movable ballast and retractable boards (ORC 3.4.1-3.4.4).

A yacht with a canting keel, a retractable daggerboard / bilge boards or water-ballast tanks is
solved several times, once per **run** (a boat configuration built by the force model in
``forces/``: ``build_hydro(keel_canted=, board_down=, water_ballast=)``); "the best speed
achieved on each point of sailing is used to calculate the handicap" (ORC 3.4.1). The runs,
exactly as the doc lists them:

* canting keel (3.4.1): keel on the centreline without righting-moment increase / fully canted
  to windward with it; each run has its own MHSD (``HydroModel.te_app_m``: keel on CL, or the
  canted keel with the rudders);
* daggerboard (3.4.2) or bilge boards (3.4.3): board up / (leeward) board down, the board's
  viscous drag as a fin keel (``build_hydro`` strips). With a canting keel the board-up run has
  the keel on CL and the board-down run the keel at full cant. A board that retracts only
  partly (``centreboard.retract_fraction`` < 1) keeps ``1 - fraction`` of its span when up; a
  fixed board (fraction 0) gives no board-up run;
* water ballast (3.4.4): with / without (the windward tank filled); with a canting keel the four
  runs tanks empty / full x keel on CL / to windward (times the board, which follows the keel);
* fresh water ballast (3.4.4, 2016): never emptied: shifted to windward upwind (runs valid
  for TWA < 90 deg) and carried on the centreline downwind (TWA >= 90 deg). The beat counts as
  upwind and the run as downwind;
* hydrofoil (ORC 3.5, ``vpp.foiling``): semifoiling runs at ``CL_LEVELS`` of the foil's
  ``cl_max`` (CL 0: the displacement run) and a flying run; the flying run counts only at a
  TWS where a semifoiling run reaches the take-off speed (eq. 3.11) at one TWA at least, and
  only at points above take-off (:func:`flying_validity`). Every point reports its regime
  (``regime``: displacement / semifoiling / foiling).

:func:`solve_runs` solves every run's polar with :func:`vpp.grids.solve_polar` and keeps the
best run per point (the fastest converged speed; for the beat and the run the best VMG).
Every point reports its winning run (``run_config``, with ``beat_run_config`` and
``run_run_config`` for the optima), each run's speeds (``speed_by_run_kn``) and the runs
themselves with their MHSD (``runs``). A boat with one run is solved as before, and its polar
has none of these keys.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.vpp.polar import Polar

Arr = NDArray[np.float64]

CL_LEVELS = (0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0)
"""Semifoiling runs at these fractions of ``hydrofoil.cl_max`` (0: the displacement run, the
foil at zero lift): ORC 3.5.1 optimises CL with FLAT, REEF and the crew; here CL is searched
over these levels, one run each, the best per point kept (docs/vpp.md)."""


@dataclass(frozen=True)
class Run:
    """One VPP run: a boat configuration and the TWA range where it may be used."""

    name: str  # short id, e.g. "keel_canted+board_down+tank_full"
    keel_canted: bool = False
    board: str = "none"  # "none" (no board), "up", "down"
    water_ballast: bool | str = False  # False, True (windward tank full), "centre"
    upwind_only: bool = False  # fresh ballast to windward: TWA < 90 deg (and the beat)
    downwind_only: bool = False  # fresh ballast on the centreline: TWA >= 90 deg (and the run)
    foil: str = "none"  # "none", "semifoiling" (at foil_cl; 0: displacement), "foiling"
    foil_cl: float = 0.0

    @property
    def regime(self) -> str:
        """ORC 3.5 regime of the run: displacement, semifoiling or foiling."""
        if self.foil == "foiling":
            return "foiling"
        return "semifoiling" if self.foil == "semifoiling" and self.foil_cl > 0 \
            else "displacement"

    def describe(self) -> str:
        """The run in words, for certificates and the CLI."""
        return self.name.replace("+", ", ").replace("_", " ")


def run_sequence(boat: Any) -> list[Run]:
    """The ORC 3.4 runs of ``boat`` (module docstring); one plain run for a fixed boat."""
    k = boat.keel
    canting = k is not None and k.max_cant_deg > 0 and bool(k.ballast_kg)
    cb = boat.centreboard
    retract = cb is not None and cb.retract_fraction > 0
    # keel and board options: the board follows the keel (3.4.2-3.4.3)
    kb: list[tuple[bool, str]]
    if canting and retract:
        kb = [(False, "up"), (True, "down")]
    elif canting:
        kb = [(False, "none" if cb is None else "down"), (True, "none" if cb is None else "down")]
    elif retract:
        kb = [(False, "up"), (False, "down")]
    else:
        kb = [(False, "none" if cb is None else "down")]
    from yachtsim.forces.stability.ballast import water_ballast_mass_kg

    wb: list[tuple[bool | str, str, bool, bool]]  # (water_ballast, label, upwind, downwind)
    if water_ballast_mass_kg(boat) <= 0:
        wb = [(False, "", False, False)]
    elif boat.water_ballast is not None and boat.water_ballast.kind == "fresh":
        wb = [(True, "fresh_windward", True, False), ("centre", "fresh_centre", False, True)]
    else:
        wb = [(False, "tank_empty", False, False), (True, "tank_full", False, False)]
    fo: list[tuple[str, float, str]] = [("none", 0.0, "")]
    f = getattr(boat, "hydrofoil", None)
    if f is not None:  # ORC 3.5: the CL levels of the semifoiling optimisation, then flying
        fo = [("semifoiling", f.cl_max * q, f"foil_cl{f.cl_max * q:.2f}") for q in CL_LEVELS]
        fo.append(("foiling", 0.0, "flying"))
    runs = []
    for (wbv, wlab, up, down), (canted, board), (foil, cl, flab) in itertools.product(
            wb, kb, fo):
        parts = []
        if canting:
            parts.append("keel_canted" if canted else "keel_centre")
        if retract:
            parts.append(f"board_{board}")
        if wlab:
            parts.append(wlab)
        if flab:
            parts.append(flab)
        runs.append(Run(name="+".join(parts) or "standard", keel_canted=canted, board=board,
                        water_ballast=wbv, upwind_only=up, downwind_only=down, foil=foil,
                        foil_cl=cl))
    return runs


def run_boat(boat: Any, run: Run) -> Any:
    """The boat of a run: with the board up, the board's unretracted part only
    (``1 - retract_fraction`` of its span; none when it retracts fully)."""
    cb = boat.centreboard
    if run.board != "up" or cb is None:
        return boat
    keep = 1.0 - cb.retract_fraction
    if keep <= 1e-9:
        return dataclasses.replace(boat, centreboard=None)
    return dataclasses.replace(boat, centreboard=dataclasses.replace(cb, span_m=cb.span_m * keep))


def run_model(boat: Any, run: Run, sea: str = "orc", rr_method: str | None = None,
              aero: Any = None) -> Any:
    """The :class:`vpp.model.BoatForces` of one run (the aero model may be shared)."""
    from yachtsim.forces.hydro import build_hydro
    from yachtsim.vpp.model import BoatForces

    b = run_boat(boat, run)
    if run.foil != "none":
        from yachtsim.vpp.foiling import FoilForces

        return FoilForces(b, run.foil, run.foil_cl, aero=aero, sea=sea, rr_method=rr_method)
    hydro = build_hydro(b, rr_method=rr_method, keel_canted=run.keel_canted,
                        board_down=True,
                        water_ballast=run.water_ballast, sea=sea)
    m = BoatForces(b, aero=aero, hydro=hydro, sea=sea, rr_method=rr_method)
    # the VPP's displacement (heel penalty, starting guesses) includes the water ballast
    m.displacement_kg = float(hydro.hp.displacement_kg)
    return m


def run_info(run: Run, model: Any) -> dict[str, Any]:
    """What the polar reports of a run: its configuration, MHSD and displacement."""
    h = model.hydro
    return {"name": run.name, "keel_canted": run.keel_canted, "board": run.board,
            "water_ballast": run.water_ballast if isinstance(run.water_ballast, str)
            else ("windward" if run.water_ballast else "none"),
            "twa_range": "upwind" if run.upwind_only else (
                "downwind" if run.downwind_only else "all"),
            "mhsd_m": float(h.te_app_m), "displacement_kg": float(h.hp.displacement_kg),
            **({"regime": run.regime, "foil_cl": run.foil_cl if run.foil == "semifoiling"
                else None} if run.foil != "none" else {})}


def solve_runs(boat: Any, tws_kn: Sequence[float] | None = None,
               twa_deg: Sequence[float] | None = None, mode: str = "orc",
               check_optimality: bool = False,
               progress: Callable[[int, int], None] | None = None, chunk_points: int = 400,
               sea: str | None = None, rr_method: str | None = None) -> Polar:
    """Polar of ``boat`` with the ORC 3.4 run sequence: the best run per point (module
    docstring). Arguments as :func:`vpp.grids.solve_polar`; ``boat`` is a ``Boat`` or a
    boat-file path (a prebuilt model is solved as it is)."""
    from yachtsim.vpp.grids import DEFAULT_TWA_DEG, DEFAULT_TWS_KN, solve_polar

    tws_kn = DEFAULT_TWS_KN if tws_kn is None else tws_kn
    twa_deg = DEFAULT_TWA_DEG if twa_deg is None else twa_deg
    kw = dict(mode=mode, check_optimality=check_optimality, chunk_points=chunk_points,
              sea=sea, rr_method=rr_method)
    if isinstance(boat, str) or hasattr(boat, "__fspath__"):
        from yachtsim.forces.boat import load_boat

        boat = load_boat(boat)
    if hasattr(boat, "orc") or not hasattr(boat, "hull"):
        return solve_polar(boat, tws_kn, twa_deg, progress=progress, **kw)
    runs = run_sequence(boat)
    if len(runs) == 1 and runs[0].name == "standard":
        return solve_polar(boat, tws_kn, twa_deg, progress=progress, **kw)
    from yachtsim.forces.aero import build_aero

    aero = build_aero(boat)
    polars, infos = [], []
    for i, r in enumerate(runs):
        m = run_model(boat, r, sea=sea or "orc", rr_method=rr_method, aero=aero)

        def prog(done: int, total: int, i: int = i) -> None:
            if progress is not None:
                progress(i * total + done, len(runs) * total)

        polars.append(solve_polar(m, tws_kn, twa_deg, progress=prog, **kw))
        infos.append(run_info(r, m))
        if r.foil == "foiling":
            takeoff = float(m.takeoff_ms)
    extra = None
    meta: dict[str, Any] = {}
    if any(r.foil == "foiling" for r in runs):
        extra, meta = flying_validity(polars, runs, takeoff)
    return merge_runs(polars, runs, infos, extra, meta)


def flying_validity(polars: Sequence[Polar], runs: Sequence[Run], takeoff_ms: float
                    ) -> tuple[tuple[Arr, Arr, Arr], dict[str, Any]]:
    """Where the flying runs may be used (ORC 3.5.2): at a TWS where the boat reaches the
    take-off speed (eq. 3.11) semifoiling at one TWA at least (the grid, the beat or the
    run), and at points whose flying speed is at least the take-off speed (the CL it needs,
    eq. 3.12, is at most CL_max). Returns the masks for :func:`merge_runs` and what the
    polar reports (``takeoff_speed_kn``, ``able_to_fly`` per TWS)."""
    from yachtsim.forces.constants import KNOT

    p0 = polars[0]
    nt, na = p0.tws_kn.size, p0.twa_deg.size
    to_kn = takeoff_ms / KNOT
    semi = [p for p, r in zip(polars, runs, strict=True) if r.foil == "semifoiling"]
    able = np.zeros(nt, bool)
    for p in semi:
        sp = np.where(p.converged, p.speed_kn, -1.0)
        able |= np.any(sp >= to_kn, axis=1)
        for key in ("beat", "run"):
            able |= getattr(p, f"{key}_converged") & (np.nan_to_num(
                getattr(p, key)["speed_kn"], nan=-1.0) >= to_kn)
    g = np.ones((len(runs), nt, na), bool)
    b = np.ones((len(runs), nt), bool)
    d = np.ones((len(runs), nt), bool)
    for i, (p, r) in enumerate(zip(polars, runs, strict=True)):
        if r.foil != "foiling":
            continue
        g[i] = able[:, None] & (np.nan_to_num(p.speed_kn, nan=-1.0) >= to_kn)
        b[i] = able & (np.nan_to_num(p.beat["speed_kn"], nan=-1.0) >= to_kn)
        d[i] = able & (np.nan_to_num(p.run["speed_kn"], nan=-1.0) >= to_kn)
    return (g, b, d), {"takeoff_speed_kn": to_kn, "able_to_fly": [bool(a) for a in able]}


def _valid(runs: Sequence[Run], twa_deg: Arr, nt: int) -> tuple[Arr, Arr, Arr]:
    """(grid (R, nt, na), beat (R, nt), run (R, nt)) masks of where each run may be used."""
    na = twa_deg.size
    g = np.ones((len(runs), nt, na), bool)
    b = np.ones((len(runs), nt), bool)
    d = np.ones((len(runs), nt), bool)
    for i, r in enumerate(runs):
        if r.upwind_only:
            g[i] &= (twa_deg < 90.0)[None, :]
            d[i] = False
        if r.downwind_only:
            g[i] &= (twa_deg >= 90.0)[None, :]
            b[i] = False
    return g, b, d


def _pick(values: Any, idx: NDArray[np.int64]) -> Any:
    """values[idx[...]][...] elementwise over the leading point axes (a list of runs)."""
    a = np.asarray(values)
    return np.take_along_axis(a, idx.reshape((1,) + idx.shape + (1,) * (a.ndim - 1 - idx.ndim)),
                              axis=0)[0]


def merge_runs(polars: Sequence[Polar], runs: Sequence[Run],
               infos: Sequence[dict[str, Any]],
               extra_valid: tuple[Arr, Arr, Arr] | None = None,
               extra_meta: dict[str, Any] | None = None) -> Polar:
    """One polar from the runs' polars: at every point the fastest converged run allowed there
    (the first run where none converged, reported as not converged). ``extra_valid``: more
    (grid, beat, run) masks of where each run may be used (:func:`flying_validity`)."""
    p0 = polars[0]
    nt, na = p0.tws_kn.size, p0.twa_deg.size
    gmask, bmask, rmask = _valid(runs, p0.twa_deg, nt)
    if extra_valid is not None:
        gmask, bmask, rmask = gmask & extra_valid[0], bmask & extra_valid[1], \
            rmask & extra_valid[2]
    sp = np.stack([np.where(p.converged, p.speed_kn, np.nan) for p in polars])
    conv = np.stack([p.converged for p in polars]) & gmask
    score = np.where(conv, np.nan_to_num(sp, nan=-1.0), -np.inf)
    best = np.argmax(score, axis=0)
    ok = np.take_along_axis(conv, best[None], axis=0)[0]
    grid = {k: _pick([p.grid[k] for p in polars], best) for k in p0.grid}
    names = [r.name for r in runs]
    opt = {}
    for key, mask in (("beat", bmask), ("run", rmask)):
        c = np.stack([getattr(p, f"{key}_converged") for p in polars]) & mask
        v = np.stack([getattr(p, key)["vmg_kn"] for p in polars])
        bi = np.argmax(np.where(c, np.nan_to_num(v, nan=-1.0), -np.inf), axis=0)
        data = {k: _pick([getattr(p, key)[k] for p in polars], bi) for k in getattr(p0, key)}
        opt[key] = (bi, data, np.take_along_axis(c, bi[None], axis=0)[0],
                    [getattr(polars[int(bi[i])], f"{key}_sail")[i] for i in range(nt)])
    sail = [[polars[int(best[i, j])].sail[i][j] for j in range(na)] for i in range(nt)]
    status = [[polars[int(best[i, j])].status[i][j] if gmask[best[i, j], i, j]
               else "not_converged" for j in range(na)] for i in range(nt)]
    iters = _pick([p.iterations for p in polars], best)
    by_sail = None
    if all(p.speed_by_sail_kn is not None for p in polars):
        s = np.stack([np.where(gmask[i][None], p.speed_by_sail_kn, np.nan)
                      for i, p in enumerate(polars)])
        by_sail = np.nanmax(np.where(np.isfinite(s), s, -np.inf), axis=0)
        by_sail = np.where(np.isfinite(by_sail), by_sail, np.nan)
    vm = {}
    for key, mask in (("beat", bmask), ("run", rmask)):
        arrs = [getattr(p, f"{key}_vmg_by_sail_kn") for p in polars]
        if all(a is not None for a in arrs):
            s = np.stack([np.where(mask[i][None], a, np.nan) for i, a in enumerate(arrs)])
            m = np.nanmax(np.where(np.isfinite(s), s, -np.inf), axis=0)
            vm[key] = np.where(np.isfinite(m), m, np.nan)
        else:
            vm[key] = None
    meta = dict(p0.meta)
    for key, idx in (("residuals_rel", best), ("rounds", best),
                     ("beat_residuals_rel", opt["beat"][0]), ("run_residuals_rel", opt["run"][0])):
        if all(key in p.meta for p in polars):
            vals = np.array([np.asarray(p.meta[key], float) for p in polars])
            meta[key] = _pick(vals, idx).tolist()
    meta["runs"] = list(infos)
    meta.update(extra_meta or {})
    meta["run_config"] = [[names[int(best[i, j])] if ok[i, j] else None for j in range(na)]
                          for i in range(nt)]
    meta["beat_run_config"] = [names[int(opt["beat"][0][i])] if opt["beat"][2][i] else None
                               for i in range(nt)]
    meta["run_run_config"] = [names[int(opt["run"][0][i])] if opt["run"][2][i] else None
                              for i in range(nt)]
    meta["speed_by_run_kn"] = {
        n: [[_num(v) for v in row] for row in np.where(gmask[i] & p.converged, p.speed_kn,
                                                       np.nan)]
        for i, (n, p) in enumerate(zip(names, polars, strict=True))}
    for key, mask in (("beat", bmask), ("run", rmask)):
        meta[f"{key}_vmg_by_run_kn"] = {
            n: [_num(v) if c and ok_ else None for v, c, ok_ in
                zip(getattr(p, key)["vmg_kn"], getattr(p, f"{key}_converged"), mask[i],
                    strict=True)]
            for i, (n, p) in enumerate(zip(names, polars, strict=True))}
    if any(r.foil != "none" for r in runs):
        reg = [r.regime for r in runs]
        meta["regime"] = [[reg[int(best[i, j])] if ok[i, j] else None for j in range(na)]
                          for i in range(nt)]
        for key in ("beat", "run"):
            meta[f"{key}_regime"] = [reg[int(opt[key][0][i])] if opt[key][2][i] else None
                                     for i in range(nt)]
    return Polar(
        tws_kn=p0.tws_kn, twa_deg=p0.twa_deg, grid=grid, converged=ok, sail=sail,
        status=status, iterations=iters.astype(np.int64), beat=opt["beat"][1],
        run=opt["run"][1], beat_converged=opt["beat"][2], run_converged=opt["run"][2],
        beat_sail=opt["beat"][3], run_sail=opt["run"][3], sail_sets=list(p0.sail_sets),
        speed_by_sail_kn=by_sail, beat_vmg_by_sail_kn=vm["beat"],
        run_vmg_by_sail_kn=vm["run"], boat=p0.boat, mode=p0.mode,
        compute_s=float(sum(p.compute_s for p in polars)), meta=meta)


def _num(v: Any) -> float | None:
    x = float(v)
    return x if np.isfinite(x) else None
