"""A VPP polar as a rerun recording: polar diagram, speed vs TWA, sail crossover chart.

Input: the VPP JSON form (``docs/logs.md``), plain lists::

    {"tws_kn": [...], "twa_deg": [...], "speed_kn": [[per TWA] per TWS], "sail": [[...]],
     "beat_angle_deg": [...], "beat_speed_kn": [...], "run_angle_deg": [...],
     "run_speed_kn": [...],                                   # optional: the VMG optima
     "dense": {"twa_deg": [[...] per TWS], "speed_kn": [[...] per TWS]}}   # optional

``dense`` is the smooth curve the VPP's smoothing rule draws through the computed points
(``yachtsim polar`` and ``yachtsim view`` pass it); without it the computed points are joined
by straight segments. Computed points are dots, the optima larger dots. The charts carry
their own axes (rings and spokes, ticks in degrees and knots) and legends (`chart2d`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from yachtsim.logs import chart2d

TWS_COLOURS = [(70, 130, 255), (0, 190, 255), (0, 215, 170), (120, 220, 60), (230, 210, 0),
               (255, 150, 0), (255, 80, 40), (230, 40, 130), (180, 90, 255)]
SAIL_COLOURS = [(66, 133, 244), (234, 67, 53), (52, 168, 83), (251, 188, 5), (171, 71, 188),
                (0, 172, 193), (255, 112, 67), (158, 157, 36), (120, 144, 156)]
SPEED_VS_TWA_ASPECT = 0.55  # chart height / width
RINGS = 7  # about this many speed rings (2 kn apart for a 40-footer)


def tws_colour(i: int, n: int) -> list[int]:
    """The colour of the ``i``-th of ``n`` wind speeds (a ramp from light to strong wind)."""
    if n <= len(TWS_COLOURS):
        c = TWS_COLOURS[i]
    else:
        f = i / max(n - 1, 1) * (len(TWS_COLOURS) - 1)
        k = min(int(f), len(TWS_COLOURS) - 2)
        w = f - k
        c = tuple(int(round((1 - w) * a + w * b)) for a, b in zip(TWS_COLOURS[k],
                                                                  TWS_COLOURS[k + 1],
                                                                  strict=True))
    return [*c, 255]


def polar_arrays(polar: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    """(tws_kn, twa_deg, speed_kn (TWS, TWA), sails) checked; ValueError names the problem."""
    def arr(key: str, value: Any) -> np.ndarray:
        try:
            return np.asarray(value, float)
        except (TypeError, ValueError):
            shown = repr(value)
            shown = shown if len(shown) <= 40 else shown[:37] + "..."
            raise ValueError(f"{key} = {shown}: must be numbers") from None

    tws = arr("tws_kn", polar["tws_kn"]).reshape(-1)
    twa = arr("twa_deg", polar["twa_deg"]).reshape(-1)
    try:
        rows = [list(r) for r in polar["speed_kn"]]
    except TypeError:
        raise ValueError("speed_kn: must be a list of rows (one per TWS) of speeds") from None
    spd = arr("speed_kn", [[np.nan if v is None else v for v in row] for row in rows])
    sails = polar.get("sail")
    if spd.shape == (len(twa), len(tws)) and len(twa) != len(tws):
        spd = spd.T
        sails = None if sails is None else [list(r) for r in zip(*sails, strict=True)]
    if spd.shape != (len(tws), len(twa)):
        raise ValueError(f"polar speed_kn has shape {spd.shape}; expected "
                         f"(len(tws_kn), len(twa_deg)) = ({len(tws)}, {len(twa)})")
    return tws, twa, spd, sails or []


def _per_tws(polar: Mapping[str, Any], key: str, n: int) -> np.ndarray:
    v = polar.get(key)
    if v is None or len(v) != n:
        return np.full(n, np.nan)
    return np.array([np.nan if x is None else float(x) for x in v])


def _curves(polar: Mapping[str, Any], tws: np.ndarray, twa: np.ndarray,
            spd: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(angles, speeds) to draw per TWS: the dense curve when given, else the points."""
    dense = polar.get("dense") or {}
    da, ds = dense.get("twa_deg"), dense.get("speed_kn")
    out = []
    for i in range(len(tws)):
        if da is not None and ds is not None and i < len(da) and len(da[i]):
            a = np.asarray(da[i], float)
            s = np.asarray([np.nan if x is None else x for x in ds[i]], float)
        else:
            a, s = twa, spd[i]
        ok = np.isfinite(a) & np.isfinite(s)
        out.append((a[ok], s[ok]))
    return out


@dataclass(frozen=True)
class _Chart:
    """What the three charts share: the checked table, the curves and the axes' extent."""

    tws: np.ndarray
    twa: np.ndarray
    spd: np.ndarray
    sails: list
    curves: list[tuple[np.ndarray, np.ndarray]]
    ring_kn: float  # speed ring step
    r_max: float  # outer ring
    x0: float  # TWA axis of the speed-vs-TWA chart
    x1: float


