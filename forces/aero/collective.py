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
from yachtsim.forces.aero.spinnaker_shape import shape_power1
from yachtsim.forces.jit import njit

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


@njit
def eff_span_corr(roach: float, fractionality: float, overlap: float) -> float:
    """ORC eq. 5.42."""
    return (1.1 + 0.08 * (roach - 0.2)
            + 0.5 * (0.68 + 0.31 * fractionality + 0.075 * overlap - 1.1))


@njit
def twist_factor(flat: float, fractionality: float) -> float:
    """ORC eq. 5.49 multiplier of Zce."""
    d = 1.0 - flat
    return 1.0 - 0.406 * d - 0.902 * d * (1.0 - fractionality)


@njit
def jib_twist_m(ftj: float, ig_m: float) -> float:
    """ORC eq. 5.40: delta CEH = (1 - ftj) 0.05 IG."""
    return (1.0 - ftj) * 0.05 * ig_m


# the model's flattened arrays (forces.aero.model.AeroArrays): column order
SLOT_COLS = ("area", "kp", "z_datum", "zce", "x_ce", "mode", "c_const", "jib", "spin")
SET_COLS = ("is_jib", "reef_min", "lpg_full", "lpg_knee", "lpg_min", "hoist", "has_headsail",
            "w_down", "heff_spi", "twist_frac", "z_ref", "x_ref", "spi_area", "spi_ref_lo",
            "spi_ref_hi", "spi_power_k")
GLOB_COLS = ("a_fore", "p", "bas", "j", "roach", "hbi", "ig", "any_spinnaker")
N_COEF = 14
"""Outputs of :func:`set_coefficients1`, in order: cl, cd, clmax, cd0max, area_m2, zce_m,
x_ce_m, heff_m, ftj, rfm, reef, kheff, shape, power."""
COEF_NAMES = ("cl", "cd", "clmax", "cd0max", "area_m2", "zce_m", "x_ce_m", "heff_m", "ftj",
              "rfm", "reef", "kheff", "shape", "power")


@njit
def reef_factors(sets: np.ndarray, k: int, reef: float) -> tuple[float, float, float]:
    """(ftj, rfm, reef) of set ``k``: jib sets read ``reef`` as RED/2 (ftj from the upper
    half, rfm the lower half), the others as REEF clipped to the set's minimum."""
    reef_o = min(max(reef, sets[k, 1]), 1.0)
    red = 2.0 * min(max(reef, 0.0), 1.0)
    if sets[k, 0] > 0.0:
        return min(max(red - 1.0, 0.0), 1.0), min(red, 1.0), reef_o
    return 1.0, reef_o, reef_o


