"""The top-down tactical view a coach reads (rerun 2-D view ``/tactical``, north up, metres).

Static: grid with east / north ticks in metres, north arrow, the true wind arrow (median
direction and speed), ladder rungs across the wind every few tens of metres labelled with the
distance upwind of the first boat's start, each boat's whole track with time ticks, and the
course when one is given: marks, the start line and the laylines to each mark. Per step: each
boat's position and a heading tick. Screen y points down, so a point (north, east) is drawn
at (east, -north).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from yachtsim.logs import chart2d
from yachtsim.logs.track import group_fields, pose_arrays

Times = Callable[[np.ndarray], list[Any]]
WIND_RGBA = [80, 160, 255, 255]
LADDER_RGBA = [70, 110, 150, 255]
MARK_RGBA = [255, 210, 0, 255]
LAYLINE_RGBA = [255, 210, 0, 150]


def start_line_course(pin: Sequence[float], committee: Sequence[float], *,
                      latlon_origin: tuple[float, float] | None = None) -> dict[str, Any]:
    """A ``course`` with the start line between the pin and committee-boat ends, given as
    (north_m, east_m) or, with ``latlon_origin``, as (lat_deg, lon_deg) (WGS-84 about it)."""
    ends = [tuple(float(x) for x in pin), tuple(float(x) for x in committee)]
    if latlon_origin is not None:
        from yachtsim.logs.frames import geodetic_to_ned

        n, e, _d = geodetic_to_ned([ends[0][0], ends[1][0]], [ends[0][1], ends[1][1]],
                                   [0.0, 0.0], latlon_origin[0], latlon_origin[1], 0.0)
        ends = [(float(n[0]), float(e[0])), (float(n[1]), float(e[1]))]
    return {"start_line": (ends[0], ends[1])}


def true_wind(tracks: Mapping[str, Mapping[str, np.ndarray]]) -> tuple[float, float] | None:
    """Median (TWD deg, TWS kn) over the tracks: ``wind.twd_deg``, else heading + TWA."""
    twd, tws = [], []
    for tr in tracks.values():
        w = group_fields(tr, "wind")
        if "twd_deg" in w:
            twd.append(np.asarray(w["twd_deg"], float))
        elif "heading_deg" in tr and "twa_deg" in tr:
            twd.append(np.asarray(tr["heading_deg"], float) + np.asarray(tr["twa_deg"], float))
        for src in (w.get("tws_kn"), tr.get("tws_kn")):
            if src is not None:
                tws.append(np.asarray(src, float))
                break
    if not twd:
        return None
    a = np.radians(np.concatenate(twd))
    a = a[np.isfinite(a)]
    if not a.size:
        return None
    d = round(math.degrees(math.atan2(np.median(np.sin(a)), np.median(np.cos(a)))), 6) % 360.0
    s = np.concatenate(tws) if tws else np.array([np.nan])
    s = s[np.isfinite(s)]
    return d, float(np.median(s)) if s.size else float("nan")


def beat_angle_deg(tracks: Mapping[str, Mapping[str, np.ndarray]]) -> float | None:
    """The median |TWA| sailed upwind (|TWA| 25..70 deg), for laylines without a polar."""
    vals = [np.abs(np.asarray(tr["twa_deg"], float)) for tr in tracks.values() if "twa_deg" in tr]
    if not vals:
        return None
    a = np.concatenate(vals)
    a = a[(a > 25.0) & (a < 70.0)]
    return float(np.median(a)) if a.size else None


def _clip(p: np.ndarray, w: np.ndarray, box: tuple[float, float, float, float],
          ray: bool = False) -> np.ndarray | None:
    """The part of the line p + s w (s >= 0 for a ``ray``) inside box (n0, n1, e0, e1), as
    two (n, e) points."""
    lo, hi = (0.0 if ray else -np.inf), np.inf
    for k, (a, b) in enumerate(((box[0], box[1]), (box[2], box[3]))):
        if abs(w[k]) < 1e-12:
            if not a <= p[k] <= b:
                return None
            continue
        s0, s1 = sorted(((a - p[k]) / w[k], (b - p[k]) / w[k]))
        lo, hi = max(lo, s0), min(hi, s1)
    if hi <= lo:
        return None
    return np.array([p + lo * w, p + hi * w])


def _screen(ne: np.ndarray) -> np.ndarray:
    ne = np.asarray(ne, float).reshape(-1, 2)
    return np.stack([ne[:, 1], -ne[:, 0]], -1)


def tactical_box(tracks: Mapping[str, Mapping[str, np.ndarray]], *,
                 origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 course: Mapping[str, Any] | None = None
                 ) -> tuple[float, float, float, float] | None:
    """(n0, n1, e0, e1): the tracks, marks and start line with a margin, in metres."""
    pts = [np.stack([p[1], p[2]], -1) for p in (pose_arrays(tr, origin) for tr in
                                                tracks.values()) if p is not None and len(p[0])]
    course = dict(course or {})
    extra = [np.asarray(v, float) for v in (course.get("marks") or {}).values()]
    extra += [np.asarray(x, float) for x in (course.get("start_line") or ())]
    if extra:
        pts.append(np.array(extra).reshape(-1, 2))
    if not pts:
        return None
    allp = np.concatenate(pts)
    n0, e0 = allp.min(0)
    n1, e1 = allp.max(0)
    pad = max(0.15 * max(n1 - n0, e1 - e0), 60.0)
    return float(n0 - pad), float(n1 + pad), float(e0 - pad), float(e1 + pad)


def map_zoom(box: tuple[float, float, float, float], lat_deg: float,
             width_px: float = 250.0) -> float:
    """Web-map zoom level at which the box spans about ``width_px`` pixels (256-px tiles: a
    tile covers 40 075 016 m x cos(lat) / 2^zoom); 250 px leaves room in the default
    layout's map, whose centre rerun chooses."""
    size = max(box[1] - box[0], box[3] - box[2], 50.0)
    m_per_px = size / width_px
    z = math.log2(40_075_016.0 * math.cos(math.radians(lat_deg)) / (256.0 * m_per_px))
    return float(min(max(round(z * 4.0) / 4.0, 2.0), 19.0))


