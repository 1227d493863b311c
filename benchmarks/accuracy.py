"""Benchmark: VPP fidelity figures (issue 14).

    python benchmarks/accuracy.py [--json] [--boats yd41,orc40,sportboat] [--quick]
                                  [--skip-dense] [--audit] [--out FILE.json]

* **Dense grid** (TWS 4-30 kn by 1 kn x TWA 30-180 deg by 1 deg, orc mode, ORC sea) of each
  shipped boat: non-converged points and "holes". A hole is a converged point that
  - dips along TWA: more than 1 % below the mean of its two 1-deg neighbours, or
  - dips along TWS: more than 1.5 % below the mean of its two 1-kn neighbours, or
  - jumps: an isolated step of more than 3 % from a 1-deg neighbour (2.5 times the
    neighbouring steps), or loses more than 2 % when the wind rises by 1 kn.
  Also the optima at table breakpoints: beat / run optimum angles and the AWA of the run
  optimum within 0.05 deg of a breakpoint of the sail tables (a C1 model has no reason to
  put them there), and heels within 0.01 deg of 20.0 / 25.0 deg.
  Every flagged point is sorted by its cause (:func:`classify_holes`: the close-hauled
  edge, the spinnaker heel limit and crossover, steep monotone changes such as the
  planing onset, or "unexplained"). With ``--audit``: every ``no_equilibrium`` label
  checked by a brute-force grid (:func:`audit_no_equilibrium`) and the strong-wind
  crossover's per-set optima against a brute-force trim scan (:func:`audit_crossover`).
* **YD-41 reaching** (flat water, TWA 90/110 x 8/12/16 kn) and what each open reading of
  the ORC text moves there (:func:`reaching`); the YD-41's polar shape against ORC's
  printed certificate (Table 8.1, another boat: :func:`orc_certificate_shape`).
* **Sysser 01** (DSYHS parent model, towing tank, ``tests/data/``): total resistance of
  each residuary route (``orc`` with the ORC friction line, ``dsyhs2008`` and
  ``dsyhs1998`` with ITTC-57) against the measurement, per Fn; the ORC route with the
  main-dimension LSMs of ``forces.boat.derive``.
* **YD-41 in flat water**: the polar on a 7 TWS (6-20 kn) x 32 TWA (36-180 deg) grid in
  flat and ORC sea, beat / run VMG and angles, and the speed against the derived
  reference (``benchmarks/data/yd41_flat_reference.json``, see its ``source``).

``--quick`` solves the dense grid every 2 kn and 2 deg (about a quarter of the work).
Prints a table, or one JSON object with ``--json``. The figures in docs/vpp.md come from
this script.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

BOATS = {"yd41": "yd41.toml", "orc40": "orc40.toml", "sportboat": "sportboat.toml"}
KN = 1852.0 / 3600.0
DEG = math.pi / 180.0
SAIL_BREAKPOINTS_DEG = sorted({28, 41, 50, 60, 67, 75, 100, 115, 130, 150, 170, 180, 7, 9, 12,
                               90, 120, 15, 20, 27})


def _solve(boat, tws, twa, sea):
    from yachtsim.vpp.grids import solve_polar

    try:
        return solve_polar(boat, tws, twa, sea=sea, chunk_points=600)
    except TypeError:  # an implementation without the sea state (the baseline)
        return solve_polar(boat, tws, twa, chunk_points=600)


def holes(speed: np.ndarray, step: float = 1.0) -> dict[str, object]:
    """Flag holes in a (n_tws, n_twa) speed table (NaN = nc) on a grid of ``step`` kn x
    ``step`` deg (thresholds scaled by the step): a dip along TWA (more than 1 % below the
    mean of its neighbours) or along TWS (1.5 %), an isolated step (more than 3 % between
    neighbours and 2.5 times the neighbouring steps: a steep but smooth curve is not a
    hole), or a loss of more than 2 % when the wind rises."""
    s = np.asarray(speed, dtype=float)
    kinds = {k: np.zeros(s.shape, dtype=bool) for k in ("dip_twa", "dip_tws", "step",
                                                        "falls_with_wind")}
    with np.errstate(invalid="ignore", divide="ignore"):
        mid_a = 0.5 * (s[:, :-2] + s[:, 2:])
        kinds["dip_twa"][:, 1:-1] = (mid_a - s[:, 1:-1]) / s[:, 1:-1] > 0.01 * step
        mid_t = 0.5 * (s[:-2] + s[2:])
        kinds["dip_tws"][1:-1] = (mid_t - s[1:-1]) / s[1:-1] > 0.015 * step
        d = np.abs(np.diff(s, axis=1)) / np.minimum(s[:, 1:], s[:, :-1])  # (n, m-1)
        nb = np.full(d.shape, np.inf)
        nb[:, 1:-1] = np.maximum(d[:, :-2], d[:, 2:])
        jump = (d > 0.03 * step) & (d > 2.5 * nb)
        kinds["step"][:, 1:] |= jump
        kinds["step"][:, :-1] |= jump
        kinds["falls_with_wind"][1:] = (s[1:] - s[:-1]) / s[:-1] < -0.02 * step
    flag = np.zeros(s.shape, dtype=bool)
    for k in kinds:
        kinds[k] &= np.isfinite(s)
        flag |= kinds[k]
    return {"count": int(flag.sum()), "points": np.argwhere(flag).tolist(),
            "by_kind": {k: int(v.sum()) for k, v in kinds.items()}, "kinds": kinds}


def _monotone(s: np.ndarray, k: dict, i: int, j: int) -> bool:
    """Is the speed monotone through (i, j) along every axis it is flagged on?"""
    if k["falls_with_wind"][i, j]:
        return False

    def mono(v: np.ndarray) -> bool:
        d = np.diff(v)
        return bool(v.size >= 3 and np.all(np.isfinite(v)) and (np.all(d > 0) or np.all(d < 0)))

    ok = True
    if k["dip_tws"][i, j]:
        ok &= mono(s[max(i - 1, 0):i + 2, j])
    if k["dip_twa"][i, j]:
        ok &= mono(s[i, max(j - 1, 0):j + 2])
    if k["step"][i, j]:
        ok &= mono(s[i, max(j - 2, 0):j + 3])
    return ok


def classify_holes(h: dict, speed: np.ndarray, twa: np.ndarray, spin: np.ndarray,
                   heel: np.ndarray, best: np.ndarray, noeq: np.ndarray) -> dict[str, object]:
    """Sort the flagged points of :func:`holes` by the physics (or rule) that makes them
    (docs/vpp.md, "Discontinuities that are physics"); "unexplained" ones are defects to find.

    * ``close_hauled_edge``: TWA <= 55 deg and at most 6 kn below a ``no_equilibrium`` point
      of the same TWA (pinching gets slower as the wind rises until no steady state is left),
      or, close-hauled (TWA <= 60 deg), the start of the terminal decline: from 1 kn below
      the point up to the top of the grid (or to the first non-converged TWS) the speed at
      this TWA falls at every step. Past its de-powering limit (FLAT at Flat_MIN, then the
      sails reefed) the boat heels more and carries more windage as the wind rises, so its
      speed at a fixed TWA falls (in flat water too) until no steady state is left; a solver
      defect would be a dip the speed recovers from;
    * ``spinnaker_heel_limit``: a spinnaker (or flying) set is the best set at the point or at
      a grid neighbour with the heel at ORC's limit (>= 20.4 deg, 5.2.3), or the best set
      changes to a neighbour (the crossover to the jib in strong wind);
    * ``steep_change``: not a falling-with-wind point, and the speed is monotone through it
      along every axis it is flagged on (a dip: the neighbours either side; a step: two
      points either side): the planing or hump onset (faster with the wind, the curve
      convex) and the end of the planing branch as the boat bears away (it falls off the
      plane: a fold of the equilibrium curve, one step, monotone on both sides);
    * ``unexplained``: the rest.
    """
    s = speed
    nt, na = s.shape
    k = h["kinds"]
    out = {c: [] for c in ("close_hauled_edge", "spinnaker_heel_limit", "steep_change",
                           "unexplained")}
    for i, j in h["points"]:
        col = s[max(i - 1, 0):, j]
        stop = np.flatnonzero(~np.isfinite(col))
        col = col[:stop[0]] if stop.size else col
        decline = twa[j] <= 60 and i >= 1 and col.size >= 2 and bool(np.all(np.diff(col) < 0))
        if (twa[j] <= 55 and np.any(noeq[i:min(nt, i + 7), j])) or decline:
            out["close_hauled_edge"].append((i, j))
            continue
        nbs = [(i, j)] + [(a, b) for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
                          if 0 <= a < nt and 0 <= b < na]
        lim = any(spin[a, b] and heel[a, b] >= 20.4 for a, b in nbs)
        change = any(best[a, b] != best[i, j] and best[a, b] >= 0 for a, b in nbs[1:])
        if lim or change:
            out["spinnaker_heel_limit"].append((i, j))
            continue
        out["steep_change" if _monotone(s, k, i, j) else "unexplained"].append((i, j))
    return {c: len(v) for c, v in out.items()} | {"unexplained_points": out["unexplained"]}


def dense(boat_file: Path, step: float) -> dict[str, object]:
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.model import BoatForces

    tws = np.arange(4.0, 30.0 + 1e-9, step)
    twa = np.arange(30.0, 180.0 + 1e-9, step)
    model = BoatForces(load_boat(boat_file))
    t0 = time.perf_counter()
    p = _solve(model, tws, twa, "orc")
    wall = time.perf_counter() - t0
    h = holes(p.speed_kn, step)
    nc = [(float(tws[i]), float(twa[j]), p.status[i][j]) for i, j in
          np.argwhere(~p.converged)]
    names = list(p.sail_sets)
    kinds = dict(zip(model.sail_sets, model.kinds, strict=True))
    best = np.array([[names.index(x) if x else -1 for x in row] for row in p.sail])
    spin = np.array([[bool(x) and kinds.get(x) in ("spinnaker", "flying") for x in row]
                     for row in p.sail])
    noeq = np.array([[st == "no_equilibrium" for st in row] for row in p.status])
    cls = classify_holes(h, p.speed_kn, twa, spin, np.nan_to_num(p.grid["heel_deg"]), best,
                         noeq)
    heel = np.where(p.converged, p.grid["heel_deg"], np.nan)
    pinned = int(np.sum(np.isclose(heel, 20.0, atol=0.01) | np.isclose(heel, 25.0, atol=0.01)))
    bp = np.array(SAIL_BREAKPOINTS_DEG, dtype=float)
    run_awa = np.abs(np.asarray(p.run["awa_deg"], dtype=float))
    at_bp = int(np.sum(np.min(np.abs(run_awa[:, None] - bp[None]), axis=1) < 0.05))
    out = {
        "boat": boat_file.name, "points": int(p.converged.size), "tws_kn": [tws[0], tws[-1], step],
        "twa_deg": [twa[0], twa[-1], step], "not_converged": len(nc) + int(
            (~p.beat_converged).sum() + (~p.run_converged).sum()),
        "not_converged_points": nc[:60], "holes": h["count"], "holes_by_kind": h["by_kind"],
        "hole_points": [(float(tws[i]), float(twa[j])) for i, j in h["points"][:40]],
        "holes_by_cause": {c: v for c, v in cls.items() if c != "unexplained_points"},
        "unexplained_hole_points": [(float(tws[i]), float(twa[j]))
                                    for i, j in cls["unexplained_points"]],
        "heel_at_20_or_25_deg": pinned, "run_awa_at_table_breakpoint": at_bp,
        "not_converged_by_status": {k: sum(1 for x in nc if x[2] == k) for k in
                                    sorted({x[2] for x in nc})},
        "no_equilibrium": [(float(tws[i]), float(twa[j]),
                            float(np.asarray(p.meta["drive_margin"], dtype=float)[i, j]))
                           for i, j in np.argwhere(noeq)],
        "speed_kn": np.round(np.where(p.converged, p.speed_kn, np.nan), 3).tolist(),
        "compute_s": round(float(p.compute_s), 2), "wall_s": round(wall, 2),
    }
    return out


def audit_no_equilibrium(boat_file: Path, points: list[tuple[float, float]],
                         margins: list[float]) -> dict[str, object]:
    """Check every ``no_equilibrium`` label independently of the solver's own search: for
    every sail set, the drive margin (FRA - FRW) / FRW with the roll balanced
    (``vpp.feasibility.heel_balance``) on a brute-force grid of 41 trims (9 FLAT x 5 REEF
    where REEF is free) x 41 speeds (Fn 0.01-0.8). A label holds when no grid cell has a
    positive margin. ``grid_minus_library_margin_max``: how far the library's margin (a
    coarser grid refined by a compass search, only from cells above
    ``feasibility.REFINE_FLOOR``) falls short of the grid's best at worst."""
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.feasibility import heel_balance
    from yachtsim.vpp.grids import _bounds, _equilibrium, default_sail_sets
    from yachtsim.vpp.model import BoatForces
    from yachtsim.vpp.optimise import OBJ_SPEED

    if not points:
        return {"points": 0}
    model = BoatForces(load_boat(boat_file))
    eq = _equilibrium(model, "orc")
    sets = default_sail_sets(model)
    worst, gap = -np.inf, -np.inf
    t0 = time.process_time()
    for (t, a), lib in zip(points, margins, strict=True):
        best = -np.inf
        for si in sets:
            s1 = np.array([si])
            _, lo, hi, free = _bounds(model, s1, np.array([a * DEG]), np.array([OBJ_SPEED]))
            if free[0, 1] and hi[0, 1] > lo[0, 1]:
                g0, g1 = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 1, 5), indexing="ij")
                q0, q1 = g0.ravel(), g1.ravel()
            else:
                q0, q1 = np.linspace(0, 1, 41), np.ones(41)
            v = np.linspace(0.025, 2.0, 41) * eq.v_scale
            k = np.repeat(np.arange(q0.size), v.size)
            c = np.stack([lo[0, 0] + q0[k] * (hi[0, 0] - lo[0, 0]),
                          lo[0, 1] + q1[k] * (hi[0, 1] - lo[0, 1]), np.full(k.size, hi[0, 2]),
                          np.full(k.size, a * DEG)], axis=1)
            _, surge, found = heel_balance(eq, c, np.full(k.size, si), np.full(k.size, t * KN),
                                           np.tile(v, q0.size))
            best = max(best, float(np.max(np.where(found, surge, -np.inf))))
        worst = max(worst, best)
        gap = max(gap, best - lib)
    return {"points": len(points), "largest_grid_margin": worst,
            "grid_minus_library_margin_max": gap,
            "labels_confirmed": bool(worst <= 0.0), "cpu_s": round(time.process_time() - t0, 1)}


