"""Physical constants and unit conversions (the only place they are defined).

Densities and viscosities are the ORC VPP values (seawater at 15 deg C, ITTC 2011
fresh/seawater tables; air at 15 deg C, ISA sea level).
"""

from __future__ import annotations

import math

G = 9.80665
"""Standard gravity, m/s^2."""

RHO_WATER = 1025.0
"""Seawater density, kg/m^3 (ITTC 7.5-02-01-03, 15 deg C, 35 g/kg: 1026.0; ORC uses 1025)."""

NU_WATER = 1.1892e-6
"""Kinematic viscosity of seawater at 15 deg C, m^2/s (ITTC 7.5-02-01-03)."""

RHO_AIR = 1.225
"""Air density, kg/m^3 (ISA sea level, 15 deg C)."""

NU_AIR = 1.4607e-5
"""Kinematic viscosity of air at 15 deg C, m^2/s."""

KNOT = 1852.0 / 3600.0
"""One knot in m/s."""

NM = 1852.0
"""One nautical mile in m."""

DEG = math.pi / 180.0
"""One degree in radians."""


def kn_to_ms(v_kn: float) -> float:
    return v_kn * KNOT


def ms_to_kn(v_ms: float) -> float:
    return v_ms / KNOT
