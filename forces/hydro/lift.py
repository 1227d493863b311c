"""Full-range lifting-surface model for the simulator (hull, keel, boards, rudders).

Coefficients over the whole angle-of-attack range (-pi, pi]:

``CL = [w a + (1 - w) CD90] sin(a) cos(a)``,
``CD = CD0 + w (dCD_lift(CL) + CL^2 A / (2 pi Te^2)) + (1 - w) CD90 sin^2(a)``,

where ``a`` is the lift slope (per rad, from the aspect ratio: :func:`forces.hydro.induced.
lift_slope`), ``w = 1 / (1 + exp((a_e - a_s) / d))`` the attached-flow weight on the angle
between the flow and the chord line ``a_e = min(|alpha|, pi - |alpha|)`` (so sternway works
too), ``a_s = CLmax / a + 2 d`` the stall angle (the blend puts the CL peak near CLmax),
``d`` = 2 deg (foils) / 5 deg (hull), CD90 the flat-plate normal-force coefficient (1.8 for
foils against the hull: Xiao & Jouffroy 2014 rudder/keel tables reach 2.05 at 90 deg;
Hoerner 1.2-2.0 with end plates), CD0 the profile drag (ORC eqs. 6.3-6.6 strips),
``dCD_lift`` ORC eq. 6.7, and ``CL^2 A / (2 pi Te^2)`` the induced drag of a surface with
effective draft Te (the coefficient form of ORC eq. 6.33).
At small angles this reduces to ``CL = a alpha``: the ORC lift-area lines.
"""

from __future__ import annotations

import numpy as np


def foil_coefficients(alpha: np.ndarray, slope: np.ndarray, cd0: np.ndarray,
                      alpha_stall: np.ndarray, width: np.ndarray, cd90: np.ndarray,
                      induced_k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(CL, CD, w) at angle of attack ``alpha`` (rad, any range; broadcasting).

    ``induced_k`` = A / (2 pi Te^2) so that the induced part is ``induced_k CL^2``."""
    sa = np.sin(alpha)
    ca = np.cos(alpha)
    ae = np.arcsin(np.minimum(np.abs(sa), 1.0))  # = min(|alpha|, pi - |alpha|)
    w = 1.0 / (1.0 + np.exp((ae - alpha_stall) / width))
    cl = (w * slope + (1.0 - w) * cd90) * sa * ca
    c = np.minimum(np.abs(cl), 0.5)
    cd = (cd0 + w * (0.0016 * c + 0.0032 * c * c + induced_k * cl * cl)
          + (1.0 - w) * cd90 * sa * sa)
    return cl, cd, w
