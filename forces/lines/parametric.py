"""A yacht-like parametric hull from main dimensions, written as an ORC offsets file.

The hull (file axes: x aft from the stem, z up from the design waterline, y half-breadth):

* sheer height ``zs(x)`` linear from ``freeboard_fwd`` at the stem to ``freeboard_aft`` at the
  transom, with a 4 cm sag amidships; sheer half-breadth ``Bs(x)``: an elliptic-like entrance
  from the stem to the maximum beam (at ``x_d + 0.04 LWL``) and a parabolic run to the transom;
* keel line (canoe-body centreline bottom) ``zk(x)``: a straight raked stem above water, then
  ``-Tc (1 - u^e)`` forward and aft of the deepest section ``x_d`` (``u`` = 1 at the waterline
  ends), rising with its end slope in the aft overhang (or ending at the transom immersion);
* sections: ``y = Bs (1 - r^p)^q`` with ``r = (zs - z)/(zs - zk)`` (vertical tangent at the
  sheer, rounded bilge). ``p, q`` are solved so the deepest section has the given BWL and
  AMAX; ``e`` and ``x_d`` so the canoe body has the given volume and LCB;
* keel fin and rudder: trapezoidal planforms with quarter-chord sweep and NACA 4-digit
  thickness; the bulb an ellipsoid of the given length, width and height under the fin tip.

The overhang split follows :mod:`forces.boat.derive` (60 % of LOA - LWL forward) unless the
transom is immersed (then the waterline reaches the transom).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yachtsim.forces.boat.model import Boat, Foil, Keel
from yachtsim.forces.lines.offsets import OffsetsFile, Station

_GZ, _GWZ = np.polynomial.legendre.leggauss(24)


def naca_half(xi: np.ndarray, tc: float, chord: np.ndarray) -> np.ndarray:
    """NACA 4-digit half thickness (open trailing edge), metres."""
    xi = np.clip(xi, 0.0, 1.0)
    t = 0.2969 * np.sqrt(xi) - 0.1260 * xi - 0.3516 * xi**2 + 0.2843 * xi**3 - 0.1015 * xi**4
    return 5.0 * tc * chord * t


@dataclass(frozen=True)
class FoilGeom:
    """A trapezoidal foil in file axes (x from the stem, z above the design waterline)."""

    x_qc_root: float
    z_root: float
    span: float  # of the fin part
    root_chord: float
    tip_chord: float
    tc: float
    sweep_rad: float

    def half(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        s = self.z_root - z
        chord = self.root_chord + (self.tip_chord - self.root_chord) * s / self.span
        chord = np.clip(chord, 1e-6, 1.15 * max(self.root_chord, self.tip_chord))
        x_le = self.x_qc_root + s * math.tan(self.sweep_rad) - 0.25 * chord
        xi = (x - x_le) / chord
        inside = (xi >= 0.0) & (xi <= 1.0) & (s <= self.span) & (s >= -0.6)
        return np.where(inside, naca_half(xi, self.tc, chord), 0.0)

    def x_range(self) -> tuple[float, float]:
        s = np.array([-0.3, 0.0, self.span])
        chord = self.root_chord + (self.tip_chord - self.root_chord) * s / self.span
        x_le = self.x_qc_root + s * math.tan(self.sweep_rad) - 0.25 * chord
        return float(x_le.min()), float((x_le + chord).max())

    def vertices(self) -> list[float]:
        out = []
        for s, c in ((0.0, self.root_chord), (self.span, self.tip_chord)):
            x_le = self.x_qc_root + s * math.tan(self.sweep_rad) - 0.25 * c
            out += [x_le + 0.004 * c, x_le + 0.996 * c]
        return out


@dataclass(frozen=True)
class BulbGeom:
    x_nose: float
    length: float
    width: float
    height: float
    z_axis: float

    def half(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        xi = (x - self.x_nose) / self.length
        f = np.sqrt(np.clip(1.0 - (2.0 * xi - 1.0) ** 2, 0.0, None))
        a = 0.5 * self.width * f
        b = 0.5 * self.height * f
        bb = np.where(b > 1e-9, b, 1.0)
        w = 1.0 - ((z - self.z_axis) / bb) ** 2
        return np.where((b > 1e-9) & (w > 0), a * np.sqrt(np.clip(w, 0, None)), 0.0)


@dataclass(frozen=True)
class ParametricHull:
    loa: float
    lwl: float
    x_fp: float
    x_ap: float
    x_d: float
    tc: float
    bmax: float
    fb_fwd: float
    fb_aft: float
    e: float
    p: float
    q: float
    r_t: float
    d_tr: float  # transom immersion (0: above water)
    keel: FoilGeom | None = None
    bulb: BulbGeom | None = None
    rudder: FoilGeom | None = None
    sag: float = 0.04

    # ---- canoe body ----
    def zs(self, x):
        xi = np.clip(np.asarray(x, float) / self.loa, 0.0, 1.0)
        return self.fb_fwd + (self.fb_aft - self.fb_fwd) * xi - self.sag * 4 * xi * (1 - xi)

    def zk(self, x):
        x = np.asarray(x, float)
        zs0 = float(self.zs(0.0))
        fwd_over = zs0 * (self.x_fp - x) / max(self.x_fp, 1e-9)
        u = np.clip((self.x_d - x) / (self.x_d - self.x_fp), 0.0, 1.0)
        fwd = -self.tc * (1.0 - u**self.e)
        v = np.clip((x - self.x_d) / (self.x_ap - self.x_d), 0.0, 1.0)
        aft = -self.tc + (self.tc - self.d_tr) * v**self.e
        slope = (self.tc - self.d_tr) * self.e / (self.x_ap - self.x_d)
        aft_over = np.minimum(slope * (x - self.x_ap), 0.6 * self.zs(x))
        out = np.where(x < self.x_fp, fwd_over, np.where(x <= self.x_d, fwd,
                       np.where(x <= self.x_ap, aft, aft_over)))
        return out

    def x_m(self) -> float:
        return min(self.x_d + 0.04 * self.lwl, 0.8 * self.loa)

    def bs(self, x):
        x = np.asarray(x, float)
        xm = self.x_m()
        f_f = np.clip(1.0 - ((xm - x) / xm) ** 2, 0.0, 1.0) ** 0.55
        f_a = 1.0 - (1.0 - self.r_t) * ((x - xm) / (self.loa - xm)) ** 2
        return np.maximum(0.5 * self.bmax * np.where(x <= xm, f_f, f_a), 0.004)

    def y_hull(self, x, z):
        zs, zk = self.zs(x), self.zk(x)
        h = np.maximum(zs - zk, 1e-9)
        r = np.clip((zs - z) / h, 0.0, 1.0)
        return self.bs(x) * np.clip(1.0 - r**self.p, 0.0, 1.0) ** self.q

    def z_of_y(self, x: float, y: float) -> float:
        """Height on the hull section at ``x`` where the half-breadth is ``y``."""
        bs = float(self.bs(x))
        frac = min(y / bs, 0.999999) ** (1.0 / self.q)
        r = (1.0 - frac) ** (1.0 / self.p)
        zs, zk = float(self.zs(x)), float(self.zk(x))
        return zs - r * (zs - zk)

    def immersed_area(self, x: np.ndarray) -> np.ndarray:
        """Canoe section area below z = 0 (Gauss in z), full section."""
        x = np.asarray(x, float)
        zk = self.zk(x)
        top = np.minimum(self.zs(x), 0.0)
        lo = np.minimum(zk, top)
        half = 0.5 * (top - lo)
        zz = lo[..., None] + half[..., None] * (_GZ + 1.0)
        y = self.y_hull(x[..., None], zz)
        return 2.0 * (y * _GWZ).sum(-1) * half

    def appendage_half(self, x, z):
        out = np.zeros(np.broadcast_shapes(np.shape(x), np.shape(z)))
        for g in (self.keel, self.bulb, self.rudder):
            if g is not None:
                out = np.maximum(out, g.half(x, z))
        return out


def _solve_section(hull: ParametricHull, bwl: float, amax: float) -> tuple[float, float]:
    x = hull.x_d
    zs, bs = float(hull.zs(x)), float(hull.bs(x))
    r0 = zs / (zs + hull.tc)
    ratio = min(0.5 * bwl / bs, 0.995)

    def q_of(p: float) -> float:
        return math.log(ratio) / math.log(1.0 - r0**p)

    def area(p: float) -> float:
        h = ParametricHull(**{**hull.__dict__, "p": p, "q": q_of(p)})
        return float(h.immersed_area(np.array([x]))[0])

    lo, hi = 1.05, 30.0
    a_lo, a_hi = area(lo), area(hi)
    if amax <= min(a_lo, a_hi) or amax >= max(a_lo, a_hi):
        p = lo if abs(amax - a_lo) < abs(amax - a_hi) else hi
        return p, q_of(p)
    inc = a_hi > a_lo
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if (area(mid) < amax) == inc:
            lo = mid
        else:
            hi = mid
    p = 0.5 * (lo + hi)
    return p, q_of(p)


def _fit(h0: ParametricHull, bwl: float, amax: float, vol: float, lcb_file: float
         ) -> ParametricHull:
    xs = np.linspace(0.0, h0.loa, 400)

    def build(e: float, xd: float) -> ParametricHull:
        h = ParametricHull(**{**h0.__dict__, "e": e, "x_d": xd})
        p, q = _solve_section(h, bwl, amax)
        return ParametricHull(**{**h.__dict__, "p": p, "q": q})

    def resid(e: float, xd: float) -> np.ndarray:
        h = build(e, xd)
        a = h.immersed_area(xs)
        v = float(np.trapezoid(a, xs))
        lcb = float(np.trapezoid(a * xs, xs)) / max(v, 1e-12)
        return np.array([v / vol - 1.0, (lcb - lcb_file) / h0.lwl])

    e, xd = 2.0, h0.x_fp + 0.5 * h0.lwl
    lo_xd, hi_xd = h0.x_fp + 0.25 * h0.lwl, h0.x_fp + 0.75 * h0.lwl
    for _ in range(25):
        r = resid(e, xd)
        if np.max(np.abs(r)) < 1e-6:
            break
        de, dx = 1e-4 * e, 1e-4 * h0.lwl
        jac = np.column_stack([(resid(e + de, xd) - r) / de, (resid(e, xd + dx) - r) / dx])
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            break
        scale = min(1.0, 0.5 * e / max(abs(step[0]), 1e-12), 0.1 * h0.lwl / max(abs(step[1]),
                                                                                  1e-12))
        e = float(np.clip(e + scale * step[0], 0.6, 12.0))
        xd = float(np.clip(xd + scale * step[1], lo_xd, hi_xd))
    return build(e, xd)


def hull_from_boat(boat: Boat) -> tuple[ParametricHull, list[str]]:
    """The parametric hull fitted to a boat's main dimensions (see the module docstring)."""
    from yachtsim.forces.boat.derive import main_dimension_parameters

    h = boat.hull
    dims = main_dimension_parameters(boat)  # the same completed dimensions the models use
    notes = list(dims.notes)
    lwl, loa, bwl, bmax, tc = dims.lwl_m, dims.loa_m, dims.bwl_m, dims.beam_max_m, dims.tc_m
    vol, amax = dims.volume_m3, dims.amax_m2
    d_tr = h.transom_depth_m
    over = max(loa - lwl, 0.0)
    if d_tr > 0:
        x_fp = over
        x_ap = loa
    else:
        x_fp = 0.6 * over
        x_ap = x_fp + lwl
    lcb = dims.lcb_m + x_fp
    r_t = 0.72
    if h.transom_beam_m > 0 and d_tr > 0:
        r_t = 0.9
    h0 = ParametricHull(loa=loa, lwl=lwl, x_fp=x_fp, x_ap=x_ap, x_d=x_fp + 0.5 * lwl, tc=tc,
                        bmax=bmax, fb_fwd=h.freeboard_fwd_m, fb_aft=h.freeboard_aft_m, e=2.0,
                        p=2.0, q=0.5, r_t=r_t, d_tr=d_tr)
    hull = _fit(h0, bwl, amax, vol, lcb)
    if h.transom_beam_m > 0 and d_tr > 0:
        # transom sheer beam so that the immersed transom has the given waterline beam
        lo, hi = 0.2, 1.0
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            t = ParametricHull(**{**hull.__dict__, "r_t": mid})
            if 2.0 * float(t.y_hull(loa, 0.0)) < h.transom_beam_m:
                lo = mid
            else:
                hi = mid
        hull = _fit(ParametricHull(**{**hull.__dict__, "r_t": 0.5 * (lo + hi)}), bwl, amax,
                    vol, lcb)
    keel = bulb = rudder = None
    if boat.keel is not None:
        k: Keel = boat.keel
        has_bulb = k.bulb_length_m > 0 and k.bulb_height_m > 0 and k.bulb_width_m > 0
        z_root = k.z_root_m if k.z_root_m is not None else -tc
        span_f = k.span_m - (0.5 * k.bulb_height_m if has_bulb else 0.0)
        x_qc = (k.x_root_le_m + 0.25 * k.root_chord_m + x_fp) if k.x_root_le_m is not None \
            else lcb
        keel = FoilGeom(x_qc_root=x_qc, z_root=z_root, span=span_f, root_chord=k.root_chord_m,
                        tip_chord=k.tip_chord_m, tc=k.thickness_ratio,
                        sweep_rad=math.radians(k.sweep_deg))
        if has_bulb:
            x_qc_tip = x_qc + span_f * math.tan(keel.sweep_rad)
            bulb = BulbGeom(x_nose=x_qc_tip - 0.45 * k.bulb_length_m, length=k.bulb_length_m,
                            width=k.bulb_width_m, height=k.bulb_height_m,
                            z_axis=z_root - span_f)
    if boat.rudders:
        r: Foil = boat.rudders[0]
        z_root = r.z_root_m if r.z_root_m is not None else 0.0
        x_qc = (r.x_root_le_m + 0.25 * r.root_chord_m + x_fp) if r.x_root_le_m is not None \
            else x_fp + 0.95 * lwl
        rudder = FoilGeom(x_qc_root=x_qc, z_root=z_root, span=r.span_m,
                          root_chord=r.root_chord_m, tip_chord=r.tip_chord_m,
                          tc=r.thickness_ratio, sweep_rad=math.radians(r.sweep_deg))
        if boat.rudders[0].twin:
            notes.append("twin rudders are not drawn in the parametric hull")
    hull = ParametricHull(**{**hull.__dict__, "keel": keel, "bulb": bulb, "rudder": rudder})
    return hull, notes


