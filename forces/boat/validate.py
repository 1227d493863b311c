"""Consistency checks across fields of a boat (run by the loader after the type/range checks).

Every field has its own physical range (``forces.boat.model``); the checks here catch boats
whose fields are each plausible but impossible together: a units mistake in one field (tonnes
typed as kilograms, a rig in feet on a hull in metres), a ballast heavier than the boat, a
spinnaker of ten times the rig's area, a rudder deeper than the keel. :func:`cross_checks`
returns the errors (one line each: file, field, value, what is allowed), :func:`warnings_for`
the warnings (plausible but suspicious; the loader issues them as :class:`InputWarning`).

Mass against the submerged volume. The mass in sailing trim (``mass.mass_kg``) must float on
the submerged volume, canoe body (``hull.volume_m3``) plus appendages, in seawater
(``RHO_WATER``):

* appendage volume: each fin ``0.685 t/c span (c_r^2 + c_r c_t + c_t^2) / 3`` (a NACA
  four-digit section has 0.685 t c of area), a bulb ``pi/6 L W H`` (an ellipsoid);
* the ratio of the mass to ``RHO_WATER x`` that volume outside 1/2 .. 2 is an error (a units
  mistake is a factor of 10 or 1000; no designer's estimate is off by a factor of two); outside
  1/1.15 .. 1.15 a warning (the tolerance of a main-dimension volume, which is not computed in
  the exact sailing trim). The shipped boats pass without a warning (YD-41 1.03, ORC-40 1.00,
  Sprint 570 1.11).
* with only the mass given, the canoe-body volume it implies must fill 15 % .. 100 % of the
  box LWL x BWL x Tc (a canoe body's block coefficient; yachts 0.2 .. 0.5).
"""

from __future__ import annotations

import math

from yachtsim.forces.boat.model import Boat, Foil
from yachtsim.forces.constants import RHO_WATER

MASS_ERROR_FACTOR = 2.0
MASS_WARN_FRACTION = 0.15
BLOCK_MIN = 0.15
RHO_LEAD = 11340.0
"""Density of lead, kg/m^3 (a ballast heavier than its keel's volume in lead is suspicious)."""


def fin_volume_m3(f: Foil) -> float:
    """Volume of a trapezoidal fin of NACA four-digit sections (0.685 t c of area each)."""
    cr, ct = f.root_chord_m, f.tip_chord_m
    return 0.685 * f.thickness_ratio * f.span_m * (cr * cr + cr * ct + ct * ct) / 3.0


def appendage_volume_m3(boat: Boat) -> float:
    """Keel fin and bulb, rudders and board (see the module docstring)."""
    v = 0.0
    if boat.keel is not None:
        k = boat.keel
        v += fin_volume_m3(k) + math.pi / 6.0 * k.bulb_length_m * k.bulb_width_m * k.bulb_height_m
    for r in boat.rudders:
        v += fin_volume_m3(r) * (2 if r.twin else 1)
    if boat.centreboard is not None:
        v += fin_volume_m3(boat.centreboard) * (2 if boat.centreboard.kind == "bilgeboards"
                                                else 1)
    return v


def _displacement_kg(boat: Boat) -> float | None:
    if boat.mass.mass_kg is not None:
        return boat.mass.mass_kg
    if boat.hull.volume_m3 is not None:
        return RHO_WATER * (boat.hull.volume_m3 + appendage_volume_m3(boat))
    return None


def _draft_m(boat: Boat) -> float | None:
    h = boat.hull
    if h.draft_max_m is not None:
        return h.draft_max_m
    if h.tc_m is not None and boat.keel is not None:
        return h.tc_m + boat.keel.span_m
    return None


