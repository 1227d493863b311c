"""Righting moment, ORC VPP section 4.4 (hull GZ, crew, RMV, RM4, movable ballast, DSS,
default RM)."""

from yachtsim.forces.stability.righting import (
    RMResult,
    StabilityModel,
    build_stability,
    default_rm1_kgm,
    righting_arm_m,
    righting_arm_scalar,
    righting_moment,
    righting_moment_scalar,
)

__all__ = ["RMResult", "StabilityModel", "build_stability", "default_rm1_kgm", "righting_arm_m",
           "righting_arm_scalar", "righting_moment", "righting_moment_scalar"]
