"""Vectorised section geometry: closed full-section polygons and their clipped integrals.

Each station is a set of half-section polylines ("pieces", starboard side, bottom up, (y, z)
in metres). A piece is mirrored into a closed counter-clockwise full-section polygon:
starboard side up, across the top (deck or appendage top), port side down, across the bottom.
All stations are packed into one edge array ``(S, E, 4)`` (``y1, z1, y2, z2``; padding edges
are degenerate and contribute nothing), so every integral below is a handful of numpy
operations over (heel angles x stations x edges).

A water line in a section is ``g(y, z) = cos(phi) z - sin(phi) y = c`` (heel ``phi`` positive
starboard down; ``g`` is the height above the water surface up to the constant ``c``); the
immersed part is ``g <= c``. Clipping a polygon by one half-plane and summing the triangles
(O, a', b') of the clipped edges, with O on the water line, gives the exact area and first
moments of the immersed part (the edges along the line pass through O and contribute zero),
for any simple polygon, convex or not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_GX, _GW = np.polynomial.legendre.leggauss(5)
_GX = 0.5 * (_GX + 1.0)
_GW = 0.5 * _GW


@dataclass(frozen=True)
class Sections:
    """Stations packed for vectorised integration (metres, file axes: x from the stem)."""

    x: np.ndarray  # (S,)
    edges: np.ndarray  # (S, E, 4)
    surf: np.ndarray  # (S, E) bool: a real surface edge (not a deck / centreline closure)
    pieces: tuple[tuple[np.ndarray, ...], ...]  # per station: half-section polylines (n, 2)
    zmin: np.ndarray  # (S,) lowest point (inf for an empty station)
    zmax: np.ndarray  # (S,)
    ymax: np.ndarray  # (S,)

    @property
    def n(self) -> int:
        return int(self.x.size)

    def subset(self, keep: np.ndarray) -> Sections:
        idx = np.flatnonzero(keep)
        return Sections(self.x[idx], self.edges[idx], self.surf[idx],
                        tuple(self.pieces[i] for i in idx), self.zmin[idx], self.zmax[idx],
                        self.ymax[idx])


def build_sections(x: np.ndarray, pieces: list[list[np.ndarray]]) -> Sections:
    """Pack half-section polylines (one list of (n, 2) arrays per station)."""
    rows: list[np.ndarray] = []
    surfs: list[np.ndarray] = []
    for plist in pieces:
        e_list = []
        s_list = []
        for p in plist:
            p = np.asarray(p, dtype=float)
            if p.shape[0] < 2:
                continue
            y, z = p[:, 0], p[:, 1]
            stb = np.stack([y[:-1], z[:-1], y[1:], z[1:]], axis=1)
            top = np.array([[y[-1], z[-1], -y[-1], z[-1]]])
            prt = np.stack([-y[1:], z[1:], -y[:-1], z[:-1]], axis=1)[::-1]
            bot = np.array([[-y[0], z[0], y[0], z[0]]])
            e_list += [stb, top, prt, bot]
            s_list += [np.ones(len(stb), bool), np.zeros(1, bool), np.ones(len(prt), bool),
                       np.zeros(1, bool)]
        if e_list:
            rows.append(np.concatenate(e_list))
            surfs.append(np.concatenate(s_list))
        else:
            rows.append(np.zeros((0, 4)))
            surfs.append(np.zeros(0, bool))
    e_max = max(1, max(r.shape[0] for r in rows))
    edges = np.zeros((len(rows), e_max, 4))
    surf = np.zeros((len(rows), e_max), bool)
    for i, (r, s) in enumerate(zip(rows, surfs, strict=True)):
        edges[i, : r.shape[0]] = r
        surf[i, : s.shape[0]] = s
    zmin = np.full(len(rows), np.inf)
    zmax = np.full(len(rows), -np.inf)
    ymax = np.zeros(len(rows))
    for i, plist in enumerate(pieces):
        pts = [np.asarray(p, float) for p in plist if len(p) >= 2]
        if pts:
            allp = np.concatenate(pts)
            zmin[i], zmax[i], ymax[i] = allp[:, 1].min(), allp[:, 1].max(), allp[:, 0].max()
    return Sections(np.asarray(x, float), edges, surf,
                    tuple(tuple(np.asarray(p, float) for p in pl) for pl in pieces),
                    zmin, zmax, ymax)


def _clip(edges: np.ndarray, cphi, sphi, c):
    """Clipped edge end points: (ya, za, yb, zb, keep), arrays broadcast to (..., S, E)."""
    y1, z1, y2, z2 = edges[..., 0], edges[..., 1], edges[..., 2], edges[..., 3]
    g1 = cphi * z1 - sphi * y1
    g2 = cphi * z2 - sphi * y2
    in1 = g1 <= c
    in2 = g2 <= c
    dg = g2 - g1
    safe = np.where(np.abs(dg) > 1e-300, dg, 1.0)
    t = np.clip((c - g1) / safe, 0.0, 1.0)
    yc = y1 + t * (y2 - y1)
    zc = z1 + t * (z2 - z1)
    ya = np.where(in1, y1, yc)
    za = np.where(in1, z1, zc)
    yb = np.where(in2, y2, yc)
    zb = np.where(in2, z2, zc)
    keep = in1 | in2
    return ya, za, yb, zb, keep


def clip_moments(sec: Sections, cphi, sphi, c):
    """Immersed area and first moments of every station below ``g <= c``.

    ``cphi``/``sphi`` broadcast against ``c`` of shape (..., S); returns
    ``(area, int y dA, int z dA)`` each (..., S).
    """
    cphi = np.asarray(cphi, float)[..., None]
    sphi = np.asarray(sphi, float)[..., None]
    cc = np.asarray(c, float)[..., None]
    ya, za, yb, zb, keep = _clip(sec.edges, cphi, sphi, cc)
    oy = -sphi * cc
    oz = cphi * cc
    uy, uz, vy, vz = ya - oy, za - oz, yb - oy, zb - oz
    cr = np.where(keep, uy * vz - uz * vy, 0.0)
    area = 0.5 * cr.sum(-1)
    my = (cr * (uy + vy)).sum(-1) / 6.0 + oy[..., 0] * area
    mz = (cr * (uz + vz)).sum(-1) / 6.0 + oz[..., 0] * area
    return area, my, mz


def breadth(sec: Sections, cphi, sphi, c, eps: float = 1e-4):
    """Length of the water line inside each section (d area / d c, central difference)."""
    cc = np.asarray(c, float)
    a1 = clip_moments(sec, cphi, sphi, cc + eps)[0]
    a0 = clip_moments(sec, cphi, sphi, cc - eps)[0]
    return np.maximum((a1 - a0) / (2.0 * eps), 0.0)


def attenuated(sec: Sections, c, kappa: float, k: int = 0):
    """Upright: integral over the immersed section of ``y^k exp(-kappa (c - z))`` dA.

    Green's theorem, ``dA -> y^(k+1)/(k+1) exp(..) dz`` along the clipped edges (the water
    line is horizontal, so it adds nothing); 5-point Gauss-Legendre along each edge.
    ``c`` has shape (..., S).
    """
    cc = np.asarray(c, float)[..., None]
    ya, za, yb, zb, keep = _clip(sec.edges, 1.0, 0.0, cc)
    dz = np.where(keep, zb - za, 0.0)
    tot = np.zeros(np.broadcast_shapes(dz.shape))
    for s, w in zip(_GX, _GW, strict=True):
        y = ya + (yb - ya) * s
        z = za + (zb - za) * s
        tot = tot + w * (y ** (k + 1)) / (k + 1) * np.exp(-kappa * np.maximum(cc - z, 0.0))
    return (tot * dz).sum(-1)


def girth(sec: Sections, c):
    """Upright: length of the immersed surface edges of each section (both sides)."""
    cc = np.asarray(c, float)[..., None]
    ya, za, yb, zb, keep = _clip(sec.edges, 1.0, 0.0, cc)
    ln = np.hypot(yb - ya, zb - za)
    return np.where(keep & sec.surf, ln, 0.0).sum(-1)


def trapz(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Trapezoidal rule along the last axis (stations may repeat x: a step)."""
    dx = np.diff(x)
    return (0.5 * (f[..., 1:] + f[..., :-1]) * dx).sum(-1)


