"""Hydrostatic restoring g(eta) and the crew's righting moment (Fossen 2021, sec. 4.1).

The hydrostatic forces are earth-fixed: the weight ``W`` acts down at the CG (the body
origin), the buoyancy ``B = W + dB`` acts up at the centre of buoyancy. Written in the level
frame (horizontal x along the heading, y to starboard, z down; the body frame without heel and
trim), their resultant is the vertical force ``(0, 0, -dB)`` and, since both are vertical,
a HORIZONTAL moment ``r_B x f_B = (K_L, M_L, 0)`` set by the horizontal offsets of the point
of action from the CG; the body-axis ``g(eta)`` is that force and moment turned into body axes
(``v_body = R_x(phi)^T R_y(theta)^T v_level``). So a heeled, trimmed boat feels no
restoring moment about the vertical (before, the pitch moment was applied about the body y
axis: heeled, it left a false yaw moment, 12.7 kN m on the YD-41's 12 kn beat).

* **Roll** ``K_L = -RM(phi, V, crew)``: the ORC righting moment (eq. 4.28) of
  :func:`forces.stability.righting_moment`, the VPP's own function: hull ``Delta g GZ(phi)``
  through the VPP's C1 GZ interpolant (``forces.interp``), crew weight x arm x cos(heel)
  (4.30/4.31, ``crew`` the signed actuator position, +1 = starboard rail, turned into the
  windward fraction the ORC function takes), RMV ``c V phi`` (4.32, ``V`` the horizontal
  speed through the water) and the DSS moment. The transverse offset of the buoyancy is
  ``y_B = W GZ(phi) / B``.
* **Heave**: ``dB = rho g Awp zeta_F``, ``zeta_F`` the sinkage at the centre of flotation
  (``zeta_F = zeta - x_F sin(theta)``).
* **Pitch** ``M_L = -W GM_L sin(theta) + dB x_F cos(theta)``, ``GM_L = BM_L + z_B - z_G``,
  ``BM_L = I_L / V``, ``I_L`` the waterplane's longitudinal second moment about the LCF from
  the hull sections (:mod:`sim.geometry`); the sinkage's buoyancy acts at the LCF.
* **Canting keel** (``keel.max_cant_deg`` > 0 and ``keel.ballast_kg``): :func:`ballast_moment`,
  a roll moment of the bulb's weight ``K = W_b d (sin(c) cos(phi) + (1 - cos(c)) sin(phi))``
  (ORC 4.4 movable-ballast form; ``cant`` > 0: bulb to starboard), level frame like the
  rest.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, HullParameters
from yachtsim.forces.constants import DEG, RHO_WATER, G
from yachtsim.forces.jit import njit
from yachtsim.forces.stability import righting_arm_m
from yachtsim.forces.stability.righting import righting_moment1
from yachtsim.sim.geometry import hull_sections
from yachtsim.sim.mass import metacentre


@dataclass(frozen=True)
class Restoring:
    weight_N: float
    stability: Any  # forces.stability.StabilityModel: the VPP's righting-moment model
    k_heave_N_m: float
    x_f_body_m: float
    k_pitch_Nm: float
    gm_m: float
    gm_l_m: float
    down0_m: float  # equilibrium 'down' coordinate of the CG (= -z_cg)
    ballast_weight_N: float = 0.0  # canting keel: bulb + fin weight (0: fixed keel)
    ballast_depth_m: float = 0.0  # its depth below the cant axis

    def gz(self, phi: NDArray) -> NDArray:
        """Odd GZ(phi), m: the VPP's interpolant (:func:`forces.stability.righting_arm_m`)."""
        return righting_arm_m(self.stability, phi)


def build_restoring(boat: Boat, hp: HullParameters, mass_kg: float, x_cg_m: float,
                    z_cg_m: float, stability: Any) -> Restoring:
    """``stability``: the hydro model's :class:`forces.stability.StabilityModel` (the VPP's)."""
    gm = gm_from_gz(lambda h: righting_arm_m(stability, h))
    sec = hull_sections(hp)
    zb, _ = metacentre(hp, sec)
    x_f = hp.lcf_m
    i_l = float(np.sum(sec.beam_m * (sec.x_m - x_f) ** 2) * sec.dx_m)
    gm_l = i_l / hp.volume_m3 + zb - z_cg_m
    return Restoring(
        weight_N=mass_kg * G, stability=stability,
        k_heave_N_m=RHO_WATER * G * hp.awp_m2, x_f_body_m=x_cg_m - x_f,
        k_pitch_Nm=mass_kg * G * gm_l, gm_m=gm, gm_l_m=gm_l, down0_m=-z_cg_m)


