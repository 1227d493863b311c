"""Polar exports: our JSON, CSV (TWA rows, TWS columns), the tab-separated ``.pol`` that
Expedition and OpenCPN read, the ``vpp`` block of the orc-data JSON format, and a text
certificate laid out like ORC Tables 8.1-8.3.

Non-converged points are never written as numbers: ``null`` in JSON, ``nc`` in CSV and the
certificate, an empty cell in ``.pol`` (or a left-out pair in the Expedition rows) plus a
``!`` comment line listing them.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.vpp.polar import Polar

NC = "nc"


def _fmt(v: Any, nd: int = 2, width: int = 0, ok: bool = True) -> str:
    try:
        x = float(v)
    except (TypeError, ValueError):
        x = float("nan")
    s = f"{x:.{nd}f}" if ok and math.isfinite(x) else NC
    return s.rjust(width) if width else s


def _tws_label(t: float) -> str:
    return f"{t:g}"


def _setting(p: Polar) -> str:
    """"mode orc, sea flat, rr orc": how the polar was solved (every output names it)."""
    parts = [f"mode {p.mode}"]
    for key, name in (("sea", "sea"), ("rr_method", "rr")):
        if p.meta.get(key):
            parts.append(f"{name} {p.meta[key]}")
    return ", ".join(parts)


def csv_text(p: Polar) -> str:
    """Boat speed (kn), a row per TWA and a column per TWS, then the beat / run rows; a first
    ``#`` line names the boat and how it was solved (``read_polar`` skips it)."""
    head = "twa_deg," + ",".join(_tws_label(t) for t in p.tws_kn)
    lines = [f"# yachtsim polar {p.boat}: {_setting(p)}", head]
    for j, a in enumerate(p.twa_deg):
        lines.append(f"{a:g}," + ",".join(_fmt(p.speed_kn[i, j], 3, ok=p.converged[i, j])
                                        for i in range(p.tws_kn.size)))
    for name, d, conv in (("beat", p.beat, p.beat_converged), ("run", p.run, p.run_converged)):
        for key, nd in (("angle_deg", 1), ("vmg_kn", 3), ("speed_kn", 3)):
            lines.append(f"{name}_{key}," + ",".join(_fmt(d[key][i], nd, ok=conv[i])
                                                      for i in range(p.tws_kn.size)))
    lines += config_block(p)
    return "\n".join(lines) + "\n"


def config_block(p: Polar) -> list[str]:
    """The CSV's extra block of a boat solved in several runs (ORC 3.4, ``vpp.runs``): the
    winning run per point (``config_<TWA>``, ``config_beat``, ``config_run`` rows) and, for a
    foiling boat, the regime (``regime_*`` rows); empty cells where a point did not converge.
    ``read_polar`` skips these rows."""
    m = p.meta
    out: list[str] = []
    for key, label, head in (("run_config", "config", "winning run (ORC 3.4 run sequence)"),
                             ("regime", "regime", "regime (ORC 3.5)")):
        grid = m.get(key)
        if grid is None:
            continue
        out.append(f"# {head} per point")
        for j, a in enumerate(p.twa_deg):
            out.append(f"{label}_{a:g}," + ",".join(grid[i][j] or "" for i in
                                                   range(p.tws_kn.size)))
        for opt in ("beat", "run"):
            vals = m.get(f"{opt}_{key}") or [None] * p.tws_kn.size
            out.append(f"{label}_{opt}," + ",".join(v or "" for v in vals))
    return out


