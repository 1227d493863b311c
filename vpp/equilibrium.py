"""Batched equilibrium solve: boat speed and heel (``orc``) or speed, drift, heel and rudder
(``balanced``) for a whole batch of (sail set, TWS, TWA, trim) points at once.

``orc`` mode (ORC 3.1-3.3): unknowns x = (V, phi), phi >= 0 the heel to leeward,
residuals (FRA - FRW, HM_total - RM_total) (ORC eqs. 3.1 and 3.4). The side force is
balanced implicitly (the hydro model gets FHA as the side force and returns the leeway).

``balanced`` mode: unknowns x = (u, v, phi, delta) in body axes (signed, ``docs/conventions.md``:
starboard tack heels to port, phi < 0, and slides to port, v < 0), residuals the net body
forces and moments (X, Y, K, N): surge, sway, roll and yaw equilibrium. Heave and pitch are
left to the simulator's hydrostatics.

The solver is a damped Newton method with a forward-difference Jacobian obtained from ONE
batched model call per iteration (the point and its n perturbations stacked), bounds by
clipping and step halving per element, and per-point status. Nothing loops over points.

Soft heel limit under spinnaker (ORC 5.2.3, "about 21.5 deg ... a rapidly increasing
resistance"): :func:`spinnaker_heel_penalty_N` is added to the resistance of spinnaker sail
sets in both modes (a VPP-side term: the force models know nothing of it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG, G
from yachtsim.vpp.model import KIND_SPINNAKER, VPPModel, hull_speed_ms

Arr = NDArray[np.float64]

MODES = ("orc", "balanced")
STATUS_NAMES = ("converged", "max_iter", "stalled", "invalid", "skipped", "unstable",
                "no_equilibrium")
CONVERGED, MAX_ITER, STALLED, INVALID, SKIPPED, UNSTABLE, NO_EQUILIBRIUM = 0, 1, 2, 3, 4, 5, 6
STATUS_REASONS = {
    "max_iter": "the Newton iteration did not settle in its iteration limit",
    "stalled": "every step was clipped at a bound (e.g. it needs heel to windward)",
    "invalid": "the forces were not finite",
    "unstable": "only a statically unstable root (stalled low-speed or past the RM peak)",
    "no_equilibrium": "drag exceeds drive at every speed and trim: too close to the wind "
                      "for this wind speed",
}
"""Why a point did not converge, as the CLI prints it."""

VMAX_FN = 2.4
"""Upper bound of the speed unknown, Fn(LWL) 2.4 (twice the fastest planing monohull's
Froude number; the hydro curves run to Fn 2.5). It was Fn 1.2: the sportboat (LWL 4.8 m)
reaching in 25-30 kn sat on it at exactly 16.00 kn with the sails flattened, because more
power put the root above the bound."""

SPIN_HEEL_START_RAD = 20.5 * DEG
"""Heel at which the spinnaker heel penalty starts (it is 1 % of the weight at 21.5 deg)."""
SPIN_HEEL_WIDTH_RAD = 1.0 * DEG


def spinnaker_heel_penalty_N(heel_rad: Arr, displacement_kg: float) -> Arr:
    """Soft heel limit under spinnaker (ORC 5.2.3, about 21.5 deg): a resistance

    D = 0.01 W ((phi - 20.5 deg) / 1 deg)^3 for phi > 20.5 deg (0 below), W the weight:
    1 % of the weight at 21.5 deg, 8 % at 22.5 deg, so the optimiser de-powers the spinnaker
    rather than heel further. The form and constants are ours (the doc gives none). It used
    to start at 19.5 deg with a 2-deg width: the boat then sailed at 20.5-21.3 deg paying up
    to 0.7 % of its weight in penalty drag, so in a rising wind its spinnaker speed FELL
    (YD-41, TWA 130 deg, 24 -> 25 kn: -2.7 %), a hole the dense grid showed.
    """
    d = np.maximum(np.asarray(heel_rad, dtype=float) - SPIN_HEEL_START_RAD, 0.0) \
        / SPIN_HEEL_WIDTH_RAD
    return 0.01 * displacement_kg * G * d**3


@dataclass
class Solution:
    """Result of :meth:`Equilibrium.solve` for M points."""

    x: Arr  # (M, n) unknowns
    residual_rel: Arr  # (M, n) residual / reference scale
    iterations: NDArray[np.int64]  # (M,)
    status: NDArray[np.int64]  # (M,) index into STATUS_NAMES
    jac: Arr  # (M, n, n) Jacobian of the scaled residuals at x

    @property
    def converged(self) -> NDArray[np.bool_]:
        return self.status == CONVERGED


class Equilibrium:
    """Residuals and batched Newton solve for one model and one mode.

    Controls ``c`` are (M, 4) arrays: FLAT, REEF (RED/2 for a jib), crew position in
    [-1, 1] (1 = full to windward) and the TWA in rad (signed in ``balanced`` mode:
    positive = starboard tack). ``s`` (M,) sail-set indices, ``tws`` (M,) m/s.
    """

    def __init__(self, model: VPPModel, mode: str = "orc") -> None:
        if mode not in MODES:
            raise ValueError(f"mode {mode!r} not in {MODES}")
        self.model = model
        self.mode = mode
        self.n = 2 if mode == "orc" else 4
        self.spin = np.array([k == KIND_SPINNAKER for k in model.kinds], dtype=bool)
        self.v_scale = hull_speed_ms(model.lwl_m)
        self.weight_N = model.displacement_kg * G
        vmax = VMAX_FN * self.v_scale / 0.4  # speed bound of the unknowns (both modes)
        if mode == "orc":
            self.lo = np.array([0.005, 0.0])
            self.hi = np.array([vmax, 1.3])
            self.h = np.array([1e-6, 1e-7])
        else:
            self.lo = np.array([0.005, -0.6 * vmax, -1.3, -0.6])
            self.hi = np.array([vmax, 0.6 * vmax, 1.3, 0.6])
            self.h = np.array([1e-6, 1e-7, 1e-7, 1e-7])
        self.calls = 0
        self.points = 0
        self.path_fmin: np.ndarray | None = None  # see trim()

    def trim(self, c: Arr, s: NDArray[np.int64]) -> tuple[Arr, Arr]:
        """(FLAT, REEF) the force model gets from the controls. For the sail sets with a
        finite ``path_fmin[set]`` (the jib sets) control 0 is the position on ORC's
        de-powering sequence (5.1.3 "DE-POWERING WITH JIB"): from 1 down to Flat_MIN it is
        FLAT (full sails); below, FLAT stays at Flat_MIN and REEF (RED/2) falls by the same
        amount, reducing the jib first, then the main (the RED split of the aero model);
        control 1 is then unused. Other sets: FLAT and REEF are the controls themselves."""
        flat, reef = c[:, 0], c[:, 1]
        if self.path_fmin is None:
            return flat, reef
        fm = self.path_fmin[s]
        on = np.isfinite(fm)
        if not np.any(on):
            return flat, reef
        fmv = np.where(on, fm, 0.0)
        return (np.where(on, np.maximum(flat, fmv), flat),
                np.where(on, 1.0 - np.maximum(fmv - flat, 0.0), reef))

    # -- residuals -------------------------------------------------------------------------
    def raw(self, x: Arr, c: Arr, s: NDArray[np.int64], tws: Arr) -> tuple[Arr, Arr]:
        """Residuals (M, n) and their reference scales (M, n) at unknowns ``x``."""
        self.calls += 1
        self.points += x.shape[0]
        m = self.model
        pen = np.where(self.spin[s], 1.0, 0.0)
        flat, reef = self.trim(c, s)
        if self.mode == "orc":
            v, heel = x[:, 0], x[:, 1]
            t = m.orc(s, tws, np.abs(c[:, 3]), v, heel, flat, reef, c[:, 2])
            drag = t.drag_N + pen * spinnaker_heel_penalty_N(heel, m.displacement_kg)
            r = np.stack([t.drive_N - drag, t.heeling_moment_Nm - t.righting_moment_Nm], axis=1)
            ref = np.stack([np.maximum(np.abs(drag), 1.0),
                            np.maximum(np.abs(t.righting_moment_Nm), 10.0)], axis=1)
            return r, ref
        u, v, phi, delta = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
        b = m.body(s, tws, c[:, 3], u, v, phi, delta, flat, reef, c[:, 2])
        tack = np.where(c[:, 3] >= 0.0, 1.0, -1.0)
        heel = np.maximum(-tack * phi, 0.0)
        xf = b.X_N - pen * spinnaker_heel_penalty_N(heel, m.displacement_kg)
        r = np.stack([xf, b.Y_N, b.K_Nm, b.N_Nm], axis=1)
        fref = np.maximum(0.002 * self.weight_N * (u / self.v_scale) ** 2, 1.0)
        ref = np.stack([fref, 3 * fref, np.full_like(u, 0.01 * self.weight_N),
                        np.full_like(u, 0.001 * self.weight_N * self.model.lwl_m)], axis=1)
        return r, ref

    def _eval(self, x: Arr, c: Arr, s: NDArray[np.int64], tws: Arr, need_jac: NDArray[np.bool_],
              ref_fixed: Arr | None) -> tuple[Arr, Arr, Arr | None]:
        """Raw residuals (M, n), their references at x (M, n) and, for the points with
        ``need_jac``, the forward-difference Jacobian (J, n, n) of r / ref_fixed, all from ONE
        model call on [x, x_J + h e_0, ..., x_J + h e_{n-1}]."""
        mpts, n = x.shape
        jx = np.flatnonzero(need_jac)
        nj = jx.size
        hstep = self.h * (1.0 + np.abs(x[jx]))
        hstep = np.where(x[jx] + hstep > self.hi, -hstep, hstep)
        xs = [x]
        for k in range(n):
            xk = x[jx].copy()
            xk[:, k] += hstep[:, k]
            xs.append(xk)
        idx = np.concatenate([np.arange(mpts)] + [jx] * n)
        r_all, ref_all = self.raw(np.concatenate(xs), c[idx], s[idx], tws[idx])
        r, ref = r_all[:mpts], ref_all[:mpts]
        if nj == 0:
            return r, ref, None
        rf = ref[jx] if ref_fixed is None else ref_fixed[jx]
        r0 = r[jx] / rf
        jac = np.empty((nj, n, n))
        for k in range(n):
            rk = r_all[mpts + k * nj: mpts + (k + 1) * nj] / rf
            jac[:, :, k] = (rk - r0) / hstep[:, k:k + 1]
        return r, ref, jac

    # -- Newton / Broyden -------------------------------------------------------------------
    def solve(self, x0: Arr, c: Arr, s: NDArray[np.int64], tws: Arr, tol: float = 1e-10,
              max_iter: int = 40, jac0: Arr | None = None) -> Solution:
        """Damped Newton from ``x0`` (M, n) until max |residual / reference| < ``tol``.

        The residuals are scaled by their references at x0 (drag, righting moment ...)
        during the iteration; convergence is tested against the references at the current
        iterate. With ``jac0`` (a Jacobian near x0, e.g. of a neighbouring solution) the
        iteration starts as Broyden's method (one model point per iteration); a rejected
        step triggers a fresh finite-difference Jacobian for that point.
        """
        x = np.clip(np.array(x0, dtype=float), self.lo, self.hi)
        mpts, n = x.shape
        c = np.asarray(c, dtype=float)
        s = np.asarray(s, dtype=np.int64)
        tws = np.asarray(tws, dtype=float)
        need = np.ones(mpts, dtype=bool) if jac0 is None else np.zeros(mpts, dtype=bool)
        r, ref_x, jn = self._eval(x, c, s, tws, need, None)
        ref = ref_x.copy()  # fixed scaling for the iteration
        jac = np.empty((mpts, n, n)) if jac0 is None else np.array(jac0, dtype=float)
        if jn is not None:
            jac[need] = jn
        iters = np.zeros(mpts, dtype=np.int64)
        status = np.full(mpts, MAX_ITER, dtype=np.int64)
        lam = np.ones(mpts)
        bad = ~np.all(np.isfinite(r), axis=1)
        status[bad] = INVALID
        done = bad | (np.max(np.abs(r / ref_x), axis=1) < tol)
        status[done & ~bad] = CONVERGED
        fresh = need.copy()  # the Jacobian is a finite difference at the current x
        need[:] = False
        smax = np.where(np.arange(n) == 0, 0.5, 0.25)  # step limits in units of (1 + |x|)
        for _ in range(max_iter):
            act = np.flatnonzero(~done)
            if act.size == 0:
                break
            refresh = need[act]
            xa, ra, ja = x[act], r[act] / ref[act], jac[act]
            with np.errstate(all="ignore"):
                try:
                    step = -np.linalg.solve(ja, ra[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    step = -(np.linalg.pinv(ja) @ ra[..., None])[..., 0]
            step = np.nan_to_num(step)
            lim = smax * (1.0 + np.abs(xa))
            fac = np.min(np.minimum(1.0, lim / np.maximum(np.abs(step), 1e-300)), axis=1)
            step *= (fac * lam[act])[:, None]
            step[refresh] = 0.0
            xt = np.clip(xa + step, self.lo, self.hi)
            # pinned at a bound (the whole step clipped away): no equilibrium inside the bounds
            pinned = (~refresh) & np.all(np.abs(xt - xa) <= 1e-14 * (1.0 + np.abs(xa)), axis=1) \
                & np.any(np.abs(step) > 0, axis=1) & fresh[act]
            if np.any(pinned):
                status[act[pinned]] = STALLED
                done[act[pinned]] = True
            rt, reft, jt = self._eval(xt, c[act], s[act], tws[act], refresh, ref[act])
            iters[act] += 1
            # 1) points that re-evaluated their Jacobian at x (no step)
            ra_idx = act[refresh]
            if ra_idx.size:
                jac[ra_idx] = jt
                fresh[ra_idx] = True
                need[ra_idx] = False
            # 2) points that stepped
            st = ~refresh
            sa = act[st]
            if sa.size == 0:
                continue
            rts, refts, xts = rt[st], reft[st], xt[st]
            nt = np.max(np.abs(rts / ref[sa]), axis=1)
            n0 = np.max(np.abs(ra[st]), axis=1)
            conv_t = np.max(np.abs(rts / refts), axis=1) < tol
            ok = np.isfinite(nt) & ((nt < n0 * (1.0 - 1e-4 * lam[sa])) | conv_t)
            dx = xts - xa[st]
            dr = rts / ref[sa] - ra[st]
            dd = np.sum(dx * dx, axis=1)
            br = ok & (dd > 0)
            if np.any(br):  # Broyden's rank-one update
                jb = ja[st][br]
                u = dr[br] - np.einsum("mij,mj->mi", jb, dx[br])
                jac[sa[br]] = jb + u[:, :, None] * dx[br][:, None, :] / dd[br][:, None, None]
                fresh[sa[br]] = False
            acc = sa[ok]
            x[acc], r[acc], ref_x[acc] = xts[ok], rts[ok], refts[ok]
            lam[acc] = np.minimum(1.0, 2.0 * lam[acc])
            rej = sa[~ok]
            halve = rej[fresh[rej]]
            lam[halve] *= 0.5
            need[rej[~fresh[rej]]] = True
            stalled = halve[lam[halve] < 1.0 / 256.0]
            status[stalled] = STALLED
            done[stalled] = True
            conv = acc[conv_t[ok]]
            status[conv] = CONVERGED
            done[conv] = True
        if self.mode == "orc":
            # a statically unstable root is not a sailing state (:func:`orc_stable`)
            def stable(j: Arr, k: NDArray[np.int64]) -> NDArray[np.bool_]:
                return orc_stable(j, self.spin[s[k]] & (x[k, 1] > SPIN_HEEL_START_RAD))

            cv = np.flatnonzero(status == CONVERGED)
            sus = cv[~stable(jac[cv], cv)]
            if sus.size:  # a Broyden Jacobian may be off: decide on a fresh one
                _, _, jf = self._eval(x[sus], c[sus], s[sus], tws[sus],
                                      np.ones(sus.size, dtype=bool), ref[sus])
                assert jf is not None
                jac[sus] = jf
                status[sus[~stable(jf, sus)]] = UNSTABLE
        return Solution(x=x, residual_rel=r / ref_x, iterations=iters, status=status, jac=jac)

    # -- initial guesses --------------------------------------------------------------------
    def initial_guess(self, c: Arr, tws: Arr, fast: bool = False) -> Arr:
        """A start for Newton: speed 0.45 TWS capped near the hull speed, heel 6 deg; with
        ``fast`` 0.9 of the hull speed (Fn 0.36): above the drag hump, for the points whose
        first solve fell onto the slow, statically unstable root (light air on a reach,
        where the boat sails faster than the wind)."""
        tws = np.asarray(tws, dtype=float)
        v0 = np.clip(0.45 * tws, 0.3, 0.9 * self.v_scale)
        if fast:
            v0 = np.full_like(tws, 0.9 * self.v_scale)
        if self.mode == "orc":
            return np.stack([v0, np.full_like(v0, 6 * DEG)], axis=1)
        tack = np.where(np.asarray(c)[:, 3] >= 0.0, 1.0, -1.0)
        return np.stack([v0, -tack * 0.05 * v0, -tack * 6 * DEG, np.zeros_like(v0)], axis=1)

    def orc_to_balanced_guess(self, x_orc: Arr, c: Arr, leeway_rad: Arr) -> Arr:
        """Balanced-mode start from an orc solution: same speed and heel, the ORC leeway."""
        tack = np.where(np.asarray(c)[:, 3] >= 0.0, 1.0, -1.0)
        v = x_orc[:, 0]
        lw = np.nan_to_num(np.clip(leeway_rad, 0.0, 0.3))
        return np.stack([v * np.cos(lw), -tack * v * np.sin(lw), -tack * x_orc[:, 1],
                         np.zeros_like(v)], axis=1)


def orc_stable(jac: Arr, heel_limit: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Static stability of orc-mode roots from the Jacobian d(surge, roll)/d(V, heel) (M, 2, 2).

    The roll equation must restore (d(HM - RM)/dphi < 0: below the RM peak) and so must the
    surge equation along the roll-balanced states, d(FRA - FRW)/dV with the heel re-balanced
    = J00 - J01 J10 / J11 < 0, i.e. det J > 0: the constant term of the characteristic
    polynomial of the linearised surge-roll motion (m dV/dt = surge, I phi'' + c phi' = roll),
    positive for every stable state whatever the masses and damping (Routh-Hurwitz). A root
    where more speed gives more drive than drag is the stalled low-speed branch. The surge
    slope at fixed heel (J00 < 0) is not required: at the close-hauled edge in strong wind
    it is positive (a little more speed at the same heel adds drive) although the boat,
    whose heel follows the speed, is stable (YD-41 26 kn TWA 37 deg: J00 +0.06, det J
    +0.06). On the spinnaker's soft heel limit (``heel_limit``: a spinnaker set above
    SPIN_HEEL_START_RAD) the steep penalty stands in for ORC's heel constraint, not for a
    force with dynamics; there J00 < 0 is accepted too (the earlier, per-equation test)."""
    j00, j01, j10, j11 = jac[:, 0, 0], jac[:, 0, 1], jac[:, 1, 0], jac[:, 1, 1]
    det = j00 * j11 - j01 * j10
    return (j11 < 0) & ((det > 0) | (heel_limit & (j00 < 0)))


def speed_ms(mode: str, x: Arr) -> Arr:
    """Boat speed through the water from the unknowns of ``mode``."""
    return x[:, 0] if mode == "orc" else np.hypot(x[:, 0], x[:, 1])


def heel_lee_rad(mode: str, x: Arr, twa_rad: Arr) -> Arr:
    """Heel to leeward (>= 0 when the boat heels away from the wind)."""
    if mode == "orc":
        return x[:, 1]
    tack = np.where(np.asarray(twa_rad) >= 0.0, 1.0, -1.0)
    return -tack * x[:, 2]


def leeway_from_body(x: Arr, twa_rad: Arr) -> Arr:
    """Leeway magnitude (track to leeward of the heading) from (u, v)."""
    tack = np.where(np.asarray(twa_rad) >= 0.0, 1.0, -1.0)
    return np.arctan2(-tack * x[:, 1], x[:, 0])


__all__ = ["Equilibrium", "Solution", "MODES", "STATUS_NAMES", "orc_stable",
           "spinnaker_heel_penalty_N",
           "speed_ms", "heel_lee_rad", "leeway_from_body"]
