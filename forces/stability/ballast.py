"""Movable ballast: the water-ballast tank of ORC 3.4.4 and its righting moment.

The tank (one each side; the VPP fills the windward one, ORC 3.4.4) comes from ``[water_ballast]``
(``volume_m3`` x ``density_kg_m3``) or from the older ``stability.water_ballast_kg``. Positions
not given take the values ORC 3.4.4 assumes "when water ballast volume is input directly":

* VCG = 0.50 x freeboard aft (height above the waterline);
* LCG = 0.70 x LOA from the bow (here converted to metres aft of the forward end of the
  waterline, with the bow overhang of :mod:`forces.boat.derive`: 60 % of LOA - LWL);
* moment arm = 0.90 x crew arm (CARM of ORC eqs. 4.30-4.31).

Righting moment of the filled windward tank. The hull's GZ curve is that of the boat with its
CG where the sailing-trim CG is; the ballasted boat's displacement includes the water
(``build_hydro``), so the hull term ``(disp + m) g GZ`` treats the water as if it were at
that CG. Moving it to the tank adds ``m g (arm cos(phi) - (VCG - VCG_boat) sin(phi))`` (the
same rigid-body moment as the canting keel's), with ``VCG_boat`` from ``mass.vcg_m`` or
``stability.vcg_m`` when the file gives one, else the waterline (documented approximation:
the ORC text gives the VCG but not how it enters). A tank on the centreline (``fresh`` ballast
downwind) adds its weight and no moment.
"""

from __future__ import annotations

from dataclasses import dataclass

from yachtsim.forces.boat.model import Boat

VCG_FREEBOARD_FRACTION = 0.50  # ORC 3.4.4
LCG_LOA_FRACTION = 0.70  # ORC 3.4.4
ARM_CREW_FRACTION = 0.90  # ORC 3.4.4
BOW_OVERHANG_FRACTION = 0.6  # forces.boat.derive: 60 % of LOA - LWL is forward


@dataclass(frozen=True)
class Tank:
    """One water-ballast tank (SI): mass when full and the position of its centre."""

    mass_kg: float
    vcg_m: float  # above the waterline
    lcg_m: float  # aft of the forward end of the waterline
    arm_m: float  # lateral, from the centreline
    kind: str  # "standard" | "fresh"
    z_ref_m: float  # VCG of the boat without the water (above the waterline)


def water_ballast_mass_kg(boat: Boat) -> float:
    """Mass of the windward tank when full (kg); 0 without water ballast."""
    w = boat.water_ballast
    if w is not None:
        return w.volume_m3 * w.density_kg_m3
    return float(boat.stability.water_ballast_kg)


def tank(boat: Boat, loa_m: float, lwl_m: float, crew_arm_m: float) -> Tank | None:
    """The tank of ``boat`` with the ORC 3.4.4 default positions (None: no water ballast)."""
    mass = water_ballast_mass_kg(boat)
    if mass <= 0:
        return None
    w = boat.water_ballast
    vcg = w.vcg_m if w is not None and w.vcg_m is not None else \
        VCG_FREEBOARD_FRACTION * boat.hull.freeboard_aft_m
    lcg = w.lcg_m if w is not None and w.lcg_m is not None else \
        LCG_LOA_FRACTION * loa_m - BOW_OVERHANG_FRACTION * max(loa_m - lwl_m, 0.0)
    arm = w.arm_m if w is not None and w.arm_m is not None else ARM_CREW_FRACTION * crew_arm_m
    zg = boat.mass.vcg_m if boat.mass.vcg_m is not None else (
        boat.stability.vcg_m if boat.stability.vcg_m is not None else 0.0)
    return Tank(mass_kg=mass, vcg_m=vcg, lcg_m=lcg, arm_m=arm,
                kind=w.kind if w is not None else "standard", z_ref_m=zg)


def tank_moment_terms(t: Tank | None, windward: bool) -> tuple[float, float]:
    """(a, b) in kg m of the filled tank's righting moment ``g (a cos(phi) - b sin(phi))``
    (module docstring); (0, 0) on the centreline or without a tank."""
    if t is None or not windward:
        return 0.0, 0.0
    return t.mass_kg * t.arm_m, t.mass_kg * (t.vcg_m - t.z_ref_m)
