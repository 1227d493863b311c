"""The simulator state: pose, body velocities and actuator states, batched.

``eta`` (n, 6) = (north, east, down, phi, theta, psi) of the CG, NED metres and zyx Euler
angles (rad; ``psi`` in [0, 2 pi)); ``nu`` (n, 6) = (u, v, w, p, q, r) in body axes over ground;
``act``: actuator values (n,) each: ``rudder`` (rad), ``tab`` (rad), ``flat``, ``reef``,
``crew`` (signed lateral position: +1 starboard rail, -1 port rail), ``sheet`` (1 trimmed,
0 released), ``cant`` (rad), and ``sail_set`` (int index into the aero model's sail sets,
-1 = no sails).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

ACT_DEFAULTS = {"rudder": 0.0, "tab": 0.0, "flat": 1.0, "reef": 1.0, "crew": 0.0, "sheet": 1.0,
                "cant": 0.0}


def _col(v, n: int) -> NDArray:
    return np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()


@dataclass
class BoatState:
    eta: NDArray
    nu: NDArray
    act: dict[str, NDArray] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.eta.shape[0]

    def copy(self) -> BoatState:
        return BoatState(self.eta.copy(), self.nu.copy(),
                         {k: v.copy() for k, v in self.act.items()})

    @classmethod
    def from_nav(cls, speed_ms=0.0, heading_rad=0.0, heel_rad=0.0, drift_rad=0.0,
                 yaw_rate_rad_s=0.0, roll_rate_rad_s=0.0, north_m=0.0, east_m=0.0,
                 down_m=np.nan, pitch_rad=0.0, rudder_rad=0.0, flat=1.0, reef=1.0, crew=0.0,
                 tab_rad=0.0, sheet=1.0, cant_rad=0.0, sail_set=0, n: int | None = None
                 ) -> BoatState:
        """A state from navigation quantities; every argument broadcasts to ``n`` boats.

        ``speed_ms``: horizontal speed through the water; ``drift_rad``: signed drift angle of
        the horizontal water track from the heading (> 0 moving to starboard of the heading;
        on starboard tack the leeway is to port, so drift < 0); ``heel_rad`` signed (> 0
        starboard down); ``crew`` signed lateral position (+1 starboard rail); ``down_m``
        NaN: the hydrostatic equilibrium.
        """
        args = [speed_ms, heading_rad, heel_rad, drift_rad, yaw_rate_rad_s, roll_rate_rad_s,
                north_m, east_m, down_m, pitch_rad, rudder_rad, flat, reef, crew, tab_rad, sheet,
                cant_rad, sail_set]
        if n is None:
            n = max(int(np.size(a)) for a in args)
        s = _col(speed_ms, n)
        d = _col(drift_rad, n)
        eta = np.stack([_col(north_m, n), _col(east_m, n), _col(down_m, n), _col(heel_rad, n),
                        _col(pitch_rad, n), np.mod(_col(heading_rad, n), 2 * np.pi)], axis=1)
        # horizontal velocity (speed, drift) in the heading frame -> body axes: R_x(phi)^T
        # R_y(theta)^T (u_h, v_h, 0)
        uh, vh = s * np.cos(d), s * np.sin(d)
        ph, th = eta[:, 3], eta[:, 4]
        cph, sph, cth, sth = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th)
        u = cth * uh
        v = sph * sth * uh + cph * vh
        w = cph * sth * uh - sph * vh
        nu = np.stack([u, v, w, _col(roll_rate_rad_s, n), np.zeros(n),
                       _col(yaw_rate_rad_s, n)], axis=1)
        act = {"rudder": _col(rudder_rad, n), "tab": _col(tab_rad, n), "flat": _col(flat, n),
               "reef": _col(reef, n), "crew": _col(crew, n), "sheet": _col(sheet, n),
               "cant": _col(cant_rad, n),
               "sail_set": np.broadcast_to(np.asarray(sail_set, dtype=int), (n,)).copy()}
        return cls(eta, nu, act)

    def select(self, idx) -> BoatState:
        return BoatState(self.eta[idx].copy(), self.nu[idx].copy(),
                         {k: v[idx].copy() for k, v in self.act.items()})
