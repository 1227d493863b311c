"""Trim optimisation on top of the batched equilibrium: FLAT, REEF/RED, crew position and,
for the beat and run points, the TWA, chosen for the highest speed (or VMG).

ORC 3.2 / 4.4.3: the VPP "seeks the highest speed on each point of sailing by adjusting the
sail trim parameters and the crew righting moment"; the optimum beat and run angles
maximise VMG (ORC 8.1.1). The objective is the equilibrium speed V*(controls), a function
obtained only through the equilibrium solve, so the search is derivative-free:

* **starts**: several starting trims (and, for the beat / run, several starting angles:
  the VMG curve can have two humps) are solved together; the best converged one per point
  starts the search; where none converges, heavily de-powered starts are tried;
* a **vectorised compass (pattern) search**: every point of the batch keeps a centre and a
  step per control; each round evaluates centre +/- step along every free control for all
  points at once (ONE batched equilibrium solve, warm-started from the centre with a secant
  predictor dx/dc and the centre's Jacobian for Broyden), moves to the best candidate, or
  halves the steps when none is better;
* with a **quadratic-model step**: the compass values give the gradient and the diagonal
  curvature (plus the mixed terms with ``mixed=True``); the model's maximiser, limited to
  twice the steps, is an extra candidate in the next round;
* **pruning**: after PRUNE_AFTER rounds a sail set more than PRUNE_REL below the best set
  of its point stops (``skipped``): it cannot become the best.

A point stops when all its steps are below ``h_min`` (or after ``max_rounds``). Candidates
whose equilibrium does not converge count as infeasible (objective -inf): never chosen. The
force model has kinks (piecewise tables, the jib RED breakpoints), so optima often sit on a
kink: the search guarantees coordinate-wise optimality to the final step sizes, which
:func:`optimality_gain` checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.vpp.equilibrium import (
    CONVERGED,
    MAX_ITER,
    SKIPPED,
    SPIN_HEEL_START_RAD,
    Equilibrium,
    Solution,
    heel_lee_rad,
    leeway_from_body,
    speed_ms,
)

Arr = NDArray[np.float64]

OBJ_SPEED, OBJ_VMG_UP, OBJ_VMG_DOWN = 0, 1, 2
N_CONTROLS = 4  # flat, reef, crew, twa
CONTROL_NAMES = ("flat", "reef", "crew", "twa")

H0 = np.array([0.2, 0.2, 0.5, 3.0 * DEG])
H_MIN = np.array([1.5e-3, 1.5e-3, 4e-3, 0.04 * DEG])
EXPAND = 1.0  # step growth after a successful axis move
PRUNE_AFTER = 6
PRUNE_REL = 0.10
IMPROVE_REL = 1e-8  # a candidate must beat the centre by this (relative) to be a move
KNOCKDOWN_HEEL_RAD = 35.0 * DEG
"""A best start heeled beyond this is on the knocked-down branch (the shipped boats sail at
most 28 deg upwind in 30 kn): the de-powered starts are tried as well and the faster wins
(YD-41, 27 kn, TWA 49 deg: the 0.6-FLAT start settles at 48 deg heel and 3.97 kn, the
de-powered one sails at 7.68 kn)."""
DEFAULT_STARTS = np.array([[1.0, 1.0, 1.0], [0.6, 1.0, 1.0]])  # besides (1, 1, 0)


@dataclass
class OptResult:
    controls: Arr  # (P, 4)
    x: Arr  # (P, n)
    objective: Arr  # (P,)
    solution: Solution  # polished equilibrium at the optimum
    rounds: NDArray[np.int64]  # (P,) rounds used
    stopped: NDArray[np.bool_]  # (P,) steps reached h_min
    stats: dict[str, int] = field(default_factory=dict)


def objective(mode: str, x: Arr, c: Arr, kind: NDArray[np.int64]) -> Arr:
    """Speed, or VMG along the true wind. In orc mode the TWA is measured from the track; in
    balanced mode from the heading, so the track is ``|TWA| + leeway`` off the wind (leeway to
    leeward from the body velocities) and the VMG is ``V cos(|TWA| + leeway)``."""
    v = speed_ms(mode, x)
    track = np.abs(c[:, 3])
    if mode != "orc":
        track = track + leeway_from_body(x, c[:, 3])
    cosa = np.cos(track)
    return np.where(kind == OBJ_SPEED, v, np.where(kind == OBJ_VMG_UP, v * cosa, -v * cosa))


def _group_best(pidx: NDArray[np.int64], f: Arr, n_groups: int) -> tuple[Arr, NDArray]:
    """Best value and the index of the best candidate per group (-inf / -1 when empty)."""
    best = np.full(n_groups, -np.inf)
    arg = np.full(n_groups, -1, dtype=np.int64)
    if pidx.size == 0:
        return best, arg
    order = np.lexsort((-f, pidx))
    ps = pidx[order]
    first = np.ones(ps.size, dtype=bool)
    first[1:] = ps[1:] != ps[:-1]
    sel = order[first]
    best[pidx[sel]] = f[sel]
    arg[pidx[sel]] = sel
    return best, arg


def optimise(eq: Equilibrium, s: NDArray[np.int64], tws: Arr, c0: Arr, lo: Arr, hi: Arr,
             free: NDArray[np.bool_], kind: NDArray[np.int64], x0: Arr | None = None,
             max_rounds: int = 80, search_tol: float = 1e-9, final_tol: float = 1e-11,
             h0: Arr | None = None, h_min: Arr | None = None, cand_iter: int = 8,
             starts: Arr | None = None, mixed: bool = False,
             group: NDArray[np.int64] | None = None,
             twa_starts: Arr | None = None) -> OptResult:
    """Maximise speed / VMG over the free controls for P points at once.

    ``c0``, ``lo``, ``hi``, ``free``: (P, 4) for (flat, reef, crew, twa); ``kind`` (P,)
    objective (OBJ_SPEED, OBJ_VMG_UP, OBJ_VMG_DOWN). ``starts`` (K, 3): alternative
    (flat, reef, crew) starting trims solved together with ``c0`` (cold starts only); the
    best converged one per point starts the search (guards against a poor branch, e.g. a
    high-heel equilibrium with the crew on the centreline). ``group`` (P,): the base point of
    each entry (its sail sets share it); after PRUNE_AFTER rounds an entry more than PRUNE_REL
    below its group's best is stopped and reported ``skipped``. ``twa_starts`` (P, K):
    alternative starting TWAs (magnitudes, NaN = none) for the free-TWA points.
    """
    mode = eq.mode
    npts = s.shape[0]
    c = np.clip(np.array(c0, dtype=float), lo, hi)
    h0v = np.tile(H0 if h0 is None else h0, (npts, 1)).astype(float)
    h = h0v.copy()
    hmin = np.tile(H_MIN if h_min is None else h_min, (npts, 1)).astype(float)
    h = np.where(free, np.minimum(h, np.maximum(hi - lo, 0.0)), 0.0)
    if x0 is None and starts is not None and len(starts) > 0:
        trims = [c] + [np.clip(np.concatenate([np.tile(st, (npts, 1)), c[:, 3:]], axis=1),
                               lo, hi) for st in np.asarray(starts, dtype=float)]
        owner = [np.arange(npts)] * len(trims)
        cands = list(trims)
        # the VMG curve can have two humps (e.g. a run angle near 145 deg and another near
        # 175): alternative start angles for the free-TWA points, with every start trim
        if twa_starts is not None:
            ts = np.asarray(twa_starts, dtype=float)
            for k in range(ts.shape[1]):
                fk = np.flatnonzero(free[:, 3] & np.isfinite(ts[:, k]))
                for tr in trims:
                    cv = tr[fk].copy()
                    cv[:, 3] = np.clip(np.sign(c[fk, 3] + 1e-300) * ts[fk, k], lo[fk, 3],
                                       hi[fk, 3])
                    cands.append(cv)
                    owner.append(fk)
        call = np.concatenate(cands)
        own = np.concatenate(owner)
        sol = eq.solve(eq.initial_guess(call, tws[own]), call, s[own], tws[own],
                       tol=search_tol, max_iter=30)
        fs = np.where(sol.status == CONVERGED, objective(mode, sol.x, call, kind[own]),
                      -np.inf)
        _, pick = _group_best(own, fs, npts)
        pick = np.where(pick < 0, np.arange(npts), pick)  # none converged: keep c0
        c, x, jac, f = call[pick], sol.x[pick], sol.jac[pick], fs[pick]
        # no start converged (e.g. knocked down at full power in a gale): heavily de-powered
        # starts, FLAT at its minimum, REEF from half to its minimum (too little sail cannot
        # beat the windage: no equilibrium either), beats also 10 deg wider
        # ... and where the best start is knocked down (KNOCKDOWN_HEEL_RAD): a converged
        # start on that branch must not keep the de-powered ones from being tried
        knocked = np.isfinite(f) & (heel_lee_rad(mode, x, c[:, 3]) > KNOCKDOWN_HEEL_RAD)
        nf = np.flatnonzero(~np.isfinite(f) | knocked)
        if nf.size:
            # first, the same starting trims again from above the drag hump: a start that
            # fell onto the slow, statically unstable root is the root cause of holes such
            # as the ORC-40's code zero at 5 kn, TWA 78-82 deg (0.33 kn found, 6.0 exists)
            heavy = [tr[nf] for tr in trims]
            n_fast = len(heavy)
            for dtwa in (0.0, 10.0 * DEG):  # free-TWA points also a wider angle
                # FLAT at its minimum with REEF from full to near its minimum: a strong
                # wind close-hauled has its equilibria in a narrow band of these (YD-41,
                # 24 kn, TWA 39 deg: FLAT 0.42-0.5 with REEF 0.55-1 only)
                fpath = eq.path_fmin[s[nf]] if eq.path_fmin is not None else \
                    np.full(nf.size, np.nan)
                seq = ~free[nf, 1] & np.isfinite(fpath)
                for rq in (1.0, 0.6, 0.35, 0.1):
                    ch = c[nf].copy()
                    ch[:, 0] = lo[nf, 0]
                    ch[:, 1] = np.maximum(lo[nf, 1], rq * (hi[nf, 1] - lo[nf, 1]) + lo[nf, 1])
                    # on the jib sets' de-powering sequence (REEF not free) the same reefs
                    # are positions on it below Flat_MIN (Equilibrium.trim)
                    ch[:, 0] = np.where(seq, lo[nf, 0] + rq * (np.nan_to_num(fpath)
                                                               - lo[nf, 0]), ch[:, 0])
                    ch[:, 2] = hi[nf, 2]
                    wide = free[nf, 3] & (kind[nf] == OBJ_VMG_UP)
                    ch[:, 3] = np.where(wide, np.clip(np.sign(ch[:, 3]) * (np.abs(ch[:, 3])
                                                                           + dtwa),
                                                      lo[nf, 3], hi[nf, 3]), ch[:, 3])
                    heavy.append(ch)
                # partly flattened, full sail, crew to windward or half in: between the
                # starts above (the sportboat at 18 kn, TWA 44 deg sails only at FLAT
                # 0.7-0.9: fuller it is knocked down, flatter the crew would need heel to
                # windward)
                for fl, cr in ((0.85, 1.0), (0.7, 1.0), (0.55, 1.0), (0.7, 0.4)):
                    ch = c[nf].copy()
                    ch[:, 0] = np.clip(fl, lo[nf, 0], hi[nf, 0])
                    ch[:, 1] = hi[nf, 1]
                    ch[:, 2] = np.clip(cr, lo[nf, 2], hi[nf, 2])
                    wide = free[nf, 3] & (kind[nf] == OBJ_VMG_UP)
                    ch[:, 3] = np.where(wide, np.clip(np.sign(ch[:, 3]) * (np.abs(ch[:, 3])
                                                                           + dtwa),
                                                      lo[nf, 3], hi[nf, 3]), ch[:, 3])
                    heavy.append(ch)
            ch = np.concatenate(heavy)
            nn = len(heavy)
            tw = np.tile(tws[nf], nn)
            xg = eq.initial_guess(ch, tw)
            nfast = n_fast * nf.size
            xg[:nfast] = eq.initial_guess(ch[:nfast], tw[:nfast], fast=True)
            sh = eq.solve(xg, ch, np.tile(s[nf], nn), tw, tol=search_tol, max_iter=30)
            fh = np.where(sh.status == CONVERGED,
                          objective(mode, sh.x, ch, np.tile(kind[nf], nn)), -np.inf)
            ph = np.argmax(fh.reshape(nn, nf.size), axis=0) * nf.size + np.arange(nf.size)
            ok = np.isfinite(fh[ph]) & (fh[ph] > f[nf])
            sel, phs = nf[ok], ph[ok]
            c[sel], x[sel], jac[sel], f[sel] = ch[phs], sh.x[phs], sh.jac[phs], fh[phs]
    else:
        x = eq.initial_guess(c, tws) if x0 is None else np.array(x0, dtype=float)
        sol = eq.solve(x, c, s, tws, tol=search_tol, max_iter=30)
        x = sol.x
        jac = sol.jac
        f = np.where(sol.status == CONVERGED, objective(mode, x, c, kind), -np.inf)
    rounds = np.zeros(npts, dtype=np.int64)
    pruned = np.zeros(npts, dtype=bool)
    if group is not None:
        group = np.asarray(group, dtype=np.int64)
    done = ~np.any(free & (h > hmin), axis=1)
    newton = np.full((npts, N_CONTROLS), np.nan)  # model-optimum candidate for the next round
    sens = np.zeros((npts, x.shape[1], N_CONTROLS))  # dx/dc, secants from the compass points
    n_cand = 0
    pairs = [(i, j) for i in range(N_CONTROLS) for j in range(i + 1, N_CONTROLS)] if mixed \
        else []
    for _ in range(max_rounds):
        act = np.flatnonzero(~done)
        if act.size == 0:
            break
        rounds[act] += 1
        # displacements actually available along each axis (clipped at the bounds)
        up = np.where(free, np.minimum(h, hi - c), 0.0)
        dn = np.where(free, np.minimum(h, c - lo), 0.0)
        dm = np.where(up > 1e-12, up, -dn)  # the side used by the mixed points
        pl, cl, tag = [], [], []
        for k in range(N_CONTROLS):
            for sgn, disp in ((-1.0, dn), (1.0, up)):
                fk = act[disp[act, k] > 1e-12]
                cv = c[fk].copy()
                cv[:, k] += sgn * disp[fk, k]
                pl.append(fk)
                cl.append(cv)
                tag.append(np.full(fk.size, 2 * k + (sgn > 0), dtype=np.int64))
        for q, (i, j) in enumerate(pairs):
            fk = act[(np.abs(dm[act, i]) > 1e-12) & (np.abs(dm[act, j]) > 1e-12)]
            cv = c[fk].copy()
            cv[:, i] += dm[fk, i]
            cv[:, j] += dm[fk, j]
            pl.append(fk)
            cl.append(cv)
            tag.append(np.full(fk.size, 100 + q, dtype=np.int64))
        pa = act[np.all(np.isfinite(newton[act]), axis=1)]
        if pa.size:
            cv = np.clip(newton[pa], lo[pa], hi[pa])
            moved = np.any(np.abs(cv - c[pa]) > 1e-12, axis=1)
            pl.append(pa[moved])
            cl.append(cv[moved])
            tag.append(np.full(int(moved.sum()), -1, dtype=np.int64))
        newton[act] = np.nan
        pidx = np.concatenate(pl)
        cc = np.concatenate(cl)
        tg = np.concatenate(tag)
        n_cand += pidx.size
        # first-order predictor from the secant sensitivities dx/dc of the last round
        xpred = x[pidx] + np.einsum("pnk,pk->pn", sens[pidx], cc - c[pidx])
        xpred = np.clip(xpred, eq.lo, eq.hi)
        cs = eq.solve(xpred, cc, s[pidx], tws[pidx], tol=search_tol, max_iter=cand_iter,
                      jac0=jac[pidx])
        # a candidate that did not settle from the centre's Broyden Jacobian in cand_iter
        # steps is not infeasible: solve it again with fresh Jacobians (a stiff residual such
        # as the spinnaker heel limit otherwise freezes the search: YD-41 at 25 kn, TWA
        # 138 deg stayed at FLAT 1, 21.9 deg and 15.1 kn where FLAT 0.9 gives 16.0 kn)
        # (only for the points whose converged candidates do not improve on the centre:
        # elsewhere the search moves anyway)
        fc0 = np.where(cs.status == CONVERGED, objective(mode, cs.x, cc, kind[pidx]), -np.inf)
        best0, _ = _group_best(pidx, fc0, npts)
        stuck = ~(best0 > f + IMPROVE_REL * np.abs(np.where(np.isfinite(f), f, 0.0)))
        # (and only in the first rounds, while the steps are large: a search that froze
        # there never moves; later a failed candidate just halves the step)
        again = np.flatnonzero((cs.status == MAX_ITER) & stuck[pidx] & (rounds[pidx] <= 3))
        if again.size:
            # ... and, in the same batch, from the cold start the starting trims use where the
            # centre is on the spinnaker's soft heel limit: the centre may sit on another
            # branch than the candidate's root (from the steep penalty the iteration heads
            # for a slow, heel-limited state; sportboat, 30 kn, TWA 154 deg: the centre at
            # crew 0 heels 22 deg at 12.3 kn, crew 0.5 from its state fails, cold it sails
            # at 15.3 kn upright)
            cold = again[eq.spin[s[pidx[again]]] & (heel_lee_rad(mode, x[pidx[again]],
                                                                 c[pidx[again], 3])
                                                    > SPIN_HEEL_START_RAD)]
            both = np.r_[again, cold]
            x2 = np.concatenate([cs.x[again], eq.initial_guess(cc[cold], tws[pidx[cold]])])
            c2 = eq.solve(x2, cc[both], s[pidx[both]], tws[pidx[both]], tol=search_tol,
                          max_iter=2 * cand_iter)
            ok2 = c2.status == CONVERGED
            # the warm solve where it settled, else the cold one
            pick = np.full(cs.status.size, -1)
            for rows in (np.arange(again.size, both.size), np.arange(again.size)):
                pick[both[rows[ok2[rows]]]] = rows[ok2[rows]]
            k = np.flatnonzero(pick >= 0)
            g = pick[k]
            cs.x[k], cs.jac[k], cs.status[k] = c2.x[g], c2.jac[g], c2.status[g]
            cs.residual_rel[k] = c2.residual_rel[g]
        fc = np.where(cs.status == CONVERGED, objective(mode, cs.x, cc, kind[pidx]), -np.inf)
        ax0 = (tg >= 0) & (tg < 100) & (cs.status == CONVERGED)
        if np.any(ax0):
            kq = tg[ax0] // 2
            pq = pidx[ax0]
            dc = cc[ax0, kq] - c[pq, kq]
            sens[pq, :, kq] = (cs.x[ax0] - x[pq]) / dc[:, None]
        # --- local quadratic model around c from this round's values ---------------------
        fm = np.full((npts, N_CONTROLS), -np.inf)
        fp = np.full((npts, N_CONTROLS), -np.inf)
        fx = np.full((npts, len(pairs)), -np.inf)
        ax = (tg >= 0) & (tg < 100)
        kk = tg[ax] // 2
        plus = (tg[ax] % 2) == 1
        fp[pidx[ax][plus], kk[plus]] = fc[ax][plus]
        fm[pidx[ax][~plus], kk[~plus]] = fc[ax][~plus]
        mx = tg >= 100
        fx[pidx[mx], tg[mx] - 100] = fc[mx]
        newton[act] = _model_step(c[act], f[act], fm[act], fp[act], fx[act], up[act], dn[act],
                                  dm[act], h[act], lo[act], hi[act], pairs)
        # --- move or shrink ---------------------------------------------------------------
        best, arg = _group_best(pidx, fc, npts)
        thr = f[act] + IMPROVE_REL * np.abs(np.where(np.isfinite(f[act]), f[act], 0.0))
        improve = act[best[act] > thr]
        if improve.size:
            sel = arg[improve]
            by_model = tg[sel] == -1
            dstep = np.abs(cc[sel] - c[improve])
            c[improve] = cc[sel]
            x[improve] = cs.x[sel]
            jac[improve] = cs.jac[sel]
            f[improve] = fc[sel]
            # success: expand the steps (a model step: to twice its own length), up to H0
            hcap = np.minimum(h0v[improve], np.maximum(hi[improve] - lo[improve], 0.0))
            hn = np.where(by_model[:, None], np.maximum(2.0 * dstep, h[improve]),
                          EXPAND * h[improve])
            h[improve] = np.where(free[improve], np.clip(hn, hmin[improve], hcap), 0.0)
        stay = np.setdiff1d(act, improve)
        h[stay] *= 0.5
        if group is not None and rounds.max() >= PRUNE_AFTER:
            # a sail set far below the best set of its point cannot become the best: stop it
            gbest = np.full(int(group.max()) + 1, -np.inf)
            np.maximum.at(gbest, group, f)
            gb = gbest[group]
            pr = np.isfinite(gb) & (f < gb - PRUNE_REL * np.abs(gb))
            pruned |= pr
        done = pruned | ~np.any(free & (h > hmin), axis=1)
    final = eq.solve(x, c, s, tws, tol=final_tol, max_iter=20, jac0=jac)
    # a polish that did not settle from the search's Broyden Jacobian (e.g. the sportboat at
    # 18 kn, TWA 42-46 deg: the point was lost although its search solution was fine) is
    # repeated with fresh finite-difference Jacobians
    redo = np.flatnonzero((final.status != CONVERGED) & ~pruned & np.isfinite(f))
    if redo.size:
        f2 = eq.solve(x[redo], c[redo], s[redo], tws[redo], tol=final_tol, max_iter=40)
        take = f2.status == CONVERGED
        k = redo[take]
        final.x[k], final.jac[k], final.status[k] = f2.x[take], f2.jac[take], f2.status[take]
        final.residual_rel[k], final.iterations[k] = f2.residual_rel[take], f2.iterations[take]
    final.status[pruned] = SKIPPED
    fin = np.where(final.status == CONVERGED, objective(mode, final.x, c, kind), -np.inf)
    return OptResult(controls=c, x=final.x, objective=fin, solution=final, rounds=rounds,
                     stopped=done, stats={"candidates": int(n_cand),
                                          "pruned": int(pruned.sum())})


def _model_step(c: Arr, f0: Arr, fm: Arr, fp: Arr, fx: Arr, up: Arr, dn: Arr, dm: Arr,
                h: Arr, lo: Arr, hi: Arr, pairs: list[tuple[int, int]]) -> Arr:
    """Maximiser of the quadratic model fitted to the compass (+/-) and mixed (i, j) values
    around ``c`` (batched), limited to twice the current steps and the bounds. Axes without
    values on both sides (at a bound) are held. NaN rows: no usable model."""
    m, n = c.shape
    ok_ax = np.isfinite(fm) & np.isfinite(fp) & (up > 1e-12) & (dn > 1e-12) \
        & np.isfinite(f0)[:, None]
    a = np.where(ok_ax, up, 1.0)
    b = np.where(ok_ax, dn, 1.0)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        dfp = np.where(ok_ax, fp - f0[:, None], 0.0)
        dfm = np.where(ok_ax, fm - f0[:, None], 0.0)
        g = (b * b * dfp - a * a * dfm) / (a * b * (a + b))
        hd = 2.0 * (dfp / a + dfm / b) / (a + b)
        H = np.zeros((m, n, n))
        H[:, np.arange(n), np.arange(n)] = np.where(ok_ax, hd, -1.0)
        g = np.where(ok_ax, g, 0.0)
        for q, (i, j) in enumerate(pairs):
            fi = np.where(dm[:, i] > 0, fp[:, i], fm[:, i])
            fj = np.where(dm[:, j] > 0, fp[:, j], fm[:, j])
            hij = (fx[:, q] - fi - fj + f0) / (dm[:, i] * dm[:, j])
            use = ok_ax[:, i] & ok_ax[:, j] & np.isfinite(hij)
            H[:, i, j] = H[:, j, i] = np.where(use, hij, 0.0)
        H = np.nan_to_num(H, nan=0.0, posinf=0.0, neginf=0.0)
        eig = np.linalg.eigvalsh(H)
        nd = np.all(eig < 0, axis=1)
        Hs = np.where(nd[:, None, None], H, -np.eye(n)[None])
        delta = -np.linalg.solve(Hs, g[..., None])[..., 0]
        # not negative definite: per-axis parabola where its curvature is negative
        diag = np.diagonal(H, axis1=1, axis2=2)
        dpar = np.where(ok_ax & (diag < 0), -g / np.where(diag < 0, diag, -1.0), 0.0)
        delta = np.where(nd[:, None], delta, dpar)
    delta = np.clip(np.nan_to_num(delta), -2.0 * h, 2.0 * h)
    delta = np.where(ok_ax, delta, 0.0)
    out = np.clip(c + delta, lo, hi)
    useful = np.any(np.abs(out - c) > 1e-12, axis=1)
    return np.where(useful[:, None], out, np.nan)


def optimality_gain(eq: Equilibrium, res: OptResult, s: NDArray[np.int64], tws: Arr,
                    lo: Arr, hi: Arr, free: NDArray[np.bool_], kind: NDArray[np.int64],
                    delta: Arr | None = None) -> Arr:
    """Largest relative gain of the objective when one free control is perturbed by
    +/- ``delta`` (default 2 h_min): <= ~0 at an optimum. (P,) array (NaN: nothing free)."""
    d = 2.0 * H_MIN if delta is None else delta
    npts = s.shape[0]
    pl, cl = [], []
    for k in range(N_CONTROLS):
        fk = np.flatnonzero(free[:, k])
        for sgn in (-1.0, 1.0):
            cv = res.controls[fk].copy()
            cv[:, k] = np.clip(cv[:, k] + sgn * d[k], lo[fk, k], hi[fk, k])
            moved = np.abs(cv[:, k] - res.controls[fk, k]) > 1e-12
            pl.append(fk[moved])
            cl.append(cv[moved])
    pidx = np.concatenate(pl)
    cc = np.concatenate(cl)
    cs = eq.solve(res.x[pidx], cc, s[pidx], tws[pidx], tol=1e-11, max_iter=20,
                  jac0=res.solution.jac[pidx])
    fc = np.where(cs.status == CONVERGED, objective(eq.mode, cs.x, cc, kind[pidx]), -np.inf)
    best, _ = _group_best(pidx, fc, npts)
    with np.errstate(invalid="ignore"):
        gain = (best - res.objective) / np.abs(res.objective)
    return np.where(np.isfinite(best) & np.isfinite(res.objective), gain, np.nan)