def audit_crossover(boat_file: Path, tws_kn: tuple[float, ...] = (22.0, 26.0, 30.0),
                    twa_deg: tuple[float, ...] = (120.0, 130.0, 140.0)) -> dict[str, object]:
    """The strong-wind spinnaker-to-jib crossover is the optimiser's optimum, not a search that
    stopped early: every sail set's optimised speed against the best equilibrium of a brute
    force over 16 FLAT x 4 REEF (where free) x 5 crew positions, each solved from a cold and
    a fast start."""
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.equilibrium import CONVERGED
    from yachtsim.vpp.grids import _bounds, _equilibrium, default_sail_sets, solve_points
    from yachtsim.vpp.model import BoatForces
    from yachtsim.vpp.optimise import OBJ_SPEED

    model = BoatForces(load_boat(boat_file))
    eq = _equilibrium(model, "orc")
    sets = default_sail_sets(model)
    rows = []
    for t in tws_kn:
        for a in twa_deg:
            pr = solve_points(model, np.array([t * KN]), np.array([a * DEG]),
                              np.array([OBJ_SPEED]))
            for n, si in enumerate(sets):
                s1 = np.array([si])
                _, lo, hi, free = _bounds(model, s1, np.array([a * DEG]), np.array([OBJ_SPEED]))
                f = np.linspace(lo[0, 0], hi[0, 0], 16)
                r = np.linspace(lo[0, 1], hi[0, 1], 4) if free[0, 1] else hi[0, 1:2]
                cr = np.linspace(lo[0, 2], hi[0, 2], 5)
                g = np.stack(np.meshgrid(f, r, cr, indexing="ij"), -1).reshape(-1, 3)
                c = np.concatenate([g, np.full((g.shape[0], 1), a * DEG)], axis=1)
                ss, tw = np.full(c.shape[0], si), np.full(c.shape[0], t * KN)
                vb = -1.0
                for fast in (False, True):
                    sol = eq.solve(eq.initial_guess(c, tw, fast=fast), c, ss, tw, max_iter=60)
                    vb = max(vb, float(np.max(np.where(sol.status == CONVERGED, sol.x[:, 0],
                                                       -1.0))))
                vo = pr.per_set["speed_ms"][0, n]
                st = int(pr.per_set["status"][0, n])
                if vb > 0 and st != 4:  # 4: skipped (far below the best set)
                    rows.append((t, a, model.sail_sets[si], round(vo / KN, 3), round(vb / KN, 3)))
    short = [r for r in rows if r[3] < r[4] * (1 - 2e-3)]
    return {"sets_checked": len(rows), "optimiser_below_brute_force_by_0.2pct": short,
            "rows": rows}


