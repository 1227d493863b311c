"""Collective sail-set coefficients (ORC VPP section 5.4, eqs. 5.35-5.49).

Run-time core :func:`sail_set_coefficients`, vectorised over a batch with a per-element sail
set. For the sails of set k at |AWA| beta:

* weights ``w_i = bk_i A_i m_i / A_ref`` (A_ref = sum of current areas; m_i = SHAPE x POWER
  for spinnakers, 1 otherwise);
* ``CLmax = sum CL_i w_i`` (5.35), ``CD0max = sum CD0_i w_i`` (5.36);
* ``KPP CLmax^2 = sum kp_i CL_i^2 w_i`` (5.41, kept multiplied out so CLmax = 0 is harmless);
* ``Zce``: 5.38 weights ``sqrt(CL_i^2 + CD0_i^2) w_i``; we divide by the sum of these weights
  (a true weighted mean) instead of ``sqrt(CLmax^2 + CD0max^2)``, which is the same when the
  sails' force vectors are parallel and otherwise puts the CE above every sail's own CE. The
  same weights give the longitudinal CE position (for the simulator);
* jib twist (5.39-5.40): ``Zce -= (1 - ftj) 0.05 IG`` (jib sets); twist function (5.49):
  ``Zce *= 1 - 0.406 (1 - flat) - 0.902 (1 - flat)(1 - frac)``, frac = I/(P+BAS) <= 1;
* effective height: jib form ``heff = eff_span_corr kheff(beta) (b + HBI)`` (5.42, 5.43,
  5.45) with the current fractionality, overlap and roach; downwind form (5.44) ``heff =
  heff_height_max_spi reef`` (b_max read as b + HBI); flying headsails blend the two by
  (HHW/HLP - 0.5)/0.35;
* ``CD = CD0max [flat f_cdmult fcdj + (1 - fcdj)] + (KPP + A_ref/(pi heff^2)) CLmax^2 flat^2
  f_cdmult``, ``CL = flat CLmax`` (5.46-5.47); fcdj is the jib's share of CD0max.

kheff (2023): the digitised pre-2023 curve (``forces/data/kheff_pre2023_digitised.csv``)
rescaled to 1.45 at 20 deg and 0.80 at 80 deg (held at 0.80 beyond 90 deg).

Every table here (the sails' CL/CD0 and blanketing on the 1-degree AWA grid, kheff,
f_cdmult) is a C1 cubic (``forces.interp``); the run-time lookups are one gather and a
Horner polynomial.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from yachtsim.forces import interp
from yachtsim.forces.aero.coefficients import AWA_GRID_DEG
from yachtsim.forces.aero.spinnaker_shape import shape_power

if TYPE_CHECKING:  # pragma: no cover
    from yachtsim.forces.aero.model import AeroModel

DATA = Path(__file__).resolve().parent.parent / "data"

FLAT_TABLE = np.array([0.10, 0.20, 0.30, 0.40, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85,
                       0.90, 0.95, 1.00])
F_CDMULT = np.array([1.06, 1.06, 1.06, 1.06, 1.06, 1.06, 1.055, 1.048, 1.035, 1.020, 1.008,
                     1.002, 1.000, 1.004, 1.06])
"""ORC 5.4.3 (2014) f_cdmult vs FLAT."""

KHEFF_2023_AT_20 = 1.45
KHEFF_2023_AT_80 = 0.80


@lru_cache(maxsize=1)
def kheff_pre2023() -> tuple[np.ndarray, np.ndarray]:
    """(AWA deg, kheff) of the digitised pre-2023 figure 5.14."""
    rows = [line for line in (DATA / "kheff_pre2023_digitised.csv").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    awa = np.array([float(x) for x in rows[0].split(",")])
    k = np.array([float(x) for x in rows[1].split(",")])
    return awa, k


@lru_cache(maxsize=1)
def kheff_curve() -> interp.Cubic:
    """kheff 2023 (see module docstring) as a C1 curve of AWA in degrees: PCHIP through the
    rescaled digitised points, held outside them."""
    awa, k = kheff_pre2023()
    k20 = float(interp.pchip(awa, k)(20.0))
    scale = (KHEFF_2023_AT_20 - KHEFF_2023_AT_80) / (k20 - KHEFF_2023_AT_80)
    new = KHEFF_2023_AT_80 + (k - KHEFF_2023_AT_80) * scale
    return interp.pchip(awa, new, "hold")


@lru_cache(maxsize=1)
def kheff_table() -> np.ndarray:
    """kheff 2023 at the nodes of :data:`AWA_GRID_DEG`."""
    return kheff_curve()(AWA_GRID_DEG)


@lru_cache(maxsize=1)
def kheff_coefficients() -> np.ndarray:
    """(180, 4): the same C1 curve as cubics per 1-degree interval of the AWA grid."""
    c = kheff_curve()
    return interp.hermite_coefficients(AWA_GRID_DEG, c(AWA_GRID_DEG), c.derivative(AWA_GRID_DEG))


def kheff(awa_deg: np.ndarray) -> np.ndarray:
    """kheff(AWA) (ORC 5.4.3, revised 2023)."""
    return kheff_curve()(np.clip(awa_deg, 0.0, 180.0))


F_CDMULT_CURVE = interp.pchip(FLAT_TABLE, F_CDMULT, "hold")
"""f_cdmult(FLAT) as a C1 curve (PCHIP through the ORC 5.4.3 table; ends held): with the
table's straight lines the optimal FLAT sticks to its breakpoints (0.90, 0.95)."""


