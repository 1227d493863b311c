"""Rotations and geodesy shared by the MCAP and rerun writers (vectorised numpy).

Euler angles are Fossen zyx (roll phi, pitch theta, yaw psi), body x fwd / y stbd / z down,
earth NED. Quaternions are (x, y, z, w) and rotate body vectors into NED.
"""

from __future__ import annotations

import numpy as np

# map (ENU, z up: display root in Foxglove) <- world (NED): 180 deg about (1, 1, 0)/sqrt(2).
NED_TO_ENU_XYZW = (np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0)


def euler_to_quat(roll, pitch, yaw) -> np.ndarray:
    """zyx Euler (rad) -> quaternion (..., 4) xyzw with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (np.asarray(a, dtype=float) / 2.0 for a in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ], axis=-1)


def quat_to_euler(q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quaternion (..., 4) xyzw -> zyx Euler (roll, pitch, yaw) rad, yaw in [0, 2 pi)."""
    q = np.asarray(q, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.mod(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)), 2 * np.pi)
    return roll, pitch, yaw


def quat_about_z(angle) -> np.ndarray:
    """Rotation about +z by ``angle`` rad -> xyzw (..., 4)."""
    a = np.asarray(angle, dtype=float) / 2.0
    zero = np.zeros_like(a)
    return np.stack([zero, zero, np.sin(a), np.cos(a)], axis=-1)


def ned_to_geodetic(north_m, east_m, down_m, lat0_deg: float, lon0_deg: float, alt0_m: float):
    """NED metres from the origin -> (lat_deg, lon_deg, alt_m) on WGS-84 (pymap3d)."""
    import pymap3d

    lat, lon, alt = pymap3d.ned2geodetic(np.asarray(north_m, float), np.asarray(east_m, float),
                                         np.asarray(down_m, float), lat0_deg, lon0_deg, alt0_m)
    return np.asarray(lat, float), np.asarray(lon, float), np.asarray(alt, float)


def geodetic_to_ned(lat_deg, lon_deg, alt_m, lat0_deg: float, lon0_deg: float, alt0_m: float):
    """(lat, lon, alt) -> NED metres from the origin (pymap3d, WGS-84)."""
    import pymap3d

    n, e, d = pymap3d.geodetic2ned(np.asarray(lat_deg, float), np.asarray(lon_deg, float),
                                   np.asarray(alt_m, float), lat0_deg, lon0_deg, alt0_m)
    return np.asarray(n, float), np.asarray(e, float), np.asarray(d, float)


def quat_mul(a, b) -> np.ndarray:
    """Hamilton product a * b of xyzw quaternions (broadcasting)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ax, ay, az, aw = (a[..., i] for i in range(4))
    bx, by, bz, bw = (b[..., i] for i in range(4))
    return np.stack([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ], axis=-1)


def enu_flu_to_ned_frd(x, y, z, q_xyzw):
    """A foreign ROS-style pose (ENU world, FLU body) -> (north, east, down, q body->NED)."""
    q_ned_enu = np.array(NED_TO_ENU_XYZW)  # a 180-degree rotation is its own inverse
    q_flu_frd = np.array([1.0, 0.0, 0.0, 0.0])
    q = quat_mul(quat_mul(q_ned_enu, q_xyzw), q_flu_frd)
    return np.asarray(y, float), np.asarray(x, float), -np.asarray(z, float), q
