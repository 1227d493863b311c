"""Added resistance in waves (RAW), ORC VPP section 6.8 (eqs. 6.61-6.73), and the pitch
gyradius (6.71-6.73 with its adjustments).

Units. The RAW formula (eq. 6.62) comes from the US IMS, written in feet and pounds: the
length function ``f(L30) = 0.5059 log(L/30) + 1`` and the wave-energy baselines (25, 45 and
75 ft) take L in feet. This implementation evaluates eq. 6.62 in those units
(rho g = 64.0 lbf/ft^3, L in ft, the energy f(Vt) as tabulated) and converts the result from
lbf to N; in SI units the same formula gives about 7 times more, which is the total upwind drag
scale of a 40-footer in 12 knots and is not plausible. ``log`` is log10 (the baselines are
decades-style IMS fits; ln changes f(L30) by < 5 % over 25-75 ft). f(beta_T) is clipped at 0
(no RAW with following seas). The 2017 LCB-LCF term is removed (ORC 2017).
"""

from __future__ import annotations

import math

import numpy as np
from yachtsim.forces import interp
from yachtsim.forces.constants import KNOT

FT = 0.3048
LBF = 4.4482216
LB = 0.45359237

RAW_TWS_KN = np.array([0.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0])
RAW_LEN_FT = np.array([25.0, 45.0, 75.0])
RAW_ENERGY = np.array([  # ORC figure 6.13 (2020 baselines), rows length 25/45/75 ft
    [0.0, 1.063, 2.866, 6.108, 9.975, 13.462, 15.981, 17.999, 20.000],
    [0.0, 0.483, 1.698, 4.200, 7.481, 11.046, 14.063, 16.199, 18.000],
    [0.0, 0.193, 1.061, 3.054, 6.096, 9.389, 12.305, 14.399, 16.000],
])


def raw_length_m(lsm1_m: float, lsm4_m: float) -> float:
    """ORC eq. 6.63 (and 6.72): ``L = 0.3194 (2 LSM1 + LSM4)``."""
    return 0.3194 * (2.0 * lsm1_m + lsm4_m)


def wave_energy_row(length_ft: float) -> np.ndarray:
    """The 2020 baselines interpolated in length (clamped to 25-75 ft), at RAW_TWS_KN."""
    lf = min(max(length_ft, RAW_LEN_FT[0]), RAW_LEN_FT[-1])
    return np.array([np.interp(lf, RAW_LEN_FT, RAW_ENERGY[:, k])
                     for k in range(RAW_ENERGY.shape[1])])


def wave_energy_curve(row: np.ndarray) -> interp.Cubic:
    """f(Vt) of one boat length as a C1 curve of TWS in knots: PCHIP through the baseline
    row (0 at 0 kn), continued along its end tangent above 20 kn (built once per boat)."""
    return interp.pchip(RAW_TWS_KN, np.asarray(row, dtype=float), ("hold", "linear"))


def wave_energy_f(tws_kn: np.ndarray, length_ft: float, row: np.ndarray | None = None,
                  energy: interp.Cubic | None = None) -> np.ndarray:
    """f(Vt): the 2020 baselines interpolated in length (clamped to 25-75 ft) and, C1, in
    TWS (:func:`wave_energy_curve`; 0 at 0 kn)."""
    if energy is None:
        energy = wave_energy_curve(wave_energy_row(length_ft) if row is None else row)
    return energy(np.maximum(tws_kn, 0.0))


def raw_shape_terms(length_m: float, bwl_m: float, tc_m: float, gyr: float) -> float:
    """The speed-independent part of the bracket of eq. 6.62:
    0.00146 + f(kyy) + f(L/B) + f(B/T) (eqs. 6.65-6.67)."""
    lb = length_m / bwl_m
    f_kyy = 0.010395 * (gyr - 0.25)
    f_lb = (5.23 ** (-lb) - 5.23 ** (-3.327)) / 8.494
    f_bt = 0.000166 * (bwl_m / tc_m - 4.443)
    return 0.00146 + f_kyy + f_lb + f_bt


def added_resistance_waves(speed_ms: np.ndarray, tws_ms: np.ndarray, twa_rad: np.ndarray,
                           length_m: float, shape_terms: float, g: float = 9.80665,
                           fs: float = 0.64, energy_row: np.ndarray | None = None,
                           energy: interp.Cubic | None = None) -> np.ndarray:
    """ORC eq. 6.62 (N): ``fs 2 rho g L f(Vt) 0.55 f(beta_T) f(L30) [0.00146 + f(Fn) + ...]``,
    clipped at 0."""
    lft = length_m / FT
    fn = np.abs(speed_ms) / math.sqrt(g * length_m)
    f_fn = 0.00191 * (fn - 0.325)  # 6.64
    f_vt = wave_energy_f(np.asarray(tws_ms) / KNOT, lft, energy_row, energy)
    f_beta = np.maximum(np.cos(twa_rad) / math.cos(math.radians(40.0)), 0.0)  # 6.69
    f_l30 = 0.5059 * math.log10(lft / 30.0) + 1.0  # 6.68
    bracket = np.maximum(shape_terms + f_fn, 0.0)
    r_lbf = fs * 2.0 * 64.0 * lft * f_vt * 0.55 * f_beta * f_l30 * bracket
    return r_lbf * LBF


def pitch_gyradius(lsm1_m: float, lsm4_m: float, adjustments: float = 0.0
                   ) -> tuple[float, float]:
    """ORC eqs. 6.71-6.73: (GYR, K_YY in m). ``K_YY = 0.222 (LSM4 + LSMH)/2``,
    ``GYR = K_YY / LSMH + Gyradius_inc``; the returned K_YY includes the adjustments."""
    lsmh = raw_length_m(lsm1_m, lsm4_m)
    kyy0 = 0.222 * (lsm4_m + lsmh) / 2.0
    gyr = kyy0 / lsmh + adjustments
    return gyr, gyr * lsmh


def default_mast_rig_lb_ft(ig_m: float, p_m: float, bas_m: float, hbi_m: float, j_m: float,
                           rm25_nm: float, carm_m: float, crew_kg: float
                           ) -> dict[str, float]:
    """ORC 6.8 item 1: default mast and rigging weights (lb) and VCGs (ft above BAS)."""
    ig, p, bas, hbi, j = (x / FT for x in (ig_m, p_m, bas_m, hbi_m, j_m))
    masthead = ig >= 0.95 * (p + bas)
    tml = 0.0 if masthead else p + bas - ig
    cp = max(0.46 * j, 0.135 * ig)
    rm25_ftlb_per_deg = rm25_nm / (FT * LBF) / 25.0
    carm = carm_m / FT
    cw = crew_kg / LB
    yp = (rm25_ftlb_per_deg * 25.0 + carm * cw * math.cos(math.radians(25.0))) / (cp / 2.0)
    dmw = (0.00083 * ig * (ig + hbi) + 0.000382 * ig * tml) * math.sqrt(max(yp, 0.0))
    dmvcg = 0.415 * (ig + p + bas) / 2.0 - bas
    lrw = 0.000155 * ig * yp
    jrw = 0.0 if masthead else 0.000027 * (p + bas - 0.85 * ig) * yp
    drw = lrw + jrw
    drvcg = (0.372 * ig * lrw + 0.5 * (p + bas + 0.85 * ig) * jrw) / drw - bas if drw > 0 else 0
    return {"dmw_lb": dmw, "dmvcg_ft": dmvcg, "drw_lb": drw, "drvcg_ft": drvcg, "yp": yp,
            "masthead": float(masthead)}
