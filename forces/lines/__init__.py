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

from __future__ import annotations

import importlib
from typing import Any

# the names below load their module on first use (PEP 562): the simulator and the VPP of a
# boat given by main dimensions need ``draft`` only, not the whole lines-processing program
_WHERE = {"Flotation": "lpp", "LppResult": "lpp", "process": "lpp", "hull_mesh": "mesh",
          "OffsetsFile": "offsets", "Station": "offsets", "format_offsets": "offsets",
          "parse_offsets": "offsets", "read_offsets": "offsets"}

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