@njit
def set_coefficients1(tabc: np.ndarray, slot: np.ndarray, sets: np.ndarray, glob: np.ndarray,
                      kheff_c: np.ndarray, fcd_knots: np.ndarray, fcd_coef: np.ndarray,
                      k: int, beta_deg: float, aws_ms: float, flat: float, reef: float,
                      body: bool, out: np.ndarray) -> None:
    """Collective coefficients of sail set ``k`` at |AWA| ``beta_deg`` into ``out``
    (:data:`COEF_NAMES`); the arrays are the model's :class:`forces.aero.model.AeroArrays`.
    ``body=True`` uses the luffing-tapered lift tables (continuous through AWA 0 and 180).
    Compiled (``forces.jit``); :func:`sail_set_coefficients` runs it over a batch."""
    b = min(max(beta_deg, 0.0), 180.0)
    i0 = int(b) if b < 179.0 else 179  # (a NaN angle stays in the table: NaN out)
    fr = b - i0
    ftj, rfm, reef_o = reef_factors(sets, k, reef)
    lfull, lknee, lmin = sets[k, 2], sets[k, 3], sets[k, 4]
    lpg = lmin + ftj * (lfull - lmin)
    s_f = lpg / lfull
    s_l = min(1.0, lpg / lknee)
    ns = slot.shape[1]
    # area factors and height factors by mode (const, main, reef, jib)
    af0, af1, af2, af3 = 1.0, rfm * rfm, reef_o * reef_o, s_f * s_l
    hf0, hf1, hf2, hf3 = 1.0, rfm, reef_o, s_l
    a_jib = 0.0
    a_ref = 0.0
    for b_ in range(ns):
        md = int(slot[k, b_, 5])
        fa = af0 if md == 0 else (af1 if md == 1 else (af2 if md == 2 else af3))
        a = slot[k, b_, 0] * fa
        a_jib += a * slot[k, b_, 7]
        a_ref += a
    f_j = (a_jib - min(a_jib, glob[0])) / max(a_jib, 1e-12)
    shape = power = 1.0  # (the formulas give exactly 1 for a set without a spinnaker)
    spin = 0.0
    for b_ in range(ns):
        spin += slot[k, b_, 8]
    if glob[7] > 0.0 and spin > 0.0:
        shape, power = shape_power1(sets[k, 12], sets[k, 13], sets[k, 14], sets[k, 15], b,
                                    aws_ms)
    spm = shape * power
    clmax = cd0max = kpcl2 = swf = zsum = xsum = jibcd = 0.0
    kc = 4 if body else 0
    for b_ in range(ns):
        md = int(slot[k, b_, 5])
        fa = af0 if md == 0 else (af1 if md == 1 else (af2 if md == 2 else af3))
        fh = hf0 if md == 0 else (hf1 if md == 1 else (hf2 if md == 2 else hf3))
        a = slot[k, b_, 0] * fa
        c = tabc[k, b_, i0]  # (5, 4): the C1 tables' cubics (forces.interp.horner)
        cl = c[kc, 0] + fr * (c[kc, 1] + fr * (c[kc, 2] + fr * c[kc, 3]))
        cd = c[1, 0] + fr * (c[1, 1] + fr * (c[1, 2] + fr * c[1, 3]))
        bkb = c[2, 0] + fr * (c[2, 1] + fr * (c[2, 2] + fr * c[2, 3]))
        bks = c[3, 0] + fr * (c[3, 1] + fr * (c[3, 2] + fr * c[3, 3]))
        jm = slot[k, b_, 7]
        bk = max(bkb - (slot[k, b_, 6] + jm * f_j) * bks, 0.0)
        mult = 1.0 + slot[k, b_, 8] * (spm - 1.0)
        w = bk * a * mult / a_ref
        clmax += cl * w
        cd0max += cd * w
        kpcl2 += slot[k, b_, 1] * cl * cl * w
        wf = math.sqrt(cl * cl + cd * cd) * w
        swf += wf
        zsum += (slot[k, b_, 2] + slot[k, b_, 3] * fh) * wf
        xsum += slot[k, b_, 4] * wf
        jibcd += jm * cd * w
    zc = zsum / swf
    xc = xsum / swf
    # effective height (5.42-5.45)
    p_m, bas, j_m, roach, hbi, ig = glob[1], glob[2], glob[3], glob[4], glob[5], glob[6]
    mainhead = p_m * rfm + bas
    hoist = sets[k, 5] * s_l
    frac = hoist / mainhead
    overlap = lpg / j_m * sets[k, 6]
    kt = kheff_c[i0]
    kh = kt[0] + fr * (kt[1] + fr * (kt[2] + fr * kt[3]))
    top = 0.5 * (hoist + mainhead) if hoist > mainhead else mainhead
    heff_up = eff_span_corr(roach, frac, overlap) * kh * (top + hbi)
    heff = heff_up + sets[k, 7] * (sets[k, 8] * reef_o - heff_up)
    fl = min(max(flat, 0.0), 1.0)
    fcdm = interp.cubic1(fcd_knots, fcd_coef, 0.0, 0.0, fl)
    cd = (cd0max - jibcd + jibcd * fl * fcdm
          + (kpcl2 + clmax * clmax * a_ref / (math.pi * heff * heff)) * fl * fl * fcdm)
    zc = (zc - sets[k, 0] * jib_twist_m(ftj, ig)) * twist_factor(fl, sets[k, 9])
    out[0] = fl * clmax
    out[1] = cd
    out[2] = clmax
    out[3] = cd0max
    out[4] = a_ref
    out[5] = zc
    out[6] = xc
    out[7] = heff
    out[8] = ftj
    out[9] = rfm
    out[10] = reef_o
    out[11] = kh
    out[12] = shape
    out[13] = power


@njit
def _coefficients_batch(tabc, slot, sets, glob, kheff_c, fcd_knots, fcd_coef, k, beta_deg,
                        aws_ms, flat, reef, body, out):
    for i in range(k.shape[0]):
        set_coefficients1(tabc, slot, sets, glob, kheff_c, fcd_knots, fcd_coef, k[i],
                          beta_deg[i], aws_ms[i], flat[i], reef[i], body, out[i])


def sail_set_coefficients(m: AeroModel, k: np.ndarray, beta_deg: np.ndarray,
                          aws_ms: np.ndarray, flat: np.ndarray, reef: np.ndarray,
                          body: bool = False) -> dict[str, np.ndarray]:
    """Collective coefficients of sail set ``k`` (int (N,)) at |AWA| ``beta_deg`` (N,).

    Returns a dict of (N,) arrays: cl, cd, clmax, cd0max, area_m2 (A_ref), zce_m (above the
    sheerline), x_ce_m (aft of FP), heff_m, ftj, rfm, reef (clipped), kheff, shape, power:
    :func:`set_coefficients1` (compiled) over the batch.
    ``body=True`` uses the luffing-tapered lift tables (continuous through AWA 0 and 180).
    """
    a = m.arrays
    k = np.ascontiguousarray(k, dtype=np.int64).reshape(-1)
    n = k.shape[0]

    def f(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (n,)))

    out = np.empty((n, N_COEF))
    _coefficients_batch(a.tabc, a.slot, a.sets, a.glob, a.kheff_c, a.fcd_knots, a.fcd_coef,
                        k, f(beta_deg), f(aws_ms), f(flat), f(reef), bool(body), out)
    return {name: out[:, i] for i, name in enumerate(COEF_NAMES)}
