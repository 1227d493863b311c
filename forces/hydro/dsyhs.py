"""Delft Systematic Yacht Hull Series regressions (alternative residuary model and heel terms).

* Keuning & Sonnenberg 1998 upright bare-hull residuary resistance (Fn 0.10-0.60).
* Keuning & Katgert 2008 upright bare-hull residuary resistance (Fn 0.15-0.75).
* Keuning & Sonnenberg 1998 change of residuary resistance with heel (at 20 deg, Fn 0.25-0.55,
  scaled by 6 phi^1.7) and heeled wetted area (5-35 deg).

Coefficients: ``forces/data/dsyhs/`` (see its README section); the LCB variable of the heel
formula is taken in % LWL from midship, positive forward (ydeos interpretation, see
``shared/reference/dsyhs-tables.md`` section 3: unverified against the paper).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from yachtsim.forces.constants import NU_WATER, RHO_WATER, G
from yachtsim.forces.interp import pchip

DATA = Path(__file__).resolve().parent.parent / "data" / "dsyhs"

# Validity of the 2008 fit (ydeos constants quoted in dsyhs-tables.md)
VALIDITY_2008 = {
    "LWL/BWL": (2.73, 5.88), "BWL/Tc": (2.46, 19.38), "LWL/Vc^(1/3)": (4.34, 8.5),
    "LCBfpp/LWL": (0.500, 0.582), "LCFfpp/LWL": (0.518, 0.595), "Cp": (0.52, 0.60),
    "Cm": (0.65, 0.79),
}


def _read_rows(name: str) -> np.ndarray:
    rows = []
    for ln in (DATA / name).read_text().splitlines():
        s = ln.strip()
        if not s or s.startswith("#"):
            continue
        try:
            rows.append([float(c) for c in s.split(",")])
        except ValueError:
            continue  # header line
    return np.array(rows)


@functools.cache
def table_2008() -> tuple[np.ndarray, np.ndarray]:
    """(fn (14,), coefficients a0..a7 (14, 8)) incl. the Fn 0 row of zeros."""
    arr = _read_rows("fossati_t2.5_wave_resistance.csv")
    return arr[0], arr[1:].T


@functools.cache
def table_1998() -> tuple[np.ndarray, np.ndarray]:
    """(fn, a0..a8) with an added Fn 0 row of zeros."""
    arr = _read_rows("ks1998_upright_residuary.csv")
    fn = np.concatenate([[0.0], arr[:, 0]])
    coef = np.vstack([np.zeros(9), arr[:, 1:]])
    return fn, coef


@functools.cache
def table_heel_rr() -> tuple[np.ndarray, np.ndarray]:
    arr = _read_rows("fossati_t2.7_heeled_resistance.csv")
    return arr[0], arr[1:].T  # fn (8,), u0..u5 (8, 6)


@functools.cache
def table_heel_wsa() -> tuple[np.ndarray, np.ndarray]:
    arr = _read_rows("fossati_t2.6_heeled_wetted_area.csv")
    return arr[0], arr[1:].T  # heel_deg (8,), s0..s3 (8, 4)


@dataclass(frozen=True)
class DsyhsHull:
    """The DSYHS hull parameters (canoe body). Positions from the forward perpendicular."""

    lwl_m: float
    bwl_m: float
    tc_m: float
    volume_m3: float
    wetted_area_m2: float
    awp_m2: float
    lcb_fpp_m: float
    lcf_fpp_m: float
    cp: float
    cm: float

    def ratios(self) -> dict[str, float]:
        return {
            "LWL/BWL": self.lwl_m / self.bwl_m, "BWL/Tc": self.bwl_m / self.tc_m,
            "LWL/Vc^(1/3)": self.lwl_m / self.volume_m3 ** (1 / 3),
            "LCBfpp/LWL": self.lcb_fpp_m / self.lwl_m, "LCFfpp/LWL": self.lcf_fpp_m / self.lwl_m,
            "Cp": self.cp, "Cm": self.cm,
        }


def validity_report(h: DsyhsHull) -> list[str]:
    """Parameters outside the DSYHS 2008 regression ranges, one line each (empty: inside)."""
    out = []
    for k, v in h.ratios().items():
        lo, hi = VALIDITY_2008[k]
        if not lo <= v <= hi:
            out.append(f"DSYHS: {k} = {v:.3f} outside the series range {lo}-{hi}")
    return out


def rr_ratio_2008(fn: np.ndarray, h: DsyhsHull) -> np.ndarray:
    """Keuning & Katgert 2008: Rr / (Vc rho g) at Fn on LWL: the regression at its Fn
    nodes, joined by PCHIP (C1, ``forces.interp``), zero at Fn 0, held above Fn 0.75."""
    fnt, a = table_2008()
    c = a.T
    r = h.ratios()
    lcb, lcf = r["LCBfpp/LWL"], h.lcb_fpp_m / h.lcf_fpp_m
    slender = h.volume_m3 ** (1 / 3) / h.lwl_m
    nodes = c[0] + (c[1] * lcb + c[2] * h.cp + c[3] * h.volume_m3 ** (2 / 3) / h.awp_m2
                    + c[4] * h.bwl_m / h.lwl_m + c[5] * lcf + c[6] * h.bwl_m / h.tc_m
                    + c[7] * h.cm) * slender
    return pchip(fnt, nodes, "hold")(np.asarray(fn, float))


def rr_ratio_1998(fn: np.ndarray, h: DsyhsHull) -> np.ndarray:
    """Keuning & Sonnenberg 1998: Rr / (Vc rho g) at Fn on LWL: the regression at its Fn
    nodes joined by PCHIP (C1), held above Fn 0.60."""
    fnt, a = table_1998()
    c = a.T
    lcb = h.lcb_fpp_m / h.lwl_m
    slender = h.volume_m3 ** (1 / 3) / h.lwl_m
    v23 = h.volume_m3 ** (2 / 3)
    nodes = c[0] + ((c[1] * lcb + c[2] * h.cp + c[3] * v23 / h.awp_m2
                     + c[4] * h.bwl_m / h.lwl_m)
                    + (c[5] * v23 / h.wetted_area_m2 + c[6] * h.lcb_fpp_m / h.lcf_fpp_m
                       + c[7] * lcb**2 + c[8] * h.cp**2)) * slender
    return pchip(fnt, nodes, "hold")(np.asarray(fn, float))


def ittc57_cf(re: np.ndarray) -> np.ndarray:
    """ITTC 1957 model-ship correlation line (used with DSYHS, Re on 0.7 LWL)."""
    return 0.075 / (np.log10(np.maximum(re, 1e4)) - 2.0) ** 2


def bare_hull_resistance(speed_ms: np.ndarray, h: DsyhsHull, method: str = "2008",
                         rho: float = RHO_WATER, nu: float = NU_WATER, g: float = G
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Upright DSYHS bare-hull resistance (friction ITTC-57 on 0.7 LWL, form factor 1, plus
    the residuary regression): returns (total_N, residuary_N)."""
    v = np.asarray(speed_ms, float)
    fn = v / np.sqrt(g * h.lwl_m)
    ratio = rr_ratio_2008(fn, h) if method == "2008" else rr_ratio_1998(fn, h)
    rr = np.maximum(ratio, 0.0) * h.volume_m3 * rho * g
    rf = 0.5 * rho * v * v * h.wetted_area_m2 * ittc57_cf(0.7 * v * h.lwl_m / nu)
    return rf + rr, rr


