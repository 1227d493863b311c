"""De-powering: FLAT, RED (jib foot ftj + main reduction rfm) and reef (ORC VPP 5.1.3).

* **FLAT** scales the collective lift (eq. 5.47); the VPP bounds it below by
  ``FLAT_MIN = 0.42 Flat8`` (2023), :func:`flat_min`.
* **RED** (sail sets with a jib): RED = 2 full sails; 1 <= RED <= 2: ftj = RED - 1 (jib
  reduced, rfm = 1); RED < 1: ftj = 0 (minimum jib), rfm = RED. The API's ``reef`` for jib
  sets is ORC's re-parametrisation reef = RED / 2.
* **Jib reduction path** (figure 5.4 routine, 2016): the foot (LPG) is reduced first, down to
  LPG = 1.05 J; from there luff and foot are reduced together (same factor) down to the
  minimum jib. LPG is linear in ftj between the full and the minimum jib. The doc's figure
  defining the minimum jib is not in the text: we take LPG_min = ``MIN_JIB_LPG_OVER_J`` x J
  (0.85 J: about 0.65 of the area of a 105 % jib). Widths scale with LPG and heights with
  the luff, so jib area x s_f s_l and jib CE height x s_l, with s_f = LPG/LPG_full,
  s_l = min(1, LPG/min(LPG_full, 1.05 J)).
* **rfm** "works like the old reef on the mainsail only": every mainsail dimension is scaled
  by rfm (area x rfm^2, CE height above the boom x rfm, P_current = rfm P).
* **reef** (spinnaker and flying-headsail sets): every sail dimension is scaled by reef
  (areas x reef^2, CE heights above each sail's datum x reef, downwind effective height
  x reef as eq. 5.44). Minimum reef: 0.85 x spinnaker area / default area under spinnaker
  (5.2.3, capped at 1), 0.91 for flying headsails (5.2.5).
"""

from __future__ import annotations

import numpy as np

FLAT_MIN_FACTOR = 0.42
"""ORC 5.1.3 (2023): FLAT_MIN = 0.42 x Flat8."""

MIN_JIB_LPG_OVER_J = 0.85
"""Minimum jib LPG / J (our reading of figure 5.4, see module docstring)."""

JIB_KNEE_LPG_OVER_J = 1.05
"""Foot-only reduction down to LPG = 105 % J (ORC 5.1.3, 2016)."""

REEF_MIN_FLYING = 0.91
REEF_MIN_SPI_FACTOR = 0.85


def flat_min(flat8: float) -> float:
    """Smallest FLAT the VPP may use: 0.42 x Flat8 (ORC 5.1.3, 2023)."""
    return FLAT_MIN_FACTOR * flat8


def red_split(red: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ftj, rfm) from RED (ORC 5.1.3): RED=2 -> (1, 1); RED=1 -> (0, 1); RED<1 -> (0, RED)."""
    red = np.asarray(red, dtype=float)
    return np.clip(red - 1.0, 0.0, 1.0), np.clip(red, 0.0, 1.0)


def jib_path(ftj: np.ndarray, lpg_full: np.ndarray, lpg_knee: np.ndarray,
             lpg_min: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(LPG, s_f, s_l) of the reduced jib: LPG linear in ftj; foot first to the knee."""
    lpg = lpg_min + ftj * (lpg_full - lpg_min)
    return lpg, lpg / lpg_full, np.minimum(1.0, lpg / lpg_knee)


def spinnaker_reef_min(area_m2: float, default_area_m2: float) -> float:
    """ORC 5.2.3 (2014): minimum reef 0.85 x spinnaker area / default area, at most 1."""
    return min(1.0, REEF_MIN_SPI_FACTOR * area_m2 / default_area_m2)