def orc_certificate_shape(boat_file: Path) -> dict[str, object]:
    """The YD-41 (ORC sea, default grid) against the one ORC VPP polar the doc prints, Table
    8.1 (the certificate of an unnamed boat of similar beat and run VMG): speed at each TWA
    over the speed at 52 deg, ours over the certificate's, per TWS. NOT a reference for the
    YD-41 (another boat); a check that the reaching-to-beating shape of our ORC model is the
    ORC VPP's: a 13-17 % reaching deficit of the model itself would show here."""
    cert = np.array([
        [6.20, 7.32, 7.87, 8.08, 8.19, 8.25, 8.39], [6.58, 7.64, 8.10, 8.31, 8.42, 8.49, 8.62],
        [6.91, 7.87, 8.29, 8.55, 8.75, 8.88, 9.03], [7.11, 8.07, 8.50, 8.80, 9.08, 9.28, 9.64],
        [6.87, 7.95, 8.46, 8.87, 9.33, 9.78, 10.55], [6.50, 7.73, 8.36, 8.80, 9.29, 9.75, 10.72],
        [5.77, 7.09, 7.99, 8.48, 8.91, 9.44, 10.69], [4.85, 6.01, 7.10, 7.94, 8.42, 8.83, 9.85]]).T
    beat = np.array([4.06, 4.88, 5.38, 5.64, 5.77, 5.87, 5.98])
    run = np.array([4.20, 5.21, 6.14, 6.94, 7.58, 8.17, 8.99])
    p = _solve(str(boat_file), (6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0),
               (52.0, 60.0, 75.0, 90.0, 110.0, 120.0, 135.0, 150.0), "orc")
    ratio = (p.speed_kn / p.speed_kn[:, :1]) / (cert / cert[:, :1]) - 1.0
    return {"twa_deg": [52, 60, 75, 90, 110, 120, 135, 150], "tws_kn": [6, 8, 10, 12, 14, 16, 20],
            "shape_pct": np.round(100 * ratio, 1).tolist(),
            "speed_pct": np.round(100 * (p.speed_kn / cert - 1.0), 1).tolist(),
            "beat_vmg_pct": np.round(100 * (np.array(p.beat["vmg_kn"]) / beat - 1), 1).tolist(),
            "run_vmg_pct": np.round(100 * (np.array(p.run["vmg_kn"]) / run - 1), 1).tolist(),
            "reach_90_110_shape_pct_6_12kn": [
                float(np.min(100 * ratio[:4, 3:5])), float(np.max(100 * ratio[:4, 3:5]))]}


