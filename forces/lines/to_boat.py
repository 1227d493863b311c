"""Offsets file -> boat model: :func:`hull_parameters_from_offsets` for ``forces.boat.derive``.

Flotation of a boat with ``hull.offsets_file`` (first that applies):

1. ``hull.measured_freeboard_fwd_m`` and ``_aft_m``: measurement trim from the freeboards at
   the file's freeboard stations, then the ORC sailing trim (crew, gear, sails: ORC 4.2.2);
2. ``mass.mass_kg``: sailing trim at that displacement (appendages included), free to trim
   with G at ``mass.lcg_m`` (aft of the sailing FP) or, without it, level in the file axes;
3. otherwise the file's z = 0 plane is the sailing waterline.

``stability.vcg_m`` is read as the height of G above the sailing waterline (the boat-file
convention: heights above the design waterline). Boat-file coordinates: x aft of the sailing
FP (forward end of the sailing waterline), z above the sailing waterline.

The full result (strips, GZ curve, LSM ratios, transom data) is available from
:func:`lpp_for_boat` (cached per boat and file modification time).
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
from yachtsim.forces.boat.hull_parameters import HullParameters
from yachtsim.forces.boat.model import Boat
from yachtsim.forces.errors import UserError
from yachtsim.forces.lines.draft import mhsd as mhsd_fn
from yachtsim.forces.lines.lpp import Flotation, LppResult, SailsInput, process
from yachtsim.forces.lines.offsets import read_offsets


def offsets_path(boat: Boat) -> Path:
    path = Path(boat.hull.offsets_file or "")
    if not path.is_absolute() and boat.source_file:
        path = Path(boat.source_file).parent / path
    return path


def sails_input(boat: Boat) -> SailsInput | None:
    """Approximate sail areas for the sail weights of ORC eq. 4.6 (None without a rig)."""
    r = boat.rig
    if r is None:
        return None
    a_main = 0.5 * r.p_m * r.e_m * 1.15
    a_jib = max((0.5 * h.hlu_m * h.hlp_m * 1.05 for h in boat.headsails),
                default=0.5 * r.i_m * r.j_m)
    spins = []
    for s in boat.spinnakers:
        if s.area_m2 is not None:
            spins.append(s.area_m2)
        elif s.slu_m and s.sfl_m and s.shw_m:
            sle = s.sle_m or s.slu_m
            spins.append(0.5 * (s.slu_m + sle) * (s.sfl_m + 4 * s.shw_m) / 6.0 * 1.0)
    hsf = []
    for f in boat.flying_headsails:
        if f.area_m2 is not None:
            hsf.append(f.area_m2)
        else:
            hsf.append(0.5 * f.hlu_m * (f.hlp_m or f.hfl_m or 0.5 * f.hlu_m) * 1.05)
    return SailsInput(a_main_m2=a_main, a_jib_m2=a_jib, a_spin_m2=max(spins, default=0.0),
                      a_hsf_m2=sum(hsf), n_hsf=len(hsf), p_m=r.p_m, bas_m=r.bas_m,
                      hbi_m=r.hbi_m)


_BOAT_FIELDS = {"displacement_kg": "mass.mass_kg", "lcg_m": "mass.lcg_m",
                "vcg_m": "stability.vcg_m", "freeboard_fwd_m": "hull.measured_freeboard_fwd_m",
                "freeboard_aft_m": "hull.measured_freeboard_aft_m",
                "waterline_z_m": "hull.offsets_file (its z = 0 plane)"}


@lru_cache(maxsize=16)
def _cached(boat: Boat, path: str, mtime: float, with_gz: bool) -> LppResult:
    try:
        return _process_boat(boat, path, mtime, with_gz)
    except UserError as err:  # name the boat file's field behind a flotation problem
        off_name = str(path)
        lines = []
        for msg in err.problems:
            for what, field in _BOAT_FIELDS.items():
                head = f"{off_name}: {what} = "
                if msg.startswith(head):
                    msg = f"{boat.source_file}: {field} = {msg[len(head):]} (hull {off_name})"
                    break
            lines.append(msg)
        raise UserError(*lines) from None


def _process_boat(boat: Boat, path: str, mtime: float, with_gz: bool) -> LppResult:
    del mtime
    off = read_offsets(path)
    h = boat.hull
    sails = sails_input(boat)
    vcg = boat.stability.vcg_m
    if h.measured_freeboard_fwd_m is not None or h.measured_freeboard_aft_m is not None:
        if h.measured_freeboard_fwd_m is None or h.measured_freeboard_aft_m is None:
            raise UserError(f"{boat.source_file}: hull.measured_freeboard_fwd_m / _aft_m: "
                            "give both measured freeboards (or neither)")
        fl = Flotation(freeboard_fwd_m=h.measured_freeboard_fwd_m,
                       freeboard_aft_m=h.measured_freeboard_aft_m)
        res = process(off, fl, sails=sails, vcg_m=vcg, vcg_in="sailing", with_gz=with_gz)
    elif boat.mass.mass_kg is not None:
        fl = Flotation(displacement_kg=boat.mass.mass_kg)
        if boat.mass.lcg_m is not None:
            first = process(off, fl, sails=sails, with_gz=False)
            x_fp = first.sailing.hydro.x_fwd_m
            lo, hi = -x_fp, float(first.stripped.x.max()) - x_fp
            if not lo <= boat.mass.lcg_m <= hi:
                raise UserError(f"{boat.source_file}: mass.lcg_m = {boat.mass.lcg_m:g}: must lie "
                                f"on the hull, {lo:.3f} .. {hi:.3f} m aft of FP (hull {path})")
            fl = Flotation(displacement_kg=boat.mass.mass_kg,
                           lcg_m=boat.mass.lcg_m + first.sailing.hydro.x_fwd_m)
        res = process(off, fl, sails=sails, vcg_m=vcg, vcg_in="sailing", with_gz=with_gz)
    else:
        res = process(off, Flotation(waterline_z_m=0.0), sails=sails, vcg_m=vcg,
                      vcg_in="sailing", with_gz=with_gz)
    cb = boat.centreboard
    if cb is not None:
        su = res.sailing
        x_fp = su.hydro.x_fwd_m
        x_cb = (cb.x_root_le_m + x_fp if cb.x_root_le_m is not None else su.hydro.lcb_m) \
            + 0.5 * cb.root_chord_m
        sh = res.stripped
        c = float(su.plane.c(x_cb))
        zroot = cb.z_root_m + c if cb.z_root_m is not None else \
            float(np.interp(x_cb, sh.x, np.where(np.isfinite(sh.canoe.zmin), sh.canoe.zmin,
                                                   c)))
        depth = c - (zroot - cb.span_m)
        md = mhsd_fn(sh, su.plane, res.beam_depth.btr, (x_cb, depth))
        res = dataclasses.replace(res, mhsd=md)
    return res


def lpp_for_boat(boat: Boat, path: str | Path | None = None, with_gz: bool = False
                 ) -> LppResult:
    """The lines-processing result of the boat's offsets file (cached)."""
    p = Path(path) if path is not None else offsets_path(boat)
    try:
        mtime = p.stat().st_mtime
    except FileNotFoundError:
        raise UserError(f"{boat.source_file}: hull.offsets_file = {boat.hull.offsets_file!r}: "
                        f"no such file {p}") from None
    return _cached(boat, str(p), mtime, with_gz)


