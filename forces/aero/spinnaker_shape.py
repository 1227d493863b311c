"""Spinnaker SHAPE (ORC eqs. 5.18-5.20) and POWER (eq. 5.21) area multipliers.

Both multiply the spinnaker's area in the collective sums (5.35-5.38). Build-time constants
per sail set come from :func:`spinnaker_constants`; :func:`shape_power1` is the compiled form
(one state), :func:`shape_power` its array wrapper.

SHAPE (2012): ``SHAPE = 1 + m(AWS) (Shape_factor - 1)``, m = 1 below 5 kn AWS, 0 above 6 kn,
linear between; ``Shape_factor = clip(1 - 3 (Ref/max(A, Ref) - 1)^2, 0.8, 1)``;
``Ref = 1.04625 ISPc SPLc / atan(2.5 (SPL or TPS) / ISPc)``; ISPc = ISP for sprits; for poles
ISP at AWA < 80 deg blending linearly to ISP - 0.16 LSM1 at AWA > 90 deg.

POWER (2013/2014): ``fsp = min(1 - 1.488 SPLc ISPc AWAfact / A - 0.17, 0)``,
``POWER = min(1 + |fsp|^1.5, 1.28)``, ``AWAfact = 0.5196 AWA^0.1274`` (AWA in degrees) above
28 deg, 0.794 below; ``SPLc`` = SPL (pole) or 0.9 TPS (sprit); ``ISPc`` = ISP (sprit) or
ISP - 0.16 LSM1 (pole), at most 0.95 (P + BAS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yachtsim.forces.constants import KNOT
from yachtsim.forces.jit import njit


@dataclass(frozen=True)
class SpinnakerConstants:
    area_m2: float
    ref_lo_m2: float  # reference area at AWA < 80 deg
    ref_hi_m2: float  # reference area at AWA > 90 deg
    power_k: float  # 1.488 SPLc ISPc (power) / A


def spinnaker_constants(area_m2: float, pole: bool, isp: float, spl: float, tps: float,
                        lsm1: float, p: float, bas: float) -> SpinnakerConstants:
    """Boat constants of SHAPE and POWER for one spinnaker (see module docstring)."""
    splc = spl if pole else 0.9 * tps
    reach = spl if pole else tps

    def ref(ispc: float) -> float:
        return 1.04625 * ispc * splc / math.atan(2.5 * reach / ispc)

    isp_pole = isp - 0.16 * lsm1 if pole else isp
    isp_pow = min(isp_pole, 0.95 * (p + bas))
    return SpinnakerConstants(area_m2=area_m2, ref_lo_m2=ref(isp), ref_hi_m2=ref(isp_pole),
                              power_k=1.488 * splc * isp_pow / area_m2)


@njit
def shape_power1(area_m2: float, ref_lo: float, ref_hi: float, power_k: float,
                 awa_deg: float, aws_ms: float) -> tuple[float, float]:
    """(SHAPE, POWER) of one spinnaker at apparent wind (deg, m/s): eqs. 5.18-5.21 (module
    docstring); compiled (``forces.jit``), the kernel's collective sums call it."""
    t = min(max((awa_deg - 80.0) * 0.1, 0.0), 1.0)
    ref = ref_lo + t * (ref_hi - ref_lo)
    r = ref / max(area_m2, ref)
    sf = min(max(1.0 - 3.0 * (r - 1.0) ** 2, 0.8), 1.0)
    mult = min(max(6.0 - aws_ms / KNOT, 0.0), 1.0)
    shape = 1.0 + mult * (sf - 1.0)
    awafact = 0.5196 * max(awa_deg, 1e-9) ** 0.1274 if awa_deg > 28.0 else 0.794
    fsp = min(1.0 - power_k * awafact - 0.17, 0.0)
    power = min(1.0 + abs(fsp) ** 1.5, 1.28)
    return shape, power


def shape_power(area_m2: np.ndarray, ref_lo: np.ndarray, ref_hi: np.ndarray,
                power_k: np.ndarray, awa_deg: np.ndarray, aws_ms: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """(SHAPE, POWER) for arrays of constants (broadcast) at apparent wind (deg, m/s):
    :func:`shape_power1` element by element (reports and tests; not on a hot path)."""
    args = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                 (area_m2, ref_lo, ref_hi, power_k, awa_deg, aws_ms)))
    out = np.array([shape_power1(*map(float, v)) for v in zip(*(a.reshape(-1) for a in args),
                                                               strict=True)]).reshape(-1, 2)
    return out[:, 0].reshape(args[0].shape), out[:, 1].reshape(args[0].shape)