def reaching(boat_file: Path) -> dict[str, object]:
    """YD-41 flat water, TWA 90 / 110 at 8 / 12 / 16 kn, and what each open reading or
    modelling choice of the ORC text moves there (percent of the speed)."""
    import dataclasses

    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp import equilibrium as E
    from yachtsim.vpp.model import BoatForces

    boat = load_boat(boat_file)
    tws, twa = (8.0, 12.0, 16.0), (90.0, 110.0)

    def run(b=boat, patch=None):
        m = BoatForces(b, sea="flat")
        if patch is not None:
            patch(m)
        return _solve(m, tws, twa, "flat")

    base = run()
    out = {"tws_kn": list(tws), "twa_deg": list(twa),
           "speed_kn": np.round(base.speed_kn, 2).tolist(), "sail": base.sail,
           "heel_deg": np.round(base.grid["heel_deg"], 1).tolist(),
           "flat": np.round(base.grid["flat"], 2).tolist(), "variants_pct": {}}

    def heff(m):  # eq. 5.44 with b_max = P + BAS (above the sheer): heff x (b + HBI) / b
        a = m.aero
        b = a.p_m + a.bas_m
        a.heff_spi_m[:] = a.heff_spi_m * (b + a.hbi_m) / b

    def reef(m):  # 5.2.3 minimum REEF read as 0.85 x default area / spinnaker area
        info = {x["name"]: x for x in m.aero.info["sails"] if "area_default_m2" in x}
        for i, n in enumerate(m.sail_sets):
            sail = info.get(n.split("+", 1)[-1])
            if sail and m.kinds[i] == "spinnaker":
                m.reef_min[i] = 0.85 * sail["area_default_m2"] / sail["area_m2"]

    def no_windage(elements):
        def patch(m):  # Table 5.10 elements switched off (what the ORC windage costs)
            from yachtsim.forces.aero.windage import ELEMENTS
            for e in elements:
                k = ELEMENTS.index(e)
                m.aero.windage.cd_front[k] = 0.0
                m.aero.windage.cd_side[k] = 0.0
        return patch

    variants = [("5.44 b_max = P + BAS", boat, heff), ("REEF_MIN 0.85 default / area", boat,
                                                          reef),
                ("no hull windage (Table 5.10)", boat, no_windage(("hull",))),
                ("no windage at all (Table 5.10)", boat, no_windage(
                    ("hull", "mast_sail", "mast_bare", "rigging", "crew")))]
    sp = boat.spinnakers[0] if boat.spinnakers else None
    if sp is not None and sp.area_m2 is not None:
        # the same area in ORC's default proportions, SHW = 0.75 SFL (eqs. 5.15-5.17):
        # SL = 0.95 sqrt(ISP^2 + J^2), area = SL (SFL + 4 SHW) / 6 = SL SFL 4 / 6
        rig = boat.rig
        sl = 0.95 * math.hypot(rig.isp_m or rig.i_m, rig.j_m)
        sfl = 1.5 * sp.area_m2 / sl
        variants += [
            ("the asym also as a flying headsail (SHW/SFL 0.75)", dataclasses.replace(
                boat, spinnakers=(dataclasses.replace(sp, area_m2=None, slu_m=sl, sle_m=sl,
                                                      sfl_m=sfl, shw_m=0.75 * sfl),)), None),
            ("asym on a pole (Table 5.8)", dataclasses.replace(
                boat, spinnakers=(dataclasses.replace(sp, type="asymmetric_pole"),)), None),
            ("symmetric (Table 5.6)", dataclasses.replace(
                boat, spinnakers=(dataclasses.replace(sp, type="symmetric"),)), None)]
    for name, b, patch in variants:
        out["variants_pct"][name] = np.round(100 * (run(b, patch).speed_kn / base.speed_kn - 1),
                                             1).tolist()
    orig = E.spinnaker_heel_penalty_N
    try:
        E.spinnaker_heel_penalty_N = lambda h, d: 0.0 * np.asarray(h)
        out["variants_pct"]["no spinnaker heel limit"] = np.round(
            100 * (run().speed_kn / base.speed_kn - 1), 1).tolist()
    finally:
        E.spinnaker_heel_penalty_N = orig
    return out


