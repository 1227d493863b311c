"""The VPP boat model of a foiling yacht (ORC 3.5.1-3.5.2) on the foil physics of
``forces.hydro.foils``.

:class:`FoilForces` is a :class:`vpp.model.BoatForces` whose ORC view adds the foil:

* ``regime = "semifoiling"`` (ORC 3.5.1) at a lift coefficient ``cl``: the vertical force
  ``Fz = cl q A_foil`` (eq. 3.9; ``cl = 0`` is the displacement run, the foil at zero lift),
  capped where the hull reaches 50 % of its volume (``foils.smooth_cap``); the hull floats on
  ``(W - Fz) / (rho g)`` (eq. 3.10): its resistance is interpolated (quadratic, C-infinity in
  the volume) between hydrodynamic models built at 100, 75 and 50 % of the volume
  (``foils.hull_at_volume``); the hull's righting moment scales with the buoyancy it
  carries, ``(1 - Fz/W) RM_hull`` (its GZ curve unchanged: a documented approximation); the
  foil adds its friction, its induced drag and the righting moment of the leeward vertical
  force;
* ``regime = "foiling"`` (ORC 3.5.2): ``Fz = W`` (eq. 3.12, the lift coefficient follows
  from the speed), no canoe-body friction, residuary resistance (upright and heeled), transom
  drag, rail-under drag or added resistance in waves; the appendages keep their drag; the
  hull's righting moment and RMV are gone, the crew's stays, the foil's is ``W y cos(phi)``
  (``forces.hydro.foils``): the heel equation is met by de-powering (the optimiser's FLAT / REEF /
  crew); the windage of the emerged hull comes from an aero model of the boat with its
  freeboards raised by the canoe-body draft plus ``hydrofoil.ride_height_m``. A point of this
  run is valid only at speeds above take-off (eq. 3.11: the CL it needs is at most
  ``cl_max``; ``vpp.runs`` masks the rest).

The ``body`` view (balanced mode, simulator) is the plain hull's: foils in 6 DOF are not
modelled yet (docs/vpp.md).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from yachtsim.forces.constants import G
from yachtsim.forces.hydro import foils
from yachtsim.vpp.model import BoatForces, OrcTerms

FRACTIONS = (1.0, 0.75, 0.5)
"""Submerged-volume fractions of the hull models the semifoiling resistance interpolates."""

HULL_COMPONENTS = ("viscous_canoe", "residuary_canoe", "residuary_heel", "transom",
                   "rail_under", "waves")
"""Drag components that vanish when the hull flies (ORC 3.5.2)."""


def flying_boat(boat: Any, rise_m: float) -> Any:
    """The boat with its hull clear of the water by ``rise_m``: freeboards raised (the
    windage of the emerged hull, ORC 3.5.2)."""
    h = boat.hull
    return dataclasses.replace(boat, hull=dataclasses.replace(
        h, freeboard_fwd_m=h.freeboard_fwd_m + rise_m,
        freeboard_aft_m=h.freeboard_aft_m + rise_m))


def _lagrange(f: np.ndarray, nodes: tuple[float, ...]) -> list[np.ndarray]:
    """Quadratic Lagrange weights of the three ``nodes`` at ``f``."""
    a, b, c = nodes
    return [(f - b) * (f - c) / ((a - b) * (a - c)), (f - a) * (f - c) / ((b - a) * (b - c)),
            (f - a) * (f - b) / ((c - a) * (c - b))]


class FoilForces(BoatForces):
    """:class:`BoatForces` with a lifting hydrofoil (module docstring)."""

    def __init__(self, boat: Any, regime: str, cl: float = 0.0, aero: Any = None,
                 sea: str = "orc", rr_method: str | None = None) -> None:
        from yachtsim.forces.aero import build_aero
        from yachtsim.forces.boat import hull_parameters
        from yachtsim.forces.hydro import build_hydro

        if boat.hydrofoil is None:
            raise ValueError("FoilForces needs a boat with a [hydrofoil]")
        if regime not in ("semifoiling", "foiling"):
            raise ValueError(f"regime {regime!r}: semifoiling or foiling")
        hp = hull_parameters(boat)
        self.regime = regime
        self.foil = boat.hydrofoil
        self.cl = float(cl)
        if regime == "foiling":
            aero = build_aero(flying_boat(boat, hp.tc_m + self.foil.ride_height_m))
        super().__init__(boat, aero=aero, sea=sea, rr_method=rr_method)
        self.weight_N = float(self.hydro.hp.displacement_kg) * G
        self.hulls = [self.hydro]
        if regime == "semifoiling" and self.cl > 0:
            self.hulls += [build_hydro(foils.hull_at_volume(boat, hp, f), rr_method=rr_method,
                                       sea=sea) for f in FRACTIONS[1:]]
        self.takeoff_ms = foils.takeoff_speed_ms(self.weight_N, self.foil.area_m2,
                                                 self.foil.cl_max, self.hydro.rho)
        if regime == "foiling":
            # the solver's speed scale (vpp.model.hull_speed_ms of lwl_m: its starting speeds
            # and its bound of 3 scales) for a boat that sails above take-off: 0.9 of the
            # scale, its start from above the drag hump, is 1.1 x the take-off speed
            self.lwl_m = max(self.lwl_m, (1.1 * self.takeoff_ms / 0.9 / 0.4) ** 2 / G)

    def foil_state(self, vs_ms: Any) -> tuple[np.ndarray, np.ndarray]:
        """(Fz_foil N, submerged-volume fraction) at speed ``vs_ms``."""
        v = np.abs(np.asarray(vs_ms, float))
        if self.regime == "foiling":
            return np.full(v.shape, self.weight_N), np.zeros(v.shape)
        fz = foils.foil_vertical_force_N(self.cl, v, self.foil.area_m2, self.hydro.rho)
        fz = foils.smooth_cap(fz, (1.0 - foils.MIN_VOLUME_FRACTION) * self.weight_N)
        return fz, 1.0 - fz / self.weight_N

    def orc(self, sail_set: Any, tws_ms: Any, twa_rad: Any, vs_ms: Any, heel_rad: Any,
            flat: Any, reef: Any, crew: Any) -> OrcTerms:
        from yachtsim.forces.aero import aero_orc
        from yachtsim.forces.hydro import resistance_orc
        from yachtsim.forces.stability import righting_moment

        twa = np.abs(np.asarray(twa_rad, float))
        a = aero_orc(self.aero, sail_set, tws_ms, twa, vs_ms, heel_rad, flat, reef)
        fha = np.asarray(a.heeling_force_N, float)
        fz, frac = self.foil_state(vs_ms)
        res = [resistance_orc(h, vs_ms, heel_rad, fha, tws_ms, twa_rad=twa, drive_N=a.drive_N)
               for h in self.hulls]
        if self.regime == "foiling":
            drag = res[0].total_N - sum(res[0].components[c] for c in HULL_COMPONENTS)
        elif len(res) == 1:
            drag = res[0].total_N
        else:
            w = _lagrange(frac, FRACTIONS)
            drag = sum(wi * r.total_N for wi, r in zip(w, res, strict=True))
        rho = self.hydro.rho
        drag = drag + foils.foil_friction_N(vs_ms, self.foil.area_m2, self.foil.span_m,
                                            self.foil.thickness_ratio, rho, self.hydro.nu)
        drag = drag + foils.foil_induced_N(fz, vs_ms, self.foil.span_m, rho)
        rm = righting_moment(self.hydro, heel_rad, vs_ms, crew)
        if self.regime == "foiling":
            rmt = rm.total_Nm - rm.hull_Nm - rm.rmv_Nm
        else:
            rmt = rm.total_Nm - (1.0 - frac) * rm.hull_Nm
        rmt = rmt + foils.foil_righting_moment_Nm(fz, heel_rad, self.foil.lateral_arm_m)
        hm = np.asarray(a.heeling_moment_Nm, float) + self.rm4_m * fha
        return OrcTerms(drive_N=np.asarray(a.drive_N, float), drag_N=np.asarray(drag, float),
                        heeling_moment_Nm=hm, righting_moment_Nm=np.asarray(rmt, float),
                        heeling_force_N=fha, leeway_rad=np.asarray(res[0].leeway_rad, float),
                        aws_ms=np.asarray(a.aws_ms, float), awa_rad=np.asarray(a.awa_rad, float))