def cross_checks(boat: Boat, file: str) -> list[str]:
    out: list[str] = []

    def err(path: str, value: object, allowed: str) -> None:
        out.append(f"{file}: {path} = {value!r}: {allowed}")

    h = boat.hull
    if h.offsets_file is None and h.lsm1_m is None:
        for name in ("lwl_m", "bwl_m", "tc_m"):
            if getattr(h, name) is None:
                out.append(f"{file}: hull.{name} is missing: required in main-dimension form "
                           "(or give hull.offsets_file, or the LPP outputs lsm1_m, b_eff_m, "
                           "t_eff_m ...)")
        if h.volume_m3 is None and boat.mass.mass_kg is None:
            out.append(f"{file}: hull.volume_m3 is missing: give the canoe-body volume "
                       "(or mass.mass_kg)")
    _hull_checks(boat, err)
    if boat.rig is None:
        out.append(f"{file}: rig is missing: required table [rig] with p_m, e_m, i_m, j_m")
    _stability_checks(boat, err)
    _mass_checks(boat, err)
    _appendage_checks(boat, err)
    _sail_checks(boat, err)
    _movable_checks(boat, err)
    if boat.crew.n_trapeze > 0 and boat.crew.hiking != "trapeze":
        err("crew.n_trapeze", boat.crew.n_trapeze, "needs crew.hiking = 'trapeze'")
    return out


def _hull_checks(boat: Boat, err) -> None:
    h = boat.hull
    if h.lwl_m is not None and h.loa_m is not None and h.loa_m < h.lwl_m:
        err("hull.loa_m", h.loa_m, f"must be at least hull.lwl_m = {h.lwl_m:g} m")
    if h.bwl_m is not None and h.beam_max_m is not None and h.beam_max_m < h.bwl_m:
        err("hull.beam_max_m", h.beam_max_m, f"must be at least hull.bwl_m = {h.bwl_m:g} m")
    if h.tc_m is not None and h.draft_max_m is not None and h.draft_max_m < h.tc_m:
        err("hull.draft_max_m", h.draft_max_m, f"must be at least hull.tc_m = {h.tc_m:g} m")
    if h.lwl_m is not None and h.bwl_m is not None and h.bwl_m > 0.6 * h.lwl_m:
        err("hull.bwl_m", h.bwl_m, f"must be at most 60 % of hull.lwl_m = {h.lwl_m:g} m "
            "(a keelboat is longer than wide: check the units)")
    if h.loa_m is not None and h.beam_max_m is not None and h.beam_max_m > 0.75 * h.loa_m:
        err("hull.beam_max_m", h.beam_max_m, f"must be at most 75 % of hull.loa_m = "
            f"{h.loa_m:g} m (check the units)")
    if h.bwl_m is not None and h.tc_m is not None and h.tc_m > 0.8 * h.bwl_m:
        err("hull.tc_m", h.tc_m, f"must be at most 80 % of hull.bwl_m = {h.bwl_m:g} m (a "
            "canoe body is wider than deep; Tc excludes the keel)")
    if h.bwl_m is not None and h.transom_beam_m > h.bwl_m:
        err("hull.transom_beam_m", h.transom_beam_m, f"must be at most hull.bwl_m = "
            f"{h.bwl_m:g} m")
    if h.tc_m is not None and h.transom_depth_m > h.tc_m:
        err("hull.transom_depth_m", h.transom_depth_m, f"must be at most hull.tc_m = "
            f"{h.tc_m:g} m")
    if h.offsets_file is None and None not in (h.lwl_m, h.bwl_m, h.tc_m):
        box = h.bwl_m * h.tc_m  # type: ignore[operator]
        if h.amax_m2 is not None and h.amax_m2 > box * (1 + 1e-9):
            err("hull.amax_m2", h.amax_m2, f"must be at most hull.bwl_m x hull.tc_m = "
                f"{box:.4g} m^2 (midship coefficient Cm <= 1)")
        elif h.amax_m2 is not None and h.volume_m3 is not None \
                and h.volume_m3 > h.amax_m2 * h.lwl_m * (1 + 1e-9):  # type: ignore[operator]
            err("hull.volume_m3", h.volume_m3, f"must be at most hull.amax_m2 x hull.lwl_m = "
                f"{h.amax_m2 * h.lwl_m:.4g} m^3 (prismatic coefficient Cp <= 1)")
        elif h.volume_m3 is not None and h.volume_m3 > box * h.lwl_m * (1 + 1e-9):  # type: ignore[operator]
            err("hull.volume_m3", h.volume_m3, f"must be at most hull.lwl_m x hull.bwl_m x "
                f"hull.tc_m = {box * h.lwl_m:.4g} m^3 (block coefficient <= 1)")
        elif h.volume_m3 is not None and h.volume_m3 < BLOCK_MIN * box * h.lwl_m:  # type: ignore[operator]
            err("hull.volume_m3", h.volume_m3, f"must be at least {BLOCK_MIN:g} x hull.lwl_m x "
                f"hull.bwl_m x hull.tc_m = {BLOCK_MIN * box * h.lwl_m:.4g} m^3 (a canoe body "
                "fills 20-50 % of its box: check the units)")
    length = h.lwl_m if h.lwl_m is not None else h.lsm1_m
    if length is None:
        return
    for name in ("lcb_m", "lcf_m"):
        v = getattr(h, name)
        if v is not None and not 0.0 < v < length:
            err(f"hull.{name}", v, f"must lie on the waterline, between 0 and hull.lwl_m = "
                f"{length:g} m aft of its forward end")
    if boat.mass.lcg_m is not None and not 0.0 < boat.mass.lcg_m < length:
        err("mass.lcg_m", boat.mass.lcg_m, f"must lie between 0 and the waterline length "
            f"{length:g} m aft of its forward end")


