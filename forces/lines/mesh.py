"""Triangulated hull, keel, bulb and rudder surfaces for the 3-D views (MCAP, rerun).

:func:`hull_mesh` returns ``[(name, vertices (N, 3) float64, triangles (M, 3) int64), ...]``
in boat-file coordinates: x aft of the FP (forward end of the sailing waterline), y to
starboard, z up from the sailing waterline. From the boat's offsets file when it has one,
else from the parametric hull fitted to its main dimensions
(:mod:`forces.lines.parametric`). Each station outline is resampled at equal fractions of
its girth and neighbouring stations are joined by quads (two triangles), on both sides; the
hull is closed by a flat deck at the sheer and capped at the transom. Triangles are wound
counter-clockwise seen from outside on the starboard side (the port side is mirrored).
"""

from __future__ import annotations

import numpy as np
from yachtsim.forces.boat.model import Boat
from yachtsim.forces.lines.stripping import StrippedHull, strip

Mesh = tuple[str, np.ndarray, np.ndarray]


def _resample(poly: np.ndarray, k: int) -> np.ndarray:
    seg = np.hypot(*np.diff(poly, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if cum[-1] <= 1e-12:
        return np.repeat(poly[:1], k, axis=0)
    f = np.linspace(0.0, cum[-1], k)
    return np.stack([np.interp(f, cum, poly[:, 0]), np.interp(f, cum, poly[:, 1])], axis=1)


def _clip_z(poly: np.ndarray, z_lo: float, z_hi: float) -> np.ndarray | None:
    """The part of a polyline (bottom up) with z in [z_lo, z_hi] (crossings inserted)."""
    out = []
    for a, b in zip(poly[:-1], poly[1:], strict=True):
        for p, q in ((a, b),):
            za, zb = p[1], q[1]
            ts = [0.0, 1.0]
            for zc in (z_lo, z_hi):
                if (za - zc) * (zb - zc) < 0:
                    ts.append((zc - za) / (zb - za))
            for t in sorted(ts):
                pt = p + t * (q - p)
                if z_lo - 1e-9 <= pt[1] <= z_hi + 1e-9:
                    if not out or np.hypot(*(pt - out[-1])) > 1e-9:
                        out.append(pt)
    return np.array(out) if len(out) >= 2 else None


def _loft(xs: list[float], rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Quads between consecutive station outlines (k points each), starboard and port."""
    k = rings[0].shape[0]
    n = len(rings)
    v = np.zeros((n, k, 3))
    for i, (x, r) in enumerate(zip(xs, rings, strict=True)):
        v[i, :, 0] = x
        v[i, :, 1] = r[:, 0]
        v[i, :, 2] = r[:, 1]
    stb = v.reshape(-1, 3)
    prt = stb * np.array([1.0, -1.0, 1.0])
    verts = np.concatenate([stb, prt])
    idx = np.arange(n * k).reshape(n, k)
    a = idx[:-1, :-1].ravel()
    b = idx[1:, :-1].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[:-1, 1:].ravel()
    t_stb = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    off = n * k
    t_prt = t_stb[:, ::-1] + off
    return verts, np.concatenate([t_stb, t_prt]).astype(np.int64)


def _component_mesh(sh: StrippedHull, idx: tuple[int, ...], z_lo: float, z_hi: float,
                    k: int) -> tuple[np.ndarray, np.ndarray] | None:
    xs, rings = [], []
    for i in idx:
        pts = [p for p in sh.appendage.pieces[i] if p.shape[0] >= 2]
        if not pts:
            continue
        poly = np.concatenate(pts)
        part = _clip_z(poly, z_lo, z_hi)
        if part is None:
            continue
        xs.append(float(sh.x[i]))
        rings.append(_resample(part, k))
    if len(rings) < 2:
        return None
    return _loft(xs, rings)


def mesh_from_stripped(sh: StrippedHull, x_fp: float, z_wl: float, k: int = 32,
                       z_bulb_top: float | None = None) -> list[Mesh]:
    """Meshes of a stripped hull, shifted to boat-file coordinates."""
    out: list[Mesh] = []
    xs, rings = [], []
    has = [bool(pl) and pl[0].shape[0] >= 2 for pl in sh.canoe.pieces]
    first = has.index(True) if any(has) else 0
    last = len(has) - 1 - has[::-1].index(True) if any(has) else -1
    for i, plist in enumerate(sh.canoe.pieces):
        if not has[i]:
            # a narrow stem or transom tip clipped as a station: still drawn as hull
            full = sh.full.pieces[i]
            if (i < first or i > last) and full and full[-1].shape[0] >= 2:
                plist = (full[-1],)
            else:
                continue
        xs.append(float(sh.x[i]))
        rings.append(_resample(plist[0], k))
    if len(rings) >= 2:
        v, t = _loft(xs, rings)
        n = len(rings)
        # deck: starboard sheer to port sheer, flat
        top_s = np.arange(n) * k + (k - 1)
        top_p = top_s + n * k
        deck = np.concatenate([np.stack([top_s[:-1], top_p[:-1], top_p[1:]], 1),
                               np.stack([top_s[:-1], top_p[1:], top_s[1:]], 1)])
        # transom cap: fan between the two sides of the last station
        last_s = (n - 1) * k + np.arange(k)
        last_p = last_s + n * k
        cap = np.concatenate([np.stack([last_s[:-1], last_s[1:], last_p[1:]], 1),
                              np.stack([last_s[:-1], last_p[1:], last_p[:-1]], 1)])
        out.append(("hull", v, np.concatenate([t, deck, cap]).astype(np.int64)))
    for comp in sh.components:
        if comp.name == "keel" and z_bulb_top is not None and np.isfinite(z_bulb_top):
            fin = _component_mesh(sh, comp.idx, z_bulb_top, np.inf, k)
            bulb = _component_mesh(sh, comp.idx, -np.inf, z_bulb_top, k)
            if fin is not None:
                out.append(("keel", *fin))
            if bulb is not None:
                out.append(("bulb", *bulb))
            continue
        m = _component_mesh(sh, comp.idx, -np.inf, np.inf, k)
        if m is not None:
            name = comp.name if comp.name != "other" else f"appendage{len(out)}"
            out.append((name, *m))
    shifted = []
    for name, v, t in out:
        v = v.copy()
        v[:, 0] -= x_fp
        v[:, 2] -= z_wl
        shifted.append((name, v.astype(np.float64), t))
    return shifted


def hull_mesh(boat: Boat, k: int = 32) -> list[Mesh]:
    """Hull, keel, bulb and rudder meshes of ``boat`` (see the module docstring)."""
    if boat.hull.offsets_file is not None:
        from yachtsim.forces.lines.to_boat import lpp_for_boat

        r = lpp_for_boat(boat)
        pl = r.sailing.plane
        x_fp = r.sailing.hydro.x_fwd_m
        zt = r.mhsd.bulb.z_top_bulb_m if (r.mhsd.bulb and r.mhsd.bulb.flag_bulb) else None
        return mesh_from_stripped(r.stripped, x_fp, float(pl.c(x_fp)), k, zt)
    from yachtsim.forces.lines.parametric import parametric_offsets

    off, hull, _ = parametric_offsets(boat, 1, points=24)
    sh = strip(off)
    zt = None
    if hull.bulb is not None:
        zt = hull.bulb.z_axis + 0.5 * hull.bulb.height
    return mesh_from_stripped(sh, hull.x_fp, 0.0, k, zt)
