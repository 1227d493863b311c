"""Windage of hull, mast, rigging and crew (ORC VPP section 5.3, eqs. 5.25-5.33, Table 5.10).

Each element has its own centre height (ZCE) and so its own apparent wind. Its drag acts
along its local apparent wind (eq. 5.25) with, at local apparent wind angle beta (eq. 5.26),

    Cd A_ref = Cd_front A_front |cos beta| + Cd_side A_side sin beta

(``cos beta sgn(90 - beta)`` is ``|cos beta|``; values at 180 deg are those at 0 deg).

Elements (Table 5.10; rfm = mainsail reduction, phi = heel magnitude):

=========== ============================== ============= =================================
element      ZCE above the waterline        Cd front/side  area front / side
=========== ============================== ============= =================================
hull         0.66 (FBAV + B sin phi)        0.816/0.816   FBAV B / HSA_phi (eq. 5.28)
mast-sail    HBI + EHM rfm / 2              0.4 / 0.6     EHM rfm MDT / EHM rfm MDL
mast-bare    HBI + EHM rfm + EHM (1-rfm)/2  0.8 / 0.8     EHM (1-rfm) MDT / .. MDL
rigging      HBI + I / 2                    1.0 (x1.2)    I d (eq. 5.31-5.33), both
crew         HBI + 0.5 + B/2 sin phi        1.08          0.25 m^2 / 0.5 m^2 x N crew
=========== ============================== ============= =================================

Deviations / substitutes, all stated:

* heeled hull side area: the 2017 form (5.29) needs heeled freeboards from the lines; the
  2013 form (5.28) HSA_phi = HSA_0 + 0.75 B/2 sin phi LOA is used, HSA_0 = FBAV LOA (5.27)
  with FBAV the mean of the bow and stern freeboards; B is BMAX.
* mast-bare ZCE: the table prints HBI + EHM (1-rfm)/2, which puts the bare part below the
  covered part; we use the centre of the bare part above the reefed mainsail.
* EHM = max(P tf + BAS, I, ISP), tf = 0.16 Zm/P + 0.94, Zm = main centroid above the boom.
* the EDM factor (non-standard mast-section aspect ratio) is not applied.
* default rigging weight (not given in the doc): 0.0065 x displacement (42 kg for 6.5 t) unless
  ``rig.rigging_weight_kg``; steel density 7850 kg/m^3; the spreader factor 0.2 applies
  when the rig has spreaders; non-round rigging Cd 0.25.
* crew (2019: default crew weight): N = default crew weight / crew body weight; frontal
  area 0.25 m^2 as printed, side 0.5 m^2 per crew member.
* longitudinal positions (simulator): hull at LOA/2 from the bow, mast elements and rigging
  at the mast, crew at 0.6 LWL aft of FP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from yachtsim.forces.jit import njit

STEEL_DENSITY = 7850.0
SPREADER_FACTOR_WINDAGE = 0.2
CD_RIGGING_ROUND = 1.0
CD_RIGGING_NON_ROUND = 0.25
DEFAULT_RIGGING_WEIGHT_PER_KG = 0.0065

ELEMENTS = ("hull", "mast_sail", "mast_bare", "rigging", "crew")


@dataclass(frozen=True, eq=False)
class WindageModel:
    """Per-element constants, arrays of shape (K,) in :data:`ELEMENTS` order.

    ZCE = z0 + z_rfm rfm + z_sin sin|phi|; A_front = af0 + af_rfm rfm;
    A_side = as0 + as_rfm rfm + as_sin sin|phi|.
    """

    x_m: np.ndarray
    z0: np.ndarray
    z_rfm: np.ndarray
    z_sin: np.ndarray
    af0: np.ndarray
    af_rfm: np.ndarray
    as0: np.ndarray
    as_rfm: np.ndarray
    as_sin: np.ndarray
    cd_front: np.ndarray
    cd_side: np.ndarray
    info: dict  # inputs, for the inventory


def rigging_wire_diameter(weight_kg: float, i_m: float) -> float:
    """ORC eq. 5.31: 2 sqrt(4 WT / I / rho_steel / pi)."""
    return 2.0 * math.sqrt(4.0 * weight_kg / i_m / STEEL_DENSITY / math.pi)


def build_windage(*, loa: float, lwl: float, beam: float, fb_fwd: float, fb_aft: float,
                  x_bow: float, x_mast: float, hbi: float, ehm: float, i_m: float,
                  mdt: float, mdl: float, rigging_weight_kg: float, non_round: bool,
                  spreaders: int, n_crew: float) -> WindageModel:
    """Constants of Table 5.10 for one boat (see module docstring)."""
    fbav = 0.5 * (fb_fwd + fb_aft)
    d = rigging_wire_diameter(rigging_weight_kg, i_m)
    cd_rig = (CD_RIGGING_NON_ROUND if non_round else CD_RIGGING_ROUND) * (
        1.0 + (SPREADER_FACTOR_WINDAGE if spreaders > 0 else 0.0))
    a_rig = i_m * d
    a = np.array
    return WindageModel(
        x_m=a([x_bow + 0.5 * loa, x_mast, x_mast, x_mast, 0.6 * lwl]),
        z0=a([0.66 * fbav, hbi, hbi + 0.5 * ehm, hbi + 0.5 * i_m, hbi + 0.5]),
        z_rfm=a([0.0, 0.5 * ehm, 0.5 * ehm, 0.0, 0.0]),
        z_sin=a([0.66 * beam, 0.0, 0.0, 0.0, 0.5 * beam]),
        af0=a([fbav * beam, 0.0, ehm * mdt, a_rig, 0.25]),
        af_rfm=a([0.0, ehm * mdt, -ehm * mdt, 0.0, 0.0]),
        as0=a([fbav * loa, 0.0, ehm * mdl, a_rig, 0.5 * n_crew]),
        as_rfm=a([0.0, ehm * mdl, -ehm * mdl, 0.0, 0.0]),
        as_sin=a([0.75 * 0.5 * beam * loa, 0.0, 0.0, 0.0, 0.0]),
        cd_front=a([0.816, 0.4, 0.8, cd_rig, 1.08]),
        cd_side=a([0.816, 0.6, 0.8, cd_rig, 1.08]),
        info={"fbav_m": fbav, "ehm_m": ehm, "rigging_diameter_m": d,
              "rigging_weight_kg": rigging_weight_kg, "n_crew": n_crew, "cd_rigging": cd_rig},
    )


def element_state(w: WindageModel, rfm: np.ndarray, sin_heel: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ZCE, A_front, A_side), each (N, K), for rfm (N,) and |sin heel| (N,)."""
    r = rfm[:, None]
    s = sin_heel[:, None]
    z = w.z0 + w.z_rfm * r + w.z_sin * s
    af = w.af0 + w.af_rfm * r
    aside = w.as0 + w.as_rfm * r + w.as_sin * s
    return z, af, aside