def _stability_checks(boat: Boat, err) -> None:
    s = boat.stability
    gz = s.gz_m
    if gz:
        heels = [p[0] for p in gz]
        if any(b <= a for a, b in zip(heels, heels[1:], strict=False)):
            err("stability.gz_m", [list(p) for p in gz][:3],
                "heel angles must increase strictly")
        if heels[0] < 0 or heels[-1] > 180:
            err("stability.gz_m", heels, "heel angles must lie in 0..180 deg")
        if len(gz) < 2:
            err("stability.gz_m", [list(p) for p in gz], "needs at least two points")
        beam = boat.hull.beam_max_m or boat.hull.bwl_m or boat.hull.b_eff_m or 10.0
        worst = max(abs(p[1]) for p in gz)
        if worst > beam:
            err("stability.gz_m", worst, f"righting arms must be at most the beam ({beam:g} m)")
    if (s.rm25_Nm is None) != (s.rm1_Nm is None) and not gz:
        if s.rm1_Nm is None:
            err("stability.rm25_Nm", s.rm25_Nm, "needs stability.rm1_Nm too")
    if s.rm1_Nm is not None and s.rm25_Nm is not None and not \
            4.0 * s.rm1_Nm <= s.rm25_Nm <= 40.0 * s.rm1_Nm:
        err("stability.rm25_Nm", s.rm25_Nm, f"must be 4 to 40 times stability.rm1_Nm = "
            f"{s.rm1_Nm:g} N m (sin 25 / sin 1 = 24 for a constant metacentric height)")
    disp = _displacement_kg(boat)
    beam = boat.hull.beam_max_m or boat.hull.bwl_m
    if disp is not None and beam is not None:
        for name in ("rm1_Nm", "rm25_Nm"):
            v = getattr(s, name)
            if v is not None and v > disp * 9.80665 * beam:
                err(f"stability.{name}", v, f"must be at most displacement x g x beam = "
                    f"{disp * 9.80665 * beam:.4g} N m (a righting arm longer than the beam)")


def floating_mass_kg(boat: Boat) -> tuple[float, float] | None:
    """(seawater mass of the canoe body and appendages, appendage volume m^3) when the file
    gives ``hull.volume_m3``, else None."""
    if boat.hull.volume_m3 is None:
        return None
    vapp = appendage_volume_m3(boat)
    return RHO_WATER * (boat.hull.volume_m3 + vapp), vapp


