"""Wind: the ORC log profile and wind triangle, apparent wind at points of a moving boat,
and time-varying, seeded wind fields for scenarios.

Conventions (``docs/conventions.md``): TWD is where the wind comes FROM, clockwise from north;
TWA/AWA > 0 is wind from starboard. Everything is SI and radians and broadcasts over leading
batch dimensions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from yachtsim.forces.jit import njit

Z0_M = 0.005
"""Roughness length of the ORC log profile since 2022 (ORC eq. 7.1, footnote 1), m."""

ZREF_M = 10.0
"""Reference height of the true wind speed (ORC eq. 7.1), m."""

Z_MIN_M = 0.05
"""Heights below this are taken at this height (the log profile diverges at z0)."""


def wind_at_height(tws_ref_ms: ArrayLike, z_m: ArrayLike, z0_m: float = Z0_M,
                   zref_m: float = ZREF_M) -> NDArray[np.float64]:
    """True wind speed at height ``z_m`` above the water from the speed at ``zref_m``.

    ORC eq. 7.1: V_Tz = V_Tzref * log(z / z0) / log(zref / z0). Heights below
    ``Z_MIN_M`` are clipped to it.
    """
    z = np.maximum(np.asarray(z_m, dtype=float), Z_MIN_M)
    return np.asarray(tws_ref_ms, dtype=float) * (np.log(z / z0_m) / math.log(zref_m / z0_m))


def apparent_wind_orc(tws_ms: ArrayLike, twa_rad: ArrayLike, boat_speed_ms: ArrayLike,
                      heel_rad: ArrayLike = 0.0, z_m: ArrayLike | None = None
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Apparent wind speed and angle in the heeled mast plane (ORC eqs. 7.2-7.3).

    The true wind (at 10 m, scaled to ``z_m`` by eq. 7.1 when given) is split into the
    component along the boat's velocity and the one across it; only the cross component is
    multiplied by cos(heel). ``awa`` keeps the sign of ``twa`` (positive: starboard).

    Returns ``(aws_ms, awa_rad)``.
    """
    vt = np.asarray(tws_ms, dtype=float)
    if z_m is not None:
        vt = wind_at_height(vt, z_m)
    twa = np.asarray(twa_rad, dtype=float)
    x = vt * np.cos(twa) + np.asarray(boat_speed_ms, dtype=float)
    y = vt * np.sin(twa) * np.cos(np.asarray(heel_rad, dtype=float))
    return np.hypot(x, y), np.arctan2(y, x)


