"""Hydrodynamic force model: ORC VPP chapter 6 (VPP view) and 6-DOF body forces (simulator).

API (docs/hydro.md): :func:`build_hydro`, :func:`resistance_orc`, :func:`hydro_forces_body`,
and the righting moment of ORC 4.4 re-exported from :mod:`forces.stability`.
"""

from yachtsim.forces.hydro.body import hull_keel_lift, hydro_forces_body
from yachtsim.forces.hydro.model import (
    COMPONENTS,
    HydroModel,
    HydroResult,
    build_hydro,
    pitch_radius_of_gyration_m,
    resistance_orc,
)
from yachtsim.forces.stability import RMResult, righting_arm_m, righting_moment

__all__ = ["COMPONENTS", "HydroModel", "HydroResult", "RMResult", "build_hydro",
           "hull_keel_lift", "hydro_forces_body", "pitch_radius_of_gyration_m",
           "resistance_orc", "righting_arm_m", "righting_moment"]