def _mass_checks(boat: Boat, err) -> None:
    h = boat.hull
    m = boat.mass.mass_kg
    vapp = appendage_volume_m3(boat)
    fl = floating_mass_kg(boat)
    if m is not None and fl is not None:
        floating = fl[0]
        if not 1.0 / MASS_ERROR_FACTOR <= m / floating <= MASS_ERROR_FACTOR:
            err("mass.mass_kg", m, f"does not float on the hull: hull.volume_m3 = "
                f"{h.volume_m3:g} m^3 plus {vapp:.3g} m^3 of appendages displace "
                f"{floating:.0f} kg of seawater (allowed {floating / MASS_ERROR_FACTOR:.0f} .. "
                f"{floating * MASS_ERROR_FACTOR:.0f} kg: check the units)")
    elif m is not None and h.offsets_file is None and None not in (h.lwl_m, h.bwl_m, h.tc_m):
        box = h.lwl_m * h.bwl_m * h.tc_m  # type: ignore[operator]
        vol = m / RHO_WATER - vapp
        if not BLOCK_MIN * box <= vol <= box:
            err("mass.mass_kg", m, f"the canoe-body volume it implies ({vol:.3g} m^3) must "
                f"fill {100 * BLOCK_MIN:.0f} .. 100 % of hull.lwl_m x hull.bwl_m x hull.tc_m = "
                f"{box:.3g} m^3 (allowed mass {RHO_WATER * (BLOCK_MIN * box + vapp):.0f} .. "
                f"{RHO_WATER * (box + vapp):.0f} kg: check the units)")
    disp = _displacement_kg(boat)
    if disp is None:
        return
    k = boat.keel
    crew = boat.crew.weight_kg or 0.0
    if k is not None and k.ballast_kg is not None and k.ballast_kg + crew >= disp:
        err("keel.ballast_kg", k.ballast_kg, f"the ballast{' and the crew' if crew else ''} "
            f"must weigh less than the whole boat ({disp:.0f} kg in sailing trim)")
    if crew > 0.6 * disp:
        err("crew.weight_kg", crew, f"must be at most 60 % of the displacement ({disp:.0f} kg "
            "in sailing trim, crew included)")
    wb = boat.stability.water_ballast_kg
    if wb > 0.6 * disp:
        err("stability.water_ballast_kg", wb, f"must be at most 60 % of the displacement "
            f"({disp:.0f} kg)")
    r = boat.mass
    if r.r_roll_m is not None and h.beam_max_m is not None and r.r_roll_m > h.beam_max_m:
        err("mass.r_roll_m", r.r_roll_m, f"must be at most hull.beam_max_m = "
            f"{h.beam_max_m:g} m")
    loa = h.loa_m or h.lwl_m
    for name in ("r_pitch_m", "r_yaw_m"):
        v = getattr(r, name)
        if v is not None and loa is not None and v > loa:
            err(f"mass.{name}", v, f"must be at most the length over all ({loa:g} m)")