def windage_rows(w: WindageModel) -> np.ndarray:
    """The model's constants as one (K, 11) array for the compiled kernel: x, z0, z_rfm,
    z_sin, af0, af_rfm, as0, as_rfm, as_sin, cd_front, cd_side per element."""
    return np.ascontiguousarray(np.stack([w.x_m, w.z0, w.z_rfm, w.z_sin, w.af0, w.af_rfm,
                                          w.as0, w.as_rfm, w.as_sin, w.cd_front, w.cd_side],
                                         axis=1), dtype=float)


@njit
def element_state1(row: np.ndarray, rfm: float, sin_heel_abs: float
                   ) -> tuple[float, float, float]:
    """(ZCE, A_front, A_side) of one element (a row of :func:`windage_rows`): the compiled
    form of :func:`element_state`."""
    return (row[1] + row[2] * rfm + row[3] * sin_heel_abs, row[4] + row[5] * rfm,
            row[6] + row[7] * rfm + row[8] * sin_heel_abs)


@njit
def drag_area1(row: np.ndarray, af: float, aside: float, cos_b: float, sin_b_abs: float
               ) -> float:
    """Cd A_ref of one element (eq. 5.26): the compiled form of :func:`drag_area`."""
    return row[9] * af * abs(cos_b) + row[10] * aside * sin_b_abs


def drag_area(w: WindageModel, af: np.ndarray, aside: np.ndarray, cos_b: np.ndarray,
              sin_b_abs: np.ndarray) -> np.ndarray:
    """Cd A_ref of each element (eq. 5.26) at the local apparent wind angle."""
    return w.cd_front * af * np.abs(cos_b) + w.cd_side * aside * sin_b_abs
