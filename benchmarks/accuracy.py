"""Benchmark: VPP fidelity figures (issue 14).

    python benchmarks/accuracy.py [--json] [--boats yd41,orc40,sportboat] [--quick]
                                  [--skip-dense] [--out FILE.json]

* **Dense grid** (TWS 4-30 kn by 1 kn x TWA 30-180 deg by 1 deg, orc mode, ORC sea) of each
  shipped boat: non-converged points and "holes". A hole is a converged point that
  - dips along TWA: more than 1 % below the mean of its two 1-deg neighbours, or
  - dips along TWS: more than 1.5 % below the mean of its two 1-kn neighbours, or
  - jumps: an isolated step of more than 3 % from a 1-deg neighbour (2.5 times the
    neighbouring steps), or loses more than 2 % when the wind rises by 1 kn.
  Also the optima at table breakpoints: beat / run optimum angles and the AWA of the run
  optimum within 0.05 deg of a breakpoint of the sail tables (a C1 model has no reason to
  put them there), and heels within 0.01 deg of 20.0 / 25.0 deg.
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
            "by_kind": {k: int(v.sum()) for k, v in kinds.items()}}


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
        "heel_at_20_or_25_deg": pinned, "run_awa_at_table_breakpoint": at_bp,
        "not_converged_by_status": {k: sum(1 for x in nc if x[2] == k) for k in
                                    sorted({x[2] for x in nc})},
        "speed_kn": np.round(np.where(p.converged, p.speed_kn, np.nan), 3).tolist(),
        "compute_s": round(float(p.compute_s), 2), "wall_s": round(wall, 2),
    }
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
    ap.add_argument("--out", default=None, help="also write the JSON to this file")
    args = ap.parse_args()
    res: dict[str, object] = {"date": time.strftime("%Y-%m-%d")}
    res["sysser01"] = sysser()
    res["yd41_flat"] = yd41_flat()
    if not args.skip_dense:
        step = 2.0 if args.quick else 1.0
        res["dense"] = [dense(ROOT / "scenarios/boats" / BOATS[b], step)
                        for b in args.boats.split(",")]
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
    for d in res.get("dense", []):
        print(f"{d['boat']}: {d['points']} points, not converged {d['not_converged']}, "
              f"holes {d['holes']}, heel at 20/25 deg {d['heel_at_20_or_25_deg']}, run AWA at a "
              f"table breakpoint {d['run_awa_at_table_breakpoint']}, compute {d['compute_s']} s")
        if d["hole_points"]:
            print("   holes (TWS, TWA):", d["hole_points"][:12])
        if d["not_converged_points"]:
            print("   not converged:", d["not_converged_points"][:12])
    return 0


if __name__ == "__main__":
    sys.exit(main())