def _appendage_checks(boat: Boat, err) -> None:
    h = boat.hull
    draft = _draft_m(boat)
    length = h.lwl_m if h.lwl_m is not None else h.lsm1_m
    k = boat.keel
    if k is not None and h.tc_m is not None and h.draft_max_m is not None:
        depth = h.tc_m + k.span_m
        if depth > 1.05 * h.draft_max_m:
            err("keel.span_m", k.span_m, f"hull.tc_m + keel.span_m = {depth:g} m must not "
                f"exceed hull.draft_max_m = {h.draft_max_m:g} m")
    for i, r in enumerate(boat.rudders):
        if draft is not None and r.span_m > 1.2 * draft:
            err(f"rudders[{i}].span_m", r.span_m, f"must be at most 1.2 x the maximum draft "
                f"({draft:g} m)")
        if r.twin and r.lateral_offset_m <= 0:
            err(f"rudders[{i}].lateral_offset_m", r.lateral_offset_m,
                "twin rudders need a lateral offset greater than 0 m")
        beam = h.beam_max_m or h.bwl_m
        if beam is not None and r.lateral_offset_m > 0.6 * beam:
            err(f"rudders[{i}].lateral_offset_m", r.lateral_offset_m, f"must be at most "
                f"0.6 x the beam ({beam:g} m)")
    c = boat.centreboard
    if c is not None and draft is not None and h.tc_m is not None \
            and h.tc_m + c.span_m > 1.5 * max(draft, h.tc_m + (k.span_m if k else 0.0)):
        err("centreboard.span_m", c.span_m, f"must reach at most 1.5 x the maximum draft "
            f"({draft:g} m) below the water")
    if k is not None and k.bulb_length_m > 0:
        if k.bulb_width_m <= 0 or k.bulb_height_m <= 0:
            err("keel.bulb_width_m", k.bulb_width_m,
                "a bulb (bulb_length_m > 0) needs bulb_width_m and bulb_height_m > 0")
        if length is not None and k.bulb_length_m > 0.6 * length:
            err("keel.bulb_length_m", k.bulb_length_m, f"must be at most 60 % of the waterline "
                f"length ({length:g} m)")
    if length is None:
        return
    foils = ([("keel", k)] if k is not None else []) + \
        [(f"rudders[{i}]", r) for i, r in enumerate(boat.rudders)] + \
        ([("centreboard", c)] if c is not None else [])
    for name, f in foils:
        if f.x_root_le_m is not None and not -0.25 * length <= f.x_root_le_m <= 1.3 * length:
            err(f"{name}.x_root_le_m", f.x_root_le_m, f"must lie within the boat: -0.25 .. "
                f"1.3 x the waterline length ({length:g} m) aft of its forward end")
        if f.tip_chord_m > 2.0 * f.root_chord_m:
            err(f"{name}.tip_chord_m", f.tip_chord_m, f"must be at most twice the root chord "
                f"({f.root_chord_m:g} m)")