def tactical_bounds(box: tuple[float, float, float, float]
                    ) -> tuple[tuple[float, float], tuple[float, float]]:
    """The 2-D view's (x, y) ranges for a `tactical_box`, its axis labels included."""
    n0, n1, e0, e1 = box
    m = 0.12 * max(n1 - n0, e1 - e0)  # room for the tick labels and axis titles
    return (e0 - m, e1 + 0.8 * m), (-n1 - 1.1 * m, -n0 + 1.4 * m)


def log_tactical_static(rec: Any, tracks: Mapping[str, Mapping[str, np.ndarray]], *,
                        origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                        colours: Sequence[Sequence[int]] = ((230, 80, 60, 255),),
                        course: Mapping[str, Any] | None = None,
                        boat_labels: bool = False) -> tuple[float, float, float, float] | None:
    """Everything of the tactical view that does not move; returns its box (n0, n1, e0, e1)."""
    import rerun as rr

    poses = {b: pose_arrays(tr, origin) for b, tr in tracks.items()}
    poses = {b: p for b, p in poses.items() if p is not None and len(p[0])}
    course = dict(course or {})
    marks = {str(k): np.asarray(v, float) for k, v in (course.get("marks") or {}).items()}
    line = course.get("start_line")
    box = tactical_box(tracks, origin=origin, course=course)
    if box is None:
        return None
    allp = np.concatenate([np.stack([p[1], p[2]], -1) for p in poses.values()]
                          + [np.array(list(marks.values())).reshape(-1, 2)])
    n0, n1, e0, e1 = box
    size = max(n1 - n0, e1 - e0)
    chart2d.cartesian_axes(rec, "tactical/axes", (e0, e1), (n0, n1), x_unit=" m", y_unit="m",
                           x_title="east [m]", y_title="north [m]")
    rec.log("tactical/north", rr.Arrows2D(origins=[[e1 - 0.04 * size, -(n1 - 0.16 * size)]],
                                          vectors=[[0.0, -0.1 * size]], labels=["N"],
                                          colors=[[220, 220, 225, 255]], show_labels=True,
                                          radii=rr.Radius.ui_points(1.5)), static=True)
    wind = true_wind(tracks)
    if wind is not None:
        twd, tws = wind
        a = math.radians(twd)
        u = np.array([math.cos(a), math.sin(a)])  # (n, e) towards the wind
        tail = np.array([n1 - 0.05 * size, 0.5 * (e0 + e1)]) + 0.06 * size * u
        tws_txt = f", {tws:.1f} kn" if math.isfinite(tws) else ""
        rec.log("tactical/wind", rr.Arrows2D(origins=_screen(tail), vectors=_screen(-0.12 * size
                                                                                   * u),
                                             labels=[f"true wind from {twd:.0f}°{tws_txt}"],
                                             colors=[WIND_RGBA], show_labels=True,
                                             radii=rr.Radius.ui_points(2.0)), static=True)
        first = next(iter(poses.values()), None)
        if first is not None:
            start = np.array([first[1][0], first[2][0]])
            w = np.array([-u[1], u[0]])
            proj = (allp - start) @ u
            step = chart2d.nice_step(size, 6)  # rungs as far apart as the grid lines
            ks = np.arange(math.floor(proj.min() / step) - 1, math.ceil(proj.max() / step) + 2)
            rungs, labs, lab_pts = [], [], []
            for k in ks:
                seg = _clip(start + k * step * u, w, box)
                if seg is None:
                    continue
                rungs.append(_screen(seg))
                d = k * step
                labs.append("start" if d == 0 else (f"+{d:g} m upwind" if d > 0
                                                    else f"{-d:g} m downwind"))
                lab_pts.append(_screen(seg[1])[0])
            if rungs:
                rec.log("tactical/ladder", rr.LineStrips2D(rungs, colors=[LADDER_RGBA],
                                                           radii=rr.Radius.ui_points(0.8),
                                                           draw_order=-5.0), static=True)
                chart2d.label_points(rec, "tactical/ladder/labels", lab_pts, labs,
                                     colour=LADDER_RGBA)
    for i, (b, p) in enumerate(poses.items()):
        col = list(colours[i % len(colours)])
        t, n, e = p[0], p[1], p[2]
        rec.log(f"tactical/track/{b}", rr.LineStrips2D(
            [_screen(np.stack([n, e], -1))], colors=[col], radii=rr.Radius.ui_points(1.5),
            labels=[b] if boat_labels else None), static=True)
        dur = float(t[-1] - t[0]) if len(t) > 1 else 0.0
        tick = chart2d.nice_step(dur, 6) if dur > 0 else 0.0
        if tick > 0:
            tt = np.arange(math.ceil(t[0] / tick) * tick, t[-1] + 1e-9, tick)
            tn, te = np.interp(tt, t, n), np.interp(tt, t, e)
            rec.log(f"tactical/track/{b}/time", rr.Points2D(
                _screen(np.stack([tn, te], -1)), labels=[f"{x:g} s" for x in tt], colors=[col],
                radii=rr.Radius.ui_points(2.5), show_labels=True), static=True)
    if marks:
        names = list(marks)
        rec.log("tactical/marks", rr.Points2D(_screen(np.array([marks[k] for k in names])),
                                              labels=names, colors=[MARK_RGBA],
                                              radii=rr.Radius.ui_points(5.0), show_labels=True),
                static=True)
        beat = course.get("layline_twa_deg") or beat_angle_deg(tracks)
        if wind is not None and beat:
            lay = []
            for mk in marks.values():
                for sgn in (-1.0, 1.0):  # approach headings TWD -/+ beat, drawn back downwind
                    h = math.radians(wind[0] + sgn * float(beat))
                    seg = _clip(mk, -np.array([math.cos(h), math.sin(h)]), box, ray=True)
                    if seg is not None:
                        lay.append(_screen(seg))
            if lay:
                rec.log("tactical/laylines", rr.LineStrips2D(lay, colors=[LAYLINE_RGBA],
                                                             radii=rr.Radius.ui_points(1.0)),
                        static=True)
    if line:
        rec.log("tactical/start_line", rr.LineStrips2D(
            [_screen(np.asarray(line, float))], colors=[MARK_RGBA], labels=["start line"],
            radii=rr.Radius.ui_points(1.5), show_labels=True), static=True)
    return box


