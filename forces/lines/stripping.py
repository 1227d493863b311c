"""Appendage stripping (ORC 4.2.4): separate the fair canoe body from keel, bulb and rudder.

Per station, the points (bottom up) are split into runs at poke-throughs (point codes 2, 8,
9, 10, 11, or Y < -0.3 ft) and across a propeller aperture (code 6 bottom point to code 7
top point). Runs below the top one are appendage. In the top run the clip point is searched
scanning down from the sheer:

* code 16 forces a clip at that point; code 12 forbids a clip at that point;
* otherwise the first "left turn" (seen scanning down) sharper than ``LEFT_TURN_DEG``, with
  everything below it narrower than ``NARROW_FRACTION`` of the station's half-breadth, is the
  appendage root (the keel or rudder meeting the hull);
* a station narrower than 3 % of BMAX is clipped entirely unless a point has code 13;
  code 14 clips the whole station; code 15 leaves the station unclipped.

The canoe body is closed below the clip point by extending the hull's last segment to the
centreline (limited to 45 deg), which is the "fair" body. Appendage stations are grouped in
contiguous runs: the deepest run is the keel, the aftmost other run the rudder, the rest
"other" (skeg, strut...). These heuristics follow the point-code definitions of ORC
Appendix A.2; ORC's own clipping code is not published, so odd hulls may need codes 12-16.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from yachtsim.forces.lines.offsets import POKE_CODES, POKE_Y_M, OffsetsFile
from yachtsim.forces.lines.sections import Sections, build_sections, clip_moments

LEFT_TURN_DEG = 30.0
NARROW_FRACTION = 0.4
NARROW_STATION = 0.03  # of BMAX (ORC point code 13 text)


@dataclass(frozen=True)
class Component:
    """One appendage: a contiguous run of stations."""

    name: str  # "keel", "rudder", "other"
    idx: tuple[int, ...]  # station indices

    @property
    def n(self) -> int:
        return len(self.idx)


@dataclass(frozen=True)
class StrippedHull:
    x: np.ndarray
    full: Sections
    canoe: Sections
    appendage: Sections  # the appendage parts of every station (may be empty)
    root_z: np.ndarray  # (S,) z of the clip point (nan: none; -inf: station fully clipped)
    components: tuple[Component, ...]
    sheer_y: np.ndarray
    sheer_z: np.ndarray
    bmax_m: float
    loa_m: float
    wing_points: tuple[tuple[int, float, float], ...]  # (station, y, z) with code 4
    prop_points: tuple[tuple[int, float, float, int], ...]  # (station, y, z, code 3/6/7)
    notes: tuple[str, ...] = field(default=())

    def component(self, name: str) -> Component | None:
        return next((c for c in self.components if c.name == name), None)


def _runs(y: np.ndarray, z: np.ndarray, c: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Split a station's points into runs at poke-throughs and apertures."""
    poke = np.isin(c, list(POKE_CODES)) | (y < POKE_Y_M)
    runs: list[list[int]] = [[]]
    in_aperture = False
    for j in range(y.size):
        if poke[j]:
            if runs[-1]:
                runs.append([])
            continue
        if c[j] == 7 and in_aperture:
            if runs[-1]:
                runs.append([])
            in_aperture = False
        runs[-1].append(j)
        if c[j] == 6:
            in_aperture = True
    return [(np.array(r), c[np.array(r)]) for r in runs if len(r) >= 1]


def _clip_index(p: np.ndarray, codes: np.ndarray, ymax_station: float) -> int | None:
    """Index of the clip point of a run (bottom up), or None: the topmost left turn (seen
    scanning down) sharper than LEFT_TURN_DEG with everything below it narrow."""
    forced = np.flatnonzero(codes == 16)
    if forced.size:
        return int(forced.max())
    n = p.shape[0]
    if n < 3:
        return None
    d_in = p[1:-1] - p[2:]  # at point i = 1..n-2: from the point above down to i
    d_out = p[:-2] - p[1:-1]  # from i down to the point below
    cr = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    dt = (d_in * d_out).sum(1)
    ang = np.degrees(np.arctan2(cr, dt))
    ok_len = (np.hypot(d_in[:, 0], d_in[:, 1]) > 1e-9) & (np.hypot(d_out[:, 0], d_out[:, 1])
                                                            > 1e-9)
    i = np.arange(1, n - 1)
    ymax_below = np.maximum.accumulate(p[:, 0])[i]
    zmin_below = np.minimum.accumulate(p[:, 1])[i]
    cand = ok_len & (ang > LEFT_TURN_DEG) & (codes[i] != 12) \
        & (ymax_below <= NARROW_FRACTION * ymax_station) & (p[i, 1] - zmin_below >= 1e-3)
    idx = np.flatnonzero(cand)
    return int(i[idx[-1]]) if idx.size else None