def _movable_checks(boat: Boat, err) -> None:
    """Canting keel, boards, water ballast and hydrofoils (ORC 3.4-3.5)."""
    h = boat.hull
    k = boat.keel
    disp = _displacement_kg(boat)
    beam = h.beam_max_m or h.bwl_m
    if k is not None and k.max_cant_deg > 0 and not k.ballast_kg:
        err("keel.ballast_kg", k.ballast_kg, "a canting keel (keel.max_cant_deg > 0) needs its "
            "ballast mass (> 0 kg): the cant moves it to windward")
    c = boat.centreboard
    if c is not None and c.kind == "bilgeboards" and c.lateral_offset_m <= 0:
        err("centreboard.lateral_offset_m", c.lateral_offset_m, "bilge boards sit off the "
            "centreline: give a lateral offset > 0 m (0 is a daggerboard: kind = 'daggerboard')")
    if c is not None and c.kind != "bilgeboards" and c.lateral_offset_m > 0:
        err("centreboard.lateral_offset_m", c.lateral_offset_m, f"a {c.kind} is on the "
            "centreline (ORC 3.4.3: lateral position 0); off-centre boards are "
            "kind = 'bilgeboards'")
    if c is not None and beam is not None and c.lateral_offset_m > 0.5 * beam:
        err("centreboard.lateral_offset_m", c.lateral_offset_m, f"must be at most half the "
            f"beam ({0.5 * beam:g} m)")
    w = boat.water_ballast
    if w is not None:
        if boat.stability.water_ballast_kg > 0:
            err("water_ballast.volume_m3", w.volume_m3, "give the water ballast once: either "
                "[water_ballast] or stability.water_ballast_kg, not both")
        mass = w.volume_m3 * w.density_kg_m3
        if disp is not None and mass > 0.6 * disp:
            err("water_ballast.volume_m3", w.volume_m3, f"{mass:.0f} kg of water must be at "
                f"most 60 % of the displacement ({disp:.0f} kg)")
        if beam is not None and w.arm_m is not None and w.arm_m > 0.5 * beam:
            err("water_ballast.arm_m", w.arm_m, f"must be at most half the beam "
                f"({0.5 * beam:g} m): the tank is inside the hull")
        fb = max(h.freeboard_fwd_m, h.freeboard_aft_m)
        if w.vcg_m is not None and w.vcg_m > fb:
            err("water_ballast.vcg_m", w.vcg_m, f"must be at most the freeboard ({fb:g} m): "
                "the tank is inside the hull")
        loa = h.loa_m or h.lwl_m
        if w.lcg_m is not None and loa is not None and not -0.3 * loa <= w.lcg_m <= loa:
            err("water_ballast.lcg_m", w.lcg_m, f"must lie within the hull, -0.3 .. 1 x LOA "
                f"({loa:g} m) aft of the forward end of the waterline")
    f = boat.hydrofoil
    if f is not None:
        ar = f.span_m ** 2 / f.area_m2
        if not 1.0 <= ar <= 40.0:
            err("hydrofoil.span_m", f.span_m, f"aspect ratio span^2 / area = {ar:.3g}: must be "
                "1 .. 40 (check the units of span_m and area_m2)")
        if beam is not None and f.lateral_arm_m > 1.5 * beam:
            err("hydrofoil.lateral_arm_m", f.lateral_arm_m, f"must be at most 1.5 x the beam "
                f"({1.5 * beam:g} m)")
        if disp is not None:
            from yachtsim.forces.constants import G

            v_to = math.sqrt(disp * G / (0.5 * RHO_WATER * f.cl_max * f.area_m2))
            if v_to > 30.0:
                err("hydrofoil.area_m2", f.area_m2, f"the take-off speed (ORC eq. 3.11) "
                    f"would be {v_to / 0.514444:.0f} kn: a foil that lifts the "
                    f"{disp:.0f} kg boat below 58 kn needs at least "
                    f"{disp * G / (0.5 * RHO_WATER * f.cl_max * 900.0):.3g} m^2")
        if boat.stability.dss_area_m2 > 0:
            err("hydrofoil.area_m2", f.area_m2, "a boat has either a DSS foil "
                "(stability.dss_area_m2) or lifting hydrofoils ([hydrofoil]), not both")