def log_marker_style(rec: Any, boat: str, colour: Sequence[int]) -> None:
    """The boat's marker (white dot) and heading arrow (its colour) in the tactical view
    (static; once per boat)."""
    import rerun as rr

    rec.log(f"tactical/boats/{boat}/position", rr.Points2D.from_fields(
        colors=[[255, 255, 255, 255]], radii=rr.Radius.ui_points(6.0), draw_order=30.0),
        static=True)
    rec.log(f"tactical/boats/{boat}/heading", rr.Arrows2D.from_fields(
        colors=[list(colour)], radii=rr.Radius.ui_points(2.0), draw_order=30.0), static=True)


def log_tactical_columns(rec: Any, boat: str, pose: tuple[np.ndarray, ...], times: Times,
                         heading_len_m: float = 30.0) -> None:
    """The boat's position and its heading (an arrow ``heading_len_m`` long) at every pose
    sample (styles: `log_marker_style`)."""
    import rerun as rr

    t, n, e, _d, _r, _p, yaw = pose
    xy = _screen(np.stack([n, e], -1))
    vec = heading_len_m * np.stack([np.sin(yaw), -np.cos(yaw)], -1)
    rec.send_columns(f"tactical/boats/{boat}/position", indexes=times(t),
                     columns=rr.Points2D.columns(positions=xy))
    rec.send_columns(f"tactical/boats/{boat}/heading", indexes=times(t),
                     columns=rr.Arrows2D.columns(origins=xy, vectors=vec))
