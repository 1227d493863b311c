"""Free flotation (sink and trim) at any heel, the righting-arm curve GZ(0..180 deg), LPS.

A flotation is ``cos(phi) z - sin(phi) y - tau (x - x_g) <= c0`` (file axes; heel ``phi``
positive starboard down, ``tau`` the slope of the water line along x: positive stern down).
For each heel the two unknowns ``(c0, tau)`` are solved, all heels at once, so that the
immersed volume equals the displacement and the centre of buoyancy lies on the vertical
through G in the pitch plane: ``(x_B - x_G) cos(phi) + tau (z_B - z_G) = 0``. Then

    GZ = ((y_B - y_G) cos(phi) + (z_B - z_G) sin(phi)) / sqrt(1 + tau^2)

(positive: righting). The hull is the full offsets geometry (canoe body and appendages)
closed by a flat deck at the sheer; superstructure is not modelled (ORC's LPP closes the
hull the same way from the offsets, which carry no deck). Integration: exact polygon
clipping per station, trapezoidal rule along x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from yachtsim.forces.lines.sections import Sections, clip_moments, trapz


@dataclass(frozen=True)
class FreeFloat:
    heel_rad: np.ndarray
    c0: np.ndarray
    tau: np.ndarray
    x_ref: float
    volume: np.ndarray
    xb: np.ndarray
    yb: np.ndarray
    zb: np.ndarray
    converged: np.ndarray

    def c(self, x: np.ndarray) -> np.ndarray:
        return self.c0[..., None] + self.tau[..., None] * (np.asarray(x) - self.x_ref)


def _integrals(sec: Sections, cphi, sphi, c):
    a, my, mz = clip_moments(sec, cphi[:, None], sphi[:, None], c)
    x = sec.x
    v = trapz(a, x)
    vs = np.where(v > 1e-12, v, 1e-12)
    return v, trapz(a * x, x) / vs, trapz(my, x) / vs, trapz(mz, x) / vs


def float_free(sec: Sections, volume: float, x_g: float, z_g: float | None,
               heel_rad: np.ndarray, free_trim: bool = True, tau0: float = 0.0,
               iters: int = 30) -> FreeFloat:
    """Solve the flotation at each heel (see the module docstring)."""
    heel = np.atleast_1d(np.asarray(heel_rad, float))
    cphi, sphi = np.cos(heel), np.sin(heel)
    x = sec.x
    dx = x - x_g
    ys, zs = [], []
    for plist in sec.pieces:
        for p in plist:
            ys.append(p[:, 0])
            zs.append(p[:, 1])
    ally = np.concatenate(ys)
    allz = np.concatenate(zs)
    g = cphi[:, None] * allz[None, :] - sphi[:, None] * np.concatenate([ally])[None, :]
    g2 = cphi[:, None] * allz[None, :] + sphi[:, None] * ally[None, :]
    lo = np.minimum(g.min(1), g2.min(1)) - 1e-6
    hi = np.maximum(g.max(1), g2.max(1)) + 1e-6
    tau = np.full(heel.shape, tau0 if not free_trim else tau0)
    # bracketed search on c0 at the initial trim (regula falsi, Illinois)
    def vol(c0: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return _integrals(sec, cphi, sphi, c0[:, None] + tau[:, None] * dx[None, :])[0]

    f_lo = vol(lo, tau) - volume
    f_hi = vol(hi, tau) - volume
    c0 = 0.5 * (lo + hi)
    side = np.zeros(heel.shape)
    for _ in range(40):
        den = np.where(np.abs(f_hi - f_lo) > 1e-15, f_hi - f_lo, 1e-15)
        c0 = hi - f_hi * (hi - lo) / den
        c0 = np.clip(c0, np.minimum(lo, hi), np.maximum(lo, hi))
        f = vol(c0, tau) - volume
        if np.all(np.abs(f) < 1e-10 * volume):
            break
        pos = np.sign(f) == np.sign(f_hi)
        hi = np.where(pos, c0, hi)
        f_hi = np.where(pos, f, f_hi)
        f_lo = np.where(pos & (side > 0), f_lo * 0.5, f_lo)
        lo = np.where(~pos, c0, lo)
        f_lo = np.where(~pos, f, f_lo)
        f_hi = np.where(~pos & (side < 0), f_hi * 0.5, f_hi)
        side = np.where(pos, 1.0, -1.0)
    length = max(float(x.max() - x.min()), 1e-6)
    zgv = z_g

    def resid(c0, tau):
        v, xb, yb, zb = _integrals(sec, cphi, sphi, c0[:, None] + tau[:, None] * dx[None, :])
        zg = zb if zgv is None else zgv
        r1 = v / volume - 1.0
        r2 = ((xb - x_g) * cphi + tau * (zb - zg)) / length
        return r1, r2, (v, xb, yb, zb)

    converged = np.zeros(heel.shape, bool)
    if free_trim:
        for _ in range(iters):
            r1, r2, _ = resid(c0, tau)
            converged = (np.abs(r1) < 1e-8) & (np.abs(r2) < 1e-8)
            if np.all(converged):
                break
            hc = 1e-5 * length
            ht = 1e-5
            a1, a2, _ = resid(c0 + hc, tau)
            b1, b2, _ = resid(c0, tau + ht)
            j11, j21 = (a1 - r1) / hc, (a2 - r2) / hc
            j12, j22 = (b1 - r1) / ht, (b2 - r2) / ht
            det = j11 * j22 - j12 * j21
            det = np.where(np.abs(det) > 1e-18, det, 1e-18)
            d_c = (-r1 * j22 + r2 * j12) / det
            d_t = (-j11 * r2 + j21 * r1) / det
            lim_c = 0.2 * length
            scale = np.minimum(1.0, np.minimum(lim_c / np.maximum(np.abs(d_c), 1e-30),
                                               0.1 / np.maximum(np.abs(d_t), 1e-30)))
            c0 = c0 + scale * d_c
            tau = tau + scale * d_t
    r1, r2, (v, xb, yb, zb) = resid(c0, tau)
    if free_trim:
        converged = (np.abs(r1) < 1e-6) & (np.abs(r2) < 1e-6)
    else:
        converged = np.abs(r1) < 1e-6
    return FreeFloat(heel_rad=heel, c0=c0, tau=tau, x_ref=x_g, volume=v, xb=xb, yb=yb, zb=zb,
                     converged=converged)


@dataclass(frozen=True)
class GZCurve:
    heel_deg: np.ndarray
    gz_m: np.ndarray
    lps_deg: float | None
    converged: np.ndarray
    trim_slope: np.ndarray
    flotation: FreeFloat


def gz_curve(sec: Sections, volume: float, x_g: float, z_g: float, y_g: float = 0.0,
             heel_deg: np.ndarray | None = None) -> GZCurve:
    """Righting arm from 0 to 180 deg heel (default every 5 deg), free to trim and sink."""
    hd = np.arange(0.0, 180.01, 5.0) if heel_deg is None else np.asarray(heel_deg, float)
    fl = float_free(sec, volume, x_g, z_g, np.radians(hd))
    ph = fl.heel_rad
    gz = ((fl.yb - y_g) * np.cos(ph) + (fl.zb - z_g) * np.sin(ph)) / np.sqrt(1 + fl.tau**2)
    return GZCurve(heel_deg=hd, gz_m=gz, lps_deg=limit_of_positive_stability(hd, gz),
                   converged=fl.converged, trim_slope=fl.tau, flotation=fl)


def limit_of_positive_stability(heel_deg: np.ndarray, gz: np.ndarray) -> float | None:
    """First heel beyond the GZ maximum where GZ falls through zero (linear interpolation);
    None if GZ stays positive to the last angle."""
    i_max = int(np.argmax(gz))
    for i in range(max(i_max, 1), len(gz) - 1):
        if gz[i] > 0 >= gz[i + 1]:
            return float(heel_deg[i] + (heel_deg[i + 1] - heel_deg[i]) * gz[i]
                         / (gz[i] - gz[i + 1]))
    return None


def heeled_freeboard(sec_full: Sections, sheer_y: np.ndarray, sheer_z: np.ndarray,
                     fl: FreeFloat, i: int = 0) -> dict[str, np.ndarray]:
    """Height of the sheer above the water at each station for flotation ``fl`` (heel i):
    lee side (starboard for positive heel), windward side, and the lateral windage area of
    the hull above the water projected on the centreplane (windward sheer, m^2)."""
    ph = float(fl.heel_rad[i])
    c = fl.c0[i] + fl.tau[i] * (sec_full.x - fl.x_ref)
    nrm = np.sqrt(1.0 + fl.tau[i] ** 2)
    lee = (np.cos(ph) * sheer_z - np.sin(ph) * sheer_y - c) / nrm
    wind = (np.cos(ph) * sheer_z + np.sin(ph) * sheer_y - c) / nrm
    area = float(trapz(np.maximum(np.maximum(lee, wind), 0.0), sec_full.x))
    return {"x_m": sec_full.x, "lee_m": lee, "windward_m": wind, "profile_area_m2": area}
