"""Boat geometry for the dynamics: hull sections, fin strips and the bulb, in boat-file axes.

Boat-file axes (``docs/conventions.md``): ``x`` aft of the forward end of the waterline (FP),
``z`` above the design waterline. :func:`to_body` converts to body axes about the CG.

Hull sections: :func:`forces.hydro.added_mass.hull_sections` (the main-dimension hull model,
shared with the hydro model's Munk moment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, HullParameters
from yachtsim.forces.hydro.added_mass import HullSections, hull_sections

__all__ = ["Bulb", "FinStrips", "HullSections", "fins", "hull_sections", "to_body"]


@dataclass(frozen=True)
class FinStrips:
    """Spanwise strips of one foil (keel, rudder, board)."""

    name: str
    x_qc_m: NDArray  # quarter-chord position aft of FP, per strip
    z_m: NDArray  # strip height above the waterline (negative below)
    chord_m: NDArray
    ds_m: float  # strip width along the span
    span_m: float
    area_m2: float
    y_m: float = 0.0  # lateral position (twin rudders: +- offset; handled by doubling)
    count: int = 1  # 2 for twin rudders / bilge boards


@dataclass(frozen=True)
class Bulb:
    x_m: float
    z_m: float
    length_m: float
    width_m: float
    height_m: float

    @property
    def volume_m3(self) -> float:
        return math.pi / 6.0 * self.length_m * self.width_m * self.height_m


def _fin(name: str, foil, x_root_le: float, z_root: float, n: int = 12,
         count: int = 1, y: float = 0.0) -> FinStrips:
    s = (np.arange(n) + 0.5) / n
    span = foil.span_m
    chord = foil.root_chord_m + (foil.tip_chord_m - foil.root_chord_m) * s
    x_qc_root = x_root_le + 0.25 * foil.root_chord_m
    x_qc = x_qc_root + s * span * math.tan(math.radians(foil.sweep_deg))
    z = z_root - s * span
    area = 0.5 * (foil.root_chord_m + foil.tip_chord_m) * span
    return FinStrips(name=name, x_qc_m=x_qc, z_m=z, chord_m=chord, ds_m=span / n, span_m=span,
                     area_m2=area, y_m=y, count=count)


def fins(boat: Boat, hp: HullParameters) -> tuple[list[FinStrips], Bulb | None]:
    """Keel, rudder(s) and board as strips, with the defaults of :class:`forces.boat.Foil`."""
    out: list[FinStrips] = []
    bulb = None
    k = boat.keel
    if k is not None:
        x_le = k.x_root_le_m if k.x_root_le_m is not None else hp.lcb_m - 0.25 * k.root_chord_m
        z_root = k.z_root_m if k.z_root_m is not None else -hp.tc_m
        fk = _fin("keel", k, x_le, z_root)
        out.append(fk)
        if k.bulb_length_m > 0 and k.bulb_width_m > 0 and k.bulb_height_m > 0:
            tip_x = x_le + 0.25 * k.root_chord_m + k.span_m * math.tan(math.radians(k.sweep_deg))
            bulb = Bulb(x_m=tip_x, z_m=z_root - k.span_m - 0.5 * k.bulb_height_m,
                        length_m=k.bulb_length_m, width_m=k.bulb_width_m,
                        height_m=k.bulb_height_m)
    for i, r in enumerate(boat.rudders):
        x_le = r.x_root_le_m if r.x_root_le_m is not None else 0.95 * hp.lwl_m
        z_root = r.z_root_m if r.z_root_m is not None else 0.0
        out.append(_fin(f"rudder{i}" if i else "rudder", r, x_le, z_root,
                        count=2 if r.twin else 1, y=r.lateral_offset_m))
    c = boat.centreboard
    if c is not None:
        x_le = c.x_root_le_m if c.x_root_le_m is not None else hp.lcb_m - 0.25 * c.root_chord_m
        z_root = c.z_root_m if c.z_root_m is not None else -hp.tc_m
        out.append(_fin("board", c, x_le, z_root,
                        count=2 if c.kind == "bilgeboards" else 1, y=c.lateral_offset_m))
    return out, bulb


def to_body(x_file_m, z_file_m, x_cg_m: float, z_cg_m: float):
    """Boat-file (x aft of FP, z up) -> body axes about the CG (x forward, z down)."""
    return x_cg_m - np.asarray(x_file_m, dtype=float), z_cg_m - np.asarray(z_file_m, dtype=float)