def speed_curve(p: Polar, i: int) -> tuple[np.ndarray, np.ndarray]:
    """(angles_deg, speeds_kn) of TWS row ``i``: its beat optimum, the converged TWA points
    between the beat and run angles, and its run optimum (the points the one C1 rule,
    :func:`vpp.vmc.polar_curve`, joins)."""
    a, v = [], []
    ba = float(p.beat["angle_deg"][i]) if p.beat_converged[i] else -1.0
    ra = float(p.run["angle_deg"][i]) if p.run_converged[i] else 181.0
    if p.beat_converged[i]:
        a.append(ba)
        v.append(float(p.beat["speed_kn"][i]))
    for j, t in enumerate(p.twa_deg):
        if p.converged[i, j] and ba + 1e-6 < t < ra - 1e-6:
            a.append(float(t))
            v.append(float(p.speed_kn[i, j]))
    if p.run_converged[i]:
        a.append(ra)
        v.append(float(p.run["speed_kn"][i]))
    return np.array(a), np.array(v)


def router_table(p: Polar) -> tuple[np.ndarray, np.ndarray]:
    """The TWA x TWS table routers read: the polar's TWAs plus every TWS's beat and run
    optimum angle (0.1 deg), (angles (m,), speeds (n_tws, m) with NaN = empty cell).

    A solved point keeps its own speed. At another TWS's optimum angle the speed is read off
    that TWS's curve through its own beat, grid and run points with the project's one C1
    rule (PCHIP, never above or below its neighbours; :func:`vpp.vmc.polar_curve`), and
    only between two converged neighbours: a cell next to a non-converged point or outside
    the beat-run range of its TWS stays empty (below the beat angle the solved TWA points are
    kept as they are)."""
    from yachtsim.forces.interp import pchip

    ang = {round(float(a), 1) for a in p.twa_deg}
    for d, conv in ((p.beat, p.beat_converged), (p.run, p.run_converged)):
        ang |= {round(float(a), 1) for a, c in zip(d["angle_deg"], conv, strict=True) if c}
    angles = np.array(sorted(ang))
    out = np.full((p.tws_kn.size, angles.size), np.nan)
    grid = {round(float(a), 1): j for j, a in enumerate(p.twa_deg)}
    for i in range(p.tws_kn.size):
        a, v = speed_curve(p, i)
        f = pchip(a, v) if a.size >= 2 else None
        opt = {}
        if p.beat_converged[i]:
            opt[round(float(p.beat["angle_deg"][i]), 1)] = float(p.beat["speed_kn"][i])
        if p.run_converged[i]:
            opt[round(float(p.run["angle_deg"][i]), 1)] = float(p.run["speed_kn"][i])
        for k, t in enumerate(angles):
            if t in opt:
                out[i, k] = opt[t]
                continue
            j = grid.get(t)
            if j is not None:
                out[i, k] = p.speed_kn[i, j] if p.converged[i, j] else np.nan
                continue
            if f is None or not a[0] < t < a[-1]:
                continue
            hi = int(np.searchsorted(a, t))
            # both neighbours on the curve must be the grid's converged points or optima
            lo_a, hi_a = a[hi - 1], a[hi]
            gap = [j2 for j2, g in enumerate(p.twa_deg) if lo_a < g < hi_a]
            if any(not p.converged[i, j2] for j2 in gap):
                continue
            out[i, k] = float(f(t))
    return angles, out


def pol_text(p: Polar) -> str:
    """The router polar (OpenCPN weather routing, qtVlm, Expedition's table import): exactly
    one header line ``TWA\\TWS`` with the wind speeds, tab separated, knots and degrees; a
    TWA 0 row of zeros; every TWS's optimum beat and run angle as rows (:func:`router_table`);
    an empty cell where no converged value exists. No comment lines (not every reader skips
    them: docs/vpp.md); the CLI reports non-converged points."""
    tws = p.tws_kn
    angles, table = router_table(p)
    lines = ["TWA\\TWS\t" + "\t".join(_tws_label(t) for t in tws),
             "0\t" + "\t".join("0" for _ in tws)]
    for k, a in enumerate(angles):
        lines.append(f"{a:g}\t" + "\t".join("" if not np.isfinite(x) else f"{x:.2f}"
                                             for x in table[:, k]))
    return "\n".join(lines) + "\n"


