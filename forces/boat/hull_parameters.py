"""The derived hull parameters of a boat (:class:`HullParameters`), SI units.

The result type of :func:`yachtsim.forces.boat.derive.hull_parameters` and of lines
processing (:func:`yachtsim.forces.lines.to_boat.hull_parameters_from_offsets`); a module of
its own so that both import it and neither imports the other at load time.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class HullParameters:
    """Every hull quantity used by the force models, SI units."""

    source: str  # "lpp", "main_dimensions" or "offsets"
    loa_m: float
    lwl_m: float
    beam_max_m: float
    bwl_m: float
    tc_m: float
    draft_max_m: float
    volume_m3: float  # canoe body, sailing trim
    displacement_kg: float  # total, sailing trim (crew included)
    wetted_area_m2: float  # canoe body
    amax_m2: float
    cp: float
    cm: float
    cwp: float
    awp_m2: float
    lcb_m: float
    lcf_m: float
    lsm0_m: float
    lsm1_m: float
    lsm4_m: float
    lsm6_m: float
    b_eff_m: float
    t_eff_m: float
    btr: float
    ams1_m2: float
    ams2_m2: float
    mhsd_m: float
    freeboard_fwd_m: float
    freeboard_aft_m: float
    transom_beam_m: float
    transom_depth_m: float
    notes: tuple[str, ...] = ()

    @property
    def lvr(self) -> float:
        """Length-volume ratio LSM1 / VOL^(1/3) (ORC 6.3.1)."""
        return self.lsm1_m / self.volume_m3 ** (1.0 / 3.0)
