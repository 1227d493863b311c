"""Hydrostatic restoring g(eta) and the crew's righting moment.

* **Roll**: ``K = -Delta g GZ(phi)`` with the boat's righting-arm curve (the hydro model's
  ``righting_arm_m`` when available, else the boat file's ``stability.gz_m``), sampled once on a
  1-deg grid over 0..180 deg and extended as an odd function.
* **Heave**: the earth-vertical buoyancy change ``-rho g Awp zeta_F``, ``zeta_F`` the sinkage at
  the centre of flotation (``zeta_F = zeta - x_F sin(theta)``), turned into body axes.
* **Pitch**: ``M = -rho g V GM_L sin(theta)`` about the CG, plus the moment of the heave force at
  the LCF. ``GM_L = BM_L + z_B - z_G``, ``BM_L = I_L / V``, ``I_L`` the waterplane's
  longitudinal second moment about the LCF from the hull sections (:mod:`sim.geometry`).
* **Canting keel** (``keel.max_cant_deg`` > 0 and ``keel.ballast_kg``): :func:`ballast_moment`.
* **Crew**: crew weight ``W_c`` at a lateral position ``y_c = crew * arm`` (body axes,
  ``crew`` the signed actuator state, +1 = starboard rail): ``K = W_c y_c cos(phi) cos(theta)``
  (ORC 4.4.3 form: crew righting moment = weight x arm x cos(heel)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, HullParameters
from yachtsim.forces.constants import DEG, RHO_WATER, G
from yachtsim.sim.geometry import hull_sections
from yachtsim.sim.mass import metacentre


@dataclass(frozen=True)
class Restoring:
    weight_N: float
    gz_heel_rad: NDArray  # 0..pi
    gz_m: NDArray
    k_heave_N_m: float
    x_f_body_m: float
    k_pitch_Nm: float
    gm_m: float
    gm_l_m: float
    crew_weight_N: float
    crew_arm_m: float
    down0_m: float  # equilibrium 'down' coordinate of the CG (= -z_cg)
    ballast_weight_N: float = 0.0  # canting keel: bulb + fin weight (0: fixed keel)
    ballast_depth_m: float = 0.0  # its depth below the cant axis

    @property
    def gz_list(self) -> list[float]:
        """GZ on the uniform heel grid as a Python list (the single-boat fast path)."""
        cached = self.__dict__.get("_gz_list")
        if cached is None:
            cached = [float(v) for v in self.gz_m]
            object.__setattr__(self, "_gz_list", cached)
        return cached

    @property
    def gz_step_rad(self) -> float:
        return float(self.gz_heel_rad[1] - self.gz_heel_rad[0])

    def gz(self, phi: NDArray) -> NDArray:
        """Odd-extended GZ(phi), m."""
        a = np.abs(phi)
        return np.sign(phi) * np.interp(a, self.gz_heel_rad, self.gz_m)


def gz_from_table(pairs: tuple[tuple[float, float], ...], lps_deg: float | None = None
                  ) -> Callable[[NDArray], NDArray]:
    """A GZ(heel) function from [heel_deg, gz_m] pairs; beyond the table a sine-shaped fall to
    zero at the limit of positive stability (``lps_deg``, default 120 deg)."""
    h = np.array([p[0] for p in pairs], dtype=float) * DEG
    z = np.array([p[1] for p in pairs], dtype=float)
    lps = (lps_deg or 120.0) * DEG

    def f(heel: NDArray) -> NDArray:
        heel = np.asarray(heel, dtype=float)
        inside = np.interp(heel, h, z)
        if h[-1] >= lps:
            return inside
        # beyond the last point: z_last * cos-taper to 0 at lps, then negative (capsize side)
        s = np.clip((heel - h[-1]) / (lps - h[-1]), 0.0, 2.0)
        outside = z[-1] * np.cos(0.5 * np.pi * s)
        return np.where(heel <= h[-1], inside, outside)

    return f


def build_restoring(boat: Boat, hp: HullParameters, mass_kg: float, x_cg_m: float,
                    z_cg_m: float, gz_func: Callable[[NDArray], NDArray], crew_weight_kg: float,
                    crew_arm_m: float) -> Restoring:
    grid = np.linspace(0.0, np.pi, 181)
    gz = np.asarray(gz_func(grid), dtype=float)
    gz[0] = 0.0
    gm = gm_from_gz(gz_func)
    sec = hull_sections(hp)
    zb, _ = metacentre(hp, sec)
    x_f = hp.lcf_m
    i_l = float(np.sum(sec.beam_m * (sec.x_m - x_f) ** 2) * sec.dx_m)
    gm_l = i_l / hp.volume_m3 + zb - z_cg_m
    return Restoring(
        weight_N=mass_kg * G, gz_heel_rad=grid, gz_m=gz,
        k_heave_N_m=RHO_WATER * G * hp.awp_m2, x_f_body_m=x_cg_m - x_f,
        k_pitch_Nm=mass_kg * G * gm_l, gm_m=gm, gm_l_m=gm_l,
        crew_weight_N=crew_weight_kg * G, crew_arm_m=crew_arm_m, down0_m=-z_cg_m)


def gm_from_gz(gz_func: Callable[[NDArray], NDArray]) -> float:
    """Initial metacentric height: slope of GZ at small heel (2 deg secant)."""
    a = 2.0 * DEG
    return float(np.asarray(gz_func(np.array([a])))[0] / np.sin(a))


def restoring_tau(rs: Restoring, eta: NDArray, crew: NDArray | float = 0.0,
                  cant: NDArray | float = 0.0) -> NDArray:
    """Restoring generalised force on the right-hand side, ``-g(eta)`` plus the crew (..., 6)."""
    phi, theta = eta[..., 3], eta[..., 4]
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    zeta_f = eta[..., 2] - rs.down0_m - rs.x_f_body_m * sth
    fz_e = -rs.k_heave_N_m * zeta_f  # earth z (down) force
    out = np.zeros(eta.shape[:-1] + (6,))
    # body components of an earth-vertical force: R^T (0, 0, F)
    out[..., 0] = -sth * fz_e
    out[..., 1] = cth * sphi * fz_e
    out[..., 2] = cth * cphi * fz_e
    out[..., 3] = -rs.weight_N * rs.gz(phi) + rs.crew_weight_N * rs.crew_arm_m * crew * cphi * cth
    out[..., 4] = -rs.k_pitch_Nm * sth - rs.x_f_body_m * cth * fz_e
    if rs.ballast_weight_N:
        out[..., 3] += ballast_moment(rs, phi, cant)
    return out


def ballast_moment(rs: Restoring, phi, cant):
    """Canting keel (``cant`` > 0: bulb to starboard): the bulb's lateral shift rights the
    boat, its rise takes away keel stability (ORC 4.4 movable-ballast form):
    ``K = W_b d (sin(c) cos(phi) + (1 - cos(c)) sin(phi))``."""
    return rs.ballast_weight_N * rs.ballast_depth_m * (
        np.sin(cant) * np.cos(phi) + (1.0 - np.cos(cant)) * np.sin(phi))