def sysser() -> dict[str, object]:
    """Total resistance of the residuary routes against the Sysser 01 tank (upright)."""
    from yachtsim.forces.boat.derive import area_curve_exponent, lsm_closed_form
    from yachtsim.forces.hydro import dsyhs, residuary

    d = np.loadtxt(ROOT / "tests/data/sysser01_towing_tank_upright.csv", delimiter=",",
                   skiprows=3)
    v, r_meas = d[:, 0], d[:, 1]
    lwl, bwl, tc, vol, wsa, cp, cm = 1.6, 0.5072, 0.12704, 0.0376136, 0.642534, 0.5644135, 0.646
    rho, nu, g = 999.1, 1.1386e-6, 9.80665  # fresh water, 15 deg C
    hull = dsyhs.DsyhsHull(lwl_m=lwl, bwl_m=bwl, tc_m=tc, volume_m3=vol, wetted_area_m2=wsa,
                           awp_m2=0.558566, lcb_fpp_m=0.53664 * lwl, lcf_fpp_m=0.55328 * lwl,
                           cp=cp, cm=cm)
    # ORC route with the main-dimension hull parameters of forces.boat.derive
    n = area_curve_exponent(cp)
    lsm1 = 1.055 * lsm_closed_form(lwl, n, 0.3)
    lsm4, lsm6 = 1.05 * lsm1, 1.02 * lsm1
    lsm0 = 1.01 * lsm_closed_form(lwl, n, 0.25)
    ams2 = cm * bwl * tc * math.exp(-10.0 * 0.42 * tc / lsm0)
    b_eff = 1.09 * bwl
    btr = b_eff / (2.07 * ams2 / b_eff)
    fn1 = v / np.sqrt(g * lsm1)
    length = residuary.composite_length(fn1, lsm1, lsm4, lsm6)
    rr = residuary.rr_surface_value(v / np.sqrt(g * length), length / vol ** (1 / 3), btr) \
        * vol * rho * 9.81 / 1000.0
    re = 0.85 * v * lsm1 / nu
    rv = 0.5 * rho * v * v * wsa * 0.066 / (np.log10(re) - 2.03) ** 2 * 1.05  # ORC 6.2
    routes = {"orc": rv + rr}
    for m in ("2008", "1998"):
        routes[f"dsyhs{m}"] = dsyhs.bare_hull_resistance(v, hull, m, rho=rho, nu=nu)[0]
    fn = v / np.sqrt(g * lwl)
    err = {k: np.round(100.0 * (x / r_meas - 1.0), 1).tolist() for k, x in routes.items()}
    sel = fn >= 0.149
    return {"fn_lwl": np.round(fn, 3).tolist(), "error_pct": err,
            "max_abs_error_pct_fn_0.15_0.60": {k: float(np.max(np.abs(np.array(e)[sel])))
                                               for k, e in err.items()},
            "orc_inputs": {"lsm1_m": lsm1, "lsm4_m": lsm4, "lsm6_m": lsm6, "btr": btr,
                           "lvr": lsm1 / vol ** (1 / 3)}}