def expedition_text(p: Polar) -> str:
    """Expedition's own polar layout: a row per TWS, then (TWA, boat speed) pairs, tab
    separated, beat and run optima included in angle order; a non-converged pair is left out
    and listed in a ``!`` comment."""
    lines = ["!Expedition polar - TWS (kn) in the first column, then TWA (deg) / BSP (kn) "
             f"pairs; yachtsim {p.boat}, {_setting(p)}"]
    bad = []
    for i, t in enumerate(p.tws_kn):
        pairs = []
        if p.beat_converged[i]:
            pairs.append((float(p.beat["angle_deg"][i]), float(p.beat["speed_kn"][i])))
        else:
            bad.append(f"TWS {t:g} beat")
        for j, a in enumerate(p.twa_deg):
            if p.converged[i, j]:
                pairs.append((float(a), float(p.speed_kn[i, j])))
            else:
                bad.append(f"TWS {t:g} TWA {a:g}")
        if p.run_converged[i]:
            pairs.append((float(p.run["angle_deg"][i]), float(p.run["speed_kn"][i])))
        else:
            bad.append(f"TWS {t:g} run")
        pairs.sort()
        lines.append(f"{t:g}\t" + "\t".join(f"{a:.1f}\t{v:.2f}" for a, v in pairs))
    if bad:
        lines.insert(1, "!not converged (left out): " + "; ".join(bad))
    return "\n".join(lines) + "\n"


TARGET_COLUMNS = ("TWS", "UpTWA", "UpBSP", "UpHeel", "UpAWA", "UpAWS", "DnTWA", "DnBSP",
                  "DnHeel", "DnAWA", "DnAWS")


def targets_text(p: Polar) -> str:
    """Expedition-style targets: a row per TWS with the upwind and downwind target TWA, boat
    speed, heel, AWA and AWS (knots, degrees), tab separated, one header line of column
    names after one ``!`` comment line; ``-`` where the optimum did not converge."""
    lines = [f"!yachtsim targets {p.boat}: {_setting(p)}", "\t".join(TARGET_COLUMNS)]
    for i, t in enumerate(p.tws_kn):
        cells = [f"{t:g}"]
        for d, ok in ((p.beat, p.beat_converged[i]), (p.run, p.run_converged[i])):
            for key, nd in (("angle_deg", 1), ("speed_kn", 2), ("heel_deg", 1), ("awa_deg", 1),
                            ("aws_kn", 2)):
                x = float(d.get(key, np.full(p.tws_kn.size, np.nan))[i])
                cells.append(f"{abs(x):.{nd}f}" if ok and math.isfinite(x) else "-")
        lines.append("\t".join(cells))
    return "\n".join(lines) + "\n"


def orc_data_vpp(p: Polar) -> dict[str, Any]:
    """The ``vpp`` block of the orc-data JSON format (speeds per TWA key, per TWS list)."""
    def col(vals: Any, conv: Any, nd: int = 2) -> list[float | None]:
        return [round(float(v), nd) if c and math.isfinite(float(v)) else None
                for v, c in zip(vals, conv, strict=True)]

    d: dict[str, Any] = {"angles": [float(a) for a in p.twa_deg],
                         "speeds": [float(t) for t in p.tws_kn]}
    d["beat_angle"] = col(p.beat["angle_deg"], p.beat_converged, 1)
    d["beat_vmg"] = col(p.beat["vmg_kn"], p.beat_converged)
    for j, a in enumerate(p.twa_deg):
        d[f"{a:g}"] = col(p.speed_kn[:, j], p.converged[:, j])
    d["run_vmg"] = col(p.run["vmg_kn"], p.run_converged)
    d["gybe_angle"] = col(p.run["angle_deg"], p.run_converged, 1)
    return d