def station_positions(hull: ParametricHull, density: int = 1) -> np.ndarray:
    """ORC spacing (5 % of LOA, 2.5 % in the front 15 %), subdivided ``density`` times, plus
    stations across the keel, bulb and rudder and at their corners."""
    base = np.concatenate([np.arange(0.0, 0.15, 0.025), np.arange(0.15, 1.0001, 0.05)])
    fr = np.concatenate([np.linspace(a, b, density + 1)[:-1] for a, b in
                         zip(base[:-1], base[1:], strict=True)] + [np.array([1.0])])
    xs = list(fr * hull.loa)
    extra: list[float] = []
    for g, n in ((hull.keel, 10), (hull.rudder, 6)):
        if g is None:
            continue
        lo, hi = g.x_range()
        extra += list(np.linspace(lo, hi, n * density + 1)) + g.vertices()
    if hull.bulb is not None:
        b = hull.bulb
        extra += list(np.linspace(b.x_nose, b.x_nose + b.length, 8 * density + 1)[1:-1])
        extra += [b.x_nose + 0.002 * b.length, b.x_nose + 0.998 * b.length]
    extra = [x for x in extra if 0.0 < x < hull.loa]
    allx = np.sort(np.array(xs + extra))
    keep = [allx[0]]
    for x in allx[1:]:
        if x - keep[-1] > 0.003:
            keep.append(x)
    return np.array(keep)


