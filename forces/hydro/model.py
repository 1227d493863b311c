"""The hydrodynamic model: :func:`build_hydro` (once per boat) and :func:`resistance_orc` (ORC
chapter 6, the VPP view); the 6-DOF body forces for the simulator are
:func:`forces.hydro.body.hydro_forces_body`.

See ``docs/hydro.md`` for the API, every formula and every deviation from ORC.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from yachtsim.forces import interp
from yachtsim.forces.boat.derive import HullParameters, crew_weight_kg, hull_parameters
from yachtsim.forces.boat.model import Boat, Foil
from yachtsim.forces.constants import NU_WATER, RHO_WATER, G
from yachtsim.forces.errors import UserError
from yachtsim.forces.hydro import dsyhs, induced, propeller, residuary, transom, viscous, waves
from yachtsim.forces.hydro import heel as heel_drag
from yachtsim.forces.hydro.added_mass import CanoeAddedMass, canoe_added_mass
from yachtsim.forces.hydro.body import HydroArrays, hydro_arrays
from yachtsim.forces.stability.righting import StabilityModel, build_stability

FN_STEP = 0.0025
FN_GRID = np.arange(0, 1001) * FN_STEP  # 0 .. 2.5, uniform (fast lookup)
HEEL_STEP_DEG = 5.0
HEEL_GRID_DEG = np.linspace(0.0, 90.0, 19)

COMPONENTS = ("viscous_canoe", "viscous_keel", "viscous_bulb", "viscous_rudder",
              "viscous_centreboard", "viscous_dss", "viscous_lift", "trim_tab", "propeller",
              "residuary_canoe", "residuary_heel", "residuary_appendages", "induced_hull",
              "induced_appendages", "transom", "rail_under", "waves")

SEA_STATES = ("orc", "flat")
"""Sea states: "orc" = the ORC VPP's added resistance in waves (ORC 6.8, the wave energy of
its TWS baselines); "flat" = flat water (that component off, everything else unchanged)."""

RR_METHODS = ("orc", "dsyhs2008", "dsyhs1998")

# channels of HydroModel.fn_curves (one C1 evaluation gives all of them)
FN_CHANNELS = ("rr_up", "rr_down", "rr_app", "drr20", "transom_imm", "length_composite")

# element groups of the appendage strips (ORC view)
G_KEEL, G_BULB, G_RUDDER, G_BOARD = 0, 1, 2, 3


@dataclass(frozen=True)
class HydroModel:
    """Everything boat-dependent, precomputed by :func:`build_hydro` (SI units)."""

    name: str
    hp: HullParameters
    stability: StabilityModel
    rr_method: str
    rho: float
    nu: float
    # canoe body
    lsm1_m: float
    wsa_m2: float
    wsa_heel_rad: np.ndarray
    wsa_heel_factor: np.ndarray
    fn_grid: np.ndarray
    rr_up_n: np.ndarray  # canoe RR on fn_grid, upwind (material length factor)
    rr_down_n: np.ndarray
    rr_app_n: np.ndarray  # appendage RR
    drr20_n: np.ndarray  # heeled RR change at 20 deg
    transom_imm_m: np.ndarray  # transom immersion on fn_grid
    transom_beam_m: float
    length_composite_m: np.ndarray  # L (Table 6.1) on fn_grid, downwind
    # appendage strips (ORC view): chord, kf, wetted, group, long-keel canoe-cf flag,
    # immersion element index
    strip_chord_m: np.ndarray
    strip_kf: np.ndarray
    strip_wetted_m2: np.ndarray
    strip_group: np.ndarray
    strip_canoe_cf: np.ndarray
    strip_elem: np.ndarray
    elem_root_depth_m: np.ndarray  # immersion of each element at heel
    elem_lat_m: np.ndarray
    elem_incl_rad: np.ndarray
    elem_span_m: np.ndarray
    elem_orc_count: np.ndarray  # 1: counted in the ORC view, 0: windward bilge board
    centreboard_area_m2: float
    centreboard_formula: bool  # ORC eq. 6.10 (centreboard) vs strips (dagger/bilge)
    keel_area_m2: float
    keel_wetted_m2: float
    rudder_area_m2: float  # physical, all blades
    trim_tab: bool
    pipa_m2: float
    dss_area_m2: float
    # induced (ORC view)
    slope_hull_m2: float  # d(CL A)/d leeway, hull
    slope_keel_m2: float
    slope_rudder_m2: float  # physical area; x rudder_area_factor(heel)
    slope_board_m2: float
    bwl_over_tc: float
    hull_asym: bool
    te_hull_m: float
    te_app_m: float  # MHSD (canting rules applied)
    z_keel_root_m: float
    trough_weight: float
    use_funsteady: bool
    lvr: float
    # waves
    raw_length_m: float
    raw_shape: float
    raw_energy_row: np.ndarray  # f(Vt) at RAW_TWS_KN for this boat's length
    gyr: float
    kyy_m: float
    # body model (stacked lifting surfaces: 0 hull, 1 keel, then boards, rudders)
    foil_names: tuple[str, ...]
    foil_root_m: np.ndarray  # (nf, 3) boat coordinates: x aft of FP, y stbd, z above WL
    foil_span_dir: np.ndarray  # (nf, 3) body frame unit span direction (root -> tip)
    foil_normal: np.ndarray  # (nf, 3) body frame unit normal (lift basis)
    foil_span_m: np.ndarray
    foil_cp_x_m: np.ndarray  # CP longitudinal offset from root point (aft +)
    foil_area_m2: np.ndarray
    foil_slope: np.ndarray  # per rad, CL basis
    foil_cd0: np.ndarray
    foil_stall: np.ndarray
    foil_width: np.ndarray
    foil_cd90: np.ndarray
    foil_induced_k: np.ndarray
    foil_speed_factor: np.ndarray
    foil_rudder: np.ndarray  # 1 for rudders (rudder angle + downwash)
    foil_tab_gain: np.ndarray  # d alpha / d tab (keel)
    downwash_k: float  # eps = downwash_k * CL_keel
    hull_asym_foil: bool
    hull_resistance_n: np.ndarray  # (n_fn, n_heel) canoe + appendage RR + transom + prop
    hull_point_m: np.ndarray  # (3,) boat coordinates of the resistance centre
    origin_x_default_m: float
    foil_wet_mask: np.ndarray  # 0 for the hull (never emerges)
    foil_hull_mask: np.ndarray
    foil_qcoef: np.ndarray  # 0.5 rho (speed factor)^2 area
    foil_rudder_idx: np.ndarray
    keel_index: int
    has_rudder: bool
    n_hull_keel: int
    inv_sqrt_gl: float
    canoe_added_mass: CanoeAddedMass | None = None  # Munk moment (forces.hydro.added_mass)
    notes: tuple[str, ...] = ()
    validity: tuple[str, ...] = ()
    extras: dict = field(default_factory=dict)
    sea: str = "orc"  # "orc": ORC added resistance in waves (6.8); "flat": flat water
    fn_curves: interp.Cubic | None = None  # C1 curves of Fn on LSM1, channels FN_CHANNELS
    wsa_heel: interp.Cubic | None = None  # C1 heeled wetted-area factor vs |heel|
    raw_energy: interp.Cubic | None = None  # C1 f(Vt) of eq. 6.62 vs TWS (kn)

    @cached_property
    def arrays(self) -> HydroArrays:
        """The body model flattened for the compiled kernel (``forces.hydro.body``), built
        once (and again for a copy made with ``dataclasses.replace``)."""
        return hydro_arrays(self, FN_STEP, HEEL_STEP_DEG)

    @property
    def rm4_m(self) -> float:
        """ORC eq. 4.29: vertical centre of lateral resistance RM4 = 0.43 Tmax."""
        return self.stability.rm4_m


@dataclass(frozen=True)
class HydroResult:
    """ORC chapter-6 resistance at a batch of states (arrays broadcast to one shape)."""

    components: dict[str, np.ndarray]
    total_N: np.ndarray
    leeway_rad: np.ndarray
    fn: np.ndarray
    fn_composite: np.ndarray
    length_composite_m: np.ndarray
    wetted_area_m2: np.ndarray
    side_force_hull_N: np.ndarray
    side_force_appendages_N: np.ndarray
    effective_draft_m: np.ndarray
    cl_keel: np.ndarray
    cl_rudder: np.ndarray


# --------------------------------------------------------------------------------------
# build


def _foil_root_x(f: Foil, hp: HullParameters, kind: str) -> float:
    if f.x_root_le_m is not None:
        return f.x_root_le_m
    cmean = 0.5 * (f.root_chord_m + f.tip_chord_m)
    if kind == "keel":
        return hp.lcb_m - 0.25 * cmean
    if kind == "rudder":
        return 0.95 * hp.lwl_m - 0.25 * cmean
    return hp.lcb_m - 0.25 * cmean - 0.1 * hp.lwl_m


def _foil_root_z(f: Foil, hp: HullParameters, kind: str) -> float:
    if f.z_root_m is not None:
        return f.z_root_m
    return -hp.tc_m if kind in ("keel", "board") else 0.0


def _immersed_fraction(root_depth: np.ndarray, lat: np.ndarray, incl: np.ndarray,
                       span: np.ndarray, heel: np.ndarray) -> np.ndarray:
    """Immersed span fraction of a foil at heel (static waterplane). ``root_depth`` > 0 below
    the water upright, ``lat`` its lateral position (+ starboard), ``incl`` tip outboard
    inclination (signed: + tip to starboard), heel + starboard down."""
    sh, ch = np.sin(heel), np.cos(heel)
    d_root = root_depth * ch + lat * sh
    grad = np.sin(incl) * sh + np.cos(incl) * ch
    out = np.maximum(-d_root, 0.0) / np.maximum(span * grad, 1e-6)
    return np.clip(1.0 - out, 0.0, 1.0)


def build_hydro(boat: Boat, rr_method: str | None = None, keel_canted: bool = False,
                board_down: bool = True, water_ballast: bool | str = False,
                rho: float = RHO_WATER, nu: float = NU_WATER, sea: str = "orc") -> HydroModel:
    """Precompute the hydrodynamic model of ``boat`` (ORC chapter 6 and section 4.4).

    ``rr_method``: "orc" (the ORC RR surfaces, 6.3.1), "dsyhs2008" (Keuning & Katgert 2008) or
    "dsyhs1998" (Keuning & Sonnenberg 1998) for the canoe-body residuary resistance; None:
    the boat file's ``hull.rr_method`` (default "orc").
    ``sea``: "orc" (the ORC added resistance in waves, 6.8) or "flat" (flat water: that
    component is zero; nothing else changes). The sea state is a property of the
    environment, not of the boat: every command passes it here, once.
    ``keel_canted``: canting keel at its maximum cant (ORC 3.4.1 second run).
    ``board_down``: centreboard / daggerboard / bilge boards down (ORC 3.4.2-3.4.3: the VPP
    runs with the board up and down and keeps the faster); False ignores the board.
    ``water_ballast``: True: the windward tank filled (ORC 3.4.4): displacement and volume grow
    by the tank's water (``[water_ballast]`` or ``stability.water_ballast_kg``), which adds a
    righting moment at the tank (``forces.stability.ballast``); "centre": the water aboard on
    the centreline (fresh water ballast downwind, ORC 3.4.4 2016): weight, no moment.
    """
    if not board_down and boat.centreboard is not None:
        import dataclasses

        boat = dataclasses.replace(boat, centreboard=None)
    if rr_method is None:
        rr_method = getattr(boat.hull, "rr_method", "orc")
    if rr_method not in RR_METHODS:
        raise UserError(f"rr_method = {rr_method!r}: use orc, dsyhs2008 or dsyhs1998")
    if sea not in SEA_STATES:
        raise UserError(f"sea = {sea!r}: use flat (flat water) or orc (ORC waves, 6.8)")
    hp = hull_parameters(boat)
    notes: list[str] = list(hp.notes)
    from yachtsim.forces.stability.ballast import water_ballast_mass_kg

    wb = water_ballast_mass_kg(boat) if water_ballast else 0.0
    if wb > 0:
        import dataclasses

        hp = dataclasses.replace(hp, displacement_kg=hp.displacement_kg + wb,
                                 volume_m3=hp.volume_m3 + wb / rho)
        notes.append(f"water ballast {wb:.0f} kg in the windward tank (ORC 3.4.4)")
    g = G
    lsm1 = hp.lsm1_m
    vol = hp.volume_m3
    disp = hp.displacement_kg
    dh = dsyhs.DsyhsHull(lwl_m=hp.lwl_m, bwl_m=hp.bwl_m, tc_m=hp.tc_m, volume_m3=vol,
                         wetted_area_m2=hp.wetted_area_m2, awp_m2=hp.awp_m2,
                         lcb_fpp_m=hp.lcb_m, lcf_fpp_m=hp.lcf_m, cp=hp.cp, cm=hp.cm)
    validity = tuple(dsyhs.validity_report(dh))
    wsa_heel_rad, wsa_fac = dsyhs.heeled_wsa_factor_table(dh)

    # ---------------- appendage geometry -------------------------------------------
    chords: list[np.ndarray] = []
    kfs: list[np.ndarray] = []
    wets: list[np.ndarray] = []
    groups: list[np.ndarray] = []
    canoe_cf: list[np.ndarray] = []
    elems: list[np.ndarray] = []
    e_root, e_lat, e_incl, e_span, e_count = [], [], [], [], []
    rr_elements: list[residuary.AppendageRRElement] = []
    keel_area = keel_wet = 0.0
    keel_span = 0.0
    slope_keel = slope_rud = slope_board = 0.0
    long_keel_volume = 0.0
    k = boat.keel
    cant = math.radians(k.max_cant_deg) if (k is not None and keel_canted) else 0.0

    def add_elem(root_depth: float, lat: float, incl: float, span: float, count: int) -> int:
        e_root.append(root_depth)
        e_lat.append(lat)
        e_incl.append(incl)
        e_span.append(span)
        e_count.append(count)
        return len(e_root) - 1

    def add_fin_strips(st: viscous.FoilStrips, tc: float, group: int, ei: int,
                       canoe_friction: bool = False) -> None:
        """The 5 horizontal strips of a fin (ORC 6.1.2) as drag elements of element ``ei``."""
        chords.append(st.chord_m)
        kfs.append(viscous.form_factor_fin(np.full(5, tc)))
        wets.append(st.wetted_m2)
        groups.append(np.full(5, group))
        canoe_cf.append(np.full(5, canoe_friction))
        elems.append(np.full(5, ei))

    if k is not None:
        st = viscous.foil_strips(k.root_chord_m, k.tip_chord_m, k.span_m, k.thickness_ratio)
        keel_area = st.planform_m2
        keel_wet = float(st.wetted_m2.sum())
        keel_span = k.span_m
        long_keel = st.chord_m[0] > 0.65 * lsm1
        ei = add_elem(hp.tc_m, 0.0, cant, k.span_m, 1)
        add_fin_strips(st, k.thickness_ratio, G_KEEL, ei, long_keel)
        if long_keel:
            notes.append("keel: top strip longer than 65 % LSM1: canoe-body friction (ORC 6.1.2)")
        has_bulb = k.bulb_length_m > 0 and k.bulb_width_m > 0 and k.bulb_height_m > 0
        # residuary elements: fin strips (top strip on the bulb line if > 1.5 x mean 2-4)
        top_ratio = st.chord_m[0] / np.mean(st.chord_m[1:4])
        for i in range(5):
            bf = 0.0
            if i == 0 and top_ratio > 1.5:
                bf = 1.0
            if i == 4 and not has_bulb:
                bf = residuary.bulb_fraction_from_chord_ratio(st.chord_m[4] / st.chord_m[3])
            rr_elements.append(residuary.AppendageRRElement(
                volume_m3=float(st.volume_m3[i]) * math.cos(cant),
                depth_m=hp.tc_m + float(st.depth_m[i]) * math.cos(cant),
                chord_m=float(st.chord_m[i]), bulb_fraction=bf))
        if has_bulb:
            bl, bw, bh = k.bulb_length_m, k.bulb_width_m, k.bulb_height_m
            b_wet = 1.10 * (bw + bh) * bl  # ORC 4.2.6 bulb
            b_vol = 0.5 * bw * bh * bl
            detected = bl > 1.2 * st.chord_m[4]  # ORC 6.1.2 bulb flag (friction)
            tcr_b = bw / bl
            chords.append(np.array([bl]))
            kfs.append(np.array([viscous.form_factor_bulb(tcr_b) if detected
                                 else viscous.form_factor_fin(tcr_b)]))
            wets.append(np.array([b_wet]))
            groups.append(np.array([G_BULB]))
            canoe_cf.append(np.array([False]))
            elems.append(np.array([ei]))
            bf = residuary.bulb_fraction_from_chord_ratio(bl / st.chord_m[4])
            rr_elements.append(residuary.AppendageRRElement(
                volume_m3=b_vol, depth_m=hp.tc_m + (k.span_m + 0.5 * bh) * math.cos(cant),
                chord_m=bl, bulb_fraction=bf))
            if not detected:
                notes.append("bulb shorter than 1.2 x the strip above: fin form factor")
        if st.chord_m[0] > 0.5 * lsm1:
            long_keel_volume = float(st.volume_m3.sum())
            rr_elements = []
            notes.append("keel chord > 50 % LSM1: keel volume added to the canoe body for RR")
        ar_k = 2.0 * (k.span_m * math.cos(cant)) ** 2 / max(keel_area * math.cos(cant), 1e-9)
        slope_keel = (induced.lift_slope(ar_k, math.radians(k.sweep_deg)) * keel_area
                      * math.cos(cant))
    for r in boat.rudders:
        st = viscous.foil_strips(r.root_chord_m, r.tip_chord_m, r.span_m, r.thickness_ratio)
        blades = (1.0, -1.0) if r.twin else (0.0,)
        for side in blades:
            depth = -_foil_root_z(r, hp, "rudder")
            ei = add_elem(depth, side * r.lateral_offset_m,
                          side * math.radians(r.inclination_deg), r.span_m, 1)
            add_fin_strips(st, r.thickness_ratio, G_RUDDER, ei)
        ar_r = 2.0 * r.span_m**2 / st.planform_m2
        # ORC: rudder lift area grows with heel; for twin rudders one blade (the leeward) works
        slope_rud += induced.lift_slope(ar_r, math.radians(r.sweep_deg)) * st.planform_m2
    rudder_area = sum(viscous.foil_strips(r.root_chord_m, r.tip_chord_m, r.span_m,
                                          r.thickness_ratio).planform_m2 * (2 if r.twin else 1)
                      for r in boat.rudders)
    cb = boat.centreboard
    cb_area = 0.0
    cb_formula = False
    if cb is not None:
        st = viscous.foil_strips(cb.root_chord_m, cb.tip_chord_m, cb.span_m, cb.thickness_ratio)
        mid = 0.5 * (cb.root_chord_m + cb.tip_chord_m)
        cb_area = 2.0 * cb.span_m * (cb.tip_chord_m + 2 * mid + cb.root_chord_m) / 4.0  # 6.11
        cb_formula = cb.kind == "centreboard"
        sides = (1.0, -1.0) if cb.kind == "bilgeboards" else (0.0,)
        for side in sides:
            count = 1 if side >= 0 else 0  # ORC view: the leeward board only
            ei = add_elem(-_foil_root_z(cb, hp, "board"), side * cb.lateral_offset_m,
                          side * math.radians(cb.inclination_deg), cb.span_m, count)
            add_fin_strips(st, cb.thickness_ratio, G_BOARD, ei)
        ar_b = 2.0 * cb.span_m**2 / st.planform_m2
        slope_board = induced.lift_slope(ar_b, math.radians(cb.sweep_deg)) * st.planform_m2
    cat = lambda xs, dt=float: np.concatenate(xs).astype(dt) if xs else np.zeros(0, dt)  # noqa: E731

    # ---------------- residuary curves on the Fn(LSM1) grid -------------------------
    fn1 = FN_GRID
    v_grid = fn1 * math.sqrt(g * lsm1)
    vol_rr = vol + long_keel_volume
    L = residuary.composite_length(fn1, lsm1, hp.lsm4_m, hp.lsm6_m)
    mat = residuary.MATERIAL_LENGTH_FACTOR[boat.hull.material]
    if rr_method == "orc":
        def rr_curve(length: np.ndarray) -> np.ndarray:
            fn_l = v_grid / np.sqrt(g * length)
            lvr_l = length / vol_rr ** (1.0 / 3.0)
            return residuary.rr_surface_value(fn_l, lvr_l, hp.btr) * disp * 9.81 / 1000.0
        rr_down = rr_curve(L)
        rr_up = rr_curve(L * mat)
        lvr_dyn = L / vol_rr ** (1.0 / 3.0)
        if np.any((lvr_dyn < 3.0) | (lvr_dyn > 9.0)) or not 2.5 <= hp.btr <= 9.0:
            notes.append("ORC RR surfaces: LVR/BTR outside the surface, clamped (ORC 6.3.1)")
    else:
        fn_lwl = v_grid / math.sqrt(g * hp.lwl_m)
        ratio = (dsyhs.rr_ratio_2008(fn_lwl, dh) if rr_method == "dsyhs2008"
                 else dsyhs.rr_ratio_1998(fn_lwl, dh))
        rr_down = np.maximum(ratio, 0.0) * vol * rho * g
        rr_up = rr_down
        notes.append(f"canoe-body RR from {rr_method} (DSYHS; no material length factor)")
    fn_b, keel_line, bulb_line = residuary.appendage_baseline()
    kk, kb = residuary.appendage_rr_weights(rr_elements, lsm1, rho, g)
    base = interp.pchip(fn_b, np.stack([keel_line, bulb_line], axis=1), "hold")(fn1)
    rr_app = kk * base[:, 0] + kb * base[:, 1]
    drr20 = dsyhs.heel_rr_delta20(v_grid / math.sqrt(g * hp.lwl_m), dh, rho, g)

    # ---------------- transom ----------------------------------------------------------
    tb = boat.hull.transom_beam_m
    if tb > 0:
        ztran = -boat.hull.transom_depth_m
        # the boat file gives the transom immersion at rest (>= 0): the lower edge is at or
        # below the static waterline, so the overhang LSM5c - LSM1c of eq. 6.57 is 0
        overhang = 0.0
        imm = transom.transom_immersion(fn1, vol, lsm1, overhang, ztran)
        # 2012 crew-forward trim: raise the transom until dry at Fn 0.35 (max 0.15 LSM1)
        imm35 = float(transom.transom_immersion(np.array(0.35), vol, lsm1, overhang, ztran))
        if imm35 > 0:
            cw = crew_weight_kg(boat, hp)
            per = transom.crew_trim_rise_m(cw, 0.01 * lsm1, disp, hp.awp_m2, hp.lwl_m, hp.lcf_m)
            steps = min(math.ceil(imm35 / max(per, 1e-9)), 15)
            imm = imm - steps * per
            notes.append(f"transom: crew moved forward {steps} % LSM1 (ORC 6.6, 2012)")
    else:
        imm = np.zeros_like(fn1)

    # ---------------- induced -----------------------------------------------------------
    canting = k is not None and k.max_cant_deg > 0
    board_cl = cb is not None and cb.kind in ("daggerboard", "centreboard")
    twin_boards = cb is not None and cb.kind == "bilgeboards"
    trough = 1.0
    hull_asym = True
    te_app = hp.mhsd_m
    if cb is not None and cb.kind in ("centreboard", "daggerboard"):
        # ORC eqs. 4.21-4.26: DEF = hull + keel draft at the board + board extension
        depth_cb = hp.tc_m + cb.span_m
        te_app = max(te_app, induced.mhsd_reduced_draft(hp.ams1_m2, depth_cb, hp.btr))
    if canting and keel_canted:
        # ORC 3.4.1-3.4.3: the canted run's MHSD from the deepest of the canted keel, the
        # (leeward) board down and the aft rudder (vpp.runs)
        deep = hp.tc_m + k.span_m * math.cos(cant)
        te_app = induced.mhsd_reduced_draft(hp.ams1_m2, deep, hp.btr)
        if cb is not None:
            te_app = max(te_app, induced.mhsd_reduced_draft(
                hp.ams1_m2, hp.tc_m + cb.span_m * math.cos(math.radians(cb.inclination_deg)),
                hp.btr))
        for r in boat.rudders[-1:]:
            te_app = max(te_app, -_foil_root_z(r, hp, "rudder")
                         + r.span_m * math.cos(math.radians(r.inclination_deg)))
    if canting and board_cl:
        trough = 0.5
    if canting and twin_boards:
        trough = 0.0
        hull_asym = False
        te_app = max(hp.mhsd_m, hp.tc_m + cb.span_m * math.cos(math.radians(cb.inclination_deg)))
    slope_hull = 0.5 * math.pi * hp.t_eff_m**2
    if boat.trim_tab is not None or (canting and board_cl):
        slope_hull = 0.0  # ORC 6.5: canard or trim-tab yachts: hull share of lift zero
    if canting:
        te_app = min(te_app, 0.19 * lsm1)  # table of 6.5: cut-off MHSD = 19 % length
    # ---------------- waves, gyradius ----------------------------------------------------
    l_raw = waves.raw_length_m(lsm1, hp.lsm4_m)
    gyr_inc, gyr_notes = gyradius_adjustments(boat, hp, l_raw)
    notes += gyr_notes
    gyr, kyy = waves.pitch_gyradius(lsm1, hp.lsm4_m, gyr_inc)
    raw_shape = waves.raw_shape_terms(l_raw, hp.bwl_m, hp.tc_m, gyr)
    pipa = propeller.pipa_m2(boat.propeller, lsm1)
    stab = build_stability(boat, hp, keel_canted, water_ballast_kg=wb,
                           ballast_windward=water_ballast != "centre")
    notes += list(stab.notes)

    chans = np.stack([rr_up, rr_down, rr_app, drr20, imm, L], axis=1)
    fn_curves = interp.hermite(fn1, chans, interp.slopes_central(fn1, chans), "linear")
    energy_row = waves.wave_energy_row(l_raw / waves.FT)
    model_kw = dict(
        sea=sea, fn_curves=fn_curves, raw_energy=waves.wave_energy_curve(energy_row),
        wsa_heel=interp.pchip(np.concatenate([-wsa_heel_rad[:0:-1], wsa_heel_rad]),
                              np.concatenate([wsa_fac[:0:-1], wsa_fac]), "hold"),
        name=boat.name, hp=hp, stability=stab, rr_method=rr_method, rho=rho, nu=nu,
        lsm1_m=lsm1, wsa_m2=hp.wetted_area_m2, wsa_heel_rad=wsa_heel_rad,
        wsa_heel_factor=wsa_fac, fn_grid=fn1, rr_up_n=rr_up, rr_down_n=rr_down,
        rr_app_n=rr_app, drr20_n=drr20, transom_imm_m=imm, transom_beam_m=tb,
        length_composite_m=L,
        strip_chord_m=cat(chords), strip_kf=cat(kfs), strip_wetted_m2=cat(wets),
        strip_group=cat(groups, int), strip_canoe_cf=cat(canoe_cf, bool),
        strip_elem=cat(elems, int), elem_root_depth_m=np.array(e_root, float),
        elem_lat_m=np.array(e_lat, float), elem_incl_rad=np.array(e_incl, float),
        elem_span_m=np.array(e_span, float), elem_orc_count=np.array(e_count, float),
        centreboard_area_m2=cb_area, centreboard_formula=cb_formula, keel_area_m2=keel_area,
        keel_wetted_m2=keel_wet, rudder_area_m2=rudder_area, trim_tab=boat.trim_tab is not None,
        pipa_m2=pipa, dss_area_m2=boat.stability.dss_area_m2, slope_hull_m2=slope_hull,
        slope_keel_m2=slope_keel,
        slope_rudder_m2=slope_rud, slope_board_m2=slope_board,
        bwl_over_tc=hp.bwl_m / hp.tc_m, hull_asym=hull_asym, te_hull_m=hp.t_eff_m,
        te_app_m=te_app, z_keel_root_m=hp.tc_m, trough_weight=trough, use_funsteady=canting,
        lvr=hp.lvr, raw_length_m=l_raw, raw_shape=raw_shape,
        raw_energy_row=energy_row, gyr=gyr, kyy_m=kyy,
    )
    body = _build_body(boat, hp, model_kw, keel_span, cant)
    model_kw.update(body)
    model_kw["canoe_added_mass"] = canoe_added_mass(hp, rho)
    model_kw["notes"] = tuple(notes)
    model_kw["validity"] = validity
    return HydroModel(**model_kw)


def gyradius_adjustments(boat: Boat, hp: HullParameters, l_raw_m: float
                         ) -> tuple[float, list[str]]:
    """Gyradius increments of ORC 6.8 items 1-9 (fraction of LSMH)."""
    notes: list[str] = []
    inc = 0.0
    rig = boat.rig
    cfg = rig.config if rig is not None else None
    lsmh = l_raw_m
    if rig is not None and cfg is not None:
        stab_rm25 = None
        st = boat.stability
        if st.gz_m:
            arr = np.array(st.gz_m)
            stab_rm25 = float(np.interp(25.0, arr[:, 0], arr[:, 1])) * hp.displacement_kg * G
        elif st.rm25_Nm is not None:
            stab_rm25 = st.rm25_Nm
        mast_known = rig.mast_weight_kg is not None
        if (mast_known or cfg.carbon_mast or cfg.fiber_rigging) and stab_rm25 is not None:
            cw = crew_weight_kg(boat, hp)
            carm = boat.crew.arm_m if boat.crew.arm_m is not None else 0.45 * hp.beam_max_m
            d = waves.default_mast_rig_lb_ft(rig.ig_m or rig.i_m, rig.p_m, rig.bas_m, rig.hbi_m,
                                             rig.j_m, stab_rm25, carm, cw)
            dmw = d["dmw_lb"] * waves.LB
            if mast_known:
                mwt = float(rig.mast_weight_kg)  # type: ignore[arg-type]
            elif cfg.carbon_mast:
                mwt = dmw * math.sqrt(70000.0 / 170000.0)
            else:
                mwt = dmw
            drw = d["drw_lb"] * waves.LB
            rw = 0.2 * drw if cfg.fiber_rigging else drw
            z_m = (d["dmvcg_ft"] * waves.FT + rig.bas_m + rig.hbi_m)
            z_r = (d["drvcg_ft"] * waves.FT + rig.bas_m + rig.hbi_m)
            lm = rig.p_m + rig.bas_m + rig.hbi_m
            di = (mwt - dmw) * (z_m**2 + lm**2 / 12.0) + (rw - drw) * z_r**2
            k0 = 0.222 * (hp.lsm4_m + lsmh) / 2.0
            k2 = max(k0**2 + di / hp.displacement_kg, 1e-6)
            adj = 0.5 * (math.sqrt(k2) - k0) / lsmh
            inc += adj
            notes.append(f"gyradius: mast/rigging adjustment {adj:+.4f} (ORC 6.8 items 1-2)")
        if not mast_known:
            total = cfg.spreaders + (cfg.forestay_adjust != "none") + cfg.running_backstays
            inc += 0.002 * max(6 - total, 0)
    if boat.mizzen is not None:
        inc += 0.002
    fwd = 0.004 if boat.hull.forward_accommodation else 0.0
    cr = 0.006 if boat.hull.cruiser_racer else 0.0
    if fwd + cr > 0 and rig is not None:
        from yachtsim.forces.stability.righting import upwind_sail_area_and_arm

        sa, _ = upwind_sail_area_and_arm(boat, hp)
        sav = sa / (hp.displacement_kg / 1025.0) ** (2.0 / 3.0)
        lft = l_raw_m / waves.FT
        f = (0.6763 * lft + 19.6926 - sav) / (0.2263 * lft + 2.6926)
        inc += (fwd + cr) * min(max(f, 0.0), 1.0)
    if boat.hull.carbon_rudder:
        inc -= 0.003
    if boat.hull.light_lifelines:
        inc -= 0.005
    return inc, notes


def _build_body(boat: Boat, hp: HullParameters, kw: dict, keel_span: float, cant: float
                ) -> dict:
    """Stacked lifting surfaces and the resistance table for :func:`hydro_forces_body`."""
    names: list[str] = ["hull"]
    roots = [[0.35 * hp.lwl_m, 0.0, 0.0]]
    span_dir = [[0.0, 0.0, 1.0]]
    normals = [[0.0, 1.0, 0.0]]
    spans = [max(hp.t_eff_m, 1e-3)]
    cp_x = [0.0]
    lat_area = hp.lwl_m * hp.tc_m * 0.8
    areas = [lat_area]
    slopes = [kw["slope_hull_m2"] / lat_area]
    cd0 = [0.0]
    stall = [math.radians(25.0)]
    width = [math.radians(5.0)]
    cd90 = [1.0]
    ind_k = [lat_area / (2 * math.pi * hp.t_eff_m**2)]
    spd = [1.0]
    rud = [0.0]
    tab_gain = [0.0]
    speed_ref = 2.0  # m/s reference for the profile-drag Reynolds number
    rho = kw["rho"]

    def cd0_of(f: Foil) -> float:
        st = viscous.foil_strips(f.root_chord_m, f.tip_chord_m, f.span_m, f.thickness_ratio)
        c = viscous.strip_drag_coefficients(np.array(speed_ref), st.chord_m,
                                            viscous.form_factor_fin(f.thickness_ratio))
        return float((c * st.wetted_m2).sum() / st.planform_m2)

    def add(name: str, f: Foil, kind: str, root_x: float, lat: float, incl: float,
            te: float, speed_factor: float, is_rudder: bool, extra_cd0: float = 0.0) -> None:
        st = viscous.foil_strips(f.root_chord_m, f.tip_chord_m, f.span_m, f.thickness_ratio)
        a = st.planform_m2
        ar = 2.0 * f.span_m**2 / a
        slope = induced.lift_slope(ar, math.radians(f.sweep_deg))
        names.append(name)
        z_root = _foil_root_z(f, hp, kind)
        roots.append([root_x, lat, z_root])
        span_dir.append([0.0, math.sin(incl), math.cos(incl)])
        normals.append([0.0, math.cos(incl), -math.sin(incl)])
        spans.append(f.span_m)
        cmean = 0.5 * (f.root_chord_m + f.tip_chord_m)
        # quarter chord of the mean chord at 45 % span, with sweep
        cp_x.append(0.25 * cmean + 0.45 * f.span_m * math.tan(math.radians(f.sweep_deg))
                    + 0.25 * (f.root_chord_m - cmean))
        areas.append(a)
        slopes.append(slope)
        cd0.append(cd0_of(f) + extra_cd0)
        stall.append(1.2 / slope + 2 * math.radians(2.0))
        width.append(math.radians(2.0))
        cd90.append(1.8)
        ind_k.append(a / (2 * math.pi * te**2))
        spd.append(speed_factor)
        rud.append(1.0 if is_rudder else 0.0)
        tab_gain.append(0.0)

    k = boat.keel
    if k is not None:
        extra = 0.0
        if k.bulb_length_m > 0 and k.bulb_width_m > 0 and k.bulb_height_m > 0:
            st = viscous.foil_strips(k.root_chord_m, k.tip_chord_m, k.span_m, k.thickness_ratio)
            b_wet = 1.10 * (k.bulb_width_m + k.bulb_height_m) * k.bulb_length_m
            c = viscous.strip_drag_coefficients(np.array(speed_ref), np.array([k.bulb_length_m]),
                                                viscous.form_factor_bulb(k.bulb_width_m
                                                                         / k.bulb_length_m))
            extra = float(c[0]) * b_wet / st.planform_m2
        te_k = kw["te_app_m"]
        add("keel", k, "keel", _foil_root_x(k, hp, "keel"), 0.0, cant, te_k, 1.0, False, extra)
        if boat.trim_tab is not None:
            e = min(boat.trim_tab.chord_m / max(0.5 * (k.root_chord_m + k.tip_chord_m), 1e-6), 1)
            th = math.acos(2 * e - 1)
            tau = 1 - (th - math.sin(th)) / math.pi
            tab_gain[-1] = tau * min(boat.trim_tab.span_m / k.span_m, 1.0)
    cb = boat.centreboard
    if cb is not None:
        sides = (1.0, -1.0) if cb.kind == "bilgeboards" else (0.0,)
        for side in sides:
            incl = side * math.radians(cb.inclination_deg)
            add(f"{cb.kind}{'' if side == 0 else ('_stbd' if side > 0 else '_port')}", cb,
                "board", _foil_root_x(cb, hp, "board"), side * cb.lateral_offset_m, incl,
                hp.tc_m + cb.span_m, 1.0, False)
    for j, r in enumerate(boat.rudders):
        sides = (1.0, -1.0) if r.twin else (0.0,)
        for side in sides:
            incl = side * math.radians(r.inclination_deg)
            nm = f"rudder{j if j else ''}{'' if side == 0 else ('_stbd' if side > 0 else '_port')}"
            z_root = _foil_root_z(r, hp, "rudder")
            te_r = max(-z_root, 0.0) + r.span_m
            add(nm, r, "rudder", _foil_root_x(r, hp, "rudder"), side * r.lateral_offset_m,
                incl, te_r, 0.9, True)
    # keel downwash at the rudder: eps = 1.5 CL_keel / (pi AR_keel) (van Oossanen 1993)
    if k is not None:
        st = viscous.foil_strips(k.root_chord_m, k.tip_chord_m, k.span_m, k.thickness_ratio)
        ar_k = 2 * k.span_m**2 / st.planform_m2
        dw = 1.5 / (math.pi * ar_k)
    else:
        dw = 0.0
    # hull resistance table (n_fn, n_heel): canoe viscous + RR (downwind length) + heel RR +
    # appendage RR + transom + propeller; appendage viscous is in the foils' CD0
    fn = kw["fn_grid"]
    v = fn * math.sqrt(G * kw["lsm1_m"])
    heel = np.radians(HEEL_GRID_DEG)
    V, H = np.meshgrid(v, heel, indexing="ij")
    area = kw["wsa_m2"] * kw["wsa_heel"](H)
    rv = viscous.canoe_viscous(V, area, kw["lsm1_m"], rho, kw["nu"])
    rr = (kw["rr_down_n"][:, None] + kw["rr_app_n"][:, None]
          + kw["drr20_n"][:, None] * dsyhs.heel_rr_scale(H))
    q = 0.5 * rho * V * V
    tr = transom.transom_drag(q, kw["transom_imm_m"][:, None], kw["transom_beam_m"],
                              hp.ams1_m2, rv) if kw["transom_beam_m"] > 0 else 0.0 * q
    prop = q * (0.81 * kw["pipa_m2"] + 0.013 * kw["dss_area_m2"])
    table = np.maximum(rv + rr + tr + prop, 0.0)
    return dict(
        foil_names=tuple(names), foil_root_m=np.array(roots, float),
        foil_span_dir=np.array(span_dir, float), foil_normal=np.array(normals, float),
        foil_span_m=np.array(spans, float), foil_cp_x_m=np.array(cp_x, float),
        foil_area_m2=np.array(areas, float), foil_slope=np.array(slopes, float),
        foil_cd0=np.array(cd0, float), foil_stall=np.array(stall, float),
        foil_width=np.array(width, float), foil_cd90=np.array(cd90, float),
        foil_induced_k=np.array(ind_k, float), foil_speed_factor=np.array(spd, float),
        foil_rudder=np.array(rud, float), foil_tab_gain=np.array(tab_gain, float),
        downwash_k=dw, hull_asym_foil=kw["hull_asym"], hull_resistance_n=table,
        hull_point_m=np.array([hp.lcb_m, 0.0, -0.3 * hp.tc_m]),
        origin_x_default_m=hp.lcb_m,
        foil_wet_mask=np.array([0.0] + [1.0] * (len(names) - 1)),
        foil_hull_mask=np.array([1.0] + [0.0] * (len(names) - 1)),
        foil_qcoef=0.5 * rho * np.array(spd, float) ** 2 * np.array(areas, float),
        foil_rudder_idx=np.flatnonzero(np.array(rud) > 0),
        keel_index=names.index("keel") if "keel" in names else -1,
        has_rudder=any(x > 0 for x in rud),
        n_hull_keel=2 if "keel" in names else 1,
        inv_sqrt_gl=1.0 / math.sqrt(G * kw["lsm1_m"]),
    )


# --------------------------------------------------------------------------------------
# ORC view


def resistance_orc(model: HydroModel, speed_ms, heel_rad, side_force_N, tws_ms,
                   twa_rad=None, drive_N=None) -> HydroResult:
    """ORC chapter 6 resistance (N) by component at speed, heel (magnitude), heeling force
    FHA and true wind speed; see docs/hydro.md for every component."""
    m = model
    v = np.abs(np.asarray(speed_ms, float))
    phi = np.abs(np.asarray(heel_rad, float))
    fs = np.abs(np.asarray(side_force_N, float))
    tws = np.asarray(tws_ms, float)
    twa = np.asarray(np.radians(40.0) if twa_rad is None else np.abs(twa_rad), float)
    v, phi, fs, tws, twa = np.broadcast_arrays(v, phi, fs, tws, twa)
    rho = m.rho
    q = 0.5 * rho * v * v
    qs = np.maximum(q, 1e-3)
    sq = math.sqrt(G * m.lsm1_m)
    fn1 = v / sq
    upwind = twa < 0.5 * np.pi
    # canoe body viscous at the heeled wetted area (6.2, 6.4)
    wsa = m.wsa_m2 * m.wsa_heel(phi)
    rv_canoe = viscous.canoe_viscous(v, wsa, m.lsm1_m, rho, m.nu)
    # residuary: every per-boat curve of Fn in one C1 evaluation (FN_CHANNELS)
    fc = m.fn_curves(fn1)
    rr_up, rr_dn, rr_app = fc[..., 0], fc[..., 1], fc[..., 2]
    rr_canoe = np.where(upwind, rr_up, rr_dn)
    rr_heel = heel_drag.heeled_residuary_delta(fc[..., 3], phi)
    L = fc[..., 5]
    # induced: lift lines (6.5)
    tcla = fs / qs
    a_h = m.slope_hull_m2
    a_r = m.slope_rudder_m2 * induced.rudder_area_factor(phi)
    a_a = m.slope_keel_m2 + a_r + m.slope_board_m2
    b0 = induced.hull_asymmetry_yaw_rad(phi, m.bwl_over_tc) if m.hull_asym else 0.0 * phi
    lee = (tcla + a_h * b0) / np.maximum(a_h + a_a, 1e-9)
    f_h = qs * a_h * (lee - b0)  # shares of FHA (qs: continuous down to V = 0)
    f_a = qs * a_a * lee
    # corrections of the appendage effective draft (6.35-6.44)
    beff = induced.keel_root_factor(tws, fn1, m.z_keel_root_m, m.lsm1_m, m.lvr, rho, G,
                                    m.trough_weight)
    fun = induced.funsteady(tws, m.hp.volume_m3) if m.use_funsteady else 1.0
    te_a = m.te_app_m * beff * fun
    # appendage viscous by strips, immersed fraction at heel, lift-dependent drag
    frac_e = _immersed_fraction(m.elem_root_depth_m, m.elem_lat_m, m.elem_incl_rad,
                                m.elem_span_m, phi[..., None]) * m.elem_orc_count
    frac = frac_e[..., m.strip_elem]
    cd = viscous.strip_drag_coefficients(v[..., None], m.strip_chord_m, m.strip_kf, m.nu)
    cd = np.where(m.strip_canoe_cf, viscous.cf_canoe(v, m.lsm1_m, m.nu)[..., None] * 1.05, cd)
    a_keel = m.keel_area_m2
    cl_k = np.where(a_a > 0, f_a * (m.slope_keel_m2 / np.maximum(a_a, 1e-9)), 0.0) / np.maximum(
        qs * max(a_keel, 1e-9), 1e-9)
    cl_r = np.where(a_a > 0, f_a * (a_r / np.maximum(a_a, 1e-9)), 0.0) / np.maximum(
        qs * max(m.rudder_area_m2, 1e-9), 1e-9)
    dcd_k = viscous.lift_drag_increment(cl_k)
    dcd_r = viscous.lift_drag_increment(cl_r)
    grp = m.strip_group
    wet = m.strip_wetted_m2 * frac
    d_strip = q[..., None] * cd * wet
    comp = {}
    for name, gi in (("viscous_keel", G_KEEL), ("viscous_bulb", G_BULB),
                     ("viscous_rudder", G_RUDDER), ("viscous_centreboard", G_BOARD)):
        sel = grp == gi
        comp[name] = d_strip[..., sel].sum(-1) if sel.any() else 0.0 * v
    if m.centreboard_formula:
        sel = grp == G_BOARD
        frac_cb = frac[..., sel].mean(-1) if sel.any() else 1.0
        comp["viscous_centreboard"] = 0.006 * q * m.centreboard_area_m2 * frac_cb  # 6.10
    wet_k = wet[..., (grp == G_KEEL) | (grp == G_BULB)].sum(-1) if m.keel_area_m2 else 0.0 * v
    wet_r = wet[..., grp == G_RUDDER].sum(-1) if (grp == G_RUDDER).any() else 0.0 * v
    comp["viscous_lift"] = q * (dcd_k * wet_k + dcd_r * wet_r)
    if m.trim_tab:
        comp["trim_tab"] = -q * viscous.trim_tab_cd_diff(f_a * (m.slope_keel_m2 / np.maximum(
            a_a, 1e-9)), qs, a_keel) * m.keel_wetted_m2
    else:
        comp["trim_tab"] = 0.0 * v
    comp["propeller"] = q * 0.81 * m.pipa_m2
    # DSS foil friction (ORC 4.4.4 gives no formula): 0.0065 q 2 A (centreboard-like)
    comp["viscous_dss"] = 0.0065 * q * 2.0 * m.dss_area_m2
    comp["viscous_canoe"] = rv_canoe
    comp["residuary_canoe"] = rr_canoe
    comp["residuary_heel"] = rr_heel
    comp["residuary_appendages"] = rr_app
    di_h = induced.induced_drag(f_h, v, m.te_hull_m, rho) if a_h > 0 else 0.0 * v
    di_a = induced.induced_drag(f_a, v, np.maximum(te_a, 1e-3), rho)
    base = sum(comp[c] for c in comp)
    drive = base if drive_N is None else np.abs(np.asarray(drive_N, float))
    mult = induced.heel_multiplier(phi, drive / np.maximum(fs, 1e-9))
    comp["induced_hull"] = di_h * mult
    comp["induced_appendages"] = di_a * mult
    if m.transom_beam_m > 0:
        imm = fc[..., 4]
        comp["transom"] = transom.transom_drag(q, imm, m.transom_beam_m, m.hp.ams1_m2, rv_canoe)
    else:
        comp["transom"] = 0.0 * v
    from yachtsim.forces.hydro.rail_under import rail_under_drag

    comp["rail_under"] = rail_under_drag(rr_dn, phi)
    if m.sea == "flat":
        comp["waves"] = 0.0 * v
    else:
        comp["waves"] = waves.added_resistance_waves(v, tws, twa, m.raw_length_m, m.raw_shape,
                                                     energy=m.raw_energy)
    shape = v.shape
    for c in COMPONENTS:
        x = comp[c]
        if not (isinstance(x, np.ndarray) and x.shape == shape):
            comp[c] = np.broadcast_to(np.asarray(x, float), shape)
    comp = {c: comp[c] for c in COMPONENTS}
    total = sum(comp.values())
    fn_l = v / np.sqrt(G * L)
    lee = np.minimum(lee, 0.5 * np.pi)  # reported leeway capped at 90 deg (V -> 0)
    return HydroResult(components=comp, total_N=total, leeway_rad=lee, fn=fn1, fn_composite=fn_l,
                       length_composite_m=L, wetted_area_m2=wsa, side_force_hull_N=f_h,
                       side_force_appendages_N=f_a, effective_draft_m=te_a + 0 * v,
                       cl_keel=cl_k, cl_rudder=cl_r)


def pitch_radius_of_gyration_m(boat: Boat, hp: HullParameters | None = None) -> float:
    """ORC eqs. 6.71-6.73 pitch radius of gyration K_YY (m) with the 6.8 adjustments (mast
    and rigging, spreaders, mizzen, accommodation, carbon rudder, lifelines): the default the
    boat model documents for ``mass.r_pitch_m``. Cheap (no build_hydro needed)."""
    hp = hp or hull_parameters(boat)
    l_raw = waves.raw_length_m(hp.lsm1_m, hp.lsm4_m)
    inc, _ = gyradius_adjustments(boat, hp, l_raw)
    return waves.pitch_gyradius(hp.lsm1_m, hp.lsm4_m, inc)[1]