def certificate_text(p: Polar, h: dict[str, Any], timings: bool = False) -> str:
    """Text certificate: Table 8.1 (velocities), 8.2 (time allowances, selected courses),
    8.3 (single-number options) and the other chapter-8 figures. ``timings``: add the compute
    time (without it identical solves give identical bytes)."""
    tws = p.tws_kn
    w = 8
    lab = 22

    def header(title: str) -> list[str]:
        return [title, "Wind Velocity".ljust(lab) + "".join(f"{t:g} kt".rjust(w) for t in tws)]

    def row(label: str, vals: Any, conv: Any, nd: int, unit: str = "") -> str:
        return label.ljust(lab) + "".join(
            (_fmt(v, nd, ok=bool(c)) + unit if (bool(c) and math.isfinite(float(v)))
             else NC).rjust(w) for v, c in zip(vals, conv, strict=True))

    out = [f"yachtsim velocity prediction certificate: {p.boat}  ({_setting(p)})", ""]
    out += particulars_lines(p)
    out += runs_lines(p)
    out += header("Rated boat velocities in knots (cf. ORC Table 8.1)")
    out.append(row("Beat Angles", p.beat["angle_deg"], p.beat_converged, 1, "°"))
    out.append(row("Beat VMG", p.beat["vmg_kn"], p.beat_converged, 2))
    for j, a in enumerate(p.twa_deg):
        out.append(row(f"{a:g}°", p.speed_kn[:, j], p.converged[:, j], 2))
    out.append(row("Run VMG", p.run["vmg_kn"], p.run_converged, 2))
    out.append(row("Gybe Angles", p.run["angle_deg"], p.run_converged, 1, "°"))
    out.append("")
    ta = np.asarray(h["time_allowance_s_per_nm"], dtype=float)
    fin = np.isfinite
    out += header("Time Allowances in secs/NM (cf. ORC Table 8.2)")
    tb = np.asarray(h["beat_vmg_s_per_nm"], dtype=float)
    tr = np.asarray(h["run_vmg_s_per_nm"], dtype=float)
    out.append(row("Beat VMG", tb, fin(tb), 1))
    for j, a in enumerate(p.twa_deg):
        out.append(row(f"{a:g}°", ta[:, j], fin(ta[:, j]), 1))
    out.append(row("Run VMG", tr, fin(tr), 1))
    out.append("Selected Courses")
    wl = np.asarray(h["windward_leeward_s_per_nm"], dtype=float)
    ap = np.asarray(h["all_purpose_s_per_nm"], dtype=float)
    out.append(row("Windward / Leeward", wl, fin(wl), 1))
    out.append(row("All purpose", ap, fin(ap), 1))
    out.append("")
    out.append("Single Number Scoring Options (cf. ORC Table 8.3)")
    out.append("Course".ljust(lab) + "Time On Distance".rjust(18) + "Time On Time".rjust(14))
    for key, name in (("windward_leeward", "Windward / Leeward"), ("all_purpose",
                                                                    "All purpose")):
        tod, tot = h["tod_s_per_nm"][key], h["tot"][key]
        out.append(name.ljust(lab) + _fmt(tod, 1).rjust(18) + _fmt(tot, 4).rjust(14))
    out.append("")
    out.append(f"GPH (s/NM): {_fmt(h['gph_s_per_nm'], 1)}    CDL (m): {_fmt(h.get('cdl_m'), 3)}")
    tn = h["triple_number"]
    out.append("Triple number (ToT)     low     medium  high")
    for k in ("inshore", "offshore"):
        out.append(k.ljust(lab) + "".join(_fmt(tn[k][r], 4).rjust(8) for r in ("low", "medium",
                                                                                 "high")))
    if h.get("dynamic_allowance_pct") is not None:
        out.append(f"Dynamic allowance: {h['dynamic_allowance_pct']:.3f} %")
    if h.get("non_manual_power_pct"):
        out.append(f"Non-manual power penalty: {h['non_manual_power_pct']:.3f} %")
    nnc = p.n_not_converged
    out.append("")
    out.append(f"{nnc} point(s) did not converge" + (" (marked nc)" if nnc else "")
               + (f"; compute {p.compute_s:.3f} s" if timings else ""))
    return "\n".join(out) + "\n"


