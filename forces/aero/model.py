"""Build the aerodynamic model of a boat once: :func:`build_aero` -> :class:`AeroModel`.

The model holds, for every sail set, stacked per-sail arrays (slot axis: mainsail, headsail,
offwind sail, mizzen, mizzen staysail; unused slots dropped) and the coefficient tables on a
common 1-degree AWA grid, so the run-time functions (:mod:`forces.aero.resolution`) are a few
gathers and sums for any batch of (sail set, state) pairs.

Sail sets (ORC 5.2, 7.2):

* ``main+jib``: mainsail and the largest jib/genoa (kind "jib"; reef = RED/2);
* ``main``: mainsail alone when the boat carries no headsail (kind "main");
* ``main+<spinnaker>``: the largest spinnaker of each type (kind "spinnaker");
* ``main+<spinnaker> (flying)``: a spinnaker with measured SHW/SFL < 0.85 also sailed with the
  flying-headsail coefficients at HHW/HLP = SHW/SFL (5.2.5; kind "flying");
* ``main+<flying headsail>``: every headsail set flying (kind "flying");
* ``main+jib (whisker pole)``: with ``rig.config.whisker_pole``, the jib with flying-headsail
  coefficients at its own HHW/HLP (5.2.2, 2022; kind "jib");
* ``jib downwind``: mainsail and 1.064 x the jib area with the asymmetric-on-centreline
  coefficients (5.2.2 "no spinnaker"; kind "downwind", meant for TWA 60-180 deg).

A mizzen (ketch/yawl) joins every set (mainsail L coefficients: the doc gives no mizzen table,
our assumption); a mizzen staysail joins the downwind sets (asymmetric-on-centreline
coefficients, CE 0.45 PY above the sheer: our assumptions).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
from yachtsim.forces import interp
from yachtsim.forces.aero import blanketing as bkf
from yachtsim.forces.aero import sail_geometry as sg
from yachtsim.forces.aero.coefficients import (
    AWA_GRID_DEG,
    SailCoefficients,
    flying_coefficients,
    flying_weight,
    jib_coefficients,
    mainsail_coefficients,
    spinnaker_coefficients,
    table_cell,
)
from yachtsim.forces.aero.collective import kheff_coefficients, kheff_table
from yachtsim.forces.aero.depowering import (
    JIB_KNEE_LPG_OVER_J,
    MIN_JIB_LPG_OVER_J,
    REEF_MIN_FLYING,
    spinnaker_reef_min,
)
from yachtsim.forces.aero.spinnaker_shape import spinnaker_constants
from yachtsim.forces.aero.windage import DEFAULT_RIGGING_WEIGHT_PER_KG, WindageModel, build_windage
from yachtsim.forces.boat.model import Boat
from yachtsim.forces.constants import G
from yachtsim.forces.errors import UserError

SLOTS = ("main", "headsail", "offwind", "mizzen", "mizzen_staysail")
MODE_CONST, MODE_MAIN, MODE_REEF, MODE_JIB = 0, 1, 2, 3
REEF_MIN_JIB_DOWNWIND = 0.85
"""Minimum reef of the "jib downwind" set (not in the doc; the spinnaker rule at default area)."""
LUFF_TAPER_180_DEG = 5.0
"""Simulator lift taper: every sail's lift goes linearly to 0 over the last 5 deg before
180 deg AWA (and from its table's first angle down to 0 deg), so lift, whose direction flips
with the tack, is continuous through a gybe and head to wind. ORC view untouched."""


@dataclass
class _Sail:
    slot: str
    name: str
    coeffs: SailCoefficients
    first_beta: float
    area_m2: float
    z_datum_m: float
    zce_m: float
    x_ce_m: float
    mode: int
    bk_base: np.ndarray
    bk_shape: np.ndarray
    c_const: float = 0.0
    jib: bool = False
    spin: bool = False


@dataclass
class _Set:
    name: str
    kind: str
    sails: list[_Sail]
    reef_min: float
    lpg: tuple[float, float, float] = (1.0, 1.0, 1.0)  # full, knee, min
    has_headsail: float = 0.0
    w_down: float = 0.0
    spi_const: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 0.0)


@dataclass(frozen=True, eq=False)
class AeroModel:
    """Precomputed aerodynamic model of one boat (arrays indexed [set, slot, ...])."""

    boat_name: str
    source_file: str
    sail_sets: tuple[str, ...]
    set_kind: tuple[str, ...]
    reef_min: np.ndarray
    warnings: tuple[str, ...]
    slots: tuple[str, ...]
    twa_min_rad: np.ndarray  # smallest TWA a set is meant for (jib downwind: 60 deg, 5.2.2)
    tab: np.ndarray  # (n, S, 181, 5): cl, cd0, bk_base, bk_shape, cl_body at the grid nodes
    tabc: np.ndarray  # (n, S, 180, 5, 4): their C1 cubics per 1-deg interval (forces.interp)
    kp: np.ndarray
    area_full: np.ndarray
    z_datum: np.ndarray
    zce_full: np.ndarray
    x_ce: np.ndarray
    mode: np.ndarray
    c_const: np.ndarray
    jib_mask: np.ndarray
    spin_mask: np.ndarray
    is_jib_set: np.ndarray
    lpg_full: np.ndarray
    lpg_knee: np.ndarray
    lpg_min: np.ndarray
    hoist_m: np.ndarray
    has_headsail: np.ndarray
    w_down: np.ndarray
    heff_spi_m: np.ndarray
    twist_frac: np.ndarray
    z_ref_m: np.ndarray  # sail-set reference height above the waterline (apparent wind)
    x_ref_m: np.ndarray
    spi_const: np.ndarray  # (n, 4)
    any_spinnaker: bool
    p_m: float
    bas_m: float
    i_m: float
    ig_m: float
    j_m: float
    hbi_m: float
    roach: float
    fractionality: float
    a_fore_m2: float
    x_mast_m: float
    kheff_tab: np.ndarray
    kheff_c: np.ndarray  # (180, 4) C1 cubic of kheff per 1-deg interval
    windage: WindageModel
    info: dict[str, Any] = field(default_factory=dict)

    @cached_property
    def arrays(self) -> AeroArrays:
        """The model flattened for the compiled kernel (:class:`AeroArrays`), built once
        (and again for a copy made with ``dataclasses.replace``)."""
        return aero_arrays(self)

    def sail_set_index(self, name: str) -> int:
        """Index of the sail set called ``name`` (UserError listing the sets if unknown)."""
        try:
            return self.sail_sets.index(name)
        except ValueError:
            raise UserError(f"{self.source_file or self.boat_name}: sail set {name!r}: "
                            f"the boat has {', '.join(self.sail_sets)}") from None

    @property
    def sail_areas_m2(self) -> dict[str, float]:
        """Rated area of every sail in the inventory, by sail name."""
        return {s["name"]: float(s["area_m2"]) for s in self.info.get("sails", [])}

    def inventory(self) -> dict[str, Any]:
        """Sails, areas, CEs, roach, fractionality, overlap, coefficient sets, warnings."""
        return {**self.info, "sail_sets": [
            {"name": n, "kind": kd, "reef_min": float(r), "twa_min_deg": math.degrees(t)}
            for n, kd, r, t in zip(self.sail_sets, self.set_kind, self.reef_min,
                                   self.twa_min_rad, strict=True)],
            "warnings": list(self.warnings)}


def _where(boat: Boat) -> str:
    return boat.source_file or boat.name


def _rm25_kgm(boat: Boat, disp_kg: float | None) -> float | None:
    st = boat.stability
    if st.rm25_Nm is not None:
        return st.rm25_Nm / G
    if disp_kg is not None and st.gz_m:
        h = [p[0] for p in st.gz_m]
        gz = [p[1] for p in st.gz_m]
        return float(np.interp(25.0, h, gz)) * disp_kg
    if st.rm1_Nm is not None:
        return 25.0 * st.rm1_Nm / G
    return None


def _taper_body(cl: np.ndarray, dcl: np.ndarray, first_beta: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """The simulator's luffing taper of a lift table and its slope (per degree): smoothstep
    ramps (C1) from 0 at AWA 0 to 1 at the table's first angle and from 1 at 175 deg to 0 at
    180 deg."""
    b = AWA_GRID_DEG
    if first_beta > 0:
        x = np.clip(b / first_beta, 0.0, 1.0)
        lo, dlo = x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / first_beta
    else:
        lo, dlo = np.ones_like(b), np.zeros_like(b)
    y = np.clip((180.0 - b) / LUFF_TAPER_180_DEG, 0.0, 1.0)
    hi, dhi = y * y * (3.0 - 2.0 * y), -6.0 * y * (1.0 - y) / LUFF_TAPER_180_DEG
    return cl * lo * hi, dcl * lo * hi + cl * (dlo * hi + lo * dhi)


def build_aero(boat: Boat) -> AeroModel:
    """Everything boat-dependent of ORC chapter 5, computed once (see module docstring).

    Raises :class:`UserError` for a rig configuration that Tables 5.2/5.5 rate "error";
    "warning" cells and other notes are in ``AeroModel.warnings``.
    """
    where = _where(boat)
    rig = boat.rig
    if rig is None:
        raise UserError(f"{where}: [rig]: missing; the aerodynamic model needs P, E, I, J")
    warnings: list[str] = []
    cfg = rig.config
    # ---- hull numbers used here -----------------------------------------------------
    lsm1 = loa = lwl = beam = disp = None
    n_crew = 6.0
    try:
        from yachtsim.forces.boat.derive import default_crew_weight_kg, hull_parameters

        hp = hull_parameters(boat)
        loa, lwl, beam, disp, lsm1 = hp.loa_m, hp.lwl_m, hp.beam_max_m, hp.displacement_kg, \
            hp.lsm1_m
        light = disp - default_crew_weight_kg(hp.lsm0_m, disp)
        n_crew = default_crew_weight_kg(hp.lsm0_m, light) / boat.crew.body_weight_kg
    except (UserError, AssertionError, ValueError, ZeroDivisionError) as exc:
        warnings.append(f"{where}: hull parameters unavailable ({exc}); windage uses LOA = "
                        "1.5 J x 2, and no MDL limit")
    p, e, bas, i_m, j = rig.p_m, rig.e_m, rig.bas_m, rig.i_m, rig.j_m
    ig = rig.ig_m if rig.ig_m is not None else i_m
    isp = rig.isp_m if rig.isp_m is not None else i_m
    spl = rig.spl_m if rig.spl_m is not None else j
    tps = rig.tps_m if rig.tps_m is not None else j
    hbi = rig.hbi_m
    loa = loa if loa is not None else 3.0 * j
    lwl = lwl if lwl is not None else 0.9 * loa
    beam = beam if beam is not None else loa / 3.3
    lsm1 = lsm1 if lsm1 is not None else lwl
    x_bow = -0.6 * max(loa - lwl, 0.0)
    x_mast = rig.x_mast_m if rig.x_mast_m is not None else x_bow + j
    frac_rig = i_m / (p + bas)
    mdl1, mdt1 = rig.mdl1_m, rig.mdt1_m
    mdl2 = rig.mdl2_m if rig.mdl2_m is not None else mdl1
    mdt2 = rig.mdt2_m if rig.mdt2_m is not None else mdt1
    # ---- MDL limit (5.30) ---------------------------------------------------------------
    rm25 = _rm25_kgm(boat, disp)
    mdl_excess = 0.0
    mdl_lim = None
    if rm25 is not None and rm25 > 0:
        mdl_lim = sg.mdl_max_m(ig, rm25)
        if mdl1 > mdl_lim:
            mdl_excess = mdl1 - mdl_lim
            warnings.append(f"{where}: rig.mdl1_m = {mdl1:.3f} exceeds MDL_max = {mdl_lim:.3f}"
                            " (ORC eq. 5.30): the excess is added to the mainsail girths")
            mdl1 = mdl_lim
            mdl2 = min(mdl2, mdl_lim)
    # ---- mainsail -------------------------------------------------------------------------
    ms = boat.mainsail
    main = sg.mainsail_geometry(
        p, e, ms.mhb_m, (ms.mqw_m, ms.mhw_m, ms.mtw_m, ms.muw_m), ms.boom_depth_m,
        hounds_above_boom_m=(ig - bas) if ig < p + bas else None,
        mast_d_m=(0.5 * (mdl1 + mdt1), 0.5 * (mdl2 + mdt2)), mdl_excess_m=mdl_excess)
    m_letter, m_cell, m_warn, m_err = table_cell(cfg, "main")
    j_letter, j_cell, j_warn, j_err = table_cell(cfg, "jib")
    errs = [x for x in (m_err, j_err if boat.headsails else None) if x]
    if errs:
        raise UserError(*(f"{where}: {x}" for x in errs))
    warnings += [f"{where}: {x}" for x in (m_warn, j_warn if boat.headsails else None) if x]
    main_c = mainsail_coefficients(m_letter, frac_rig, cfg.low_tech_sails)
    main_x = x_mast + 0.5 * mdl1 + main.x_ce_from_mast_m
    ones, zeros = bkf.ones(), np.zeros_like(AWA_GRID_DEG)

    def main_sail(c_const: float = 0.0) -> _Sail:
        return _Sail("main", "mainsail", main_c, 0.0, main.area_m2, bas, main.ceh_m, main_x,
                     MODE_MAIN, ones, bkf.main_shape(), c_const=c_const)

    tf = 0.16 * (main.ceh_m - 0.024 * p) / p + 0.94
    heff_spi = p * tf + bas + hbi
    ehm = max(p * tf + bas, i_m, isp)
    # ---- mizzen ---------------------------------------------------------------------------
    miz = boat.mizzen
    miz_geo = None
    if miz is not None:
        miz_geo = sg.mainsail_geometry(miz.py_m, miz.ey_m, 0.1, (None, None, None, None))
        tfy = 0.16 * (miz_geo.ceh_m - 0.024 * miz.py_m) / miz.py_m + 0.94
        heff_spi = max(heff_spi, miz.py_m * tfy + hbi)
        x_miz = miz.x_mast_m if miz.x_mast_m is not None else x_bow + 0.85 * loa
        miz_c = mainsail_coefficients("L", frac_rig, cfg.low_tech_sails, mizzen=True)
        warnings.append(f"{where}: [mizzen]: ORC chapter 5 gives no mizzen coefficients; the "
                        "mainsail L set (Table 5.1) is used")

    def extras(downwind: bool) -> list[_Sail]:
        out: list[_Sail] = []
        if miz is None or miz_geo is None:
            return out
        mode = MODE_REEF if downwind else MODE_CONST
        out.append(_Sail("mizzen", "mizzen", miz_c, 0.0, miz_geo.area_m2, miz.bay_m,
                         miz_geo.ceh_m, x_miz + miz_geo.x_ce_from_mast_m, mode, ones, zeros))
        if downwind and miz.staysail_area_m2 > 0:
            f_ys = miz_geo.area_m2 / (1.16 * miz.staysail_area_m2)
            out.append(_Sail("mizzen_staysail", "mizzen staysail",
                             spinnaker_coefficients("asymmetric_centreline"), 28.0,
                             miz.staysail_area_m2, 0.0, 0.45 * miz.py_m,
                             0.5 * (x_mast + x_miz), MODE_REEF, bkf.mizzen_staysail_base(),
                             bkf.mizzen_staysail_shape(), c_const=f_ys))
        return out

    f_m = (1.16 * miz.staysail_area_m2 / main.area_m2) if miz is not None else 0.0
    sets: list[_Set] = []
    info_sails: list[dict[str, Any]] = [{
        "name": "mainsail", "type": "mainsail", "area_m2": main.area_m2,
        "area_trapezoids_m2": main.area_trapezoids_m2, "boom_penalty_m2": main.boom_penalty_m2,
        "mast_shadow_m2": main.mast_shadow_m2, "ceh_m": main.ceh_m, "ceh_over_p": main.ceh_m / p,
        "ce_height_above_water_m": hbi + bas + main.ceh_m, "x_ce_m": main_x, "roach": main.roach,
        "girths_m": dict(zip(("mqw", "mhw", "mtw", "muw", "mhb"), main.girths_m, strict=True)),
        "girth_heights_m": dict(zip(("mqwh", "mhwh", "mtwh", "muwh"), main.heights_m,
                                    strict=True)),
        "default_girths": main.default_girths, "coefficients": main_c.label,
        "table_5_2_cell": m_cell}]
    if miz is not None and miz_geo is not None:
        info_sails.append({
            "name": "mizzen", "type": "mizzen", "area_m2": miz_geo.area_m2, "ceh_m": miz_geo.ceh_m,
            "ce_height_above_water_m": hbi + miz.bay_m + miz_geo.ceh_m,
            "x_ce_m": x_miz + miz_geo.x_ce_from_mast_m, "roach": miz_geo.roach,
            "coefficients": miz_c.label})
        if miz.staysail_area_m2 > 0:
            info_sails.append({
                "name": "mizzen staysail", "type": "mizzen_staysail",
                "area_m2": miz.staysail_area_m2, "ceh_m": 0.45 * miz.py_m,
                "ce_height_above_water_m": hbi + 0.45 * miz.py_m, "x_ce_m": 0.5 * (x_mast + x_miz),
                "coefficients": "asymmetric spinnaker on centreline (Table 5.7), assumed"})
    # ---- jib --------------------------------------------------------------------------------
    luff_angle = math.atan2(j, ig)
    x_tack = x_mast - j
    jib = None
    if boat.headsails:
        geos = [sg.headsail_geometry(h.name, h.hlu_m, h.hlp_m, h.hhb_m,
                                     (h.hqw_m, h.hhw_m, h.htw_m, h.huw_m), luff_angle)
                for h in boat.headsails]
        ij = int(np.argmax([g.area_m2 for g in geos]))
        jib, hs = geos[ij], boat.headsails[ij]
        furl = hs.roller_furling if hs.roller_furling is not None else cfg.roller_furling
        furl_applies = furl and jib.hlp_m > 1.10 * j and len(boat.headsails) == 1
        jib_c = jib_coefficients(j_letter, frac_rig, furl_applies, cfg.low_tech_sails)
        lpg_full = jib.hlp_m
        lpg_min = min(MIN_JIB_LPG_OVER_J * j, lpg_full)
        lpg_knee = max(min(JIB_KNEE_LPG_OVER_J * j, lpg_full), lpg_min)
        jx = x_tack + jib.x_ce_from_tack_m
        jib_sail = _Sail("headsail", jib.name, jib_c, 7.0, jib.area_m2, 0.0, jib.ceh_m, jx,
                         MODE_JIB, ones, bkf.jib_shape(), jib=True)
        sets.append(_Set("main+jib", "jib", [main_sail(), jib_sail, *extras(False)], 0.0,
                         (lpg_full, lpg_knee, lpg_min), 1.0, 0.0))
        for g, h in zip(geos, boat.headsails, strict=True):
            info_sails.append({
                "name": g.name, "type": "jib", "area_m2": g.area_m2, "ceh_m": g.ceh_m,
                "ce_height_above_water_m": hbi + g.ceh_m, "x_ce_m": x_tack + g.x_ce_from_tack_m,
                "hlu_m": g.hlu_m, "lpg_m": g.hlp_m, "overlap": g.hlp_m / j,
                "hhw_over_hlp": g.ratio_hhw_hlp, "rated": g is jib,
                "coefficients": jib_c.label if g is jib else "",
                "table_5_5_cell": j_cell, "roller_furling": bool(
                    h.roller_furling if h.roller_furling is not None else cfg.roller_furling)})
        if cfg.whisker_pole:
            wc = flying_coefficients(jib.ratio_hhw_hlp, hs.battens)
            ws = _Sail("headsail", jib.name + " (whisker pole)", wc, 7.0, jib.area_m2, 0.0,
                       jib.ceh_m, jx, MODE_JIB, ones, bkf.jib_shape(), jib=True)
            sets.append(_Set("main+jib (whisker pole)", "jib", [main_sail(), ws,
                                                                *extras(False)], 0.0,
                             (lpg_full, lpg_knee, lpg_min), 1.0,
                             flying_weight(jib.ratio_hhw_hlp)))
    else:
        sets.append(_Set("main", "main", [main_sail(), *extras(False)], 0.1))
    # ---- spinnakers: the largest of each type ------------------------------------------------
    spi_by_type: dict[str, tuple[float, Any, dict[str, Any]]] = {}
    for s in boat.spinnakers:
        sym = s.type == "symmetric"
        pole = s.type != "asymmetric_centreline"
        d_sl, d_sfl, d_shw, d_area = sg.default_spinnaker(isp, j, spl, tps, sym)
        ratio = None
        if s.slu_m is not None and s.sfl_m is not None and s.shw_m is not None:
            sle = s.sle_m if s.sle_m is not None else s.slu_m
            meas = sg.spinnaker_area(0.5 * (s.slu_m + sle), s.sfl_m, s.shw_m)
            sfl = s.sfl_m
            ratio = s.shw_m / s.sfl_m
        elif s.area_m2 is not None:
            meas, sfl = s.area_m2, d_sfl
        else:
            meas, sfl = d_area, d_sfl
        rated = max(meas, d_area)
        reach = spl if pole else tps
        d = {"name": s.name, "type": s.type, "area_measured_m2": meas, "area_default_m2": d_area,
             "area_m2": rated, "ceh_m": sg.SPINNAKER_CEH_FRACTION * isp,
             "ce_height_above_water_m": hbi + sg.SPINNAKER_CEH_FRACTION * isp,
             "x_ce_m": x_mast + (sfl - 2.0 * reach) / 3.0, "shw_over_sfl": ratio,
             "reef_min": spinnaker_reef_min(rated, d_area), "sfl_m": sfl, "pole": pole}
        if s.type not in spi_by_type or rated > spi_by_type[s.type][0]:
            spi_by_type[s.type] = (rated, s, d)
        info_sails.append({**d, "rated": False})
    for _t, (rated, s, d) in spi_by_type.items():
        for row in info_sails:
            if row.get("name") == s.name and row.get("type") == s.type:
                row["rated"] = True
        c = spinnaker_coefficients(s.type)
        for row in info_sails:
            if row.get("name") == s.name:
                row["coefficients"] = c.label
        sc = spinnaker_constants(rated, d["pole"], isp, spl, tps, lsm1, p, bas)
        sp = _Sail("offwind", s.name, c, 28.0, rated, 0.0, d["ceh_m"], d["x_ce_m"], MODE_REEF,
                   ones, zeros, spin=True)
        sets.append(_Set(f"main+{s.name}", "spinnaker",
                         [main_sail(f_m), sp, *extras(True)], d["reef_min"], w_down=1.0,
                         spi_const=(sc.area_m2, sc.ref_lo_m2, sc.ref_hi_m2, sc.power_k)))
        if d["shw_over_sfl"] is not None and d["shw_over_sfl"] < 0.85:
            r = d["shw_over_sfl"]
            wgt = flying_weight(r)
            fc = flying_coefficients(r, False)
            fs = _Sail("offwind", s.name + " (flying)", fc, 7.0, rated, 0.0, d["ceh_m"],
                       d["x_ce_m"], MODE_REEF, ones, zeros)
            sets.append(_Set(f"main+{s.name} (flying)", "flying",
                             [main_sail(f_m), fs, *extras(True)], REEF_MIN_FLYING,
                             (d["sfl_m"], d["sfl_m"], d["sfl_m"]), 1.0, wgt))
    # ---- flying headsails --------------------------------------------------------------------
    for fh in boat.flying_headsails:
        tack = fh.tack_m if fh.tack_m is not None else 0.0
        notes = []
        if fh.hlp_m is not None:
            hlp = fh.hlp_m
            if fh.hhw_m is not None:
                ratio = fh.hhw_m / hlp
            else:
                ratio = 0.625
                notes.append("HHW not given: HHW/HLP = 0.625 assumed")
            meas = sg.headsail_area(fh.hlu_m, hlp, *sg.flying_virtual_girths(hlp, ratio),
                                    k_lp=1.4444444)
            if fh.area_m2 is not None:
                meas = fh.area_m2
        elif fh.hfl_m is not None and fh.hhw_m is not None:
            ratio = fh.hhw_m / fh.hfl_m
            meas = sg.legacy_code_zero_area(fh.hlu_m, fh.hlu_m, fh.hfl_m, fh.hhw_m)
            if fh.area_m2 is not None:
                meas = fh.area_m2
            hlp = sg.flying_hlp_from_area(meas, fh.hlu_m, ratio)
            notes.append("legacy code-zero conversion (ORC 5.2.5, 2013-2014)")
        elif fh.area_m2 is not None:
            ratio = 0.625
            meas = fh.area_m2
            hlp = sg.flying_hlp_from_area(meas, fh.hlu_m, ratio)
            notes.append("only the area given: HHW/HLP = 0.625 assumed")
        else:
            raise UserError(f"{where}: flying_headsails {fh.name!r}: give hlp_m (and hhw_m), "
                            "or hfl_m and hhw_m (legacy code zero), or area_m2")
        d_area = sg.flying_default_area(isp, tps, ratio)
        rated = max(meas, d_area)
        ang = math.atan2(j + tack, isp)
        g = sg.headsail_geometry(fh.name, fh.hlu_m, hlp, 0.05 * hlp,
                                 sg.flying_virtual_girths(hlp, ratio)[:4], ang, 1.4444444)
        wgt = flying_weight(ratio)
        ceh = (1 - wgt) * g.ceh_m + wgt * sg.SPINNAKER_CEH_FRACTION * isp
        foot = fh.hfl_m if fh.hfl_m is not None else hlp
        x_j = x_tack - tack + g.x_ce_from_tack_m
        x_s = x_mast + (foot - 2.0 * (j + tack)) / 3.0
        xce = (1 - wgt) * x_j + wgt * x_s
        fc = flying_coefficients(ratio, fh.battens)
        info_sails.append({"name": fh.name, "type": "flying_headsail", "area_measured_m2": meas,
                           "area_default_m2": d_area, "area_m2": rated, "hhw_over_hlp": ratio,
                           "hlp_m": hlp, "ceh_m": ceh, "ce_height_above_water_m": hbi + ceh,
                           "x_ce_m": xce, "coefficients": fc.label, "rated": True,
                           "notes": notes})
        warnings += [f"{where}: flying_headsails {fh.name!r}: {n}" for n in notes
                     if "assumed" in n]
        fs = _Sail("offwind", fh.name, fc, 7.0, rated, 0.0, ceh, xce, MODE_REEF, ones, zeros)
        sets.append(_Set(f"main+{fh.name}", "flying", [main_sail(f_m), fs, *extras(True)],
                         REEF_MIN_FLYING, (hlp, hlp, hlp), 1.0, wgt))
    # ---- jib downwind ------------------------------------------------------------------------
    if jib is not None:
        c = spinnaker_coefficients("asymmetric_centreline")
        jd = _Sail("headsail", "jib downwind", dataclasses.replace(
                   c, label="jib downwind: asymmetric on centreline (Table 5.7), 1.064 x jib "
                   "area"),
                   28.0, 1.064 * jib.area_m2, 0.0, jib.ceh_m, x_tack + jib.x_ce_from_tack_m,
                   MODE_REEF, ones, zeros)
        sets.append(_Set("jib downwind", "downwind", [main_sail(f_m), jd, *extras(True)],
                         REEF_MIN_JIB_DOWNWIND, w_down=1.0))
    # ---- windage ----------------------------------------------------------------------------
    wt = rig.rigging_weight_kg
    if wt is None:
        wt = DEFAULT_RIGGING_WEIGHT_PER_KG * (disp if disp is not None else 1000.0)
    windage = build_windage(
        loa=loa, lwl=lwl, beam=beam, fb_fwd=boat.hull.freeboard_fwd_m,
        fb_aft=boat.hull.freeboard_aft_m, x_bow=x_bow, x_mast=x_mast, hbi=hbi, ehm=ehm,
        i_m=i_m, mdt=0.5 * (mdt1 + mdt2), mdl=0.5 * (mdl1 + mdl2), rigging_weight_kg=wt,
        non_round=rig.rigging_non_round, spreaders=cfg.spreaders, n_crew=n_crew)
    return _assemble(boat, sets, warnings, windage, info_sails, p=p, bas=bas, i_m=i_m, ig=ig,
                     j=j, hbi=hbi, roach=main.roach, frac=frac_rig, a_fore=0.5 * ig * j,
                     x_mast=x_mast, heff_spi=heff_spi, extra={
                         "fractionality": frac_rig, "overlap": (jib.hlp_m / j) if jib else 0.0,
                         "roach": main.roach, "mdl_max_m": mdl_lim, "ehm_m": ehm,
                         "heff_height_max_spi_m": heff_spi, "x_mast_m": x_mast,
                         "windage": windage.info})


def _assemble(boat: Boat, sets: list[_Set], warnings: list[str], windage: WindageModel,
              info_sails: list[dict[str, Any]], *, p: float, bas: float, i_m: float, ig: float,
              j: float, hbi: float, roach: float, frac: float, a_fore: float, x_mast: float,
              heff_spi: float, extra: dict[str, Any]) -> AeroModel:
    used = [s for s in SLOTS if any(sl.slot == s for st in sets for sl in st.sails)]
    n, ns, ng = len(sets), len(used), AWA_GRID_DEG.size
    tab = np.zeros((n, ns, ng, 5))
    dtab = np.zeros((n, ns, ng, 5))  # slopes per degree (C1 tables, forces.interp)
    tab[..., 1] = 1.0  # drag of empty slots (area 0): keeps the CE weights positive
    tab[..., 2] = 1.0
    arr = {k: np.zeros((n, ns)) for k in ("kp", "area", "zd", "zce", "x", "c", "jm", "sm")}
    mode = np.zeros((n, ns), dtype=np.intp)
    for a, st in enumerate(sets):
        for sl in st.sails:
            b = used.index(sl.slot)
            c = sl.coeffs
            tab[a, b, :, 0], dtab[a, b, :, 0] = c.cl, c.dcl
            tab[a, b, :, 1], dtab[a, b, :, 1] = c.cd0, c.dcd0
            # blanketing: the doc's formulas sampled at the nodes (their kinks rounded
            # within one degree by central-difference slopes)
            tab[a, b, :, 2] = sl.bk_base
            dtab[a, b, :, 2] = interp.slopes_central(AWA_GRID_DEG, sl.bk_base)
            tab[a, b, :, 3] = sl.bk_shape
            dtab[a, b, :, 3] = interp.slopes_central(AWA_GRID_DEG, sl.bk_shape)
            tab[a, b, :, 4], dtab[a, b, :, 4] = _taper_body(c.cl, c.dcl, sl.first_beta)
            for key, val in (("kp", c.kp), ("area", sl.area_m2), ("zd", sl.z_datum_m),
                             ("zce", sl.zce_m), ("x", sl.x_ce_m), ("c", sl.c_const),
                             ("jm", float(sl.jib)), ("sm", float(sl.spin))):
                arr[key][a, b] = val
            mode[a, b] = sl.mode
    area = arr["area"]
    z_ref = hbi + (area * (arr["zd"] + arr["zce"])).sum(1) / area.sum(1)
    x_ref = (area * arr["x"]).sum(1) / area.sum(1)
    f = np.array
    info = {"boat": boat.name, "sails": info_sails, **extra}
    model = AeroModel(
        boat_name=boat.name, source_file=boat.source_file,
        sail_sets=tuple(s.name for s in sets), set_kind=tuple(s.kind for s in sets),
        reef_min=f([s.reef_min for s in sets]), warnings=tuple(warnings), slots=tuple(used),
        twa_min_rad=f([math.radians(60.0) if s.kind == "downwind" else 0.0 for s in sets]),
        tab=tab, tabc=np.ascontiguousarray(np.moveaxis(interp.hermite_coefficients(
            AWA_GRID_DEG, np.moveaxis(tab, 2, 0), np.moveaxis(dtab, 2, 0)), 0, 2)),
        kp=arr["kp"], area_full=area, z_datum=arr["zd"], zce_full=arr["zce"],
        x_ce=arr["x"], mode=mode, c_const=arr["c"], jib_mask=arr["jm"], spin_mask=arr["sm"],
        is_jib_set=f([s.kind == "jib" for s in sets]),
        lpg_full=f([s.lpg[0] for s in sets]), lpg_knee=f([s.lpg[1] for s in sets]),
        lpg_min=f([s.lpg[2] for s in sets]),
        hoist_m=f([i_m for _ in sets]), has_headsail=f([s.has_headsail for s in sets]),
        w_down=f([s.w_down for s in sets]), heff_spi_m=f([heff_spi for _ in sets]),
        twist_frac=f([min(frac, 1.0) for _ in sets]), z_ref_m=z_ref, x_ref_m=x_ref,
        spi_const=f([s.spi_const for s in sets]),
        any_spinnaker=bool(arr["sm"].any()), p_m=p, bas_m=bas, i_m=i_m, ig_m=ig, j_m=j,
        hbi_m=hbi, roach=roach, fractionality=frac, a_fore_m2=a_fore, x_mast_m=x_mast,
        kheff_tab=kheff_table(), kheff_c=kheff_coefficients(), windage=windage, info=info)
    _ = model.arrays  # flattened once, at build time
    return model


class AeroArrays(NamedTuple):
    """The model flattened into arrays for the compiled kernel (``forces.jit``): columns as
    ``forces.aero.collective.SLOT_COLS`` / ``SET_COLS`` / ``GLOB_COLS``; ``windage`` as
    :func:`forces.aero.windage.windage_rows`; f_cdmult as a :func:`forces.interp.cubic1`."""

    tabc: np.ndarray  # (n, S, 180, 5, 4)
    slot: np.ndarray  # (n, S, 9)
    sets: np.ndarray  # (n, 16)
    glob: np.ndarray  # (8,)
    kheff_c: np.ndarray  # (180, 4)
    fcd_knots: np.ndarray
    fcd_coef: np.ndarray
    windage: np.ndarray  # (K, 11)


def aero_arrays(m: AeroModel) -> AeroArrays:
    """:class:`AeroArrays` of a model (built once by :func:`build_aero`)."""
    from yachtsim.forces.aero.collective import F_CDMULT_CURVE
    from yachtsim.forces.aero.windage import windage_rows

    slot = np.stack([m.area_full, m.kp, m.z_datum, m.zce_full, m.x_ce, m.mode.astype(float),
                     m.c_const, m.jib_mask, m.spin_mask], axis=-1)
    sets = np.concatenate([np.stack([m.is_jib_set.astype(float), m.reef_min, m.lpg_full,
                                     m.lpg_knee, m.lpg_min, m.hoist_m, m.has_headsail,
                                     m.w_down, m.heff_spi_m, m.twist_frac, m.z_ref_m,
                                     m.x_ref_m], axis=1), m.spi_const], axis=1)
    glob = np.array([m.a_fore_m2, m.p_m, m.bas_m, m.j_m, m.roach, m.hbi_m, m.ig_m,
                     float(m.any_spinnaker)])
    kn, co, _lo, _hi = interp.cubic_arrays(F_CDMULT_CURVE)

    def c(a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a, dtype=float)

    return AeroArrays(c(m.tabc), c(slot), c(sets), c(glob), c(m.kheff_c), kn, co,
                      windage_rows(m.windage))


__all__ = ["AeroArrays", "AeroModel", "aero_arrays", "build_aero"]
