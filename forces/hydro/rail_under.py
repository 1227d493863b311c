"""Rail-under drag, ORC VPP section 6.7 (eq. 6.60).

An artifice to keep the VPP away from extreme heel, not a physical drag: it is not used by
:func:`forces.hydro.hydro_forces_body`.
"""

from __future__ import annotations

import numpy as np


def rail_under_drag(residuary_upright_n: np.ndarray, heel_rad: np.ndarray) -> np.ndarray:
    """ORC eq. 6.60: ``D_RU = 0.0004 D_RESIDUARY (phi - 30)^2`` for phi > 30 deg (phi in deg),
    with the upright residuary resistance; zero up to 30 deg."""
    over = np.maximum(np.degrees(np.abs(heel_rad)) - 30.0, 0.0)
    return 0.0004 * residuary_upright_n * over * over
