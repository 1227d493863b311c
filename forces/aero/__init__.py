"""Aerodynamic force model: all of ORC VPP chapter 5, state-based and vectorised.

``build_aero(boat) -> AeroModel`` once; then ``aero_orc`` (the ORC 2-equation view, section
5.5) and ``aero_forces_body`` (3-D force and moment in body axes for the simulator) on batches.
See ``docs/aero.md``.
"""

from yachtsim.forces.aero.depowering import flat_min
from yachtsim.forces.aero.model import AeroModel, build_aero
from yachtsim.forces.aero.resolution import AeroResult, aero_forces_body, aero_orc

__all__ = ["AeroModel", "AeroResult", "aero_forces_body", "aero_orc", "build_aero", "flat_min"]
