"""Velocity made along the course (ORC 7.2.1) from the splined polar at 2-degree intervals.

The best-performance polar of a TWS is joined by the one C1 rule (:func:`polar_curve`: PCHIP
in boat speed vs TWA, zero slope at 180 deg) through the beat point, the converged TWA points
and the run point, and sampled every
2 deg between the beat and run angles, on both tacks. To reach a mark at course angle
theta (relative to the true wind, 0 = dead upwind) the boat may sail one or two legs; the
best average velocity along the course is where the ray at theta leaves the convex hull of
the sampled velocity points, so VMC(theta) = max over leg pairs (i, j) of the distance at
which the segment p_i -> p_j crosses the ray (a single leg when i = j). This gives VMG
upwind / downwind as the special cases theta = 0 and 180 deg.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.vpp.polar import Polar

Arr = NDArray[np.float64]


def polar_curve(angles_deg: Arr, speeds_kn: Arr) -> Any:
    """The one rule that joins a polar's solved points (plots, VMC, handicaps, router
    tables): PCHIP through (TWA, boat speed) (``forces.interp``: C1, and never above or below
    its neighbouring points, so the curve reads 9.73 kn dead downwind where the VPP says
    9.73); when the last point is at 180 deg the curve is mirrored there (zero slope at 180,
    the polar is symmetric). Linear through two points. Returns a callable of the angle."""
    from yachtsim.forces.interp import pchip

    a = np.asarray(angles_deg, dtype=float)
    v = np.asarray(speeds_kn, dtype=float)
    if a.size < 2:
        return lambda x: np.full(np.shape(x), v[0] if v.size else np.nan)
    if a[-1] >= 180.0 - 1e-9 and a.size >= 3:
        a = np.r_[a, 360.0 - a[-2::-1][:2]]
        v = np.r_[v, v[-2::-1][:2]]
    return pchip(a, v, "hold")


def splined_speeds(polar: Polar, tws_kn: float, step_deg: float = 2.0
                   ) -> tuple[Arr, Arr]:
    """(angles_deg, speeds_kn) of the splined polar at ``tws_kn`` from the beat to the run
    angle every ``step_deg`` (linear interpolation between the polar's TWS rows)."""
    tws = np.asarray(polar.tws_kn, dtype=float)
    if not (tws.min() - 1e-9 <= tws_kn <= tws.max() + 1e-9):
        raise ValueError(f"TWS {tws_kn} kn outside the polar's range {tws.min()}..{tws.max()}")
    sp = np.where(polar.converged, polar.speed_kn, np.nan)
    ba = np.where(polar.beat_converged, polar.beat["angle_deg"], np.nan)
    bv = np.where(polar.beat_converged, polar.beat["vmg_kn"], np.nan)
    ra = np.where(polar.run_converged, polar.run["angle_deg"], np.nan)
    rv = np.where(polar.run_converged, polar.run["vmg_kn"], np.nan)

    def at(a: Arr) -> Arr:
        if tws.size == 1:
            return np.asarray(a, dtype=float)[0]
        return np.array([np.interp(tws_kn, tws, col) for col in np.atleast_2d(a.T)]).reshape(
            np.shape(a)[1:])

    spv, b_a, b_v, r_a, r_v = at(sp), float(at(ba)), float(at(bv)), float(at(ra)), float(at(rv))
    if not all(math.isfinite(v) for v in (b_a, b_v, r_a, r_v)):
        return np.array([]), np.array([])
    twa = np.asarray(polar.twa_deg, dtype=float)
    keep = np.isfinite(spv) & (twa > b_a + 1e-6) & (twa < r_a - 1e-6)
    a = np.r_[b_a, twa[keep], r_a]
    v = np.r_[b_v / math.cos(math.radians(b_a)), spv[keep],
              r_v / max(abs(math.cos(math.radians(r_a))), 1e-9)]
    f = polar_curve(a, v)
    grid = np.unique(np.r_[np.arange(math.ceil(b_a / step_deg) * step_deg, r_a, step_deg),
                           b_a, r_a])
    return grid, np.asarray(f(grid), dtype=float)


def vmc(polar: Polar, tws_kn: float, course_deg: Any, step_deg: float = 2.0
        ) -> dict[str, Any]:
    """Best VMC (kn) towards course angle(s) ``course_deg`` (0 = upwind), with the legs."""
    ang, spd = splined_speeds(polar, tws_kn, step_deg)
    th = np.atleast_1d(np.abs(np.asarray(course_deg, dtype=float)))
    if ang.size == 0:
        nan = np.full(th.shape, np.nan)
        return {"course_deg": th.tolist(), "vmc_kn": nan.tolist(), "leg1_twa_deg": nan.tolist(),
                "leg2_twa_deg": nan.tolist(), "leg2_fraction": nan.tolist()}
    a = np.r_[ang, -ang]
    v = np.r_[spd, spd]
    px, py = v * np.sin(np.radians(a)), v * np.cos(np.radians(a))  # x across, y upwind
    dx, dy = np.sin(np.radians(th)), np.cos(np.radians(th))  # (K,)
    # segment p_i + t (p_j - p_i) = r d: cross products (K, N, N)
    ex = px[None, :] - px[:, None]
    ey = py[None, :] - py[:, None]
    den = dx[:, None, None] * ey[None] - dy[:, None, None] * ex[None]
    num_t = dy[:, None, None] * px[None, :, None] - dx[:, None, None] * py[None, :, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num_t / den
        r = (px[None, :, None] + t * ex[None]) * dx[:, None, None] \
            + (py[None, :, None] + t * ey[None]) * dy[:, None, None]
    ok = np.isfinite(t) & (t >= -1e-12) & (t <= 1 + 1e-12)
    # single legs (i = j): VMC = |p_i| when p_i lies on the ray
    single = np.abs(px[None] * dy[:, None] - py[None] * dx[:, None]) < 1e-9 * (1 + v[None])
    r = np.where(ok, r, -np.inf)
    n = a.size
    flat = r.reshape(th.size, -1)
    best = np.argmax(flat, axis=1)
    rb = flat[np.arange(th.size), best]
    i, j = np.divmod(best, n)
    tb = t.reshape(th.size, -1)[np.arange(th.size), best]
    r1 = np.where(single, (px[None] * dx[:, None] + py[None] * dy[:, None]), -np.inf).max(axis=1)
    use1 = r1 >= rb
    vmc_kn = np.where(use1, r1, rb)
    leg1 = np.where(use1, th, a[i])
    leg2 = np.where(use1, th, a[j])
    frac = np.where(use1, 0.0, tb)
    return {"course_deg": th.tolist(), "vmc_kn": vmc_kn.tolist(), "leg1_twa_deg": leg1.tolist(),
            "leg2_twa_deg": leg2.tolist(), "leg2_fraction": frac.tolist()}