def yd41_flat() -> dict[str, object]:
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.model import BoatForces

    ref_file = ROOT / "benchmarks" / "data" / "yd41_flat_reference.json"
    ref = json.loads(ref_file.read_text()) if ref_file.exists() else None
    tws = np.array([6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0])
    twa = np.array(ref["twa_deg"] if ref else np.arange(36.0, 181.0, 4.5))
    model = BoatForces(load_boat(ROOT / "scenarios/boats/yd41.toml"))
    out: dict[str, object] = {}
    for sea in ("flat", "orc"):
        p = _solve(model, tws, twa, sea)
        out[sea] = {"beat_vmg_kn": np.round(p.beat["vmg_kn"], 3).tolist(),
                    "beat_angle_deg": np.round(p.beat["angle_deg"], 1).tolist(),
                    "run_vmg_kn": np.round(p.run["vmg_kn"], 3).tolist(),
                    "run_angle_deg": np.round(p.run["angle_deg"], 1).tolist(),
                    "heel_beat_deg": np.round(p.beat["heel_deg"], 1).tolist(),
                    "not_converged": p.n_not_converged}
        if ref and sea == "flat":
            r = np.array(ref["speed_kn"], dtype=float)
            e = p.speed_kn / r - 1.0
            ok = np.isfinite(e)
            out["vs_reference"] = {
                "rms_pct": round(float(100 * np.sqrt(np.mean(e[ok] ** 2))), 2),
                "bias_pct": round(float(100 * np.mean(e[ok])), 2),
                "beat_vmg_pct": np.round(100 * (p.beat["vmg_kn"] / np.array(
                    ref["beat_vmg_kn"]) - 1.0), 1).tolist(),
                "reach_88_117_pct": round(float(100 * np.nanmean(
                    e[:, (twa >= 88) & (twa <= 117)])), 1),
                "reference": ref.get("source", "")}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--boats", default="yd41,orc40,sportboat")
    ap.add_argument("--quick", action="store_true", help="dense grid every 2 kn x 2 deg")
    ap.add_argument("--skip-dense", action="store_true")
    ap.add_argument("--audit", action="store_true",
                    help="also check every no_equilibrium label and the strong-wind crossover "
                         "by brute force (slow)")
    ap.add_argument("--out", default=None, help="also write the JSON to this file")
    args = ap.parse_args()
    res: dict[str, object] = {"date": time.strftime("%Y-%m-%d")}
    res["sysser01"] = sysser()
    res["yd41_flat"] = yd41_flat()
    yd41 = ROOT / "scenarios/boats/yd41.toml"
    res["yd41_reaching"] = reaching(yd41)
    res["yd41_vs_orc_table_8_1"] = orc_certificate_shape(yd41)
    if not args.skip_dense:
        step = 2.0 if args.quick else 1.0
        res["dense"] = [dense(ROOT / "scenarios/boats" / BOATS[b], step)
                        for b in args.boats.split(",")]
        if args.audit:
            for d, b in zip(res["dense"], args.boats.split(","), strict=True):
                f = ROOT / "scenarios/boats" / BOATS[b]
                ne = d["no_equilibrium"]
                d["audit_no_equilibrium"] = audit_no_equilibrium(
                    f, [(t, a) for t, a, _ in ne], [m for _, _, m in ne])
                d["audit_crossover"] = audit_crossover(f)
    text = json.dumps(res, default=float).replace("NaN", "null")
    if args.out:
        Path(args.out).write_text(text + "\n")
    if args.json:
        print(text)
        return 0
    s = res["sysser01"]
    print("Sysser 01 total resistance, error % per Fn(LWL):", s["fn_lwl"])
    for k, e in s["error_pct"].items():
        print(f"  {k:10s}", e)
    y = res["yd41_flat"]
    for sea in ("flat", "orc"):
        print(f"YD-41 {sea:4s} beat VMG", y[sea]["beat_vmg_kn"], "at", y[sea]["beat_angle_deg"])
        print(f"YD-41 {sea:4s} run  VMG", y[sea]["run_vmg_kn"], "at", y[sea]["run_angle_deg"])
    if "vs_reference" in y:
        print("YD-41 flat vs reference:", y["vs_reference"])
    r = res["yd41_reaching"]
    print("YD-41 flat reaching, TWA", r["twa_deg"], "at TWS", r["tws_kn"], ":", r["speed_kn"])
    for k, v in r["variants_pct"].items():
        print(f"   {k:50s} {v} %")
    c = res["yd41_vs_orc_table_8_1"]
    print("YD-41 vs ORC Table 8.1 (another boat), speed/speed(52) ratio - 1 %, rows TWS:")
    for t, row in zip(c["tws_kn"], c["shape_pct"], strict=True):
        print(f"   {t:4.0f} kn", row)
    for d in res.get("dense", []):
        print(f"{d['boat']}: {d['points']} points, not converged {d['not_converged']}, "
              f"holes {d['holes']} {d['holes_by_cause']}, heel at 20/25 deg "
              f"{d['heel_at_20_or_25_deg']}, run AWA at a table breakpoint "
              f"{d['run_awa_at_table_breakpoint']}, compute {d['compute_s']} s")
        if d["unexplained_hole_points"]:
            print("   unexplained holes (TWS, TWA):", d["unexplained_hole_points"][:20])
        for key in ("audit_no_equilibrium", "audit_crossover"):
            if key in d:
                print(f"   {key}:", {k: v for k, v in d[key].items() if k != "rows"})
        if d["hole_points"]:
            print("   holes (TWS, TWA):", d["hole_points"][:12])
        if d["not_converged_points"]:
            print("   not converged:", d["not_converged_points"][:12])
    return 0


if __name__ == "__main__":
    sys.exit(main())
