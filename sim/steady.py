"""The simulator's own steady state: nu_dot = 0 for straight sailing at a given TWA and trim.

Unknowns per boat ``(u, v, down, phi, theta, delta)``; equations: the six components of
``M nu_dot = 0`` (surge, sway, heave, roll, pitch, yaw) with ``p = q = r = 0`` and the body
heave velocity ``w`` that keeps the motion horizontal (:func:`level_w`: a heeled boat sliding
sideways has a body-z velocity component), solved by a
batched damped Newton method with a finite-difference Jacobian (7 force evaluations of the
whole batch per iteration, no loop over boats). Started from the VPP ``balanced`` solution
(``vpp.grids.steady_state``) this removes the small differences between the VPP's 4-DOF
balance and the 6-DOF model (Munk moment, heave and pitch trim), so a run started there is
exactly steady.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.sim.dynamics import Dynamics, Env


@dataclass
class SteadyResult:
    x: NDArray  # (n, 6): u, v, down, phi, theta, delta
    converged: NDArray
    residual: NDArray  # (n, 6) scaled residuals
    iterations: int


def level_w(u: NDArray, v: NDArray, phi: NDArray, theta: NDArray) -> NDArray:
    """Body heave velocity that makes the motion horizontal (earth 'down' rate zero):
    ``-s_theta u + c_theta s_phi v + c_theta c_phi w = 0``."""
    return (np.sin(theta) * u - np.cos(theta) * np.sin(phi) * v) / (np.cos(theta) * np.cos(phi))


def _residual(dyn: Dynamics, env: Env, z: NDArray, psi: NDArray, act: dict[str, NDArray],
              t: float) -> NDArray:
    n = z.shape[0]
    x = np.zeros((n, 12))
    x[:, 2] = z[:, 2]
    x[:, 3] = z[:, 3]
    x[:, 4] = z[:, 4]
    x[:, 5] = psi
    x[:, 6] = z[:, 0]
    x[:, 7] = z[:, 1]
    x[:, 8] = level_w(z[:, 0], z[:, 1], z[:, 3], z[:, 4])
    a = dict(act)
    a["rudder"] = z[:, 5]
    xd = dyn.rhs(t, x, a, env)
    return xd[:, 6:12] @ dyn.mass.m_total.T


def solve_steady(dyn: Dynamics, env: Env, psi: NDArray, act: dict[str, NDArray],
                 z0: NDArray, t: float = 0.0, iters: int = 40, tol: float = 1e-6
                 ) -> SteadyResult:
    """Newton on the 6 equilibrium equations; ``z0`` (n, 6) initial guess."""
    z = np.array(z0, dtype=float)
    n = z.shape[0]
    w = dyn.restoring.weight_N
    scale = np.array([w * 0.01, w * 0.01, w * 0.01, w, w * 10.0, w])  # N, N, N, N m ...
    h = np.array([1e-4, 1e-4, 1e-5, 1e-5, 1e-6, 1e-5])
    maxstep = np.array([0.5, 0.2, 0.05, 0.1, 0.02, 0.05])
    conv = np.zeros(n, dtype=bool)
    it = 0
    r = _residual(dyn, env, z, psi, act, t) / scale
    for it in range(1, iters + 1):  # noqa: B007
        jac = np.empty((n, 6, 6))
        for j in range(6):
            zj = z.copy()
            zj[:, j] += h[j]
            jac[:, :, j] = (_residual(dyn, env, zj, psi, act, t) / scale - r) / h[j]
        try:
            dz = -np.linalg.solve(jac, r[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            dz = -np.einsum("nij,nj->ni", np.linalg.pinv(jac), r)
        dz = np.where(np.isfinite(dz), dz, 0.0)
        k = np.min(np.where(np.abs(dz) > 0, np.minimum(1.0, maxstep / np.maximum(np.abs(dz),
                                                                               1e-300)), 1.0),
                   axis=1)
        z_new = z + k[:, None] * dz
        r_new = _residual(dyn, env, z_new, psi, act, t) / scale
        # simple backtracking on members whose residual grew
        worse = np.linalg.norm(r_new, axis=1) > np.linalg.norm(r, axis=1) * 1.5
        if worse.any():
            z_half = z + 0.3 * k[:, None] * dz
            r_half = _residual(dyn, env, z_half, psi, act, t) / scale
            z_new = np.where(worse[:, None], z_half, z_new)
            r_new = np.where(worse[:, None], r_half, r_new)
        z, r = z_new, r_new
        conv = np.max(np.abs(r), axis=1) < tol
        if conv.all():
            break
    return SteadyResult(x=z, converged=conv, residual=r, iterations=it)
