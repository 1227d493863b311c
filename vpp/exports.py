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


def csv_text(p: Polar) -> str:
    """Boat speed (kn), a row per TWA and a column per TWS, then the beat / run rows."""
    head = "twa_deg," + ",".join(_tws_label(t) for t in p.tws_kn)
    lines = [head]
    for j, a in enumerate(p.twa_deg):
        lines.append(f"{a:g}," + ",".join(_fmt(p.speed_kn[i, j], 3, ok=p.converged[i, j])
                                        for i in range(p.tws_kn.size)))
    for name, d, conv in (("beat", p.beat, p.beat_converged), ("run", p.run, p.run_converged)):
        for key, nd in (("angle_deg", 1), ("vmg_kn", 3), ("speed_kn", 3)):
            lines.append(f"{name}_{key}," + ",".join(_fmt(d[key][i], nd, ok=conv[i])
                                                      for i in range(p.tws_kn.size)))
    return "\n".join(lines) + "\n"


def pol_text(p: Polar) -> str:
    """Expedition / OpenCPN polar: ``TWA\\TWS`` header, tab separated, knots and degrees.

    Rows are the beat angle region (the mean beat angle with the beat speeds), the TWA grid and
    the run; a non-converged cell is left empty and listed in a ``!`` comment."""
    tws = p.tws_kn
    lines = [f"!yachtsim polar {p.boat} mode {p.mode}".rstrip()]
    bad = [f"TWS {tws[i]:g} TWA {p.twa_deg[j]:g}" for i in range(tws.size)
           for j in range(p.twa_deg.size) if not p.converged[i, j]]
    bad += [f"TWS {tws[i]:g} beat" for i in range(tws.size) if not p.beat_converged[i]]
    bad += [f"TWS {tws[i]:g} run" for i in range(tws.size) if not p.run_converged[i]]
    if bad:
        lines.append("!not converged (empty cells): " + "; ".join(bad))
    lines.append("TWA\\TWS\t" + "\t".join(_tws_label(t) for t in tws))
    rows: list[tuple[float, list[str]]] = []
    for j, a in enumerate(p.twa_deg):
        rows.append((float(a), [f"{p.speed_kn[i, j]:.2f}" if p.converged[i, j] else ""
                                for i in range(tws.size)]))
    rows.append((0.0, ["0"] * tws.size))
    rows.sort(key=lambda r: r[0])
    for a, cells in rows:
        lines.append(f"{a:g}\t" + "\t".join(cells))
    return "\n".join(lines) + "\n"


def expedition_text(p: Polar) -> str:
    """Expedition's own polar layout: a row per TWS, then (TWA, boat speed) pairs, tab
    separated, beat and run optima included in angle order; a non-converged pair is left out
    and listed in a ``!`` comment."""
    lines = ["!Expedition polar - TWS (kn) in the first column, then TWA (deg) / BSP (kn) "
             f"pairs; yachtsim {p.boat} mode {p.mode}"]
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


def certificate_text(p: Polar, h: dict[str, Any]) -> str:
    """Text certificate: Table 8.1 (velocities), 8.2 (time allowances, selected courses),
    8.3 (single-number options) and the other chapter-8 figures."""
    tws = p.tws_kn
    w = 8
    lab = 22

    def header(title: str) -> list[str]:
        return [title, "Wind Velocity".ljust(lab) + "".join(f"{t:g} kt".rjust(w) for t in tws)]

    def row(label: str, vals: Any, conv: Any, nd: int, unit: str = "") -> str:
        return label.ljust(lab) + "".join(
            (_fmt(v, nd, ok=bool(c)) + unit if (bool(c) and math.isfinite(float(v)))
             else NC).rjust(w) for v, c in zip(vals, conv, strict=True))

    out = [f"yachtsim velocity prediction certificate: {p.boat}  (mode {p.mode})", ""]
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
               + f"; compute {p.compute_s:.3f} s")
    return "\n".join(out) + "\n"


def write_polar_file(p: Polar, path: str | Path, force: bool = False) -> Path:
    """Write ``p`` as JSON / CSV / .pol / .exp.txt (Expedition rows) / .txt (certificate),
    chosen by the file name."""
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
    elif ext == ".txt":
        from yachtsim.vpp.handicap import compute_handicaps

        text = certificate_text(p, compute_handicaps(p))
    else:
        raise UserError(f"{path}: unknown output format {ext!r}: use .json, .csv, .pol, "
                        ".exp.txt (Expedition) or .txt (certificate)")
    check_output_path(path, force)
    return write_text_atomic(path, text)