def hull_parameters_from_offsets(boat: Boat, path: str | Path) -> HullParameters:
    """Every hull parameter of the boat model, from the offsets file (sailing trim)."""
    r = lpp_for_boat(boat, path)
    su = r.sailing.hydro
    x_fp = su.x_fwd_m
    bd = r.beam_depth
    notes = [f"offsets file {Path(path).name} processed by forces.lines"] + list(r.notes)
    tr = r.transom
    return HullParameters(
        source="offsets", loa_m=r.loa_m, lwl_m=su.lwl_m, beam_max_m=r.bmax_m, bwl_m=su.bwl_m,
        tc_m=su.tc_m, draft_max_m=su.tmax_m, volume_m3=su.volume_canoe_m3,
        displacement_kg=r.sailing.displacement_kg, wetted_area_m2=su.wetted_canoe_m2,
        amax_m2=su.ams1_m2, cp=su.cp, cm=su.cm, cwp=su.cwp, awp_m2=su.awp_m2,
        lcb_m=su.lcb_canoe_m - x_fp, lcf_m=su.lcf_m - x_fp, lsm0_m=r.lsm0_m, lsm1_m=r.lsm1_m,
        lsm4_m=r.lsm4_m, lsm6_m=r.lsm6_m, b_eff_m=bd.b_eff_m, t_eff_m=bd.t_eff_m, btr=bd.btr,
        ams1_m2=bd.ams1_m2, ams2_m2=bd.ams2_m2, mhsd_m=r.mhsd.mhsd_m,
        freeboard_fwd_m=r.freeboard_fwd_m, freeboard_aft_m=r.freeboard_aft_m,
        transom_beam_m=tr.beam_wl_m, transom_depth_m=tr.depth_m, notes=tuple(notes),
    )


def righting_arm_curve(boat: Boat) -> tuple[tuple[float, float], ...] | None:
    """GZ (heel_deg, gz_m) 0..180 deg from the offsets and ``stability.vcg_m``, free to trim
    and sink (None without an offsets file or a VCG)."""
    if boat.hull.offsets_file is None or boat.stability.vcg_m is None:
        return None
    r = lpp_for_boat(boat, with_gz=True)
    if r.gz is None:
        return None
    return tuple((float(a), float(b)) for a, b in zip(r.gz.heel_deg, r.gz.gz_m, strict=True)
                 if math.isfinite(b))


def heeled_hull_parameters(boat: Boat, heel_deg) -> dict[str, np.ndarray]:
    """ORC 6.4 heeled hull parameters of a boat with an offsets file (see
    :func:`forces.lines.lpp.heeled_parameters`): arrays over ``heel_deg``."""
    from yachtsim.forces.lines.lpp import heeled_parameters

    return heeled_parameters(lpp_for_boat(boat), heel_deg)