def _segments(x: np.ndarray) -> list[slice]:
    """Runs of strictly increasing x (a repeated x is a step between two runs)."""
    cuts = np.flatnonzero(np.diff(x) <= 1e-9) + 1
    bounds = np.concatenate([[0], cuts, [x.size]])
    return [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)
            if b > a]


def smooth_integral(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Integral along the last axis of a cubic spline (not-a-knot) through the station values,
    piecewise between repeated stations; trapezoidal rule for runs of fewer than 4 stations."""
    from scipy.interpolate import CubicSpline

    f = np.asarray(f, float)
    tot = np.zeros(f.shape[:-1])
    for sl in _segments(x):
        xs = x[sl]
        if xs.size < 2:
            continue
        if xs.size < 4:
            tot = tot + trapz(f[..., sl], xs)
            continue
        cs = CubicSpline(xs, np.moveaxis(f[..., sl], -1, 0), axis=0)
        tot = tot + cs.integrate(xs[0], xs[-1])
    return tot


def dense(f: np.ndarray, x: np.ndarray, per_interval: int = 8
          ) -> tuple[np.ndarray, np.ndarray]:
    """Station values resampled on a fine grid by the same piecewise cubic splines
    (``per_interval`` points per station interval); returns (x_fine, f_fine)."""
    from scipy.interpolate import CubicSpline

    xs_all, fs_all = [], []
    for sl in _segments(x):
        xs = x[sl]
        if xs.size < 2:
            continue
        t = np.linspace(0.0, 1.0, per_interval + 1)[:-1]
        xf = np.concatenate([a + (b - a) * t for a, b in zip(xs[:-1], xs[1:], strict=True)]
                            + [xs[-1:]])
        if xs.size < 4:
            ff = np.interp(xf, xs, f[sl])
        else:
            ff = CubicSpline(xs, f[sl])(xf)
        xs_all.append(xf)
        fs_all.append(ff)
    return np.concatenate(xs_all), np.concatenate(fs_all)
