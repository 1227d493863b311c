"""Handicaps from a polar (ORC chapter 8; DA 3.6; non-manual power 3.7).

Works on any :class:`vpp.polar.Polar` (solved or loaded from our JSON). All time allowances
are in s/NM; ``None`` / NaN propagate (a non-converged point never becomes a number).

* Time allowance TA = 3600 / v (ORC 8.1.2), for every (TWS, TWA) and the beat / run VMG.
* Windward/leeward course: 50 % beat VMG + 50 % run VMG, TA = (TA_beat + TA_run) / 2
  (this reproduces Table 8.2: 6 kn (886.1 + 857.7) / 2 = 871.9).
* All purpose (circular random) course: the boat sails round a circular island, so the
  course direction relative to the wind is uniform over 0..180 deg; the time per mile is
  the average over course angles of 1 / VMC, with VMC from the splined polar (cubic spline,
  not-a-knot, zero slope at 180 deg where the polar is symmetric, through the beat point, the
  converged TWA points and the run point, in boat speed vs TWA): tacking below the beat angle
  (VMC = VMG_beat / cos(course)), gybing beyond the run angle (VMC = VMG_run / |cos(course)|).
  This is our reading of 8.1.2; it reproduces Table 8.2's all-purpose row from Tables
  8.1-8.2 within 0.13 s/NM at 6-14 kn (663.6, 554.7, 501.3, 472.6, 454.3 vs 663.6, 554.7,
  501.3, 472.7, 454.4) and within 1.2 s/NM at 16-20 kn (440.1, 417.8 vs 438.9, 416.9), where
  the certificate VPP had its 165 / 180 deg points.
* Wind averaging (8.1.2, used for GPH only): weights 1.79, 4.89, 11.73, 19.8, 23.58, 19.8,
  11.73, 4.89, 1.79 % over TWS - 8 ... TWS + 8 kn in 2 kn steps, applied to the course
  speed 3600 / TA (linear in TWS, to 0 at 0 kn below the polar's range, held above it; the
  doc does not say how it extrapolates: this is our choice).
* GPH (8.2): "the average of the time allowances of 8 and 12 knots true wind speed for the
  all purpose course" (with the wind averaging), as the doc words it.
* Time on distance (8.2.1): weighted average over TWS 6..20 with weights 5/10/20/30/20/10/5 %
  of the course TA (Table 8.3: W/L 601.8, AP 486.3 from Table 8.2). Time on time 600 / ToD.
  Polars without the seven standard wind speeds interpolate their course TA linearly in TWS
  (null outside the solved range).
* Triple numbers (8.2.3, Table 8.4): ToT = 600 / weighted TA for low / medium / high;
  inshore from windward/leeward, offshore from all purpose.
* CDL (8.2.4, eq. 8.5): VMG_UP12 = 3600 / UP12 * 0.5144, RL = VMG^2 / (0.28^2 * 9.81),
  CDL = (IMSL + RL) / 2 with UP12 the beat TA at 12 kn.
* Dynamic allowance (3.6, eq. 3.13-3.15) and non-manual power (3.7, eq. 3.16) are applied to
  the speeds before everything else when the polar's ``handicap_inputs`` declare them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.vpp.polar import Polar

Arr = NDArray[np.float64]

STANDARD_TWS_KN = (6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0)
TOD_WEIGHTS = (0.05, 0.10, 0.20, 0.30, 0.20, 0.10, 0.05)
TRIPLE_WEIGHTS = {  # Table 8.4 (fractions of the seven standard wind speeds)
    "low": (0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
    "medium": (0.0, 1.0 / 12.0, 1.0 / 3.0, 1.0 / 3.0, 0.25, 0.0, 0.0),
    "high": (0.0, 0.0, 0.0, 0.0, 0.25, 0.375, 0.375),
}
WIND_AVG_OFFSETS_KN = (-8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0, 8.0)
WIND_AVG_WEIGHTS = (0.0179, 0.0489, 0.1173, 0.198, 0.2358, 0.198, 0.1173, 0.0489, 0.0179)
CDL_FROUDE = 0.28
KNOT_MS_CDL = 0.5144  # the doc's knot in m/s for eq. 8.5
G_CDL = 9.81

# ORC 3.6.1, eq. 3.13: (racer_slope, racer_incpt, cruiser_slope, cruiser_incpt, max credit)
DA_TABLE = {
    "btgsa_vol": (0.620, 19.0, 0.392, 15.238, 0.0075),
    "runsa_vol": (1.000, 32.0, 0.727, 25.093, 0.0030),
    "btgsa_ws": (0.058, 2.39, 0.0294, 2.38, 0.0075),
    "runsa_ws": (0.089, 4.10, 0.059, 3.924, 0.0030),
    "l_vol": (0.062, 4.45, 0.055, 3.985, 0.0030),
}
# ORC Table 3.1: pw by division and use of non-manual power
NMP_PW = {"performance": {"rig": 0.50, "sheets": 0.50, "all": 1.00},
          "cruiser_racer": {"rig": 0.25, "sheets": 0.75, "all": 1.00}}


def ta(v_kn: Any) -> Arr:
    """Time allowance 3600 / v in s/NM (ORC 8.1.2); NaN where v is missing or <= 0."""
    v = np.asarray(v_kn, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isfinite(v) & (v > 0), 3600.0 / v, np.nan)


def windward_leeward(beat_vmg_kn: Any, run_vmg_kn: Any) -> Arr:
    return 0.5 * (ta(beat_vmg_kn) + ta(run_vmg_kn))


def all_purpose(twa_deg: Any, speed_kn: Any, beat_angle_deg: Any, beat_vmg_kn: Any,
                run_angle_deg: Any, run_vmg_kn: Any, step_deg: float = 0.1) -> Arr:
    """All-purpose (circular random) course TA per TWS (see the module docstring)."""
    twa = np.asarray(twa_deg, dtype=float)
    sp = np.atleast_2d(np.asarray(speed_kn, dtype=float))
    ba, bv = np.atleast_1d(beat_angle_deg).astype(float), np.atleast_1d(beat_vmg_kn).astype(float)
    ra, rv = np.atleast_1d(run_angle_deg).astype(float), np.atleast_1d(run_vmg_kn).astype(float)
    th = np.arange(0.0, 180.0 + 0.5 * step_deg, step_deg)
    out = np.full(sp.shape[0], np.nan)
    for i in range(sp.shape[0]):  # one spline per wind speed (7 rows): not a hot path
        if not all(np.isfinite(v) for v in (ba[i], bv[i], ra[i], rv[i])) or bv[i] <= 0 \
                or rv[i] <= 0:
            continue
        keep = np.isfinite(sp[i]) & (twa > ba[i] + 1e-6) & (twa < ra[i] - 1e-6)
        a = np.r_[ba[i], twa[keep], ra[i]]
        v = np.r_[bv[i] / math.cos(math.radians(ba[i])), sp[i][keep],
                  rv[i] / abs(math.cos(math.radians(ra[i])))] if ra[i] < 180 - 1e-9 else \
            np.r_[bv[i] / math.cos(math.radians(ba[i])), sp[i][keep], rv[i]]
        if a.size < 2:
            continue
        f = _spline(a, v)
        vmc = np.empty_like(th)
        up = th < ba[i]
        dn = th > ra[i]
        mid = ~(up | dn)
        vmc[up] = bv[i] / np.cos(np.radians(th[up]))
        vmc[dn] = rv[i] / np.abs(np.cos(np.radians(th[dn])))
        vmc[mid] = f(th[mid])
        if np.any(vmc <= 0):
            continue
        out[i] = np.trapezoid(3600.0 / vmc, th) / 180.0
    return out


def _spline(a: Arr, v: Arr) -> Any:
    """Cubic spline of boat speed vs TWA (not-a-knot; zero slope at 180 deg, where the polar
    is symmetric); linear through fewer than 4 points. Used for the chapter-8 all-purpose
    integral only, because it reproduces ORC Table 8.2 (0.13 s/NM at 6-14 kn, where the
    display rule :func:`vpp.vmc.polar_curve`, PCHIP, gives 0.20 s/NM); plots, VMC and router
    tables use ``polar_curve``."""
    from scipy.interpolate import CubicSpline

    if a.size < 4:
        return lambda x: np.interp(x, a, v)
    if a[-1] >= 180.0 - 1e-9:
        return CubicSpline(a, v, bc_type=("not-a-knot", (1, 0.0)))
    return CubicSpline(a, v)


def interp_tws(tws_kn: Any, values: Any, at_kn: Any, hold: bool = False) -> Arr:
    """Linear interpolation of per-TWS values; NaN outside the range unless ``hold``."""
    x = np.asarray(tws_kn, dtype=float)
    y = np.asarray(values, dtype=float)
    q = np.asarray(at_kn, dtype=float)
    ok = np.isfinite(y)
    if ok.sum() == 0:
        return np.full(q.shape, np.nan)
    xo, yo = x[ok], y[ok]
    order = np.argsort(xo)
    xo, yo = xo[order], yo[order]
    r = np.interp(q, xo, yo)
    if not hold:
        r = np.where((q < xo[0] - 1e-9) | (q > xo[-1] + 1e-9), np.nan, r)
        # a gap of missing values inside the range also gives NaN
        exact = np.isin(q, x[~ok])
        r = np.where(exact, np.nan, r)
    return r


def wind_average(tws_kn: Any, ta_values: Any, at_kn: Any) -> Arr:
    """Wind-averaged TA at ``at_kn`` (ORC 8.1.2 weights over TWS - 8 ... TWS + 8 kn).

    The average is taken over the course SPEED 3600 / TA (a time allowance at 0 kn is
    infinite): speed interpolated linearly in TWS, going linearly to 0 at TWS 0 below the
    polar's range and held beyond its top; the result is returned as 3600 / mean speed.
    """
    x = np.asarray(tws_kn, dtype=float)
    v = ta(ta_values)  # course speed in kn, 3600 / TA (NaN kept)
    ok = np.isfinite(v)
    if ok.sum() == 0:
        return np.full(np.shape(at_kn), np.nan)
    xs = np.r_[0.0, x[ok]]
    vs = np.r_[0.0, v[ok]]
    order = np.argsort(xs)
    q = np.asarray(at_kn, dtype=float)[..., None] + np.asarray(WIND_AVG_OFFSETS_KN)
    vq = np.interp(np.maximum(q, 0.0), xs[order], vs[order])
    return ta(np.sum(vq * np.asarray(WIND_AVG_WEIGHTS), axis=-1))


def weighted(tws_kn: Any, course_ta: Any, weights: Any) -> float:
    """Weighted average of a course TA over the standard wind speeds (ToD, triple number)."""
    w = np.asarray(weights, dtype=float)
    vals = interp_tws(tws_kn, course_ta, STANDARD_TWS_KN)
    use = w > 0
    if not np.all(np.isfinite(vals[use])):
        return float("nan")
    return float(np.sum(vals[use] * w[use]) / np.sum(w[use]))


def cdl_m(up12_s_per_nm: float, imsl_m: float) -> dict[str, float]:
    """Class division length, ORC eq. 8.5."""
    vmg = 3600.0 / up12_s_per_nm * KNOT_MS_CDL
    rl = vmg**2 / (CDL_FROUDE**2 * G_CDL)
    return {"vmg_up12_ms": vmg, "rated_length_m": rl, "cdl_m": 0.5 * (imsl_m + rl)}


# ---------------------------------------------------------------------------------------------
# Dynamic allowance and non-manual power
# ---------------------------------------------------------------------------------------------
def da_credit(ratio: str, value: float, imsl_m: float) -> float:
    """One DA credit (fraction), ORC eq. 3.13, clipped to [0, max credit]."""
    rs, ri, cs, ci, cmax = DA_TABLE[ratio]
    c = cmax * (rs * imsl_m + ri - value) / ((rs - cs) * imsl_m + (ri - ci))
    return float(min(max(c, 0.0), cmax))


def da_matrix(hin: dict[str, Any], tws_kn: Arr, twa_deg: Arr, beat_angle_deg: Arr,
              run_angle_deg: Arr) -> tuple[Arr, Arr, Arr, dict[str, float]]:
    """DA credit fractions for the grid (n_tws, n_twa), the beat and the run (n_tws,).

    Beating credit (eq. 3.14) = C(btgsa/ws) (20 - TWS) / 14 + C(bsa/vol) TWS / 20, full at the
    beat VMG falling linearly to 0 at TWA 70; running credit (eq. 3.15, its product sign
    read as a sum like 3.14) = C(runsa/ws) (20 - TWS) / 14 + C(dsa/vol) TWS / 20, full at the
    run VMG falling to 0 at TWA 90; the L/vol credit applies everywhere.
    """
    L = float(hin["imsl_m"])
    vol = float(hin["volume_m3"])
    ws = float(hin["wetted_area_m2"])
    btg = float(hin["upwind_sail_area_m2"])
    run = float(hin["downwind_sail_area_m2"])
    bsa = float(hin.get("main_foretriangle_area_m2", btg))
    dsa = float(hin.get("downwind_volume_sail_area_m2", run))
    v23 = vol ** (2.0 / 3.0)
    cr = {
        "btgsa_ws": da_credit("btgsa_ws", btg / ws, L),
        "bsa_vol": da_credit("btgsa_vol", bsa / v23, L),
        "runsa_ws": da_credit("runsa_ws", run / ws, L),
        "dsa_vol": da_credit("runsa_vol", dsa / v23, L),
        "l_vol": da_credit("l_vol", L / vol ** (1.0 / 3.0), L),
    }
    t = np.clip(np.asarray(tws_kn, dtype=float), 6.0, 20.0)
    beat_c = cr["btgsa_ws"] * (20.0 - t) / 14.0 + cr["bsa_vol"] * t / 20.0
    run_c = cr["runsa_ws"] * (20.0 - t) / 14.0 + cr["dsa_vol"] * t / 20.0
    a = np.asarray(twa_deg, dtype=float)[None, :]
    ba = np.asarray(beat_angle_deg, dtype=float)[:, None]
    ra = np.asarray(run_angle_deg, dtype=float)[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        fb = np.clip((70.0 - a) / np.maximum(70.0 - np.nan_to_num(ba, nan=40.0), 1e-6), 0, 1)
        fr = np.clip((a - 90.0) / np.maximum(np.nan_to_num(ra, nan=170.0) - 90.0, 1e-6), 0, 1)
    grid = beat_c[:, None] * fb + run_c[:, None] * fr + cr["l_vol"]
    return grid, beat_c + cr["l_vol"], run_c + cr["l_vol"], cr


def nmp_factor_pct(hin: dict[str, Any]) -> float:
    """Non-manual power penalty in %, ORC eq. 3.16 with Table 3.1."""
    use = hin.get("non_manual_power")
    if not use:
        return 0.0
    div = str(hin.get("division", "performance"))
    pw = NMP_PW.get(div, NMP_PW["performance"]).get(str(use), 0.0)
    cw = float(hin.get("crew_weight_kg") or 0.0)
    cwd = float(hin.get("default_crew_weight_kg") or cw or 1.0)
    return 0.5 * pw * min(cw / cwd, 1.0) ** 2


# ---------------------------------------------------------------------------------------------
def compute_handicaps(p: Polar, apply_corrections: bool = True) -> dict[str, Any]:
    """Every chapter-8 figure from a polar (the ``yachtsim handicap --json`` object)."""
    tws = np.asarray(p.tws_kn, dtype=float)
    twa = np.asarray(p.twa_deg, dtype=float)
    speed = np.where(p.converged, p.speed_kn, np.nan)
    bang = np.where(p.beat_converged, p.beat["angle_deg"], np.nan)
    bvmg = np.where(p.beat_converged, p.beat["vmg_kn"], np.nan)
    rang = np.where(p.run_converged, p.run["angle_deg"], np.nan)
    rvmg = np.where(p.run_converged, p.run["vmg_kn"], np.nan)
    hin = dict(p.meta.get("handicap_inputs") or {})
    notes: list[str] = []
    da_pct = None
    nmp_pct = 0.0
    base_gph = None
    if apply_corrections and hin:
        if hin.get("non_manual_power"):
            nmp_pct = nmp_factor_pct(hin)
            k = 1.0 + nmp_pct / 100.0
            speed, bvmg, rvmg = speed * k, bvmg * k, rvmg * k
            notes.append(f"non-manual power ({hin['non_manual_power']}): speeds x {k:.5f}")
        if hin.get("dynamic_allowance"):
            base_gph = _gph(tws, twa, speed, bang, bvmg, rang, rvmg)
            g, b, r, cr = da_matrix(hin, tws, twa, bang, rang)
            speed, bvmg, rvmg = speed / (1 + g), bvmg / (1 + b), rvmg / (1 + r)
            notes.append("dynamic allowance applied (credits " + ", ".join(
                f"{k} {100 * v:.3f} %" for k, v in cr.items()) + ")")
    ta_grid = ta(speed)
    ta_beat, ta_run = ta(bvmg), ta(rvmg)
    wl = windward_leeward(bvmg, rvmg)
    ap = all_purpose(twa, speed, bang, bvmg, rang, rvmg)
    gph = _gph(tws, twa, speed, bang, bvmg, rang, rvmg, ap=ap)
    if base_gph is not None and math.isfinite(base_gph) and math.isfinite(gph):
        da_pct = 100.0 * (gph / base_gph - 1.0)
    tod = {"windward_leeward": weighted(tws, wl, TOD_WEIGHTS),
           "all_purpose": weighted(tws, ap, TOD_WEIGHTS)}
    tot = {k: (600.0 / v if math.isfinite(v) else float("nan")) for k, v in tod.items()}
    triple = {}
    for name, course in (("inshore", wl), ("offshore", ap)):
        triple[name] = {}
        for rng, w in TRIPLE_WEIGHTS.items():
            t = weighted(tws, course, w)
            triple[name][rng] = 600.0 / t if math.isfinite(t) else float("nan")
    up12 = float(interp_tws(tws, ta_beat, [12.0])[0])
    out: dict[str, Any] = {
        "boat": p.boat, "tws_kn": tws.tolist(), "twa_deg": twa.tolist(),
        "time_allowance_s_per_nm": ta_grid.tolist(),
        "beat_vmg_s_per_nm": ta_beat.tolist(), "run_vmg_s_per_nm": ta_run.tolist(),
        "windward_leeward_s_per_nm": wl.tolist(), "all_purpose_s_per_nm": ap.tolist(),
        "all_purpose_wind_averaged_s_per_nm": wind_average(tws, ap, tws).tolist()
        if np.any(np.isfinite(ap)) else [float("nan")] * tws.size,
        "gph_s_per_nm": gph, "tod_s_per_nm": tod, "tot": tot, "triple_number": triple,
        "up12_s_per_nm": up12,
        "dynamic_allowance_pct": da_pct, "non_manual_power_pct": nmp_pct if nmp_pct else None,
        "notes": notes,
    }
    imsl = hin.get("imsl_m")
    if imsl is not None and math.isfinite(up12):
        out["cdl"] = cdl_m(up12, float(imsl))
        out["cdl_m"] = out["cdl"]["cdl_m"]
    else:
        out["cdl_m"] = None
    return out


def _gph(tws: Arr, twa: Arr, speed: Arr, bang: Arr, bvmg: Arr, rang: Arr, rvmg: Arr,
         ap: Arr | None = None) -> float:
    if ap is None:
        ap = all_purpose(twa, speed, bang, bvmg, rang, rvmg)
    if not np.any(np.isfinite(ap)) or tws.min() > 8.0 + 1e-9 or tws.max() < 12.0 - 1e-9:
        return float("nan")
    w = wind_average(tws, ap, [8.0, 12.0])
    return float(np.mean(w))


def boat_handicap_inputs(boat: Any, hp: Any, aero: Any = None) -> dict[str, Any]:
    """The declarations and dimensions chapter 8 needs, from a boat (for the polar JSON)."""
    from yachtsim.forces.boat import crew_weight_kg
    from yachtsim.forces.boat.derive import default_crew_weight_kg

    rig = boat.rig
    areas = getattr(aero, "sail_areas_m2", None) if aero is not None else None
    main = jib = spin = None
    if isinstance(areas, dict):
        main = areas.get("mainsail", areas.get("main"))
        hs = [v for k, v in areas.items() if k in {h.name for h in boat.headsails}]
        sp = [v for k, v in areas.items() if k in {s.name for s in boat.spinnakers}]
        jib = max(hs) if hs else None
        spin = max(sp) if sp else None
    if rig is not None:
        if main is None:
            main = 0.55 * rig.p_m * rig.e_m  # triangle plus a typical roach
        if jib is None:
            jib = max((0.5 * h.hlu_m * h.hlp_m * 1.05 for h in boat.headsails),
                      default=0.5 * rig.i_m * rig.j_m)
        if spin is None:
            spin = max((s.area_m2 or 0.0 for s in boat.spinnakers), default=0.0) or \
                (1.15 * (rig.isp_m or rig.i_m) * (rig.spl_m or rig.j_m) if boat.spinnakers
                 else jib)
        fore = 0.5 * rig.i_m * rig.j_m
    else:
        main = jib = spin = fore = 0.0
    light = hp.displacement_kg - default_crew_weight_kg(hp.lsm0_m, hp.displacement_kg)
    cfg = rig.config if rig is not None else None
    nmp = None
    if cfg is not None and cfg.non_manual_power:
        nmp = getattr(cfg, "non_manual_power_use", "sheets")
    return {
        "imsl_m": float(hp.lsm1_m), "volume_m3": float(hp.volume_m3),
        "wetted_area_m2": float(hp.wetted_area_m2),
        "upwind_sail_area_m2": float(main + jib), "downwind_sail_area_m2": float(main + spin),
        "main_foretriangle_area_m2": float(main + fore),
        "downwind_volume_sail_area_m2": float(main + spin),
        "dynamic_allowance": bool(getattr(boat, "dynamic_allowance", False)),
        "division": "cruiser_racer" if (getattr(boat, "division", "") == "cruiser_racer"
                                        or getattr(boat.hull, "cruiser_racer", False))
        else "performance",
        "non_manual_power": nmp,
        "crew_weight_kg": float(crew_weight_kg(boat, hp)),
        "default_crew_weight_kg": float(default_crew_weight_kg(hp.lsm0_m, light)),
        "notes": "imsl_m is LSM1 (sailing-trim second-moment length); sail areas from the "
                 "aero model when it publishes them, else rig triangles (main 0.55 P E).",
    }
