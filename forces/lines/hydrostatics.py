"""Upright hydrostatics of an offsets hull (ORC 4.1, 4.2) and the flotation conditions.

A flotation plane upright is ``z = c0 + tau (x - x_ref)`` in the file axes (x from the stem,
z up). Quantities (canoe body unless named "total"): displaced volume, LCB, VCB, waterplane
area, LCF, waterline ends and length, maximum waterline beam, canoe draft, maximum section
area AMS1 and its position, Cp, Cm, Cwp, wetted areas of the canoe body and of each
appendage.

Integration along x: trapezoidal rule over the stations, with the waterline ends inserted as
zero-area stations where the keel line crosses the water (linear interpolation of the
immersion between the last dry and the first wet station), so that overhangs do not smear
volume forward of the true ends. Section integrals are exact for the polygonal sections.
Wetted area: the immersed girth of each station is resampled at equal fractions and
adjacent stations are joined by triangles (so the longitudinal slope of the surface counts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from yachtsim.forces.lines.sections import Sections, breadth, clip_moments, smooth_integral, trapz
from yachtsim.forces.lines.stripping import StrippedHull


@dataclass(frozen=True)
class Plane:
    """Upright flotation plane ``z = c0 + tau (x - x_ref)`` (file axes, metres)."""

    c0: float
    tau: float = 0.0
    x_ref: float = 0.0

    def c(self, x: np.ndarray) -> np.ndarray:
        return self.c0 + self.tau * (np.asarray(x, float) - self.x_ref)

    def raised(self, dz_fwd: float, dz_aft: float, x_fwd: float, x_aft: float) -> Plane:
        """This plane raised by ``dz_fwd`` at ``x_fwd`` and ``dz_aft`` at ``x_aft``."""
        slope = (dz_aft - dz_fwd) / max(x_aft - x_fwd, 1e-9)
        c_f = float(self.c(x_fwd)) + dz_fwd
        return Plane(c0=c_f + (self.tau + slope) * (self.x_ref - x_fwd), tau=self.tau + slope,
                     x_ref=self.x_ref)


def waterline_ends(canoe: Sections, full: Sections, plane: Plane
                   ) -> tuple[float, float, np.ndarray]:
    """Forward and aft ends of the canoe-body waterline, and the wet-station mask."""
    x = canoe.x
    zmin = np.where(np.isfinite(canoe.zmin), canoe.zmin, full.zmin)
    d = plane.c(x) - zmin
    wet = d > 0
    if not wet.any():
        return float("nan"), float("nan"), wet
    i0 = int(np.flatnonzero(wet)[0])
    i1 = int(np.flatnonzero(wet)[-1])
    xf, xa = float(x[i0]), float(x[i1])
    if i0 > 0 and np.isfinite(d[i0 - 1]):
        # the keel line is smooth under water but usually kinks at the stem: extrapolate
        # the immersion of the first two wet stations, within the last dry interval
        xf = x[i0 - 1] + (x[i0] - x[i0 - 1]) * (-d[i0 - 1]) / (d[i0] - d[i0 - 1])
        if i0 + 1 <= i1 and d[i0 + 1] > d[i0] and x[i0 + 1] > x[i0]:
            xe = x[i0] - d[i0] * (x[i0 + 1] - x[i0]) / (d[i0 + 1] - d[i0])
            xf = float(np.clip(xe, x[i0 - 1], x[i0]))
    if i1 < x.size - 1 and np.isfinite(d[i1 + 1]):
        xa = x[i1] + (x[i1 + 1] - x[i1]) * d[i1] / (d[i1] - d[i1 + 1])
        if i1 - 1 >= i0 and d[i1 - 1] > d[i1] and x[i1] > x[i1 - 1]:
            xe = x[i1] + d[i1] * (x[i1] - x[i1 - 1]) / (d[i1 - 1] - d[i1])
            xa = float(np.clip(xe, x[i1], x[i1 + 1]))
    return float(xf), float(xa), wet


def with_ends(x: np.ndarray, vals: list[np.ndarray], xf: float, xa: float,
              wet: np.ndarray | None = None) -> tuple[np.ndarray, list[np.ndarray]]:
    """Restrict station values to [xf, xa] and add zero-valued end stations there, except
    where the end is the first / last station itself and wet (a vertical end: a barge, an
    immersed transom), whose value is kept."""
    keep_f = wet is not None and bool(wet[0]) and xf <= x[0]
    keep_a = wet is not None and bool(wet[-1]) and xa >= x[-1]
    inside = (x > xf) & (x < xa)
    xs = np.concatenate([[xf], x[inside], [xa]])
    out = [np.concatenate([[v[0] if keep_f else 0.0], v[inside], [v[-1] if keep_a else 0.0]])
           for v in vals]
    return xs, out


def _immersed_girth(sec: Sections, c: np.ndarray) -> list[np.ndarray | None]:
    """Per station: the immersed part of its surface polylines (starboard), as one polyline
    (pieces joined in order), or None when dry."""
    out: list[np.ndarray | None] = []
    for i, plist in enumerate(sec.pieces):
        pts: list[np.ndarray] = []
        for p in plist:
            if p.shape[0] < 2:
                continue
            for a, b in zip(p[:-1], p[1:], strict=True):
                ina, inb = a[1] <= c[i], b[1] <= c[i]
                if not (ina or inb):
                    continue
                if ina and inb:
                    aa, bb = a, b
                else:
                    t = (c[i] - a[1]) / (b[1] - a[1])
                    cut = a + t * (b - a)
                    aa, bb = (a, cut) if ina else (cut, b)
                if not pts or np.hypot(*(aa - pts[-1])) > 1e-12:
                    pts.append(aa)
                pts.append(bb)
        out.append(np.array(pts) if len(pts) >= 2 else None)
    return out


def _fractions(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    return cum / cum[-1] if cum[-1] > 0 else np.linspace(0, 1, cum.size), cum


def _tri_area(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    u = b - a
    v = c - a
    cx = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
    cy = u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2]
    cz = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    return 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)


def wetted_area(sec: Sections, plane: Plane, ends: tuple[float, float] | None = None,
                k: int = 24) -> float:
    """Wetted area (both sides) of the sections below the plane: neighbouring stations'
    immersed girths are matched at equal girth fractions (plus every vertex of either, so
    knuckles are kept) and joined by triangles."""
    x = sec.x
    c = plane.c(x)
    polys = _immersed_girth(sec, c)
    items: list[tuple[float, np.ndarray]] = []
    for i in range(x.size):
        if ends is not None and not (ends[0] <= x[i] <= ends[1]):
            continue
        p = polys[i]
        if p is None:
            zz = float(c[i])
            p = np.array([[0.0, zz], [0.0, zz]])
        items.append((float(x[i]), p))
    if ends is not None:
        if not items or items[0][0] > ends[0] + 1e-12:
            zf = float(plane.c(ends[0]))
            items.insert(0, (ends[0], np.array([[0.0, zf], [0.0, zf]])))
        if items[-1][0] < ends[1] - 1e-12:
            za = float(plane.c(ends[1]))
            items.append((ends[1], np.array([[0.0, za], [0.0, za]])))
    total = 0.0
    base = np.linspace(0.0, 1.0, k)
    for (x0, p0), (x1, p1) in zip(items[:-1], items[1:], strict=True):
        f0, _ = _fractions(p0)
        f1, _ = _fractions(p1)
        f = np.unique(np.concatenate([base, f0, f1]))
        q0 = np.stack([np.full(f.size, x0), np.interp(f, f0, p0[:, 0]),
                       np.interp(f, f0, p0[:, 1])], 1)
        q1 = np.stack([np.full(f.size, x1), np.interp(f, f1, p1[:, 0]),
                       np.interp(f, f1, p1[:, 1])], 1)
        total += float(_tri_area(q0[:-1], q0[1:], q1[1:]).sum()
                       + _tri_area(q0[:-1], q1[1:], q1[:-1]).sum())
    return 2.0 * total


def appendage_wetted_area(sec: Sections, plane: Plane) -> float:
    """Wetted area of a thin appendage: immersed girth (both sides) integrated along x
    (trapezoidal rule over its stations; the longitudinal slope of a foil surface is small)."""
    from yachtsim.forces.lines.sections import girth

    return float(trapz(girth(sec, plane.c(sec.x)), sec.x))


@dataclass(frozen=True)
class Upright:
    plane: Plane
    volume_canoe_m3: float
    volume_total_m3: float
    volume_parts_m3: dict[str, float]
    lcb_m: float  # total (with appendages), file x
    lcb_canoe_m: float
    vcb_m: float  # total, file z
    awp_m2: float
    lcf_m: float
    x_fwd_m: float
    x_aft_m: float
    lwl_m: float
    bwl_m: float
    tc_m: float
    tmax_m: float
    ams1_m2: float
    x_ams_m: float
    cp: float
    cm: float
    cwp: float
    wetted_canoe_m2: float
    wetted_parts_m2: dict[str, float]
    section_area_m2: np.ndarray  # canoe, per station
    section_area_total_m2: np.ndarray
    depth_total_m: np.ndarray  # immersed depth of each station (appendages included)


def upright(sh: StrippedHull, plane: Plane, wetted: bool = True) -> Upright:
    """Upright hydrostatics of the stripped hull at ``plane`` (``wetted=False``: skip the
    wetted areas, reported as nan)."""
    canoe, full = sh.canoe, sh.full
    x = sh.x
    c = plane.c(x)
    a_c, _, mz_c = clip_moments(canoe, 1.0, 0.0, c)
    a_f, _, mz_f = clip_moments(full, 1.0, 0.0, c)
    xf, xa, _wet = waterline_ends(canoe, full, plane)
    xs, (ac_e, acx_e) = with_ends(x, [a_c, a_c * x], xf, xa, _wet)
    v_c = float(smooth_integral(ac_e, xs))
    lcb_c = float(smooth_integral(acx_e, xs)) / max(v_c, 1e-12)
    # total = canoe + appendages (the appendage parts are integrated over their own stations)
    a_app = np.maximum(a_f - a_c, 0.0)
    v_app = float(trapz(a_app, x))
    v_t = v_c + v_app
    lcb_t = (lcb_c * v_c + float(trapz(a_app * x, x))) / max(v_t, 1e-12)
    mz_app = mz_f - mz_c
    xs2, (mzc_e,) = with_ends(x, [mz_c], xf, xa, _wet)
    vcb = (float(smooth_integral(mzc_e, xs2)) + float(trapz(mz_app, x))) / max(v_t, 1e-12)
    parts: dict[str, float] = {}
    for comp in sh.components:
        m = np.zeros(x.size, bool)
        m[list(comp.idx)] = True
        lo, hi = max(comp.idx[0] - 1, 0), min(comp.idx[-1] + 1, x.size - 1)
        sl = slice(lo, hi + 1)
        parts[comp.name] = parts.get(comp.name, 0.0) + float(trapz(np.where(m, a_app, 0)[sl],
                                                                      x[sl]))
    b = breadth(canoe, 1.0, 0.0, c)
    xs3, (b_e, bx_e) = with_ends(x, [b, b * x], xf, xa, _wet)
    awp = float(smooth_integral(b_e, xs3))
    lcf = float(smooth_integral(bx_e, xs3)) / max(awp, 1e-12)
    zmin_c = np.where(np.isfinite(canoe.zmin), canoe.zmin, np.inf)
    depth_c = np.where(np.isfinite(zmin_c), c - zmin_c, 0.0)
    depth_t = np.where(np.isfinite(full.zmin), c - full.zmin, 0.0)
    i_am = int(np.argmax(a_c))
    ams1 = float(a_c[i_am])
    bwl = float(b.max())
    lwl = xa - xf
    tc = float(max(depth_c.max(), 0.0))
    cm = ams1 / max(b[i_am] * depth_c[i_am], 1e-12)
    cp = v_c / max(ams1 * lwl, 1e-12)
    cwp = awp / max(lwl * bwl, 1e-12)
    wc = wetted_area(canoe, plane, (xf, xa)) if wetted else float("nan")
    wparts: dict[str, float] = {}
    for comp in sh.components if wetted else ():
        idx = np.array(comp.idx)
        sub = sh.appendage.subset(np.isin(np.arange(x.size), idx))
        wparts[comp.name] = wparts.get(comp.name, 0.0) + appendage_wetted_area(sub, plane)
    return Upright(plane=plane, volume_canoe_m3=v_c, volume_total_m3=v_t, volume_parts_m3=parts,
                   lcb_m=lcb_t, lcb_canoe_m=lcb_c, vcb_m=vcb, awp_m2=awp, lcf_m=lcf,
                   x_fwd_m=xf, x_aft_m=xa, lwl_m=lwl, bwl_m=bwl, tc_m=tc,
                   tmax_m=float(depth_t.max()), ams1_m2=ams1, x_ams_m=float(x[i_am]), cp=cp,
                   cm=cm, cwp=cwp, wetted_canoe_m2=wc, wetted_parts_m2=wparts,
                   section_area_m2=a_c, section_area_total_m2=a_f, depth_total_m=depth_t)


def volume_at(sh: StrippedHull, plane: Plane) -> float:
    return upright(sh, plane).volume_total_m3


def plane_at_volume(sh: StrippedHull, volume_m3: float, x_g: float | None = None,
                    z_g: float | None = None) -> Plane:
    """Upright plane with the given total displaced volume: level in the file axes when
    ``x_g`` is None, else free to trim with the LCB under ``x_g``.

    Solved on the full sections (whose trapezoid volume can differ from :func:`upright`'s
    end-corrected one by a few parts in 10^4), then the level is corrected once with the
    waterplane area so that ``upright(...).volume_total_m3`` matches.
    """
    from yachtsim.forces.lines.stability import float_free

    x_ref = x_g if x_g is not None else 0.5 * float(sh.x.min() + sh.x.max())
    fl = float_free(sh.full, volume_m3, x_ref, z_g, np.array([0.0]), free_trim=x_g is not None)
    pl = Plane(c0=float(fl.c0[0]), tau=float(fl.tau[0]), x_ref=x_ref)
    for _ in range(3):
        u = upright(sh, pl, wetted=False)
        dv = volume_m3 - u.volume_total_m3
        if abs(dv) < 1e-9 * volume_m3:
            break
        pl = Plane(c0=pl.c0 + dv / max(u.awp_m2, 1e-9), tau=pl.tau, x_ref=pl.x_ref)
    return pl


def plane_from_freeboards(sh: StrippedHull, x_fwd: float, x_aft: float, fb_fwd: float,
                          fb_aft: float, corr_fwd: float = 0.0, corr_aft: float = 0.0) -> Plane:
    """Measurement flotation through the freeboards measured at two stations (ORC 4.1):
    the water is ``fb`` below the sheer (top point + FFPV/FAPV correction)."""
    zs_f = float(np.interp(x_fwd, sh.x, sh.sheer_z)) + corr_fwd
    zs_a = float(np.interp(x_aft, sh.x, sh.sheer_z)) + corr_aft
    zf, za = zs_f - fb_fwd, zs_a - fb_aft
    tau = (za - zf) / max(x_aft - x_fwd, 1e-9)
    return Plane(c0=zf, tau=tau, x_ref=x_fwd)