def f_cdmult(flat: np.ndarray) -> np.ndarray:
    """ORC 5.4.3 f_cdmult(FLAT) (:data:`F_CDMULT_CURVE`)."""
    return F_CDMULT_CURVE(flat)


def eff_span_corr(roach: np.ndarray, fractionality: np.ndarray, overlap: np.ndarray
                  ) -> np.ndarray:
    """ORC eq. 5.42."""
    return (1.1 + 0.08 * (roach - 0.2)
            + 0.5 * (0.68 + 0.31 * fractionality + 0.075 * overlap - 1.1))


def twist_factor(flat: np.ndarray, fractionality: np.ndarray) -> np.ndarray:
    """ORC eq. 5.49 multiplier of Zce."""
    d = 1.0 - flat
    return 1.0 - 0.406 * d - 0.902 * d * (1.0 - fractionality)


def jib_twist_m(ftj: np.ndarray, ig_m: float) -> np.ndarray:
    """ORC eq. 5.40: delta CEH = (1 - ftj) 0.05 IG."""
    return (1.0 - ftj) * 0.05 * ig_m


def sail_set_coefficients(m: AeroModel, k: np.ndarray, beta_deg: np.ndarray,
                          aws_ms: np.ndarray, flat: np.ndarray, reef: np.ndarray,
                          body: bool = False) -> dict[str, np.ndarray]:
    """Collective coefficients of sail set ``k`` (int (N,)) at |AWA| ``beta_deg`` (N,).

    Returns a dict of (N,) arrays: cl, cd, clmax, cd0max, area_m2 (A_ref), zce_m (above the
    sheerline), x_ce_m (aft of FP), heff_m, ftj, rfm, reef (clipped), kheff, shape, power.
    ``body=True`` uses the luffing-tapered lift tables (continuous through AWA 0 and 180).
    """
    b = np.clip(beta_deg, 0.0, 180.0)
    i0 = np.minimum(b.astype(np.intp), 179)
    fr = b - i0
    t = interp.horner(m.tabc[k, :, i0], fr[:, None, None])  # (N, S, 5): the C1 tables
    cl_i = t[..., 4] if body else t[..., 0]
    cd_i = t[..., 1]
    isj = m.is_jib_set[k]
    reef_o = np.clip(reef, m.reef_min[k], 1.0)
    red = 2.0 * np.clip(reef, 0.0, 1.0)
    ftj = np.where(isj, np.clip(red - 1.0, 0.0, 1.0), 1.0)
    rfm = np.where(isj, np.clip(red, 0.0, 1.0), reef_o)
    lpg_full = m.lpg_full[k]
    lpg = m.lpg_min[k] + ftj * (lpg_full - m.lpg_min[k])
    s_f = lpg / lpg_full
    s_l = np.minimum(1.0, lpg / m.lpg_knee[k])
    one = np.ones_like(rfm)
    fac = np.stack([one, rfm * rfm, reef_o * reef_o, s_f * s_l,
                    one, rfm, reef_o, s_l], axis=-1)  # (N, 8): area factors, height factors
    mode = m.mode[k]
    afac = np.take_along_axis(fac, mode, axis=1)
    hfac = np.take_along_axis(fac, mode + 4, axis=1)
    area = m.area_full[k] * afac
    zce = m.z_datum[k] + m.zce_full[k] * hfac
    jm = m.jib_mask[k]
    a_jib = (area * jm).sum(axis=1)
    f_j = (a_jib - np.minimum(a_jib, m.a_fore_m2)) / np.maximum(a_jib, 1e-12)
    bk = np.maximum(t[..., 2] - (m.c_const[k] + jm * f_j[:, None]) * t[..., 3], 0.0)
    if m.any_spinnaker:
        shape, power = _shape_power(m, k, b, aws_ms)
        mult = 1.0 + m.spin_mask[k] * (shape * power - 1.0)[:, None]
    else:
        shape = power = one
        mult = 1.0
    a_ref = area.sum(axis=1)
    w = bk * area * mult / a_ref[:, None]
    clmax = (cl_i * w).sum(axis=1)
    cd0max = (cd_i * w).sum(axis=1)
    kpcl2 = (m.kp[k] * cl_i * cl_i * w).sum(axis=1)
    wf = np.sqrt(cl_i * cl_i + cd_i * cd_i) * w
    swf = wf.sum(axis=1)
    zc = (zce * wf).sum(axis=1) / swf
    xc = (m.x_ce[k] * wf).sum(axis=1) / swf
    jibcd = (jm * cd_i * w).sum(axis=1)
    # effective height (5.42-5.45)
    mainhead = m.p_m * rfm + m.bas_m
    hoist = m.hoist_m[k] * s_l
    frac = hoist / mainhead
    overlap = lpg / m.j_m * m.has_headsail[k]
    kh = interp.horner(m.kheff_c[i0], fr)
    top = np.where(hoist > mainhead, 0.5 * (hoist + mainhead), mainhead)
    heff_up = eff_span_corr(m.roach, frac, overlap) * kh * (top + m.hbi_m)
    heff = heff_up + m.w_down[k] * (m.heff_spi_m[k] * reef_o - heff_up)
    fl = np.clip(flat, 0.0, 1.0)
    fcdm = F_CDMULT_CURVE(fl)
    cd = (cd0max - jibcd + jibcd * fl * fcdm
          + (kpcl2 + clmax * clmax * a_ref / (math.pi * heff * heff)) * fl * fl * fcdm)
    zc = (zc - isj * (1.0 - ftj) * 0.05 * m.ig_m) * twist_factor(fl, m.twist_frac[k])
    return {"cl": fl * clmax, "cd": cd, "clmax": clmax, "cd0max": cd0max, "area_m2": a_ref,
            "zce_m": zc, "x_ce_m": xc, "heff_m": heff, "ftj": ftj, "rfm": rfm,
            "reef": reef_o, "kheff": kh, "shape": shape, "power": power}


def _shape_power(m: AeroModel, k: np.ndarray, b: np.ndarray, aws: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    c = m.spi_const[k]  # (N, 4): area, ref_lo, ref_hi, power_k
    return shape_power(c[:, 0], c[:, 1], c[:, 2], c[:, 3], b, aws)