def gm_from_gz(gz_func: Callable[[NDArray], NDArray]) -> float:
    """Initial metacentric height: slope of GZ at small heel (2 deg secant)."""
    a = 2.0 * DEG
    return float(np.asarray(gz_func(np.array([a])))[0] / np.sin(a))


def restoring_arrays(rs: Restoring) -> np.ndarray:
    """The restoring constants for the compiled kernel: weight, k_heave, x_f, k_pitch, down0,
    ballast weight, ballast depth (:func:`restoring1`'s ``rc``)."""
    return np.array([rs.weight_N, rs.k_heave_N_m, rs.x_f_body_m, rs.k_pitch_Nm, rs.down0_m,
                     rs.ballast_weight_N, rs.ballast_depth_m], dtype=float)


@njit
def restoring1(rc: np.ndarray, gz_knots: np.ndarray, gz_coef: np.ndarray, sc: np.ndarray,
               down: float, phi: float, theta: float, crew: float, cant: float,
               speed_ms: float, out: np.ndarray) -> None:
    """The hydrostatic + crew resultant (module docstring) into ``out`` (6): computed in the
    level frame (vertical force, roll moment about the horizontal longitudinal axis, pitch
    moment about the horizontal transverse axis; no yaw moment: all forces are vertical) and
    turned into body axes (``v_body = R_x(phi)^T R_y(theta)^T v_level``). ``crew``: the signed
    actuator position (+1 = starboard rail); ``speed_ms`` the horizontal speed through the
    water (RMV). Compiled (``forces.jit``)."""
    sth, cth = math.sin(theta), math.cos(theta)
    d_b = rc[1] * (down - rc[4] - rc[2] * sth)  # extra buoyancy, N
    w = -crew if phi >= 0.0 else crew  # windward fraction of the ORC form
    k_l = -righting_moment1(gz_knots, gz_coef, sc, phi, speed_ms, w)
    if rc[5] != 0.0:  # canting keel (ballast_moment)
        k_l += rc[5] * rc[6] * (math.sin(cant) * math.cos(phi)
                                + (1.0 - math.cos(cant)) * math.sin(phi))
    m_l = -rc[3] * sth + d_b * rc[2] * cth
    f_d = -d_b
    cphi, sphi = math.cos(phi), math.sin(phi)
    out[0] = -sth * f_d
    out[1] = cth * sphi * f_d
    out[2] = cth * cphi * f_d
    out[3] = cth * k_l
    out[4] = cphi * m_l + sphi * sth * k_l
    out[5] = -sphi * m_l + cphi * sth * k_l


@njit
def _restoring_batch(rc, kn, co, sc, eta, crew, cant, speed, out):
    for i in range(eta.shape[0]):
        restoring1(rc, kn, co, sc, eta[i, 2], eta[i, 3], eta[i, 4], crew[i], cant[i], speed[i],
                   out[i])


def restoring_tau(rs: Restoring, eta: NDArray, crew: NDArray | float = 0.0,
                  cant: NDArray | float = 0.0, speed_ms: NDArray | float = 0.0) -> NDArray:
    """Restoring generalised force on the right-hand side, ``-g(eta)`` plus the crew (..., 6),
    body axes: :func:`restoring1` over a batch."""
    eta = np.asarray(eta, dtype=float)
    shape = eta.shape[:-1]
    n = int(np.prod(shape)) if shape else 1

    def f(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float),
                                                    shape).reshape(n))

    out = np.empty((n, 6))
    kn, co, sc = rs.stability.arrays
    _restoring_batch(restoring_arrays(rs), kn, co, sc,
                     np.ascontiguousarray(eta.reshape(n, 6)), f(crew), f(cant), f(speed_ms), out)
    return out.reshape(shape + (6,))