def _intervals(mask: np.ndarray) -> list[tuple[int, int]]:
    out = []
    i = 0
    n = mask.size
    while i < n:
        if mask[i]:
            j = i
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append((i, j))
            i = j + 1
        else:
            i += 1
    return out


def station_points(hull: ParametricHull, x: float, points: int = 40
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(z, y, ptc) of one station, bottom up, metres (``points`` on the hull curve)."""
    k_h = points
    zk, zs = float(hull.zk(x)), float(hull.zs(x))
    z_lo = min(zk, zs) - 0.05
    if hull.keel is not None:
        z_lo = min(z_lo, hull.keel.z_root - hull.keel.span - 0.01)
    if hull.bulb is not None:
        z_lo = min(z_lo, hull.bulb.z_axis - 0.5 * hull.bulb.height - 0.01)
    if hull.rudder is not None:
        z_lo = min(z_lo, hull.rudder.z_root - hull.rudder.span - 0.01)
    zg = np.linspace(z_lo, zk, 600)
    ya = hull.appendage_half(x, zg)
    yh_g = np.where(zg >= zk, hull.y_hull(x, zg), 0.0)
    present = ya > 1e-4
    z_pts: list[float] = []
    y_pts: list[float] = []
    c_pts: list[int] = []
    # junction with the hull: the appendage reaches the keel line
    y_at_zk = float(hull.appendage_half(x, zk))
    ivals = _intervals(present)
    joined = y_at_zk > 1e-4
    if joined:
        z_j = zk
        for _ in range(60):  # where the hull half-breadth equals the appendage half-thickness
            zz = np.linspace(zk, zk + 0.6 * (zs - zk), 400)
            diff = hull.y_hull(x, zz) - hull.appendage_half(x, zz)
            idx = np.flatnonzero(diff >= 0)
            z_j = float(zz[idx[0]]) if idx.size else zk
            break
        if ivals and ivals[-1][1] == zg.size - 1:
            ivals[-1] = (ivals[-1][0], zg.size - 1)
    n_k = max(points // 2, 8)
    for m, (i0, i1) in enumerate(ivals):
        last_joined = joined and m == len(ivals) - 1
        za, zb = float(zg[i0]), (z_j if last_joined else float(zg[i1]))
        zz = za + (zb - za) * (1 - np.cos(np.linspace(0, np.pi, n_k))) / 2
        yy = hull.appendage_half(x, zz)
        if last_joined:
            yy[-1] = float(hull.y_hull(x, zb))
        z_pts.append(za)
        y_pts.append(0.0)
        c_pts.append(0)
        z_pts += list(zz[1:] if yy[0] <= 1e-4 else zz)
        y_pts += list(yy[1:] if yy[0] <= 1e-4 else yy)
        c_pts += [0] * (len(zz) - (1 if yy[0] <= 1e-4 else 0))
        if not last_joined:
            z_pts.append(zb)
            y_pts.append(0.0)
            c_pts.append(0)
            nxt = float(zg[ivals[m + 1][0]]) if m + 1 < len(ivals) else zk
            z_pts.append(0.5 * (zb + nxt))
            y_pts.append(-0.2)
            c_pts.append(2)
    del yh_g
    if joined:
        s_start = float(np.clip((z_j - zk) / max(zs - zk, 1e-9), 0.0, 1.0))
        s = s_start + (1.0 - s_start) * (1 - np.cos(np.linspace(0, np.pi, k_h + 1))) / 2
        s = s[1:]
    else:
        s = (1 - np.cos(np.linspace(0, np.pi, k_h + 1))) / 2
    zz = zk + s * (zs - zk)
    yy = hull.y_hull(x, zz)
    z_pts += list(zz)
    y_pts += list(yy)
    c_pts += [0] * len(zz)
    c_pts[-1] = 1
    return np.array(z_pts), np.array(y_pts), np.array(c_pts, dtype=int)


def parametric_offsets(boat: Boat, density: int = 1, name: str | None = None,
                       points: int = 40) -> tuple[OffsetsFile, ParametricHull, list[str]]:
    """An offsets file (metres in memory; write with ``write_offsets``) of the boat's
    parametric hull; z = 0 is the design waterline."""
    hull, notes = hull_from_boat(boat)
    xs = station_positions(hull, density)
    stations = []
    i_f = int(np.argmin(np.abs(xs - 0.1 * hull.loa)))
    i_a = int(np.argmin(np.abs(xs - 0.95 * hull.loa)))
    for i, x in enumerate(xs):
        z, y, c = station_points(hull, float(x), points)
        scd = 1 if i == i_f else (2 if i == i_a else 0)
        stations.append(Station(x_m=float(x), side=3, code=scd, z_m=z, y_m=y, ptc=c,
                                number=i + 1))
    label = (name or boat.name or "HULL").upper().replace(" ", "")[:7]
    off = OffsetsFile(stations=tuple(stations), units="mm", file_name=label,
                      class_name="PARAMETRIC", loa_m=hull.loa,
                      line2=(float(xs[i_f]), float(xs[i_f]), 0.0, 0.0),
                      line3=(float(xs[i_a]), float(xs[i_a]), 0.0, 0.0),
                      time="12:00:00", date="12/12/26", measurer="0", machine=1,
                      age_date="11226")
    return off, hull, notes