def _chart(polar: Mapping[str, Any]) -> _Chart:
    tws, twa, spd, sails = polar_arrays(polar)
    curves = _curves(polar, tws, twa, spd)
    finite = [s for _, s in curves if s.size] + [spd[np.isfinite(spd)]]
    v_max = max([float(np.max(s)) for s in finite if s.size] or [1.0])
    ring = chart2d.nice_step(v_max, RINGS)
    a_all = np.concatenate([c[0] for c in curves if c[0].size] + [twa])
    x0 = 10.0 * math.floor(min(float(np.min(a_all)), 180.0) / 10.0)
    x1 = 10.0 * math.ceil(max(float(np.max(a_all)), x0 + 10.0) / 10.0)
    return _Chart(tws, twa, spd, sails, curves, ring, ring * math.ceil(v_max / ring), x0, x1)


def log_polar(rec: Any, polar: Mapping[str, Any]) -> None:
    """Log a polar (see the module text) into an open recording."""
    c = _chart(polar)
    n = len(c.tws)
    opt = {k: _per_tws(polar, k, n) for k in ("beat_angle_deg", "beat_speed_kn",
                                              "run_angle_deg", "run_speed_kn")}
    cols = [tws_colour(i, n) for i in range(n)]
    r_max = c.r_max

    # --- polar diagram (wind from the top of the view, starboard half)
    base = "polar/diagram"
    chart2d.polar_grid(rec, f"{base}/grid", r_max, ring_step=c.ring_kn)

    def xy(a_deg: np.ndarray, s: np.ndarray) -> np.ndarray:
        a = np.radians(a_deg)
        return np.stack([s * np.sin(a), -s * np.cos(a)], -1)

    _log_curves(rec, base, c, opt, cols, xy)
    chart2d.legend(rec, f"{base}/legend", (-0.42 * r_max, -0.95 * r_max),
                   [f"TWS {w:g} kn" for w in c.tws], cols, dy=0.08 * r_max)
    chart2d.label_points(rec, f"{base}/key", [[-0.42 * r_max, (-0.95 + 0.08 * (n + 0.6)) * r_max],
                                             [-0.42 * r_max, (-0.95 + 0.08 * (n + 1.4)) * r_max]],
                         ["small dot: computed point", "large dot: beat / run VMG optimum"])
    chart2d.label_points(rec, f"{base}/wind", [[0.0, -1.12 * r_max]], ["true wind ↓"])

    # --- speed vs TWA (x: TWA deg, y: speed kn)
    base = "polar/speed_vs_twa"
    x0, x1 = c.x0, c.x1
    ysc = SPEED_VS_TWA_ASPECT * (x1 - x0) / r_max
    chart2d.cartesian_axes(rec, f"{base}/axes", (x0, x1), (0.0, r_max), x_unit="°", y_unit="kn",
                           y_scale=ysc, x_ticks=chart2d.ticks(x0, x1, 8),
                           x_title="TWA [deg]", y_title="boat speed [kn]")

    def xy2(a_deg: np.ndarray, s: np.ndarray) -> np.ndarray:
        return np.stack([np.asarray(a_deg, float), -np.asarray(s, float) * ysc], -1)

    _log_curves(rec, base, c, opt, cols, xy2)
    chart2d.legend(rec, f"{base}/legend", (x1 + 0.04 * (x1 - x0), -r_max * ysc),
                   [f"TWS {w:g} kn" for w in c.tws], cols, dy=0.075 * r_max * ysc)

    if c.sails:
        _log_crossover(rec, c.tws, c.twa, c.spd, c.sails)


def _log_curves(rec: Any, base: str, c: _Chart, opt: Mapping[str, np.ndarray],
                cols: Sequence[list[int]], xy: Any) -> None:
    """Per TWS: the curve, the computed points and the optima, placed by ``xy(angle, speed)``."""
    import rerun as rr

    for i, w in enumerate(c.tws):
        path = f"{base}/tws_{w:g}kn"
        a, s = c.curves[i]
        if a.size > 1:
            rec.log(f"{path}/curve", rr.LineStrips2D(
                [xy(a, s)], colors=[cols[i]], radii=rr.Radius.ui_points(1.6)), static=True)
        ok = np.isfinite(c.spd[i])
        if ok.any():
            rec.log(f"{path}/points", rr.Points2D(
                xy(c.twa[ok], c.spd[i][ok]), colors=[cols[i]], radii=rr.Radius.ui_points(3.5)),
                static=True)
        _log_optima(rec, f"{path}/optima", opt, i, cols[i], xy)


