"""Axes, grids and legends for charts drawn in rerun 2-D views (polar diagram, speed vs TWA,
crossover chart, tactical view), from plain numbers.

rerun's 2-D view has no axes of its own: it shows points and lines in a plane whose y axis
points DOWN (image convention). These helpers draw the rings, spokes, ticks and labels a chart
needs so a number can be read off it. Every function takes the recording and an entity path
and logs static data there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

GRID_RGBA = (110, 110, 120, 255)
LABEL_RGBA = (220, 220, 225, 255)


def nice_step(span: float, target_ticks: int = 6) -> float:
    """A 1-2-5 step that cuts ``span`` into about ``target_ticks`` intervals."""
    if not math.isfinite(span) or span <= 0.0:
        return 1.0
    raw = span / max(target_ticks, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * mag * (1.0 + 1e-9):
            return m * mag
    return 10.0 * mag


def ticks(lo: float, hi: float, target_ticks: int = 6) -> np.ndarray:
    """Tick values at a `nice_step` covering [lo, hi] (ends included when on a step)."""
    step = nice_step(hi - lo, target_ticks)
    first = math.ceil(lo / step - 1e-9) * step
    return np.round(np.arange(first, hi + 0.5 * step * 1e-6, step), 10)


def fmt(v: float) -> str:
    """A tick label: no trailing zeros (``4``, ``2.5``, ``-100``)."""
    return f"{v:.6g}" if abs(v) >= 1e-9 else "0"


def label_points(rec: Any, path: str, xy: Sequence[Sequence[float]], labels: Sequence[str],
                 colour: Sequence[int] = LABEL_RGBA, radius: float = 0.0) -> None:
    """Text anchored at points (rerun draws a label beside its point)."""
    import rerun as rr

    if not len(labels):
        return
    rec.log(path, rr.Points2D(np.asarray(xy, float), labels=list(labels), colors=[colour],
                              radii=rr.Radius.ui_points(max(radius, 0.5)), show_labels=True),
            static=True)


def polar_grid(rec: Any, path: str, r_max: float, *, ring_step: float | None = None,
               spoke_step_deg: float = 30.0, unit: str = "kn", half: bool = True) -> float:
    """Speed rings and angle spokes of a polar diagram (wind from the top, angle clockwise).

    A point at angle ``a`` (deg off the wind) and radius ``r`` sits at ``(r sin a, -r cos a)``.
    Rings are labelled along the 0 deg spoke ("6 kn"), spokes at their outer end ("90°").
    Returns the ring step.
    """
    import rerun as rr

    step = ring_step or nice_step(r_max, 5)
    rings = np.arange(step, r_max + 1e-9, step)
    a_end = 180.0 if half else 360.0
    ang = np.radians(np.linspace(0.0, a_end, 91 if half else 181))
    strips = [np.stack([r * np.sin(ang), -r * np.cos(ang)], -1) for r in rings]
    r_out = rings[-1] if len(rings) else r_max
    spokes = np.arange(0.0, a_end + 1e-9, spoke_step_deg)
    for a in np.radians(spokes):
        strips.append(np.array([[0.0, 0.0], [r_out * math.sin(a), -r_out * math.cos(a)]]))
    rec.log(f"{path}/lines", rr.LineStrips2D(strips, colors=[GRID_RGBA],
                                             radii=rr.Radius.ui_points(0.6), draw_order=-10.0),
            static=True)
    lab_r = r_out * 1.06
    label_points(rec, f"{path}/angle_labels",
                 [[lab_r * math.sin(math.radians(a)), -lab_r * math.cos(math.radians(a))]
                  for a in spokes], [f"{a:g}°" for a in spokes])
    a_lab = math.radians(-4.0)  # ring labels just left of the wind axis
    label_points(rec, f"{path}/ring_labels",
                 [[r * math.sin(a_lab), -r * math.cos(a_lab)] for r in rings],
                 [f"{fmt(r)} {unit}" for r in rings])
    return step


def cartesian_axes(rec: Any, path: str, x_range: tuple[float, float],
                   y_range: tuple[float, float], *, x_unit: str, y_unit: str,
                   y_scale: float = 1.0, x_ticks: Sequence[float] | None = None,
                   y_ticks: Sequence[float] | None = None, x_title: str = "",
                   y_title: str = "") -> None:
    """Grid lines and tick labels of an x-y chart; the data y is drawn at ``-y * y_scale``
    (up on screen, stretched to a readable aspect)."""
    import rerun as rr

    x0, x1 = x_range
    y0, y1 = y_range
    xt = np.asarray(ticks(x0, x1) if x_ticks is None else x_ticks, float)
    yt = np.asarray(ticks(y0, y1) if y_ticks is None else y_ticks, float)
    strips = [np.array([[x, -y0 * y_scale], [x, -y1 * y_scale]]) for x in xt]
    strips += [np.array([[x0, -y * y_scale], [x1, -y * y_scale]]) for y in yt]
    rec.log(f"{path}/lines", rr.LineStrips2D(strips, colors=[GRID_RGBA],
                                             radii=rr.Radius.ui_points(0.6), draw_order=-10.0),
            static=True)
    dy = 0.04 * (y1 - y0) * y_scale
    dx = 0.03 * (x1 - x0)
    label_points(rec, f"{path}/x_labels", [[x, -y0 * y_scale + dy] for x in xt],
                 [f"{fmt(x)}{x_unit}" for x in xt])
    label_points(rec, f"{path}/y_labels", [[x0 - dx, -y * y_scale] for y in yt],
                 [f"{fmt(y)} {y_unit}" for y in yt])
    if x_title:
        label_points(rec, f"{path}/x_title", [[0.5 * (x0 + x1), -y0 * y_scale + 2.6 * dy]],
                     [x_title])
    if y_title:
        label_points(rec, f"{path}/y_title", [[x0, -y1 * y_scale - 2.0 * dy]], [y_title])


def legend(rec: Any, path: str, corner: tuple[float, float], labels: Sequence[str],
           colours: Sequence[Sequence[int]], *, dy: float, radius: float = 4.0) -> None:
    """A column of coloured dots with their labels, from ``corner`` downwards on screen."""
    import rerun as rr

    if not len(labels):
        return
    xy = np.array([[corner[0], corner[1] + k * dy] for k in range(len(labels))], float)
    rec.log(path, rr.Points2D(xy, labels=list(labels), colors=[list(c) for c in colours],
                              radii=rr.Radius.ui_points(radius), show_labels=True,
                              draw_order=20.0), static=True)
