"""Consistency checks across fields of a boat (run by the loader after type/range checks).

Each check returns one line per problem: file, field, value, what is allowed.
"""

from __future__ import annotations

from yachtsim.forces.boat.model import Boat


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
    if h.lwl_m is not None and h.loa_m is not None and h.loa_m < h.lwl_m:
        err("hull.loa_m", h.loa_m, f"must be at least hull.lwl_m = {h.lwl_m:g} m")
    if h.bwl_m is not None and h.beam_max_m is not None and h.beam_max_m < h.bwl_m:
        err("hull.beam_max_m", h.beam_max_m, f"must be at least hull.bwl_m = {h.bwl_m:g} m")
    if h.tc_m is not None and h.draft_max_m is not None and h.draft_max_m < h.tc_m:
        err("hull.draft_max_m", h.draft_max_m, f"must be at least hull.tc_m = {h.tc_m:g} m")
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
    if boat.rig is None:
        out.append(f"{file}: rig is missing: required table [rig] with p_m, e_m, i_m, j_m")
    gz = boat.stability.gz_m
    if gz:
        heels = [p[0] for p in gz]
        if any(b <= a for a, b in zip(heels, heels[1:], strict=False)):
            err("stability.gz_m", [list(p) for p in gz][:3],
                "heel angles must increase strictly")
        if heels[0] < 0 or heels[-1] > 180:
            err("stability.gz_m", heels, "heel angles must lie in 0..180 deg")
        if len(gz) < 2:
            err("stability.gz_m", [list(p) for p in gz], "needs at least two points")
    if (boat.stability.rm25_Nm is None) != (boat.stability.rm1_Nm is None) and not gz:
        if boat.stability.rm1_Nm is None:
            err("stability.rm25_Nm", boat.stability.rm25_Nm, "needs stability.rm1_Nm too")

    names: dict[str, str] = {}
    sails = (
        [("headsails", s) for s in boat.headsails]
        + [("spinnakers", s) for s in boat.spinnakers]
        + [("flying_headsails", s) for s in boat.flying_headsails]
    )
    for i, (kind, s) in enumerate(sails):
        if s.name in names or s.name == "main":
            err(f"{kind}.name", s.name, "sail names must be unique (and not 'main')")
        names[s.name] = kind
        del i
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
    for i, r in enumerate(boat.rudders):
        if r.twin and r.lateral_offset_m <= 0:
            err(f"rudders[{i}].lateral_offset_m", r.lateral_offset_m,
                "twin rudders need a lateral offset greater than 0 m")
    if boat.keel is not None and boat.keel.bulb_length_m > 0:
        k = boat.keel
        if k.bulb_width_m <= 0 or k.bulb_height_m <= 0:
            err("keel.bulb_width_m", k.bulb_width_m,
                "a bulb (bulb_length_m > 0) needs bulb_width_m and bulb_height_m > 0")
    if boat.crew.n_trapeze > 0 and boat.crew.hiking != "trapeze":
        err("crew.n_trapeze", boat.crew.n_trapeze, "needs crew.hiking = 'trapeze'")
    if boat.rig is not None and boat.rig.ig_m is not None and boat.rig.ig_m < boat.rig.i_m * 0.5:
        err("rig.ig_m", boat.rig.ig_m, "implausible against rig.i_m (must be at least I/2)")
    return out