def _log_optima(rec: Any, path: str, opt: Mapping[str, np.ndarray], i: int, col: list[int],
                xy: Any) -> None:
    import rerun as rr

    pts, labels = [], []
    for k in ("beat", "run"):
        a, s = opt[f"{k}_angle_deg"][i], opt[f"{k}_speed_kn"][i]
        if math.isfinite(a) and math.isfinite(s):
            pts.append(xy(np.array([a]), np.array([s]))[0])
            labels.append(f"{k} {a:.0f}° {s:.2f} kn")
    if pts:
        rec.log(path, rr.Points2D(np.array(pts), colors=[col], radii=rr.Radius.ui_points(5.0),
                                  labels=labels, show_labels=False, draw_order=15.0), static=True)


def _log_crossover(rec: Any, tws: np.ndarray, twa: np.ndarray, spd: np.ndarray,
                   sails: Sequence[Sequence[Any]]) -> None:
    """Best sail per (TWA, TWS) cell: columns are the TWAs, rows the TWSs (strong wind up)."""
    import rerun as rr

    base = "polar/crossover"
    names = sorted({str(x) for row in sails for x in row if x not in (None, "")})
    if not names:
        return
    ids = {nm: k + 1 for k, nm in enumerate(names)}
    colours = {nm: SAIL_COLOURS[(ids[nm] - 1) % len(SAIL_COLOURS)] for nm in names}
    rec.log(base, rr.AnnotationContext([(ids[nm], nm, colours[nm]) for nm in names]), static=True)
    xs, ys, cls, labels = [], [], [], []
    for i in range(len(tws)):
        for j in range(len(twa)):
            sname = sails[i][j] if j < len(sails[i]) else None
            if sname in (None, "") or not np.isfinite(spd[i, j]):
                continue
            xs.append(float(j))
            ys.append(-float(i))
            cls.append(ids[str(sname)])
            labels.append(f"{sname} {spd[i, j]:.2f} kn (TWA {twa[j]:g}°, TWS {tws[i]:g} kn)")
    if not xs:
        return
    rec.log(f"{base}/cells", rr.Points2D(np.stack([xs, ys], -1), radii=0.46, class_ids=cls,
                                         labels=labels, show_labels=False), static=True)
    step = max(1, math.ceil(len(twa) / 12))
    chart2d.label_points(rec, f"{base}/twa_axis",
                         [[float(j), 0.9] for j in range(0, len(twa), step)],
                         [f"{twa[j]:g}°" for j in range(0, len(twa), step)])
    chart2d.label_points(rec, f"{base}/tws_axis", [[-1.0, -float(i)] for i in range(len(tws))],
                         [f"{w:g} kn" for w in tws])
    chart2d.label_points(rec, f"{base}/titles",
                         [[0.5 * (len(twa) - 1), 1.6], [-1.0, -float(len(tws) - 1) - 0.9]],
                         ["TWA [deg]", "TWS [kn]"])
    chart2d.legend(rec, f"{base}/legend", (len(twa) + 0.2, -float(len(tws) - 1)),
                   [f"{nm}" for nm in names], [colours[nm] for nm in names], dy=0.8, radius=6.0)
    chart2d.label_points(rec, f"{base}/legend_title",
                         [[len(twa) + 0.2, -float(len(tws) - 1) - 0.8]], ["best sail set"])


def polar_bounds(polar: Mapping[str, Any] | None) -> dict[str, tuple[tuple[float, float],
                                                                     tuple[float, float]]]:
    """2-D view bounds ((x0, x1), (y0, y1)) per chart, so legends and labels are in view."""
    if polar is None:
        return {}
    c = _chart(polar)
    r, x0, x1 = c.r_max, c.x0, c.x1
    h = SPEED_VS_TWA_ASPECT * (x1 - x0)
    out = {"diagram": ((-0.6 * r, 1.2 * r), (-1.2 * r, 1.15 * r)),
           "speed_vs_twa": ((x0 - 0.12 * (x1 - x0), x1 + 0.25 * (x1 - x0)),
                            (-1.1 * h, 0.2 * h))}
    if c.sails:
        out["crossover"] = ((-2.0, len(c.twa) + 3.0), (-len(c.tws) - 0.5, 2.2))
    return out


def polar_blueprint(polar: Mapping[str, Any] | None = None) -> Any:
    """Diagram on the left; speed vs TWA over the crossover chart on the right."""
    import rerun.blueprint as rrb

    b = polar_bounds(polar)

    def view(name: str, key: str) -> Any:
        kw = {}
        if key in b:
            kw["visual_bounds"] = rrb.VisualBounds2D(x_range=b[key][0], y_range=b[key][1])
        return rrb.Spatial2DView(name=name, origin=f"/polar/{key}", **kw)

    return rrb.Blueprint(
        rrb.Horizontal(
            view("Polar diagram: boat speed [kn] by TWA [deg]", "diagram"),
            rrb.Vertical(view("Boat speed [kn] vs TWA [deg]", "speed_vs_twa"),
                         view("Sail crossover: best sail set by TWA and TWS", "crossover")),
            column_shares=[1, 1]),
        collapse_panels=True)
