"""Equations of motion and integrator: roll decay vs closed form, RK4 order, energy, mirror."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import KNOT, G
from yachtsim.forces.wind import WindField
from yachtsim.sim.api import make_env
from yachtsim.sim.dynamics import DynOptions, Env, build_dynamics, coriolis_exact
from yachtsim.sim.integrator import rk4_step

BOAT = "scenarios/boats/yd41.toml"


@lru_cache(maxsize=1)
def full():
    return build_dynamics(load_boat(BOAT))


def bare(**kw):
    opts = DynOptions(aero=False, hydro=False, **kw)
    d = full()
    return d.with_options(**{f.name: getattr(opts, f.name)
                             for f in opts.__dataclass_fields__.values()})


ACT = {"rudder": np.zeros(1), "tab": np.zeros(1), "flat": np.ones(1), "reef": np.ones(1),
       "crew": np.zeros(1), "sheet": np.ones(1), "cant": np.zeros(1),
       "sail_set": np.zeros(1, dtype=int)}


def integrate(d, x0, dt, t_end, env=None):
    env = env or Env(None)
    x = x0.copy()
    out = [x[0].copy()]
    for i in range(int(round(t_end / dt))):
        x = rk4_step(lambda t, y, a: d.rhs(t, y, a, env), i * dt, x, dt, ACT)
        out.append(x[0].copy())
    return np.array(out)


def x_rest(d, phi=0.0):
    x = np.zeros((1, 12))
    x[0, 2] = d.restoring.down0_m
    x[0, 3] = phi
    return x


def test_roll_free_decay_period_matches_closed_form():
    d = bare(damping=False)
    dt = 0.02
    tr = integrate(d, x_rest(d, math.radians(2.0)), dt, 12.0)
    phi = tr[:, 3]
    t = np.arange(phi.size) * dt
    up = np.where((phi[:-1] < 0) & (phi[1:] >= 0))[0]
    tc = t[up] - phi[up] / (phi[up + 1] - phi[up]) * dt  # interpolated zero up-crossings
    period = float(np.mean(np.diff(tc)))
    # closed form T = 2 pi sqrt(I_eff / (W GM)); with sway and yaw free the effective roll
    # inertia is 1 / (M^-1)_44 (the sway-roll added-mass coupling of the keel)
    i_eff = 1.0 / d.mass.m_inv[3, 3]
    t_closed = 2 * math.pi * math.sqrt(i_eff / (d.restoring.weight_N * d.restoring.gm_m))
    assert period == pytest.approx(t_closed, rel=0.01)
    # and the diagonal-only estimate (Ixx + Kpdot) is within a few per cent of it
    t_diag = 2 * math.pi * math.sqrt((d.mass.inertia_kgm2[0] + d.mass.m_a[3, 3])
                                     / (d.mass.mass_kg * G * d.restoring.gm_m))
    assert abs(t_diag / t_closed - 1) < 0.05


def test_rk4_error_shrinks_with_fourth_power_of_dt():
    # a smooth right-hand side: roll inside the first 1-deg cell of the GZ table (linear, so no
    # kinks), heave and pitch springs, Coriolis and added-mass terms with surge and yaw
    d = bare(damping=False)
    x0 = x_rest(d, math.radians(0.6))
    x0[0, 2] += 0.02
    x0[0, 4] = math.radians(0.3)
    x0[0, 6] = 1.0
    x0[0, 11] = 0.1
    ref = integrate(d, x0, 0.005, 4.0)[-1]
    errs = []
    for dt in (0.2, 0.1, 0.05):
        errs.append(np.max(np.abs(integrate(d, x0, dt, 4.0)[-1] - ref)))
    r1, r2 = errs[0] / errs[1], errs[1] / errs[2]
    # fourth order: halving dt divides the error by 2^4 = 16
    assert 12.0 < r1 < 20.0 and 12.0 < r2 < 20.0, errs


def test_kinetic_energy_conserved_with_forces_off():
    # the added-mass Coriolis matrix is skew-symmetric with Kirchhoff's Munk term on (the
    # ideal-fluid check of C_RB and C_A); normal runs take the steady Munk couple from the
    # hydro model instead (forces.hydro.added_mass, docs/sim.md) and leave this term off
    d = bare(restoring=False, damping=False, munk=True)
    x0 = np.zeros((1, 12))
    x0[0, 6:12] = [3.0, -0.4, 0.1, 0.3, -0.05, 0.2]
    tr = integrate(d, x0, 0.01, 10.0)
    nu = tr[:, 6:12]
    ke = 0.5 * np.einsum("ti,ij,tj->t", nu, d.mass.m_total, nu)
    assert np.max(np.abs(ke / ke[0] - 1.0)) < 1e-6
    assert np.max(np.abs(nu[-1] - nu[0])) > 0.01  # the motion is not trivial


def test_total_energy_conserved_with_restoring_roll():
    import dataclasses

    # the ORC speed-dependent RMV term is not conservative: off here
    d0 = bare(damping=False, heave_pitch=False)
    rs = d0.restoring
    d = dataclasses.replace(d0, restoring=dataclasses.replace(
        rs, stability=dataclasses.replace(rs.stability, rmv_coef=0.0)))
    x0 = x_rest(d, math.radians(15.0))
    tr = integrate(d, x0, 0.01, 6.0)
    nu = tr[:, 6:12]
    phi = tr[:, 3]
    grid = np.linspace(0, abs(phi).max() + 1e-3, 2001)
    gz = d.restoring.gz(grid)
    pot = d.restoring.weight_N * np.interp(np.abs(phi), grid,
                                           np.concatenate([[0], np.cumsum(0.5 * (gz[1:] + gz[:-1])
                                                                          * np.diff(grid))]))
    ke = 0.5 * np.einsum("ti,ij,tj->t", nu, d.mass.m_total, nu)
    e = ke + pot
    assert np.max(np.abs(e - e[0])) / e[0] < 2e-3


def test_coriolis_equals_fossen_matrices():
    """coriolis1 written out equals Fossen's C_RB(nu) nu + C_A(nu_r) nu_r built as matrices
    (eqs. 3.56 / 6.43 about the CG: C = [[0, -S(M11 v + M12 w)], [-S(M11 v + M12 w),
    -S(M21 v + M22 w)]])."""
    d = full()
    m = d.mass

    def skew(a):
        return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])

    def c_matrix(mm, n):
        c = np.zeros((6, 6))
        a1 = mm[:3, :3] @ n[:3] + mm[:3, 3:] @ n[3:]
        a2 = mm[3:, :3] @ n[:3] + mm[3:, 3:] @ n[3:]
        c[:3, 3:] = -skew(a1)
        c[3:, :3] = -skew(a1)
        c[3:, 3:] = -skew(a2)
        return c

    m_rb = np.diag([m.mass_kg] * 3 + list(m.inertia_kgm2))
    rng = np.random.default_rng(3)
    nu = rng.standard_normal((4, 6))
    nur = nu.copy()
    nur[:, :3] -= rng.standard_normal((4, 3))  # a current
    got = coriolis_exact(d.with_options(munk=True), nu, nur)
    for i in range(4):
        want = c_matrix(m_rb, nu[i]) @ nu[i] + c_matrix(m.m_a, nur[i]) @ nur[i]
        assert np.allclose(got[i], want, rtol=1e-10, atol=1e-8)
    # without the Munk moment, the v_r x p1 part of the moments is left out
    off = coriolis_exact(d, nu, nur)
    p1 = nur @ m.m_a[:3].T
    assert np.allclose(got[:, 3:] - off[:, 3:], np.cross(nur[:, :3], p1), atol=1e-8)


def test_rhs_mirror_symmetry_full_model():
    d = full()
    env = make_env(WindField(tws_ms=12 * KNOT), 2)
    x = np.zeros((2, 12))
    x[0] = [10.0, 5.0, d.restoring.down0_m + 0.01, -0.35, -0.01, 0.2, 3.5, -0.3, 0.05, 0.02,
            0.01, 0.03]
    # mirror about the wind axis (TWD = 0): east, phi, psi, v, p, r change sign
    m = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1], float)
    x[1] = x[0] * m
    x[1, 5] = 2 * math.pi - x[0, 5]
    act = {"rudder": np.array([0.05, -0.05]), "tab": np.zeros(2), "flat": np.full(2, 0.9),
           "reef": np.ones(2), "crew": np.array([1.0, -1.0]), "sheet": np.ones(2),
           "cant": np.zeros(2), "sail_set": np.zeros(2, dtype=int)}
    xd = d.rhs(0.0, x, act, env)
    assert np.allclose(xd[1], xd[0] * m, rtol=1e-9, atol=1e-9)


def test_compiled_step_equals_rk4_over_rhs():
    """The simulator's compiled RK4 step (actuators linear over the step, the sail set of the
    step's end) is the classical scheme of ``rk4_step`` over the same right-hand side."""
    from yachtsim.sim.dynamics import W_TAU, act_rows, current_rows
    from yachtsim.sim.integrator import step_members

    d = full()
    env = make_env(WindField(tws_ms=12 * KNOT), 3)
    env.current_ned_ms = np.array([[0.3, -0.2, 0.0]] * 3)
    rng = np.random.default_rng(5)
    a0 = {"rudder": np.array([0.07, -0.1, 0.0]), "tab": np.zeros(3),
          "flat": np.array([0.9, 1.0, 0.7]), "reef": np.array([0.95, 1.0, 0.8]),
          "crew": np.array([0.8, -1.0, 0.0]), "sheet": np.array([1.0, 0.4, 1.0]),
          "cant": np.zeros(3), "sail_set": np.array([0, 0, -1])}
    a1 = {k: (v + 0.05 if k != "sail_set" else v) for k, v in a0.items()}
    x = np.zeros((3, 12))
    x[:, 2] = d.restoring.down0_m + 0.01 * rng.standard_normal(3)
    x[:, 3:6] = [-0.35, 0.01, 0.7] + 0.05 * rng.standard_normal((3, 3))
    x[:, 6:12] = [3.5, -0.3, 0.05, 0.02, 0.01, 0.03] + 0.05 * rng.standard_normal((3, 6))
    dt = 0.02
    want = rk4_step(lambda t, y, a: d.rhs(t, y, a, env), 0.0, x, dt, a0, a1)
    wind = np.empty((3, 3, 2))
    for i, t in enumerate((0.0, 0.5 * dt, dt)):
        wind[i, :, 0], wind[i, :, 1] = env.wind_at(t)
    got, wk = step_members(d.kernel, x, dt, act_rows(a0, 3), act_rows(a1, 3), wind,
                           current_rows(env, 3))
    assert np.allclose(got, want, rtol=1e-13, atol=1e-13)
    tau, _ = d.tau(0.0, x, a0, env)
    assert np.allclose(wk[:, W_TAU:W_TAU + 6], tau, rtol=1e-13, atol=1e-9)