def true_wind_from_apparent(aws_ms: ArrayLike, awa_rad: ArrayLike, boat_speed_ms: ArrayLike,
                            heel_rad: ArrayLike = 0.0
                            ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Invert eqs. 7.2-7.3 (at one height): ``(tws_ms, twa_rad)`` from apparent wind and speed.

    The cross component is divided by cos(heel), which undoes the ORC heel projection; with
    heel = 0 this is the plain wind triangle used for instrument data.
    """
    aws = np.asarray(aws_ms, dtype=float)
    awa = np.asarray(awa_rad, dtype=float)
    x = aws * np.cos(awa) - np.asarray(boat_speed_ms, dtype=float)
    y = aws * np.sin(awa) / np.cos(np.asarray(heel_rad, dtype=float))
    return np.hypot(x, y), np.arctan2(y, x)


def wrap_angle(a: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles into (-pi, pi]."""
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def wind_velocity_ned(speed_ms: ArrayLike, twd_rad: ArrayLike) -> NDArray[np.float64]:
    """Velocity of the air (m/s, NED, shape (..., 3)) for a wind coming FROM ``twd_rad``."""
    s = np.asarray(speed_ms, dtype=float)
    d = np.asarray(twd_rad, dtype=float)
    s, d = np.broadcast_arrays(s, d)
    return np.stack([-s * np.cos(d), -s * np.sin(d), np.zeros_like(s)], axis=-1)


def rotation_body_to_ned(euler: ArrayLike) -> NDArray[np.float64]:
    """Fossen's zyx rotation matrix R(Theta) (shape (..., 3, 3)); v_ned = R @ v_body.

    ``euler[..., 0:3] = (phi, theta, psi)``: roll, pitch, yaw.
    """
    e = np.asarray(euler, dtype=float)
    cphi, sphi = np.cos(e[..., 0]), np.sin(e[..., 0])
    cth, sth = np.cos(e[..., 1]), np.sin(e[..., 1])
    cpsi, spsi = np.cos(e[..., 2]), np.sin(e[..., 2])
    r = np.empty(e.shape[:-1] + (3, 3))
    r[..., 0, 0] = cpsi * cth
    r[..., 0, 1] = -spsi * cphi + cpsi * sth * sphi
    r[..., 0, 2] = spsi * sphi + cpsi * cphi * sth
    r[..., 1, 0] = spsi * cth
    r[..., 1, 1] = cpsi * cphi + sphi * sth * spsi
    r[..., 1, 2] = -cpsi * sphi + sth * spsi * cphi
    r[..., 2, 0] = -sth
    r[..., 2, 1] = cth * sphi
    r[..., 2, 2] = cth * cphi
    return r


def relative_air_components(tws_ref_ms: ArrayLike, twd_rad: ArrayLike, euler: ArrayLike,
                            nu: ArrayLike, r_body_m: ArrayLike, origin_z_m: ArrayLike = 0.0
                            ) -> tuple[NDArray[np.float64], ...]:
    """The components ``(vx, vy, vz, height)`` of :func:`apparent_wind_body`, written out
    term by term (Fossen's R(Theta) entries, no einsum or stacking: the batched aero and the
    simulator call it on (boats x points) arrays every RK4 stage). Arguments as there."""
    e = np.asarray(euler, dtype=float)
    n = np.asarray(nu, dtype=float)
    r = np.asarray(r_body_m, dtype=float)
    cf, sf = np.cos(e[..., 0]), np.sin(e[..., 0])
    ct, st = np.cos(e[..., 1]), np.sin(e[..., 1])
    cp, sp = np.cos(e[..., 2]), np.sin(e[..., 2])
    rx, ry, rz = r[..., 0], r[..., 1], r[..., 2]
    height = np.asarray(origin_z_m, dtype=float) - (-st * rx + ct * sf * ry + ct * cf * rz)
    z = np.maximum(height, Z_MIN_M)
    vt = np.asarray(tws_ref_ms, dtype=float) * (np.log(z / Z0_M) / math.log(ZREF_M / Z0_M))
    d = np.asarray(twd_rad, dtype=float)
    an, ae = -vt * np.cos(d), -vt * np.sin(d)
    # R^T v_air with v_air = (an, ae, 0)
    bx = cp * ct * an + sp * ct * ae
    by = (-sp * cf + cp * st * sf) * an + (cp * cf + sf * st * sp) * ae
    bz = (sp * sf + cp * cf * st) * an + (-cp * sf + st * sp * cf) * ae
    u, v, w = n[..., 0], n[..., 1], n[..., 2]
    p, q, rr = n[..., 3], n[..., 4], n[..., 5]
    return (bx - (u + q * rz - rr * ry), by - (v + rr * rx - p * rz),
            bz - (w + p * ry - q * rx), height)


def apparent_wind_body(tws_ref_ms: ArrayLike, twd_rad: ArrayLike, euler: ArrayLike,
                       nu: ArrayLike, r_body_m: ArrayLike, origin_z_m: ArrayLike = 0.0
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Air velocity relative to a point of the boat, in body axes, and that point's height.

    ``tws_ref_ms``: true wind speed at 10 m; ``twd_rad``: direction it comes from;
    ``euler`` (..., 3): (phi, theta, psi); ``nu`` (..., 6): body velocities over ground
    (u, v, w, p, q, r) (the air does not see the current); ``r_body_m`` (..., 3): the point
    in body axes relative to the body origin; ``origin_z_m``: height of the body origin
    above the water.

    The point's height is ``h = origin_z_m - (R r)_down``; the wind there follows the log
    profile (eq. 7.1). The returned vector is ``R^T v_air(h) - (v + omega x r)``: the wind the
    point feels (for a boat moving forward in calm air it points aft, -x). Its apparent wind
    angle in the body frame is ``atan2(-y, -x)`` of this vector (positive: from starboard).
    Leading dimensions of all inputs broadcast (give points shape (B, K, 3) and the boat
    state shape (B, 1, ...) for K points per boat).
    """
    vx, vy, vz, height = relative_air_components(tws_ref_ms, twd_rad, euler, nu, r_body_m,
                                                 origin_z_m)
    return np.stack([vx, vy, vz], axis=-1), height


_LOGREF = math.log(ZREF_M / Z0_M)


@njit
def air_frame1(twd_rad: float, phi: float, theta: float, psi: float
               ) -> tuple[float, float, float, float, float, float]:
    """The attitude's part of :func:`relative_air1`, shared by every point of one boat: the
    body-frame direction of the air's velocity per unit speed (``R^T (-cos TWD, -sin TWD, 0)``)
    and the body-frame row of the down axis (``R[2, :]``: a point's depth below the origin is
    this row dotted with its body coordinates). Compiled."""
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    an, ae = -math.cos(twd_rad), -math.sin(twd_rad)
    return (cp * ct * an + sp * ct * ae,
            (-sp * cf + cp * st * sf) * an + (cp * cf + sf * st * sp) * ae,
            (sp * sf + cp * cf * st) * an + (-cp * sf + st * sp * cf) * ae,
            -st, ct * sf, ct * cf)


@njit
def relative_air_at1(frame: tuple[float, float, float, float, float, float],
                     tws_ref_ms: float, u: float, v: float, w: float, p: float, q: float,
                     r: float, rx: float, ry: float, rz: float, origin_z_m: float
                     ) -> tuple[float, float, float, float]:
    """(vx, vy, vz, height) of :func:`relative_air1` at one point, from the boat's
    :func:`air_frame1`: ``R^T v_air(h) - (v + omega x r)`` with the log profile (eq. 7.1) at
    the point's height ``h``. Compiled."""
    bx, by, bz, dx, dy, dz = frame
    h = origin_z_m - (dx * rx + dy * ry + dz * rz)
    vt = tws_ref_ms * (math.log(max(h, Z_MIN_M) / Z0_M) / _LOGREF)
    return (vt * bx - (u + q * rz - r * ry), vt * by - (v + r * rx - p * rz),
            vt * bz - (w + p * ry - q * rx), h)


@njit
def relative_air1(tws_ref_ms: float, twd_rad: float, phi: float, theta: float, psi: float,
                  u: float, v: float, w: float, p: float, q: float, r: float, rx: float,
                  ry: float, rz: float, origin_z_m: float
                  ) -> tuple[float, float, float, float]:
    """:func:`relative_air_components` for one boat and one point, compiled
    (``forces.jit``): (vx, vy, vz, height) of :func:`apparent_wind_body`."""
    return relative_air_at1(air_frame1(twd_rad, phi, theta, psi), tws_ref_ms, u, v, w, p, q,
                            r, rx, ry, rz, origin_z_m)


@njit
def relative_air_xy1(tws_ref_ms: float, twd_rad: float, phi: float, theta: float, psi: float,
                     u: float, v: float, p: float, q: float, r: float, rx: float, ry: float,
                     rz: float, origin_z_m: float) -> tuple[float, float]:
    """Body x and y of :func:`relative_air1` (the air's vertical velocity does not enter)."""
    vx, vy, _vz, _h = relative_air1(tws_ref_ms, twd_rad, phi, theta, psi, u, v, 0.0, p, q, r,
                                    rx, ry, rz, origin_z_m)
    return vx, vy


def awa_aws_from_relative(v_rel_body: ArrayLike) -> tuple[NDArray[np.float64],
                                                           NDArray[np.float64]]:
    """(aws_ms, awa_rad) in the body x-y plane of a relative air velocity from
    :func:`apparent_wind_body` (AWA positive: from starboard)."""
    v = np.asarray(v_rel_body, dtype=float)
    return np.hypot(v[..., 0], v[..., 1]), np.arctan2(-v[..., 1], -v[..., 0])


@dataclass(frozen=True)
class WindShift:
    """A persistent shift starting at ``t_s`` and completed over ``rise_s`` (smoothstep)."""

    t_s: float
    dtwd_rad: float = 0.0
    dtws_ms: float = 0.0
    rise_s: float = 10.0


@dataclass(frozen=True)
class WindField:
    """A time-varying true wind at 10 m height, uniform in space, reproducible from ``seed``.

    speed(t) = tws_ms + ramp + shifts + gust(t);  direction(t) = twd_rad + ramp + oscillation
    + shifts + direction gust(t). Components:

    * linear ramp of speed (``ramp_ms_per_s``) and direction (``ramp_rad_per_s``) between
      ``ramp_start_s`` and ``ramp_end_s``;
    * oscillating shift ``osc_amplitude_rad * sin(2 pi t / osc_period_s + osc_phase_rad)``;
    * persistent shifts (:class:`WindShift`);
    * gusts: Ornstein-Uhlenbeck processes in speed (``gust_sigma_ms``, stationary standard
      deviation) and direction (``gust_dir_sigma_rad``) with correlation time ``gust_tau_s``,
      sampled exactly on a 0.1 s grid from ``numpy.random.default_rng(seed)`` and linearly
      interpolated, so RK4 stages and reruns see the same wind.

    ``at(t)`` is defined for 0 <= t <= horizon_s (held constant beyond).
    """

    tws_ms: float
    twd_rad: float = 0.0
    ramp_ms_per_s: float = 0.0
    ramp_rad_per_s: float = 0.0
    ramp_start_s: float = 0.0
    ramp_end_s: float = math.inf
    osc_amplitude_rad: float = 0.0
    osc_period_s: float = 0.0
    osc_phase_rad: float = 0.0
    shifts: tuple[WindShift, ...] = ()
    gust_sigma_ms: float = 0.0
    gust_dir_sigma_rad: float = 0.0
    gust_tau_s: float = 20.0
    seed: int = 0
    horizon_s: float = 3600.0
    grid_dt_s: float = field(default=0.1, repr=False)

    @cached_property
    def _gusts(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        n = int(math.ceil(self.horizon_s / self.grid_dt_s)) + 2
        if self.gust_sigma_ms == 0.0 and self.gust_dir_sigma_rad == 0.0:
            z = np.zeros(n)
            return z, z
        rng = np.random.default_rng(self.seed)
        a = math.exp(-self.grid_dt_s / self.gust_tau_s)
        b = math.sqrt(1.0 - a * a)
        w = rng.standard_normal((2, n))
        out = np.empty((2, n))
        out[:, 0] = w[:, 0]
        for i in range(1, n):  # one-off precompute at construction, not on the hot path
            out[:, i] = a * out[:, i - 1] + b * w[:, i]
        return out[0] * self.gust_sigma_ms, out[1] * self.gust_dir_sigma_rad

    def at(self, t_s: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(tws_ms, twd_rad) at time(s) ``t_s`` (true wind at 10 m)."""
        t = np.asarray(t_s, dtype=float)
        tr = np.clip(t, self.ramp_start_s, self.ramp_end_s) - self.ramp_start_s
        speed = self.tws_ms + self.ramp_ms_per_s * tr
        direction = self.twd_rad + self.ramp_rad_per_s * tr
        if self.osc_amplitude_rad and self.osc_period_s > 0:
            direction = direction + self.osc_amplitude_rad * np.sin(
                2.0 * np.pi * t / self.osc_period_s + self.osc_phase_rad)
        for s in self.shifts:
            x = np.clip((t - s.t_s) / max(s.rise_s, 1e-9), 0.0, 1.0)
            k = x * x * (3.0 - 2.0 * x)
            speed = speed + k * s.dtws_ms
            direction = direction + k * s.dtwd_rad
        if self.gust_sigma_ms or self.gust_dir_sigma_rad:
            gs, gd = self._gusts
            grid_t = np.arange(gs.size) * self.grid_dt_s
            tc = np.clip(t, 0.0, self.horizon_s)
            speed = speed + np.interp(tc, grid_t, gs)
            direction = direction + np.interp(tc, grid_t, gd)
        return np.maximum(speed, 0.0), np.mod(direction, 2.0 * np.pi)