def heel_rr_delta20(fn: np.ndarray, h: DsyhsHull, rho: float = RHO_WATER, g: float = G
                    ) -> np.ndarray:
    """Keuning & Sonnenberg 1998: change of residuary resistance at 20 deg heel (N), Fn on LWL.

    The regression at its Fn nodes 0.25-0.55, 0 at Fn 0.20 and below, joined by PCHIP (C1)
    and held above 0.55."""
    fnt, u = table_heel_rr()  # fnt[0] = 0 row of zeros
    fn_nodes = np.concatenate([[0.0, 0.20], fnt[1:]])
    u_nodes = np.vstack([np.zeros((2, 6)), u[1:]])
    lcb = (0.5 - h.lcb_fpp_m / h.lwl_m) * 100.0
    bt = h.bwl_m / h.tc_m
    terms = np.array([1.0, h.lwl_m / h.bwl_m, bt, bt * bt, lcb, lcb * lcb])
    nodes = 1e-3 * (u_nodes @ terms) * h.volume_m3 * rho * g
    return pchip(fn_nodes, nodes, "hold")(np.asarray(fn, float))


def heel_rr_scale(heel_rad: np.ndarray) -> np.ndarray:
    """``6 phi^1.7`` (phi in rad): the K&S 1998 heel scaling of the 20 deg value."""
    return 6.0 * np.abs(heel_rad) ** 1.7


def heeled_wsa_factor_table(h: DsyhsHull) -> tuple[np.ndarray, np.ndarray]:
    """(heel_rad nodes, Sc(phi)/Sc(0)) from K&S 1998 (5-35 deg; 1 at 0 deg)."""
    heel, s = table_heel_wsa()
    bt = h.bwl_m / h.tc_m
    fac = 1.0 + 0.01 * (s[:, 0] + s[:, 1] * bt + s[:, 2] * bt * bt + s[:, 3] * h.cm)
    fac[0] = 1.0
    return np.radians(heel), fac
