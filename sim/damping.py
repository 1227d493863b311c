"""Damping D(nu_r) nu_r that the quasi-steady force models do not give.

The lifting surfaces' rotation terms (keel, rudder and sails feel the local inflow including
``p`` and ``r``) come from the aero and hydro force models themselves. Added here:

* **Quadratic roll and yaw damping** (cross-flow drag of the rotating keel, rudder and hull):
  ``K = -K_pp p |p|``, ``N = -N_rr r |r|`` with
  ``K_pp = 1/2 rho C_D sum_fins int c(z) |z|^3 dz`` (levers from the CG) and
  ``N_rr = 1/2 rho C_D (int_hull t(x) |x|^3 dx + sum_fins int c |x|^3 ds)``, ``C_D = 1.0``
  (cross-flow drag of a flat plate of finite span, Hoerner 1965 ch. 3 gives 1.1-1.2 for
  plates, less for rounded hull sections). Overridable: ``dynamics.roll_damping_quadratic``,
  ``dynamics.yaw_damping_quadratic`` (kg m^2).
* **Linear heave, pitch and roll damping** (heave on the earth-vertical velocity, see
  :func:`damping_tau`) as fractions of critical damping
  ``c = 2 zeta sqrt(k m)`` (wave radiation and viscous hull damping, not in the quasi-steady
  model): heave and pitch ``zeta = 0.3`` (the range of radiation damping of yacht hulls near
  resonance), roll ``zeta = 0.02`` (hull friction only; foil lift gives the rest at speed).
* No extra surge or sway damping: the hydro model's resistance and its full-range lift and
  cross-flow drag act at every speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, HullParameters
from yachtsim.forces.constants import RHO_WATER
from yachtsim.forces.jit import njit
from yachtsim.sim.geometry import fins, hull_sections, to_body
from yachtsim.sim.mass import MassModel
from yachtsim.sim.restoring import Restoring


@dataclass(frozen=True)
class Damping:
    linear: NDArray  # (6,) linear coefficients
    k_pp: float
    n_rr: float
    zeta: tuple[float, float, float]  # heave, pitch, roll fraction of critical


def build_damping(boat: Boat, hp: HullParameters, mm: MassModel, rs: Restoring,
                  zeta_heave: float = 0.3, zeta_pitch: float = 0.3, zeta_roll: float = 0.02,
                  cd: float = 1.0) -> Damping:
    fin_list, _ = fins(boat, hp)
    k_pp = 0.0
    n_rr = 0.0
    for f in fin_list:
        xb, zb = to_body(f.x_qc_m + 0.25 * f.chord_m, f.z_m, mm.x_cg_m, mm.z_cg_m)
        k_pp += 0.5 * RHO_WATER * cd * float(np.sum(f.chord_m * np.abs(zb) ** 3) * f.ds_m) * f.count
        n_rr += 0.5 * RHO_WATER * cd * float(np.sum(f.chord_m * f.ds_m * np.abs(xb) ** 3)) * f.count
    sec = hull_sections(hp)
    xh, _ = to_body(sec.x_m, 0.0, mm.x_cg_m, mm.z_cg_m)
    n_rr += 0.5 * RHO_WATER * cd * float(np.sum(sec.draft_m * np.abs(xh) ** 3) * sec.dx_m)
    d = boat.dynamics
    if d.roll_damping_quadratic is not None:
        k_pp = d.roll_damping_quadratic
    if d.yaw_damping_quadratic is not None:
        n_rr = d.yaw_damping_quadratic
    m = mm.m_total
    lin = np.zeros(6)
    lin[2] = 2.0 * zeta_heave * np.sqrt(rs.k_heave_N_m * m[2, 2])
    lin[4] = 2.0 * zeta_pitch * np.sqrt(rs.k_pitch_Nm * m[4, 4])
    lin[3] = 2.0 * zeta_roll * np.sqrt(rs.weight_N * max(rs.gm_m, 1e-3) * m[3, 3])
    return Damping(linear=lin, k_pp=k_pp, n_rr=n_rr, zeta=(zeta_heave, zeta_pitch, zeta_roll))


def damping_arrays(dp: Damping) -> np.ndarray:
    """(8,): the six linear coefficients, K_pp and N_rr (:func:`damping1`'s ``dc``)."""
    return np.concatenate([np.asarray(dp.linear, dtype=float), [dp.k_pp, dp.n_rr]])


@njit
def damping1(dc: np.ndarray, phi: float, theta: float, u: float, v: float, w: float, p: float,
             q: float, r: float, out: np.ndarray) -> None:
    """``-D(nu_r) nu_r`` (right-hand side) into ``out`` (6), water-relative velocities.

    The heave (wave-radiation) damping acts on the earth-vertical velocity of the hull
    relative to the water surface, ``down_dot = -s_theta u + c_theta s_phi v + c_theta c_phi w``,
    as an earth-vertical force turned into body axes: a heeled boat sliding sideways in steady
    sailing has a body-z velocity but no vertical motion, and is not damped. Compiled."""
    cf, sf, ct, st_ = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    fz = -dc[2] * (-st_ * u + ct * sf * v + ct * cf * w)
    out[0] = -dc[0] * u - st_ * fz
    out[1] = -dc[1] * v + ct * sf * fz
    out[2] = ct * cf * fz
    out[3] = -dc[3] * p - dc[6] * p * abs(p)
    out[4] = -dc[4] * q
    out[5] = -dc[5] * r - dc[7] * r * abs(r)


@njit
def _damping_batch(dc, nu_r, eta, out):
    for i in range(nu_r.shape[0]):
        damping1(dc, eta[i, 3], eta[i, 4], nu_r[i, 0], nu_r[i, 1], nu_r[i, 2], nu_r[i, 3],
                 nu_r[i, 4], nu_r[i, 5], out[i])


def damping_tau(dp: Damping, nu_r: NDArray, eta: NDArray) -> NDArray:
    """``-D(nu_r) nu_r`` (right-hand side), shape (n, 6): :func:`damping1` over a batch."""
    nu_r = np.ascontiguousarray(nu_r, dtype=float).reshape(-1, 6)
    out = np.empty_like(nu_r)
    _damping_batch(damping_arrays(dp), nu_r,
                   np.ascontiguousarray(np.broadcast_to(eta, nu_r.shape), dtype=float), out)
    return out
