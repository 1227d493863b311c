"""Does a steady state exist? The best drive-minus-drag a sail set can reach at a TWS and TWA
with the roll equation balanced (ORC 3.1-3.4, orc view), over every trim and speed.

A point whose equilibrium solve fails is either a solver failure (a steady state exists and
the starts missed it) or physics (at this TWA and wind no trim gives more drive than drag at
any speed: the boat cannot point that high). The two are told apart by

    margin = max over (trim, V) of (FRA - FRW) / FRW  at the heel where HM = RM,

the trim being the solver's controls (the jib sets' position on ORC's de-powering sequence,
5.1.3; FLAT and REEF for the other sets) with the crew on the windward rail, the heel the first
root of HM - RM above zero (the statically stable one: HM - RM falls through zero there), the
spinnaker heel limit included (:func:`vpp.equilibrium.spinnaker_heel_penalty_N`, through
:meth:`Equilibrium.raw`). ``margin > 0`` means a stable equilibrium exists: along the speed,
at the best trim, drive minus drag is positive there and negative at high speed, so it crosses
zero with a negative slope (stable in surge) in between; :func:`speed_root` finds that
crossing and gives the solver a start on it. ``margin <= 0`` is ``no_equilibrium``.

Why the crew on the rail is enough: in the orc view the crew position enters only the
righting moment, which grows with it; more crew to windward lowers the balancing heel, and
lower heel gives more drive (wider effective AWA, eq. 7.2) and less resistance, so the rail
bounds every other crew position. Where HM < RM already upright, the heel is 0 (the crew
moves in until the moments balance upright; the forces do not depend on the crew).

How exact: a coarse grid over (trim, V) followed by a compass search from its best cells,
the heel solved by bracketing (5-deg scan) and regula falsi (Illinois) to 1e-7 rad; the
benchmark (``benchmarks/accuracy.py``) confirms every ``no_equilibrium`` label of the dense
grids against a brute-force scan 40 times finer. Everything is batched: one model call per
heel iteration for all points, trims and speeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.vpp.equilibrium import Equilibrium

Arr = NDArray[np.float64]

HEEL_SCAN_RAD = np.arange(0.0, 75.1, 7.5) * DEG
"""Heels scanned for the first sign change of HM - RM (beyond 75 deg: knocked down)."""
HEEL_TOL_RAD = 1e-7
V_GRID = np.geomspace(0.05, 2.0, 14)
"""Speeds of the coarse grid, in units of Fn(LWL) 0.4 (the solver's ``v_scale``)."""
N_FLAT, N_REEF = 6, 3
N_PATH = N_FLAT * N_REEF
"""Coarse trims: positions on the jib sets' de-powering path; FLAT x REEF for the others."""
REFINE_ROUNDS = 30
REFINE_FLOOR = -0.25
"""Coarse cells with a margin below this are not refined (drive is a quarter below drag:
no cell-sized move of trim or speed closes that; the benchmark checks the labels)."""


@dataclass(frozen=True)
class Feasibility:
    """Result of :func:`best_margin` for P points (one sail set each)."""

    margin: Arr  # (P,) best (FRA - FRW) / FRW with HM = RM; -inf: knocked down everywhere
    controls: Arr  # (P, 4) the trim (flat, reef, crew, twa) where it is reached
    v_ms: Arr  # (P,)
    heel_rad: Arr  # (P,)


def heel_balance(eq: Equilibrium, c: Arr, s: NDArray[np.int64], tws: Arr, v: Arr
                 ) -> tuple[Arr, Arr, NDArray[np.bool_]]:
    """The heel where HM = RM (first root above 0, stable), the relative surge
    (FRA - FRW) / FRW there, and whether such a heel exists (False: knocked down, HM > RM up
    to 75 deg). Where HM <= RM upright the heel is 0 (see the module docstring). (M,) arrays."""
    m = v.size
    nh = HEEL_SCAN_RAD.size
    rep = np.repeat(np.arange(m), nh)
    x = np.stack([v[rep], np.tile(HEEL_SCAN_RAD, m)], axis=1)
    r, ref = eq.raw(x, c[rep], s[rep], tws[rep])
    rm = r[:, 1].reshape(m, nh)
    su = (r[:, 0] / ref[:, 0]).reshape(m, nh)
    upright = rm[:, 0] <= 0.0
    cross = (rm[:, :-1] > 0.0) & (rm[:, 1:] <= 0.0)
    found = upright | cross.any(axis=1)
    k = np.argmax(cross, axis=1)
    rows = np.arange(m)
    a, b = HEEL_SCAN_RAD[k], HEEL_SCAN_RAD[k + 1]
    fa, fb = rm[rows, k], rm[rows, k + 1]
    heel = np.where(upright, 0.0, a)
    surge = np.where(upright, su[:, 0], np.nan)
    act = np.flatnonzero(found & ~upright)
    side = np.zeros(m)
    for _ in range(40):  # Illinois regula falsi on the bracket
        if act.size == 0:
            break
        h = (a[act] * fb[act] - b[act] * fa[act]) / (fb[act] - fa[act])
        h = np.where(np.isfinite(h), h, 0.5 * (a[act] + b[act]))
        ri, rf = eq.raw(np.stack([v[act], h], axis=1), c[act], s[act], tws[act])
        fh = ri[:, 1]
        small = np.abs(fh) <= 1e-12 * rf[:, 1]
        heel[act], surge[act] = h, ri[:, 0] / rf[:, 0]
        left = fh > 0.0  # the root is above h
        a[act] = np.where(left, h, a[act])
        fa[act] = np.where(left, fh, np.where(side[act] < 0, 0.5, 1.0) * fa[act])
        b[act] = np.where(left, b[act], h)
        fb[act] = np.where(left, np.where(side[act] > 0, 0.5, 1.0) * fb[act], fh)
        side[act] = np.where(left, 1.0, -1.0)
        act = act[(b[act] - a[act] > HEEL_TOL_RAD) & ~small]
    return heel, np.where(found, surge, -np.inf), found


def _margin(eq: Equilibrium, c: Arr, s: NDArray[np.int64], tws: Arr, v: Arr
            ) -> tuple[Arr, Arr]:
    heel, surge, found = heel_balance(eq, c, s, tws, v)
    return np.where(found & np.isfinite(surge), surge, -np.inf), heel


def best_margin(eq: Equilibrium, s: NDArray[np.int64], tws: Arr, twa: Arr, lo: Arr, hi: Arr,
                free: NDArray[np.bool_]) -> Feasibility:
    """The best margin of P (sail set, TWS, TWA) points over trims and speeds (module
    docstring). ``lo``/``hi``/``free`` (P, 4): the optimiser's control bounds; the TWA is
    held at ``twa`` (magnitude, rad)."""
    p = s.size
    # --- coarse grid: trims x speeds ------------------------------------------------------
    two = free[:, 1] & (hi[:, 1] > lo[:, 1])
    # trims as fractions of the control ranges (P, K, 2): a FLAT x REEF grid where REEF is
    # free, else N_PATH positions along control 0 (the jib sets' de-powering path)
    g0, g1 = np.meshgrid(np.linspace(0.0, 1.0, N_FLAT), np.linspace(0.0, 1.0, N_REEF),
                         indexing="ij")
    kk = N_PATH
    t0 = np.where(two[:, None], g0.ravel()[None], np.linspace(0.0, 1.0, N_PATH)[None])
    t1 = np.where(two[:, None], g1.ravel()[None], 1.0)
    trims = np.stack([t0, t1], axis=-1)
    nv = V_GRID.size
    vv = V_GRID * eq.v_scale
    shape = (p, kk, nv)
    pi = np.broadcast_to(np.arange(p)[:, None, None], shape).reshape(-1)
    ti = np.broadcast_to(np.arange(kk)[None, :, None], shape).reshape(-1)
    vi = np.broadcast_to(np.arange(nv)[None, None, :], shape).reshape(-1)

    def controls(pidx: NDArray[np.int64], frac: Arr) -> Arr:
        cc = np.empty((pidx.size, 4))
        cc[:, 0] = lo[pidx, 0] + frac[:, 0] * (hi[pidx, 0] - lo[pidx, 0])
        cc[:, 1] = np.where(two[pidx], lo[pidx, 1] + frac[:, 1] * (hi[pidx, 1] - lo[pidx, 1]),
                            hi[pidx, 1])
        cc[:, 2] = hi[pidx, 2]
        cc[:, 3] = twa[pidx]
        return cc

    cg = controls(pi, trims[pi, ti])
    mg, hg = _margin(eq, cg, s[pi], tws[pi], vv[vi])
    mg = mg.reshape(p, kk * nv)
    # --- refinement: compass search in (trim fractions, log V) from the best cell ---------
    best = np.argmax(mg, axis=1)
    f = mg[np.arange(p), best]
    z = np.stack([trims[np.arange(p), best // nv, 0], trims[np.arange(p), best // nv, 1],
                  np.log(vv[best % nv])], axis=1)
    heel = hg.reshape(p, kk * nv)[np.arange(p), best]
    dlog = np.log(V_GRID[1] / V_GRID[0])
    step = np.tile([1.0 / (N_PATH - 1), 1.0 / (N_REEF - 1), dlog], (p, 1))
    step[two, 0] = 1.0 / (N_FLAT - 1)
    step[~two, 1] = 0.0
    act = np.flatnonzero(np.isfinite(f) & (f > REFINE_FLOOR))
    for _ in range(REFINE_ROUNDS):
        if act.size == 0:
            break
        cand_p, cand_z = [], []
        for j in range(3):
            for sg in (-1.0, 1.0):
                use = act[step[act, j] > 0]
                zz = z[use].copy()
                zz[:, j] += sg * step[use, j]
                zz[:, :2] = np.clip(zz[:, :2], 0.0, 1.0)
                zz[:, 2] = np.clip(zz[:, 2], np.log(0.02 * eq.v_scale), np.log(eq.hi[0]))
                cand_p.append(use)
                cand_z.append(zz)
        cp = np.concatenate(cand_p)
        cz = np.concatenate(cand_z)
        mc, hc = _margin(eq, controls(cp, cz[:, :2]), s[cp], tws[cp], np.exp(cz[:, 2]))
        order = np.lexsort((-mc, cp))
        first = np.ones(order.size, dtype=bool)
        first[1:] = cp[order][1:] != cp[order][:-1]
        sel = order[first]
        better = mc[sel] > f[cp[sel]] + 1e-12
        up = cp[sel][better]
        f[up], z[up], heel[up] = mc[sel][better], cz[sel][better], hc[sel][better]
        shrink = np.setdiff1d(act, up)
        step[shrink] *= 0.5
        act = act[np.any(step[act] > np.array([2e-4, 2e-4, 2e-4]), axis=1)]
    c = controls(np.arange(p), z[:, :2])
    return Feasibility(margin=f, controls=c, v_ms=np.exp(z[:, 2]), heel_rad=heel)


def speed_root(eq: Equilibrium, c: Arr, s: NDArray[np.int64], tws: Arr, v0: Arr
               ) -> tuple[Arr, NDArray[np.bool_]]:
    """A start on the stable equilibrium at trim ``c`` for points where the margin at speed
    ``v0`` is positive: the speed above ``v0`` where drive minus drag falls through zero
    (bracketed by 25 % steps, then regula falsi), with its balancing heel. Returns x (M, 2) =
    (V, heel) and whether it was found."""
    m = v0.size
    a = v0.copy()
    fa, _ = _margin(eq, c, s, tws, a)
    b = a.copy()
    fb = fa.copy()
    act = np.flatnonzero(fa > 0)
    for _ in range(40):  # bracket: step up until drive falls below drag
        if act.size == 0:
            break
        bt = np.minimum(b[act] * 1.25, eq.hi[0])
        mt, _ = _margin(eq, c[act], s[act], tws[act], bt)
        pos = mt > 0
        a[act[pos]], fa[act[pos]] = bt[pos], mt[pos]
        b[act], fb[act] = bt, mt
        act = act[pos & (bt < eq.hi[0])]
    ok = (fa > 0) & (fb <= 0) & np.isfinite(fb)
    act = np.flatnonzero(ok)
    v = 0.5 * (a + b)
    heel = np.zeros(m)
    side = np.zeros(m)
    for _ in range(40):  # Illinois on the speed
        if act.size == 0:
            break
        vt = (a[act] * fb[act] - b[act] * fa[act]) / (fb[act] - fa[act])
        mt, ht = _margin(eq, c[act], s[act], tws[act], vt)
        v[act], heel[act] = vt, ht
        left = mt > 0
        a[act] = np.where(left, vt, a[act])
        fa[act] = np.where(left, mt, np.where(side[act] < 0, 0.5, 1.0) * fa[act])
        b[act] = np.where(left, b[act], vt)
        fb[act] = np.where(left, np.where(side[act] > 0, 0.5, 1.0) * fb[act], mt)
        side[act] = np.where(left, 1.0, -1.0)
        act = act[(np.abs(mt) > 1e-9) & (b[act] - a[act] > 1e-9 * (1.0 + b[act]))]
    return np.stack([v, heel], axis=1), ok


__all__ = ["Feasibility", "best_margin", "heel_balance", "speed_root"]