def _sail_checks(boat: Boat, err) -> None:
    names: dict[str, str] = {}
    sails = ([("headsails", s) for s in boat.headsails]
             + [("spinnakers", s) for s in boat.spinnakers]
             + [("flying_headsails", s) for s in boat.flying_headsails])
    for kind, s in sails:
        if s.name in names or s.name == "main":
            err(f"{kind}.name", s.name, "sail names must be unique (and not 'main')")
        names[s.name] = kind
    for i, s in enumerate(boat.spinnakers):
        girths = (s.slu_m, s.sfl_m, s.shw_m)
        if s.area_m2 is None and any(g is not None for g in girths) and None in girths:
            missing = [n for n, g in zip(("slu_m", "sfl_m", "shw_m"), girths, strict=True)
                       if g is None]
            err(f"spinnakers[{i}].{missing[0]}", None,
                f"spinnaker {s.name!r} of type {s.type!r} with measured girths needs SLU, "
                "SFL and SHW")
        if s.shw_m is not None and s.sfl_m is not None and s.shw_m < 0.75 * s.sfl_m * 0.5:
            err(f"spinnakers[{i}].shw_m", s.shw_m, "implausibly small against SFL "
                "(SHW must be at least 0.375 SFL)")
    for i, hs in enumerate(boat.headsails):
        if hs.hlp_m > hs.hlu_m:
            err(f"headsails[{i}].hlp_m", hs.hlp_m, f"must not exceed HLU = {hs.hlu_m:g} m")
    rig = boat.rig
    if rig is None:
        return
    if rig.ig_m is not None and rig.ig_m < rig.i_m * 0.5:
        err("rig.ig_m", rig.ig_m, "implausible against rig.i_m (must be at least I/2)")
    h = boat.hull
    length = h.lwl_m if h.lwl_m is not None else h.lsm1_m
    mast = rig.p_m + rig.bas_m + rig.hbi_m
    if length is not None and mast > 3.5 * length:
        err("rig.p_m", rig.p_m, f"the mainsail head ({mast:g} m above the water with BAS and "
            f"HBI) must be at most 3.5 x the waterline length ({length:g} m): check the units")
    if rig.i_m > 1.6 * (rig.p_m + rig.bas_m) + 1.0:
        err("rig.i_m", rig.i_m, f"must be at most 1.6 x (P + BAS) + 1 m = "
            f"{1.6 * (rig.p_m + rig.bas_m) + 1.0:g} m (the foretriangle is below the masthead)")
    e, j = rig.e_m, rig.j_m
    isp = rig.isp_m if rig.isp_m is not None else rig.i_m
    forward = max(j, rig.spl_m or 0.0, rig.tps_m or 0.0)
    forestay = math.hypot(rig.ig_m if rig.ig_m is not None else rig.i_m, j)
    m = boat.mainsail
    for name in ("mhb_m", "muw_m", "mtw_m", "mhw_m", "mqw_m"):
        v = getattr(m, name)
        if v is not None and v > 1.2 * e:
            err(f"mainsail.{name}", v, f"must be at most 1.2 x rig.e_m = {1.2 * e:g} m (a girth "
                "wider than the foot)")
    for i, hs in enumerate(boat.headsails):
        if hs.hlu_m > 1.1 * forestay:
            err(f"headsails[{i}].hlu_m", hs.hlu_m, f"must be at most 1.1 x the forestay "
                f"sqrt(IG^2 + J^2) = {1.1 * forestay:.3g} m")
        if hs.hlp_m > 3.0 * j:
            err(f"headsails[{i}].hlp_m", hs.hlp_m, f"must be at most 3 x rig.j_m = {3 * j:g} m")
        for name in ("hhb_m", "huw_m", "htw_m", "hhw_m", "hqw_m"):
            v = getattr(hs, name)
            if v is not None and v > 1.2 * hs.hlp_m:
                err(f"headsails[{i}].{name}", v, f"must be at most 1.2 x its HLP = "
                    f"{1.2 * hs.hlp_m:.3g} m")
    spin_area_max = 6.0 * isp * forward
    for i, s in enumerate(boat.spinnakers):
        if s.slu_m is not None and s.slu_m > 1.5 * isp:
            err(f"spinnakers[{i}].slu_m", s.slu_m, f"must be at most 1.5 x the spinnaker hoist "
                f"ISP = {1.5 * isp:.3g} m")
        if s.sle_m is not None and s.sle_m > 1.5 * isp:
            err(f"spinnakers[{i}].sle_m", s.sle_m, f"must be at most 1.5 x the spinnaker hoist "
                f"ISP = {1.5 * isp:.3g} m")
        if s.sfl_m is not None and s.sfl_m > 3.5 * forward:
            err(f"spinnakers[{i}].sfl_m", s.sfl_m, f"must be at most 3.5 x max(J, SPL, TPS) = "
                f"{3.5 * forward:.3g} m")
        if s.shw_m is not None and s.sfl_m is not None and s.shw_m > 1.5 * s.sfl_m:
            err(f"spinnakers[{i}].shw_m", s.shw_m, f"must be at most 1.5 x its SFL = "
                f"{1.5 * s.sfl_m:.3g} m")
        if s.area_m2 is not None and s.area_m2 > spin_area_max:
            err(f"spinnakers[{i}].area_m2", s.area_m2, f"must be at most 6 x ISP x max(J, SPL, "
                f"TPS) = {spin_area_max:.4g} m^2 for this rig")
    for i, f in enumerate(boat.flying_headsails):
        reach = max(j, rig.tps_m or 0.0) + (f.tack_m or 0.0)
        luff = 1.3 * math.hypot(isp, reach)
        if f.hlu_m > luff:
            err(f"flying_headsails[{i}].hlu_m", f.hlu_m, f"must be at most 1.3 x the distance "
                f"from the hoist to the tack = {luff:.3g} m")
        for name in ("hlp_m", "hfl_m"):
            v = getattr(f, name)
            if v is not None and v > 3.5 * reach:
                err(f"flying_headsails[{i}].{name}", v, f"must be at most 3.5 x the tack "
                    f"distance max(J, TPS) + tack = {3.5 * reach:.3g} m")
        width = max(f.hfl_m or 0.0, f.hlp_m or 0.0)
        if f.hhw_m is not None and width > 0 and f.hhw_m > 1.2 * width:
            err(f"flying_headsails[{i}].hhw_m", f.hhw_m, f"must be at most 1.2 x its foot or "
                f"LP = {1.2 * width:.3g} m")
        if f.area_m2 is not None and f.area_m2 > spin_area_max:
            err(f"flying_headsails[{i}].area_m2", f.area_m2, f"must be at most 6 x ISP x "
                f"max(J, SPL, TPS) = {spin_area_max:.4g} m^2 for this rig")
    z = boat.mizzen
    if z is not None:
        if z.py_m > 1.2 * rig.p_m:
            err("mizzen.py_m", z.py_m, f"must be at most 1.2 x rig.p_m = {1.2 * rig.p_m:g} m")
        if z.ey_m > 1.5 * e:
            err("mizzen.ey_m", z.ey_m, f"must be at most 1.5 x rig.e_m = {1.5 * e:g} m")
    if length is not None and rig.x_mast_m is not None and \
            not -0.2 * length <= rig.x_mast_m <= length:
        err("rig.x_mast_m", rig.x_mast_m, f"must lie between -0.2 and 1 x the waterline length "
            f"({length:g} m) aft of its forward end")


