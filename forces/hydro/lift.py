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

import math

import numpy as np
from yachtsim.forces.jit import njit


@njit
def foil_coefficients1(alpha: float, slope: float, cd0: float, alpha_stall: float,
                       width: float, cd90: float, induced_k: float
                       ) -> tuple[float, float, float]:
    """(CL, CD, w) at angle of attack ``alpha`` (rad, any range) of one surface (module
    docstring); ``induced_k`` = A / (2 pi Te^2) so that the induced part is
    ``induced_k CL^2``. Compiled (``forces.jit``): the body forces' kernel calls it."""
    sa = math.sin(alpha)
    ca = math.cos(alpha)
    ae = math.asin(min(abs(sa), 1.0))  # = min(|alpha|, pi - |alpha|)
    x = (ae - alpha_stall) / width
    w = 1.0 / (1.0 + math.exp(x)) if x < 700.0 else 0.0
    cl = (w * slope + (1.0 - w) * cd90) * sa * ca
    c = min(abs(cl), 0.5)
    cd = (cd0 + w * (0.0016 * c + 0.0032 * c * c + induced_k * cl * cl)
          + (1.0 - w) * cd90 * sa * sa)
    return cl, cd, w


def foil_coefficients(alpha, slope, cd0, alpha_stall, width, cd90, induced_k):
    """:func:`foil_coefficients1` on broadcast arrays (reports and tests)."""
    args = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                 (alpha, slope, cd0, alpha_stall, width, cd90, induced_k)))
    out = np.array([foil_coefficients1(*map(float, v))
                    for v in zip(*(a.reshape(-1) for a in args), strict=True)]).reshape(-1, 3)
    return tuple(out[:, i].reshape(args[0].shape) for i in range(3))