def _close_canoe(p: np.ndarray, i: int) -> np.ndarray:
    """Close the canoe body below the clip point: a parabolic bottom ``z = z0 + k y^2``
    through the clip point with the chord slope of the hull segment above it."""
    yi, zi = p[i]
    if yi <= 1e-9:
        return p[i:].copy()
    y1, z1 = p[i + 1]
    if y1 - yi <= 1e-9:
        return np.vstack([[0.0, zi], p[i:]])
    k = max((z1 - zi) / (y1 * y1 - yi * yi), 0.0)
    z_cl = zi - min(k * yi * yi, yi)
    return np.vstack([[0.0, z_cl], p[i:]])


def strip(off: OffsetsFile) -> StrippedHull:
    """Canoe body and appendages of an offsets file (see the module docstring)."""
    notes: list[str] = []
    stations = []
    for s in off.stations:
        if stations and abs(s.x_m - stations[-1].x_m) < 1e-3 and s.side != stations[-1].side \
                and {s.side, stations[-1].side} == {1, 2}:
            notes.append(f"station at x = {s.x_m:.3f} m measured on both sides: the first "
                         "side is used (the hull is taken as symmetric)")
            continue
        stations.append(s)
    ymax_all = max(float(np.max(np.maximum(s.y_m, 0.0))) for s in stations)
    bmax = 2.0 * ymax_all
    loa = off.loa_m if off.loa_m > 0 else max(s.x_m for s in stations)
    x = np.array([s.x_m for s in stations])
    full_p: list[list[np.ndarray]] = []
    canoe_p: list[list[np.ndarray]] = []
    app_p: list[list[np.ndarray]] = []
    root_z = np.full(len(stations), np.nan)
    sheer_y = np.zeros(len(stations))
    sheer_z = np.zeros(len(stations))
    wing: list[tuple[int, float, float]] = []
    prop: list[tuple[int, float, float, int]] = []
    for k, s in enumerate(stations):
        y = s.y_m.copy()
        z = s.z_m
        c = s.ptc
        poke = np.isin(c, list(POKE_CODES)) | (y < POKE_Y_M)
        y = np.where(poke, y, np.maximum(y, 0.0))
        sh = np.flatnonzero(c == 1)
        j_sh = int(sh[-1]) if sh.size else int(np.flatnonzero(~poke)[-1])
        sheer_y[k], sheer_z[k] = y[j_sh], z[j_sh]
        for j in np.flatnonzero(c == 4):
            wing.append((k, float(y[j]), float(z[j])))
        for j in np.flatnonzero(np.isin(c, [3, 6, 7])):
            prop.append((k, float(y[j]), float(z[j]), int(c[j])))
        runs = _runs(y, z, c)
        polys = [np.stack([y[r], z[r]], axis=1) for r, _ in runs]
        full_p.append(polys)
        ymax_st = float(max(p[:, 0].max() for p in polys))
        if np.any(c == 15):
            canoe_p.append(polys)
            app_p.append([])
            continue
        if np.any(c == 14) or (2.0 * ymax_st < NARROW_STATION * bmax and not np.any(c == 13)):
            canoe_p.append([])
            app_p.append(polys)
            root_z[k] = -np.inf
            continue
        top = polys[-1]
        top_codes = runs[-1][1]
        lower = polys[:-1]
        i = _clip_index(top, top_codes, ymax_st) if top.shape[0] >= 3 else None
        if i is None:
            canoe_p.append([top])
            app_p.append(lower)
            if lower:
                root_z[k] = float(top[0, 1])
            continue
        canoe_p.append([_close_canoe(top, i)])
        app_p.append(lower + [top[: i + 1]])
        root_z[k] = float(top[i, 1])
    full = build_sections(x, full_p)
    canoe = build_sections(x, canoe_p)
    app = build_sections(x, app_p)
    has_app = np.array([len(a) > 0 and any(len(p) >= 2 for p in a) for a in app_p])
    comps: list[list[int]] = []
    for k in range(len(stations)):
        if has_app[k]:
            if comps and comps[-1][-1] == k - 1:
                comps[-1].append(k)
            else:
                comps.append([k])
    components: list[Component] = []
    # drop "appendages" without area (a clipped stem tip)
    area_app = clip_moments(app, 1.0, 0.0, np.full(x.size, 1e9))[0]
    comps = [c for c in comps if float(np.max(area_app[c])) > 1e-5]
    if comps:
        zbot = [float(np.min(app.zmin[c])) for c in comps]
        ik = int(np.argmin(zbot))
        names = ["other"] * len(comps)
        names[ik] = "keel"
        aft = [j for j in range(len(comps)) if j > ik]
        if aft:
            names[aft[-1]] = "rudder"
        components = [Component(n, tuple(c)) for n, c in zip(names, comps, strict=True)]
    return StrippedHull(x=x, full=full, canoe=canoe, appendage=app, root_z=root_z,
                        components=tuple(components), sheer_y=sheer_y, sheer_z=sheer_z,
                        bmax_m=bmax, loa_m=loa, wing_points=tuple(wing),
                        prop_points=tuple(prop), notes=tuple(notes))
