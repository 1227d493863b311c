"""True wind from apparent wind, boat speed and heading, with the error propagation of
Binns et al. 2008 ("IACC start simulation", Appendix A, eqs. 1-4).

Wind triangle (ours, docs/conventions.md): the apparent wind, coming FROM angle AWA off the
bow at speed AWS, is the true wind plus the head wind of the boat's own motion V_B, so in
body axes (x forward, y starboard, "coming from" vectors)

    true = (AWS cos AWA - V_B, AWS sin AWA),  TWS = |true|,  TWA = atan2(y, x),
    TWD = heading + TWA.

Paper convention: its eq. 1 reads beta_TW = atan(V_AW sin b / (V_AW cos b + V_B)), with a plus
sign, so its angle b is measured from the STERN (the direction the apparent wind blows TO):
b = pi - AWA, and its beta_TW = pi - TWA. Both give D = V_AW^2 + 2 V_AW V_B cos b + V_B^2 =
TWS^2. The squared partial derivatives of eqs. 3 and 4 are the same in either convention,
which `true_wind_errors` uses literally (b = pi - AWA) and the tests check against a
finite-difference Jacobian of the triangle above.

Sensor errors (paper section 3, the assumptions behind its figures 3 and 4): AWA +-2 deg,
AWA-to-heading alignment +-1 deg, AWS +-0.2 kn, boat speed +-0.05 kn. The paper's TWA error
of "2 to 3 deg" is reproduced with the AWA error alone in eq. 3 (the angle relative to the
boat); the alignment/heading error enters the true wind DIRECTION:
eps_TWD = sqrt(eps_TWA^2 + eps_heading^2). All of them are configurable (`SensorErrors`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yachtsim.forces.wind import apparent_wind_orc, wrap_angle

KN = 1852.0 / 3600.0
_D2R = math.pi / 180.0


@dataclass(frozen=True)
class SensorErrors:
    """One-sigma sensor errors, in the units people quote them in (degrees and knots).

    Defaults: the paper's assumptions (Binns 2008 section 3) plus GPS figures for the filter.
    """

    awa_deg: float = 2.0
    heading_deg: float = 1.0  # compass / AWA-to-heading alignment
    aws_kn: float = 0.2
    stw_kn: float = 0.05
    gps_m: float = 3.0
    sog_kn: float = 0.1
    cog_deg: float = 2.0
    heel_deg: float = 1.0

    @property
    def awa_rad(self) -> float:
        return self.awa_deg * _D2R

    @property
    def heading_rad(self) -> float:
        return self.heading_deg * _D2R

    @property
    def aws_mps(self) -> float:
        return self.aws_kn * KN

    @property
    def stw_mps(self) -> float:
        return self.stw_kn * KN

    @property
    def sog_mps(self) -> float:
        return self.sog_kn * KN

    @property
    def cog_rad(self) -> float:
        return self.cog_deg * _D2R

    @property
    def heel_rad(self) -> float:
        return self.heel_deg * _D2R


wrap_pi = wrap_angle
"""Wrap into (-pi, pi] (:func:`forces.wind.wrap_angle`)."""


def true_from_apparent(
    aws: np.ndarray | float, awa: np.ndarray | float, boat_speed: np.ndarray | float,
    heading: np.ndarray | float | None = None,
    lateral_speed: np.ndarray | float | None = None,
    heel: np.ndarray | float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(TWS, TWA, TWD) from AWS [m/s], AWA [rad], boat speed [m/s], heading [rad] (optional).

    The wind triangle of :func:`forces.wind.true_wind_from_apparent`: a masthead instrument
    measures the wind in the heeled mast plane, so with ``heel`` (rad) the cross component is
    divided by cos(heel) (the inverse of ORC eq. 7.2). ``lateral_speed`` (optional, m/s,
    + = to starboard) is the horizontal sideways velocity through the water (leeway); without
    it the boat is taken to move along its heading.
    TWA in (-pi, pi], + = wind from starboard; TWD clockwise from north in [0, 2 pi).
    """
    aws = np.asarray(aws, dtype=float)
    awa = np.asarray(awa, dtype=float)
    vb = np.asarray(boat_speed, dtype=float)
    heel_rad = 0.0 if heel is None else np.nan_to_num(np.asarray(heel, dtype=float))
    x = aws * np.cos(awa) - vb
    y = aws * np.sin(awa) / np.cos(heel_rad)
    if lateral_speed is not None:
        y = y - np.nan_to_num(np.asarray(lateral_speed, dtype=float))
    tws = np.hypot(x, y)
    twa = wrap_pi(np.arctan2(y, x))
    twd = None if heading is None else np.mod(np.asarray(heading, dtype=float) + twa, 2 * np.pi)
    return tws, twa, twd


def apparent_from_true(
    tws: np.ndarray | float, twa: np.ndarray | float, boat_speed: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """(AWS, AWA) from TWS [m/s], TWA [rad], boat speed [m/s] (the inverse, upright):
    :func:`forces.wind.apparent_wind_orc` at zero heel."""
    aws, awa = apparent_wind_orc(tws, twa, boat_speed)
    return aws, wrap_pi(awa)


def true_wind_errors(
    aws: np.ndarray | float,
    awa: np.ndarray | float,
    boat_speed: np.ndarray | float,
    errors: SensorErrors | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One-sigma errors (eps_TWS [m/s], eps_TWA [rad], eps_TWD [rad]): Binns 2008 App. A.

    eq. 3: eps_bTW^2 = (V_B sin b / D)^2 e_VAW^2 + ((V_AW^2 + V_AW V_B cos b) / D)^2 e_b^2
                       + (-V_AW sin b / D)^2 e_VB^2
    eq. 4: eps_VTW^2 = ((V_AW + V_B cos b) / sqrt D)^2 e_VAW^2
                       + (-V_AW V_B sin b / sqrt D)^2 e_b^2 + ((V_B + V_AW cos b) / sqrt D)^2 e_VB^2
    with D = V_AW^2 + 2 V_AW V_B cos b + V_B^2 and b = pi - AWA (see the module docstring).
    Where D = 0 (the boat exactly in step with the wind) the errors are NaN.
    """
    e = errors or SensorErrors()
    vaw = np.asarray(aws, dtype=float)
    b = np.pi - np.asarray(awa, dtype=float)
    vb = np.asarray(boat_speed, dtype=float)
    sb, cb = np.sin(b), np.cos(b)
    D = vaw**2 + 2.0 * vaw * vb * cb + vb**2
    with np.errstate(divide="ignore", invalid="ignore"):
        Dm = np.where(D > 0, D, np.nan)
        rD = np.sqrt(Dm)
        e_twa = np.sqrt(
            (vb * sb / Dm) ** 2 * e.aws_mps**2
            + ((vaw**2 + vaw * vb * cb) / Dm) ** 2 * e.awa_rad**2
            + (-vaw * sb / Dm) ** 2 * e.stw_mps**2
        )
        e_tws = np.sqrt(
            ((vaw + vb * cb) / rD) ** 2 * e.aws_mps**2
            + (-vaw * vb * sb / rD) ** 2 * e.awa_rad**2
            + ((vb + vaw * cb) / rD) ** 2 * e.stw_mps**2
        )
    e_twd = np.hypot(e_twa, e.heading_rad)
    return e_tws, e_twa, e_twd