def runs_lines(p: Polar) -> list[str]:
    """The VPP runs of a boat with movable ballast or boards (ORC 3.4, ``vpp.runs``): each
    run's configuration and MHSD, and which run the beat and the run optima used."""
    runs = p.meta.get("runs")
    if not runs:
        return []
    out = ["VPP runs (ORC 3.4: the best run per point is rated)"]
    for r in runs:
        mhsd = r.get("mhsd_m")
        out.append(f"  {str(r['name']).ljust(44)}MHSD {_fmt(mhsd, 3)} m  "
                   f"displacement {_fmt(r.get('displacement_kg'), 0)} kg"
                   + (f"  ({r['twa_range']} only)" if r.get("twa_range", "all") != "all" else ""))
    for opt, title in (("beat", "Beat"), ("run", "Run")):
        vals = p.meta.get(f"{opt}_run_config") or []
        out.append(f"  {title} optimum run: " + ", ".join(
            f"{t:g} kt {v or NC}" for t, v in zip(p.tws_kn, vals, strict=False)))
    return out + [""]


def particulars_lines(p: Polar) -> list[str]:
    """The boat's particulars as an ORC certificate heads them (from ``meta["particulars"]``
    and ``meta["handicap_inputs"]``): LOA, IMS L, displacement, crew weight, rated sail
    areas, limit of positive stability."""
    pt = p.meta.get("particulars") or {}
    hi = p.meta.get("handicap_inputs") or {}
    if not pt and not hi:
        return []

    def f(v: Any, nd: int, unit: str) -> str:
        try:
            x = float(v)
        except (TypeError, ValueError):
            return "-"
        return f"{x:.{nd}f} {unit}" if math.isfinite(x) else "-"

    rows = [("LOA", f(pt.get("loa_m"), 2, "m")), ("IMS L", f(hi.get("imsl_m"), 3, "m")),
            ("Displacement", f(pt.get("displacement_kg"), 0, "kg")),
            ("Crew weight", f(pt.get("crew_kg"), 0, "kg")),
            ("Limit of positive stability", f(pt.get("lps_deg"), 1, "deg"))]
    out = ["Particulars"]
    out += [f"  {k.ljust(30)}{v}" for k, v in rows]
    sails = pt.get("sail_areas_m2") or {}
    if sails:
        out.append("  Rated sail areas")
        out += [f"    {str(k).ljust(28)}{f(v, 2, 'm2')}" for k, v in sails.items()]
    return out + [""]


def write_polar_file(p: Polar, path: str | Path, force: bool = False) -> Path:
    """Write ``p`` as JSON / CSV / .pol / .exp.txt (Expedition rows) / .targets.txt
    (Expedition targets) / .txt (certificate), chosen by the file name."""
    from yachtsim.forces.errors import UserError
    from yachtsim.forces.files import check_output_path, write_text_atomic

    path = Path(path)
    ext = path.suffix.lower()
    if ext == ".json":
        text = p.to_json_text()
    elif ext == ".csv":
        text = csv_text(p)
    elif ext == ".pol":
        text = pol_text(p)
    elif path.name.lower().endswith(".exp.txt"):
        text = expedition_text(p)
    elif path.name.lower().endswith(".targets.txt"):
        text = targets_text(p)
    elif ext == ".txt":
        from yachtsim.vpp.handicap import compute_handicaps

        text = certificate_text(p, compute_handicaps(p))
    else:
        raise UserError(f"{path}: unknown output format {ext!r}: use .json, .csv, .pol, "
                        ".exp.txt (Expedition polar), .targets.txt (Expedition targets) or "
                        ".txt (certificate)")
    check_output_path(path, force)
    return write_text_atomic(path, text)
