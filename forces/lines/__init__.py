"""Lines processing (ORC VPP chapter 4 and Appendix A): offsets files to hull parameters.

* :mod:`forces.lines.offsets` reads and writes ORC ``.OFF`` files (Appendix A.2);
* :mod:`forces.lines.stripping` separates the canoe body from keel, bulb and rudder (4.2.4);
* :mod:`forces.lines.hydrostatics`, :mod:`forces.lines.lengths`, :mod:`forces.lines.draft`,
  :mod:`forces.lines.strips`, :mod:`forces.lines.stability`: hydrostatics, LSMs, B, T, BTR,
  MHSD with bulb/winglet DeltaD, the 5-strip appendage geometry, GZ 0-180 deg and LPS;
* :mod:`forces.lines.lpp` runs it all (``process``) in measurement and sailing trim;
* :mod:`forces.lines.to_boat` feeds the boat model (``hull_parameters_from_offsets``,
  ``righting_arm_curve``, ``lpp_for_boat``);
* :mod:`forces.lines.parametric` builds a yacht-like hull from main dimensions;
* :mod:`forces.lines.mesh` triangulates hull, keel, bulb and rudder (``hull_mesh``).

See ``docs/lines.md``.
"""

from yachtsim.forces.lines.lpp import Flotation, LppResult, process
from yachtsim.forces.lines.mesh import hull_mesh
from yachtsim.forces.lines.offsets import (
           OffsetsFile,
           Station,
           format_offsets,
           parse_offsets,
           read_offsets,
)

__all__ = ["Flotation", "LppResult", "OffsetsFile", "Station", "format_offsets", "hull_mesh",
           "parse_offsets", "process", "read_offsets"]