def warnings_for(boat: Boat, file: str) -> list[str]:
    """Plausible but suspicious values (one line each); the boat is still loaded."""
    out: list[str] = []
    h = boat.hull
    m = boat.mass.mass_kg
    fl = floating_mass_kg(boat)
    if m is not None and fl is not None:
        floating, vapp = fl
        ratio = m / floating
        if abs(ratio - 1.0) > MASS_WARN_FRACTION and \
                1.0 / MASS_ERROR_FACTOR <= ratio <= MASS_ERROR_FACTOR:
            out.append(f"{file}: mass.mass_kg = {m:g}: {100 * (ratio - 1):+.0f} % from the "
                       f"{floating:.0f} kg that hull.volume_m3 = {h.volume_m3:g} m^3 plus "
                       f"{vapp:.3g} m^3 of appendages displace (tolerance "
                       f"{100 * MASS_WARN_FRACTION:.0f} %)")
    disp = _displacement_kg(boat)
    k = boat.keel
    if disp is not None and k is not None and k.ballast_kg is not None:
        if k.ballast_kg > 0.65 * disp and k.ballast_kg + (boat.crew.weight_kg or 0.0) < disp:
            out.append(f"{file}: keel.ballast_kg = {k.ballast_kg:g}: "
                       f"{100 * k.ballast_kg / disp:.0f} % of the displacement (keelboats "
                       "carry 25-55 %)")
        lead = RHO_LEAD * (fin_volume_m3(k) + math.pi / 6.0 * k.bulb_length_m * k.bulb_width_m
                           * k.bulb_height_m)
        if k.ballast_kg > 1.3 * lead:
            out.append(f"{file}: keel.ballast_kg = {k.ballast_kg:g}: heavier than the keel's "
                       f"fin and bulb filled with lead ({lead:.0f} kg)")
    return out
