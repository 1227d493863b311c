"""Five-strip geometry of the keel and the rudder (ORC 4.3.1, used by 6.1.2 and 6.3.3).

Each appendage (as stripped from the offsets, sailing trim) is cut by horizontal planes into
five strips of equal height between its highest root point and its lowest point. For each
strip: the real wetted area (both sides, immersed girth integrated along x: ORC uses the real
area since 2016), the volume, the mean depth of its volume below the water, the chord at
mid-height (leading and trailing edges interpolated between stations from the local bottom
of the appendage), the maximum thickness at mid-height and t/c. Strip 1 is the bottom one.

A bulb is flagged (ORC 6.1.2) when the bottom strip's chord is more than 20 % longer than the
strip above; then its chord is the largest longitudinal distance between offsets points in
the strip and its thickness ``(1.6 vol / area) / 0.66`` (area: the strip's wetted area).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from yachtsim.forces.lines.hydrostatics import Plane
from yachtsim.forces.lines.sections import breadth, clip_moments, girth, trapz
from yachtsim.forces.lines.stripping import StrippedHull


@dataclass(frozen=True)
class Strip:
    z_bottom_m: float  # file z
    z_top_m: float
    depth_m: float  # depth of the strip's centre of volume below the water
    chord_m: float
    thickness_m: float
    tc: float
    wetted_area_m2: float
    volume_m3: float
    bulb: bool = False


def appendage_strips(sh: StrippedHull, plane: Plane, name: str, n: int = 5
                     ) -> tuple[Strip, ...]:
    comp = sh.component(name)
    if comp is None:
        return ()
    idx = np.array(comp.idx)
    lo, hi = max(idx[0] - 1, 0), min(idx[-1] + 1, sh.x.size - 1)
    rng = np.arange(lo, hi + 1)
    inside = np.isin(rng, idx)
    sec = sh.appendage.subset(np.isin(np.arange(sh.x.size), rng))
    x = sec.x
    zbot_all = np.where(inside, sec.zmin, np.nan)
    ztop_all = np.where(inside, sec.zmax, np.nan)
    z_top = float(np.nanmax(ztop_all))
    z_bot = float(np.nanmin(zbot_all))
    c_wl = plane.c(x)
    levels = np.linspace(z_bot, z_top, n + 1)
    cl = np.broadcast_to(levels[:, None], (levels.size, x.size))
    a, _, mz = clip_moments(sec, 1.0, 0.0, np.minimum(cl, c_wl))
    g = girth(sec, np.minimum(cl, c_wl))
    strips = []
    for j in range(n):
        z0, z1 = levels[j], levels[j + 1]
        vol = float(trapz(a[j + 1] - a[j], x))
        wet = float(trapz(g[j + 1] - g[j], x))
        mzj = float(trapz(mz[j + 1] - mz[j], x))
        zc = mzj / vol if vol > 1e-12 else 0.5 * (z0 + z1)
        zm = 0.5 * (z0 + z1)
        bw = breadth(sec, 1.0, 0.0, np.full(x.size, zm))
        # mean chord: profile area of the strip (vertical extent at each station, integrated
        # along x) over its height
        ext = np.zeros(x.size)
        for i in np.flatnonzero(inside):
            for p in sec.pieces[i]:
                if p.shape[0] >= 2:
                    lo_p, hi_p = float(p[:, 1].min()), float(p[:, 1].max())
                    ext[i] += max(min(z1, hi_p) - max(z0, lo_p), 0.0)
        chord = float(trapz(ext, x)) / (z1 - z0)
        thick = float(bw[inside].max()) if inside.any() else 0.0
        depth = float(np.interp(0.5 * (x[0] + x[-1]), x, c_wl)) - zc
        strips.append(Strip(z_bottom_m=float(z0), z_top_m=float(z1), depth_m=depth,
                            chord_m=chord, thickness_m=thick,
                            tc=thick / chord if chord > 0 else 0.0, wetted_area_m2=wet,
                            volume_m3=vol))
    if n >= 2 and strips[1].chord_m > 0 and strips[0].chord_m > 1.2 * strips[1].chord_m:
        s0 = strips[0]
        xs = []
        for i in np.flatnonzero(inside):
            for p in sec.pieces[i]:
                if np.any((p[:, 1] >= s0.z_bottom_m) & (p[:, 1] <= s0.z_top_m)):
                    xs.append(x[i])
                    break
        chord = float(max(xs) - min(xs)) if xs else s0.chord_m
        thick = (1.6 * s0.volume_m3 / max(s0.wetted_area_m2, 1e-12)) / 0.66
        strips[0] = Strip(z_bottom_m=s0.z_bottom_m, z_top_m=s0.z_top_m, depth_m=s0.depth_m,
                          chord_m=chord, thickness_m=thick, tc=thick / chord if chord else 0,
                          wetted_area_m2=s0.wetted_area_m2, volume_m3=s0.volume_m3, bulb=True)
    return tuple(strips)
