"""Drag due to heel, ORC VPP section 6.4.

ORC evaluates the viscous and residuary components with the wetted area, BTR and LVR of the
heeled hull from its lines. Without heeled lines-processing output this implementation uses
the DSYHS regressions (Keuning & Sonnenberg 1998, see :mod:`forces.hydro.dsyhs`):

* heeled canoe-body wetted area ``Sc(phi) = Sc(0) (1 + 0.01 (s0 + s1 B/T + s2 (B/T)^2 + s3 Cm))``
  (5-35 deg, held beyond 35 deg; a C1 curve of heel built per boat, ``HydroModel.wsa_heel``)
  -> used by the canoe-body viscous drag (ORC eq. 6.2);
* heeled residuary change ``dRr(phi) = dRr20 6 phi^1.7`` added to the upright surfaces.
"""

from __future__ import annotations

import numpy as np
from yachtsim.forces.hydro.dsyhs import heel_rr_scale


def heeled_residuary_delta(delta20_n: np.ndarray, heel_rad: np.ndarray) -> np.ndarray:
    """Change of canoe-body residuary resistance with heel (N) from its 20 deg value."""
    return delta20_n * heel_rr_scale(heel_rad)
