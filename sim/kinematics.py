"""Kinematics: Euler-angle (zyx) rotation and rate transforms, batched (Fossen 2021, ch. 2).

State convention (``docs/sim.md``): ``eta = (north, east, down, phi, theta, psi)`` of the body
origin (the centre of gravity), ``nu = (u, v, w, p, q, r)`` body-frame velocities over ground.
Euler angles are used rather than a quaternion: a yacht never approaches +-90 deg pitch (the
only singularity of the zyx set), heel and heading are what the force models take, and no
renormalisation is needed, so the state stays minimal and readable.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.jit import njit
from yachtsim.forces.wind import rotation_body_to_ned, wrap_angle

__all__ = ["rotation_body_to_ned", "euler_rate_matrix", "eta_dot", "eta_dot1", "wrap_pi",
           "wrap_2pi"]


def euler_rate_matrix(phi: NDArray, theta: NDArray) -> NDArray:
    """T(Theta) with Theta_dot = T omega (Fossen eq. 2.41); shape (..., 3, 3)."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth = np.cos(theta)
    tth = np.tan(theta)
    t = np.zeros(np.shape(phi) + (3, 3))
    t[..., 0, 0] = 1.0
    t[..., 0, 1] = sphi * tth
    t[..., 0, 2] = cphi * tth
    t[..., 1, 1] = cphi
    t[..., 1, 2] = -sphi
    t[..., 2, 1] = sphi / cth
    t[..., 2, 2] = cphi / cth
    return t


def eta_dot(eta: NDArray, nu: NDArray, rot: NDArray | None = None) -> NDArray:
    """Time derivative of eta (n, 6) from nu (n, 6): (R v, T omega) (Fossen eq. 2.40-2.41),
    written out component by component (no 3x3 matrices on the hot path)."""
    out = np.empty(np.broadcast_shapes(eta.shape, nu.shape))
    phi, theta, psi = eta[..., 3], eta[..., 4], eta[..., 5]
    u, v, w = nu[..., 0], nu[..., 1], nu[..., 2]
    p, q, r = nu[..., 3], nu[..., 4], nu[..., 5]
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cpsi, spsi = np.cos(psi), np.sin(psi)
    # body -> NED: v_ned = R v
    a = cth * u + sth * (sphi * v + cphi * w)  # horizontal-forward part after pitch/roll
    b = cphi * v - sphi * w
    out[..., 0] = cpsi * a - spsi * b
    out[..., 1] = spsi * a + cpsi * b
    out[..., 2] = -sth * u + cth * (sphi * v + cphi * w)
    sq = sphi * q + cphi * r
    out[..., 3] = p + sq * (sth / cth)
    out[..., 4] = cphi * q - sphi * r
    out[..., 5] = sq / cth
    return out


@njit
def eta_dot1(phi: float, theta: float, psi: float, u: float, v: float, w: float, p: float,
             q: float, r: float, out: np.ndarray) -> None:
    """:func:`eta_dot` of one boat into ``out`` (6), compiled (the kernel's kinematics)."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    a = cth * u + sth * (sphi * v + cphi * w)
    b = cphi * v - sphi * w
    out[0] = cpsi * a - spsi * b
    out[1] = spsi * a + cpsi * b
    out[2] = -sth * u + cth * (sphi * v + cphi * w)
    sq = sphi * q + cphi * r
    out[3] = p + sq * (sth / cth)
    out[4] = cphi * q - sphi * r
    out[5] = sq / cth


wrap_pi = wrap_angle
"""Wrap into (-pi, pi] (:func:`forces.wind.wrap_angle`)."""


def wrap_2pi(a: NDArray | float) -> NDArray:
    """Wrap into [0, 2 pi)."""
    return np.mod(np.asarray(a, dtype=float), 2.0 * np.pi)
