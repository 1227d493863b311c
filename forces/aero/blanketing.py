"""Blanketing functions (ORC VPP section 5.6) on the coefficient grid.

Each sail's blanketing factor is written ``bk(beta) = base(beta) - c * shape(beta)`` so that
the part that depends on the current sail areas (the jib's ``f_j`` changes as the jib is
reduced) is a run-time scalar ``c`` times a precomputed table.

Reading of the printed formulas (two deviations, both for continuity):

* mainsail and mizzen staysail: the cubic is taken as ``1 + 1.5 x - 0.5 x^3`` with
  ``x = (beta - 135)/45`` (the source prints ``1 - 1.5 x - 0.5 x^3``, which jumps at 90 deg;
  with ``+1.5 x`` the bracket is 0 at 90 deg and 2 at 180 deg with zero slope at both ends);
* mizzen staysail below 45 deg: 0 (the source prints 1, a jump from 0 at 45 deg; the staysail
  is not drawing there).
"""

from __future__ import annotations

import numpy as np
from yachtsim.forces.aero.coefficients import AWA_GRID_DEG


def _cubic(beta: np.ndarray) -> np.ndarray:
    x = (beta - 135.0) / 45.0
    return np.where(beta >= 90.0, 1.0 + 1.5 * x - 0.5 * x**3, 0.0)


def main_shape() -> np.ndarray:
    """Mainsail (5.6.1): bk = 1 - 0.5 f_m (cubic) above 90 deg; returns 0.5 * cubic, so
    ``bk = 1 - f_m * shape`` with f_m = 1.16 A_miz_staysail / A_main."""
    return 0.5 * _cubic(AWA_GRID_DEG)


def jib_shape() -> np.ndarray:
    """Jib (5.6.2): bk = 1 - f_j (beta - 135)/45 above 135 deg; returns the ramp, with
    f_j = (A_jib - min(A_jib, A_fore)) / A_jib applied at run time."""
    return np.clip((AWA_GRID_DEG - 135.0) / 45.0, 0.0, None)


def mizzen_staysail_base() -> np.ndarray:
    """Mizzen staysail (5.6.4) part independent of f_ys: 0 below 45 deg, 1 - ((60-b)/15)^2
    between 45 and 60, 1 above."""
    b = AWA_GRID_DEG
    return np.where(b <= 45.0, 0.0, np.where(b < 60.0, 1.0 - ((60.0 - b) / 15.0) ** 2, 1.0))


def mizzen_staysail_shape() -> np.ndarray:
    """Mizzen staysail (5.6.4): the cubic above 90 deg, times f_ys = A_mizzen / (1.16 A_stay)."""
    return _cubic(AWA_GRID_DEG)


def ones() -> np.ndarray:
    """Mizzen, jib downwind, spinnaker, flying headsail (5.6.3): bk = 1."""
    return np.ones_like(AWA_GRID_DEG)
