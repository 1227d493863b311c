"""The boat data model: frozen dataclasses for the whole ORC input set.

One boat file (TOML, see ``scenarios/boats/``) maps onto :class:`Boat`; each TOML table is
one dataclass below (``[hull]`` -> :class:`Hull`, ``[[rudders]]`` -> :class:`Rudder`, ...).
The same object feeds the steady VPP and the 6-DOF simulator.

Units are SI and stated in each field's name suffix (``_m``, ``_m2``, ``_kg``, ``_deg`` for
angles in files) and metadata. Geometry conventions (``docs/conventions.md``): ``x_*_m``
aft of the forward end of the design waterline, ``z_*_m`` above the design waterline.
A ``None`` default means "derived" (by :mod:`forces.boat.derive` or the force model, whose
docstrings cite the formula used).

Every number has a physical range (``min``/``max`` of :func:`~forces.boat.spec.param`, shown in
``docs/boat.md``): wide enough for every keelboat the ORC rates, from a 5 m sportboat through
Class 40s, IMOCA 60s and foilers to 100 ft maxis (LOA up to 40 m, masts to 70 m, 250 t), and
narrow enough to refuse units mistakes and values no yacht has. Checks across fields are in
:mod:`forces.boat.validate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from yachtsim.forces.boat.spec import param

_POS = {"min": 0.0}


@dataclass(frozen=True, kw_only=True)
class Hull:
    """Canoe body. Three forms: LPP outputs, main dimensions, or an offsets file.

    Form (a) ORC lines-processing outputs: give ``lsm0_m`` ... ``ams2_m2`` (the LPP values are
    then used as they are). Form (b) main dimensions: give ``lwl_m``, ``bwl_m``, ``tc_m``,
    ``volume_m3`` (or ``displacement_kg``) and what else is known; every ORC hull parameter
    is derived in :mod:`forces.boat.derive`. Form (c): ``offsets_file`` names an ORC ``.OFF``
    file (relative to the boat file), processed by :mod:`forces.lines`.
    """

    # --- main dimensions (form b) ---
    loa_m: float | None = param("length over all", "m", None, min=2.0, max=40.0)
    lwl_m: float | None = param("design waterline length", "m", None, min=2.0, max=40.0)
    beam_max_m: float | None = param("maximum beam of the hull (BMAX)", "m", None,
                                     min=0.5, max=10.0)
    bwl_m: float | None = param("waterline beam", "m", None, min=0.3, max=9.0)
    tc_m: float | None = param("canoe-body draft", "m", None, min=0.05, max=3.0)
    draft_max_m: float | None = param("maximum draft, keel included (Tmax)", "m", None,
                                      min=0.1, max=8.0)
    volume_m3: float | None = param("canoe-body displaced volume in sailing trim", "m^3", None,
                                    min=0.05, max=250.0)
    wetted_area_m2: float | None = param("canoe-body wetted surface upright", "m^2", None,
                                         min=0.5, max=500.0)
    amax_m2: float | None = param("maximum section area of the canoe body", "m^2", None,
                                  min=0.01, max=25.0)
    cp: float | None = param("prismatic coefficient", "", None, min=0.3, max=0.9)
    cm: float | None = param("midship-section coefficient", "", None, min=0.3, max=1.0)
    cwp: float | None = param("waterplane coefficient", "", None, min=0.4, max=1.0)
    awp_m2: float | None = param("waterplane area", "m^2", None, min=0.5, max=350.0)
    lcb_m: float | None = param("longitudinal centre of buoyancy, aft of FP", "m", None,
                                min=-5.0, max=45.0)
    lcf_m: float | None = param("longitudinal centre of flotation, aft of FP", "m", None,
                                min=-5.0, max=45.0)
    freeboard_fwd_m: float = param("freeboard at the bow", "m", 1.0, min=0.0, max=5.0)
    freeboard_aft_m: float = param("freeboard at the stern", "m", 0.8, min=0.0, max=5.0)
    measured_freeboard_fwd_m: float | None = param(
        "with offsets_file: freeboard measured afloat in measurement trim at the file's "
        "forward freeboard station (ORC 4.1; None: flotation from mass.mass_kg, else z = 0 "
        "of the file is the sailing waterline)", "m", None, min=0.0, max=5.0)
    measured_freeboard_aft_m: float | None = param(
        "with offsets_file: freeboard measured at the aft freeboard station (ORC 4.1)", "m",
        None, min=0.0, max=5.0)
    # --- transom (ORC 6.6) ---
    transom_beam_m: float = param("waterline beam at the transom at rest", "m", 0.0,
                                  min=0.0, max=9.0)
    transom_depth_m: float = param("immersion of the transom at rest", "m", 0.0, min=0.0, max=1.5)
    # --- ORC LPP outputs (form a) ---
    lsm0_m: float | None = param("second-moment length at measurement trim (ORC 4.2.3)", "m",
                                 None, min=1.5, max=45.0)
    lsm1_m: float | None = param("second-moment length in sailing trim (ORC 4.2.3)", "m", None,
                                 min=1.5, max=45.0)
    lsm4_m: float | None = param("LSM at the sunk plane RRLSM4 (ORC 6.3.1)", "m", None,
                                 min=1.5, max=45.0)
    lsm6_m: float | None = param("LSM at the sunk plane RRLSM6 (ORC 6.3.1)", "m", None,
                                 min=1.5, max=45.0)
    b_eff_m: float | None = param("effective beam B (ORC eq. 4.14)", "m", None, min=0.3, max=12.0)
    t_eff_m: float | None = param("effective canoe-body depth T (ORC eq. 4.15)", "m", None,
                                  min=0.02, max=3.0)
    btr: float | None = param("beam-depth ratio B/T (ORC 4.2.5)", "", None, min=1.0, max=30.0)
    ams1_m2: float | None = param("maximum section area, canoe body (ORC 4.2)", "m^2", None,
                                  min=0.01, max=25.0)
    ams2_m2: float | None = param("maximum section area, with appendages (ORC 4.2)", "m^2",
                                  None, min=0.01, max=25.0)
    mhsd_m: float | None = param("maximum effective draft MHSD (ORC 4.2.6)", "m", None,
                                 min=0.05, max=8.0)
    # --- form (c) ---
    offsets_file: str | None = param("ORC offsets file (.OFF), relative to the boat file", "",
                                     None, max_len=1000)
    material: str = param("hull construction for the length factor (ORC Table 6.3): carbon "
                          "1.000, light 0.995, cored 0.990, solid 0.985; standard = cored, "
                          "heavy = solid", "",
                          "standard", choices=("standard", "light", "heavy", "carbon", "cored",
                                               "solid"))
    rr_method: str = param("canoe-body residuary resistance route: orc (the ORC RR surfaces, "
                           "ORC 6.3.1), dsyhs2008 (Keuning & Katgert 2008) or dsyhs1998 "
                           "(Keuning & Sonnenberg 1998); the CLI's --rr-method overrides it "
                           "(docs/hydro.md compares the routes with the Sysser 01 tank)", "",
                           "orc", choices=("orc", "dsyhs2008", "dsyhs1998"))
    forward_accommodation: bool = param("forward accommodation (ORC 6.8 gyradius item 5)", "",
                                        False)
    cruiser_racer: bool = param("cruiser/racer division, IMS appendix 1 (ORC 6.8 item 7)", "",
                                False)
    carbon_rudder: bool = param("carbon-fibre rudder (ORC 6.8 gyradius item 6)", "", False)
    light_lifelines: bool = param("titanium/carbon lifeline elements (ORC 6.8 item 9)", "",
                                  False)


@dataclass(frozen=True, kw_only=True)
class Foil:
    """A trapezoidal lifting surface: keel fin, rudder, centreboard, daggerboard."""

    root_chord_m: float = param("chord at the root (hull)", "m", min=0.02, max=6.0)
    tip_chord_m: float = param("chord at the tip", "m", min=0.0, max=6.0)
    span_m: float = param("span (depth below the hull for a keel)", "m", min=0.05, max=8.0)
    thickness_ratio: float = param("thickness over chord t/c", "", 0.12, min=0.01, max=0.5)
    sweep_deg: float = param("quarter-chord sweep, aft positive", "deg", 0.0, min=-60.0, max=60.0)
    x_root_le_m: float | None = param("leading edge of the root chord, aft of FP "
                                      "(None: keel quarter chord at LCB; rudder at 0.95 LWL)",
                                      "m", None, min=-10.0, max=50.0)
    z_root_m: float | None = param("height of the root chord (None: -Tc for a keel, "
                                   "0 for a rudder)", "m", None, min=-8.0, max=3.0)


@dataclass(frozen=True, kw_only=True)
class Keel(Foil):
    """Keel fin with an optional bulb. ``bulb_*`` all zero means no bulb."""

    bulb_length_m: float = param("bulb length", "m", 0.0, min=0.0, max=10.0)
    bulb_width_m: float = param("bulb width", "m", 0.0, min=0.0, max=3.0)
    bulb_height_m: float = param("bulb height", "m", 0.0, min=0.0, max=3.0)
    ballast_kg: float | None = param("keel and bulb mass (None: not used)", "kg", None,
                                     min=0.0, max=1.0e5)
    max_cant_deg: float = param("maximum cant angle of a canting keel (0: fixed keel)", "deg",
                                0.0, min=0.0, max=60.0)
    cant_rate_deg_s: float = param("canting rate of the keel ram (simulator; a canting keel "
                                   "swings in seconds)", "deg/s", 3.0, min=0.1, max=30.0)


@dataclass(frozen=True, kw_only=True)
class Rudder(Foil):
    """Rudder blade. Twin rudders: ``twin = true`` and a lateral offset of each blade."""

    twin: bool = param("two rudders, one each side", "", False)
    lateral_offset_m: float = param("lateral position of each twin rudder from the centreline",
                                    "m", 0.0, min=0.0, max=5.0)
    inclination_deg: float = param("inclination of twin rudders from vertical, tips outboard",
                                   "deg", 0.0, min=0.0, max=45.0)
    max_angle_deg: float = param("mechanical rudder stop", "deg", 35.0, min=1.0, max=90.0)
    rate_deg_s: float = param("maximum rudder rate (steering gear / helm)", "deg/s", 20.0,
                              min=0.5, max=200.0)
    lag_s: float = param("first-order lag of the rudder actuator", "s", 0.1, min=0.0, max=5.0)


@dataclass(frozen=True, kw_only=True)
class Centreboard(Foil):
    """Centreboard, daggerboard or a pair of bilge boards."""

    kind: str = param("kind of board", "", "centreboard",
                      choices=("centreboard", "daggerboard", "bilgeboards"))
    lateral_offset_m: float = param("lateral position of bilge boards from the centreline",
                                    "m", 0.0, min=0.0, max=5.0)
    inclination_deg: float = param("inclination of bilge boards from vertical", "deg", 0.0,
                                   min=0.0, max=60.0)
    retract_fraction: float = param("fraction of the span that retracts into the hull when "
                                    "the board is up (ORC 3.4.3 bilgeboard fraction; 0: a fixed "
                                    "board, no board-up run)", "", 1.0, min=0.0, max=1.0)
    rate_m_s: float = param("hoisting / lowering rate of the board (simulator)", "m/s", 0.1,
                            min=0.005, max=2.0)


@dataclass(frozen=True, kw_only=True)
class WaterBallast:
    """Water ballast tanks, one each side (ORC 3.4.4). ``None``: the ORC assumed positions.

    The VPP runs with the windward tank full and empty and keeps the faster per point; a
    ``fresh`` ballast (ORC 2016) is never emptied: shifted to windward upwind (TWA < 90 deg),
    carried on the centreline downwind (see docs/vpp.md, "Run sequences").
    """

    volume_m3: float = param("volume of ONE tank (the windward tank when filled)", "m^3",
                             min=0.0, max=20.0, min_exclusive=True)
    kind: str = param("standard (filled and emptied: runs with and without, ORC 3.4.4) or "
                      "fresh (ORC 2016: shifted to windward upwind, not emptied downwind)", "",
                      "standard", choices=("standard", "fresh"))
    density_kg_m3: float = param("density of the ballast water", "kg/m^3", 1025.0,
                                 min=990.0, max=1040.0)
    vcg_m: float | None = param("height of the tank centre above the waterline (None: 0.50 x "
                                "hull.freeboard_aft_m, ORC 3.4.4)", "m", None, min=-3.0, max=5.0)
    lcg_m: float | None = param("tank centre aft of the forward end of the waterline (None: "
                                "0.70 x LOA from the bow, ORC 3.4.4)", "m", None,
                                min=-5.0, max=45.0)
    arm_m: float | None = param("lateral arm of the tank centre from the centreline (None: "
                                "0.90 x the crew arm, ORC 3.4.4)", "m", None, min=0.0, max=6.0)
    pump_rate_m3_s: float = param("transfer rate from tank to tank (simulator)", "m^3/s",
                                  0.01, min=1e-4, max=1.0)


@dataclass(frozen=True, kw_only=True)
class Hydrofoil:
    """Lifting hydrofoils of a foiling or semifoiling yacht (ORC 3.5, eqs. 3.9-3.12).

    One working foil: the leeward foil carries the vertical force (ORC 3.5.2: the windward foil
    is not active), at ``lateral_arm_m`` to leeward and ``z_m`` below the waterline.
    """

    area_m2: float = param("horizontal projection of the lifting foil area A_foil (ORC eq. "
                           "3.9)", "m^2", min=0.01, max=20.0)
    span_m: float = param("span of the lifting foil (induced drag, lifting line)", "m",
                          min=0.1, max=12.0)
    cl_max: float = param("maximum lift coefficient (ORC 3.5.1: bounded at 0.9)", "", 0.9,
                          min=0.05, max=0.9)
    thickness_ratio: float = param("section thickness over chord (form factor of the friction)",
                                   "", 0.12, min=0.02, max=0.3)
    lateral_arm_m: float = param("centre of lift of the leeward foil from the centreline",
                                 "m", min=0.0, max=8.0)
    z_m: float = param("height of the centre of lift above the waterline (negative: below)",
                       "m", -0.8, min=-8.0, max=0.0)
    x_m: float | None = param("centre of lift aft of the forward end of the waterline (None: "
                              "at the LCB)", "m", None, min=-5.0, max=45.0)
    ride_height_m: float = param("clearance of the canoe body above the water when flying "
                                 "(windage of the emerged hull, ORC 3.5.2)", "m", 0.3,
                                 min=0.0, max=3.0)


@dataclass(frozen=True, kw_only=True)
class TrimTab:
    """Keel trim tab (ORC eqs. 6.13-6.15)."""

    chord_m: float = param("tab chord", "m", min=0.01, max=2.0)
    span_m: float = param("tab span", "m", min=0.05, max=8.0)
    max_angle_deg: float = param("maximum tab angle", "deg", 15.0, min=0.0, max=45.0)


@dataclass(frozen=True, kw_only=True)
class Propeller:
    """Propeller installation with the ORC measurement names (ORC section 6.2)."""

    installation: str = param("installation type (ORC 6.2.1-6.2.4)", "", "shaft",
                              choices=("shaft", "strut", "aperture", "tractor"))
    blade_type: str = param("blade type", "", "folding",
                            choices=("folding", "feathering", "solid"))
    blades: int = param("number of blades", "", 2, min=2, max=6)
    twin: bool = param("twin screws (ORC 6.2.5)", "", False)
    prd_m: float = param("PRD, propeller diameter", "m", 0.45, min=0.0, max=2.0)
    phd_m: float = param("PHD, propeller hub diameter", "m", 0.08, min=0.0, max=0.6)
    phl_m: float = param("PHL, propeller hub length", "m", 0.10, min=0.0, max=1.0)
    psd_m: float = param("PSD, propeller shaft diameter", "m", 0.025, min=0.0, max=0.3)
    psa_deg: float = param("PSA, propeller shaft angle", "deg", 10.0, min=0.0, max=45.0)
    esl_m: float = param("ESL, exposed shaft length", "m", 0.5, min=0.0, max=5.0)
    st1_m: float = param("ST1, strut depth dimension", "m", 0.0, min=0.0, max=3.0)
    st2_m: float = param("ST2, strut dimension", "m", 0.0, min=0.0, max=3.0)
    st3_m: float = param("ST3, strut dimension", "m", 0.0, min=0.0, max=3.0)
    st4_m: float = param("ST4, strut dimension", "m", 0.0, min=0.0, max=3.0)
    st5_m: float = param("ST5, strut dimension", "m", 0.0, min=0.0, max=3.0)
    pip_m: float = param("PIP, aperture / in-line dimension", "m", 0.0, min=0.0, max=3.0)
    apt_m: float = param("APT, aperture top width (ORC eq. 6.28; 0: not measured)", "m", 0.0,
                         min=0.0, max=3.0)
    aph_m: float = param("APH, aperture height (ORC eq. 6.29; 0: not measured)", "m", 0.0,
                         min=0.0, max=3.0)
    apb_m: float = param("APB, aperture bottom width (ORC eq. 6.30; 0: not measured)", "m",
                         0.0, min=0.0, max=3.0)


@dataclass(frozen=True, kw_only=True)
class Stability:
    """Static stability: a GZ curve, or RM at 1 and 25 deg, or an inclining-test VCG.

    Precedence: ``gz_m`` if given, else ``vcg_m`` (with hydrostatics from offsets), else
    ``rm1_Nm``/``rm25_Nm``, else the ORC default RM (eq. 4.33).
    """

    gz_m: tuple[tuple[float, float], ...] = param(
        "righting-arm curve as [heel_deg, gz_m] pairs, heel increasing from 0", "deg, m",
        default_factory=tuple)
    rm1_Nm: float | None = param("righting moment at 1 deg heel", "N m", None,
                                 min=0.0, max=5.0e5, min_exclusive=True)
    rm25_Nm: float | None = param("righting moment at 25 deg heel", "N m", None,
                                  min=0.0, max=1.0e7, min_exclusive=True)
    vcg_m: float | None = param("vertical centre of gravity above the waterline "
                                "(inclining test)", "m", None, min=-6.0, max=10.0)
    lps_deg: float | None = param("limit of positive stability", "deg", None, min=60.0, max=180.0)
    water_ballast_kg: float = param("water ballast in the windward tank when filled (ORC 3.4.4; "
                                    "arm 0.9 x crew arm)", "kg", 0.0, min=0.0, max=20000.0)
    dss_area_m2: float = param("Dynamic Stability System foil planform area (0: no DSS)",
                               "m^2", 0.0, min=0.0, max=10.0)
    dss_arm_m: float = param("DSS foil lateral lever arm from the centreline", "m", 0.0,
                             min=0.0, max=10.0)
    dss_cl: float = param("DSS foil working lift coefficient", "", 0.3, min=0.0, max=1.5)
    dss_max_fraction: float = param("DSS righting moment cap, fraction of the hull RM at "
                                    "25 deg heel", "", 0.25, min=0.0, max=1.0)


@dataclass(frozen=True, kw_only=True)
class Crew:
    """Crew weight and position (ORC 4.4.3)."""

    weight_kg: float | None = param("total crew weight (None: ORC eq. 4.1, "
                                    "25.8 LSM0^1.4262, at most half the light displacement)",
                                    "kg", None, min=30.0, max=4000.0)
    body_weight_kg: float = param("average crew body weight", "kg", 89.0, min=30.0, max=150.0)
    arm_m: float | None = param("crew righting arm on the rail (None: from the beam)", "m",
                                None, min=0.0, max=8.0)
    z_m: float = param("height of the crew centre of gravity above the waterline", "m", 1.0,
                       min=-1.0, max=8.0)
    hiking: str = param("sportboat crew-arm extension (ORC 4.4.3): none, hiking straps (+0.5 m)"
                        " or trapeze (+1.2 m)", "", "none",
                        choices=("none", "hiking", "trapeze"))
    n_trapeze: int = param("number of crew on trapezes (with hiking = trapeze)", "", 0,
                           min=0, max=20)
    sportboat: bool = param("ORC Sportboat (affects crew rules and default LPS)", "", False)


@dataclass(frozen=True, kw_only=True)
class RigConfig:
    """Rig configuration that selects ORC coefficient sets (ORC Tables 5.2 and 5.5)."""

    backstay: bool = param("adjustable backstay", "", True)
    running_backstays: bool = param("running backstays", "", False)
    checkstays: bool = param("checkstays", "", False)
    forestay_adjust: str = param("adjustable forestay", "", "none",
                                 choices=("none", "fwd", "aft", "fwd_aft"))
    spreaders: int = param("number of spreader sets", "", 2, min=0, max=6)
    spreader_sweep: bool = param("swept spreaders", "", True)
    roller_furling: bool = param("headsail on a roller-furling system", "", False)
    low_tech_sails: bool = param("low-tech sail cloth (ORC Table 5.3 credit)", "", False)
    whisker_pole: bool = param("whisker pole for the jib downwind", "", False)
    non_manual_power: bool = param("non-manual power used for sail handling (ORC 3.7)", "",
                                   False)
    non_manual_power_use: str = param("what the non-manual power drives (ORC Table 3.1): rig, "
                                      "sheets or all", "", "sheets",
                                      choices=("rig", "sheets", "all"))
    carbon_mast: bool = param("carbon mast (ORC 6.8 pitch gyradius)", "", False)
    fiber_rigging: bool = param("PBO/carbon standing rigging (ORC 6.8: 0.2 x default weight)",
                                "", False)
    furling_mainsail: bool = param("in-mast or in-boom furling mainsail", "", False)
    inner_forestay_adjustable: bool = param("adjustable inner forestay (counts as a second "
                                            "backstay in ORC Table 5.2)", "", False)


@dataclass(frozen=True, kw_only=True)
class Rig:
    """Rig measurements (ORC section 5.2)."""

    p_m: float = param("P, mainsail luff length", "m", min=0.5, max=70.0)
    e_m: float = param("E, mainsail foot length", "m", min=0.3, max=25.0)
    bas_m: float = param("BAS, boom height above sheerline", "m", 1.5, min=0.0, max=6.0)
    i_m: float = param("I (IG), foretriangle height (headsail hoist)", "m", min=0.5, max=70.0)
    ig_m: float | None = param("IG, height of the forestay (None: equal to I)", "m", None,
                               min=0.0, max=70.0)
    j_m: float = param("J, foretriangle base", "m", min=0.3, max=25.0)
    isp_m: float | None = param("ISP, spinnaker hoist height (None: I)", "m", None,
                                min=0.5, max=75.0)
    spl_m: float | None = param("SPL, spinnaker pole length (None: J)", "m", None,
                                min=0.2, max=25.0)
    tps_m: float | None = param("TPS, tack point of an asymmetric spinnaker forward of the "
                                "mast (None: J)", "m", None, min=0.2, max=25.0)
    hbi_m: float = param("HBI, height of the sheerline above the waterline at the mast",
                         "m", 1.0, min=0.0, max=6.0)
    mdt1_m: float = param("MDT1, mast section transverse dimension", "m", 0.12, min=0.0, max=2.0)
    mdl1_m: float = param("MDL1, mast section longitudinal dimension", "m", 0.18, min=0.0, max=2.0)
    mdt2_m: float | None = param("MDT2, mast top transverse dimension (None: MDT1)", "m", None,
                                 min=0.0, max=2.0)
    mdl2_m: float | None = param("MDL2, mast top longitudinal dimension (None: MDL1)", "m",
                                 None, min=0.0, max=2.0)
    mast_weight_kg: float | None = param("mast weight (None: ORC default)", "kg", None,
                                         min=0.0, max=10000.0)
    rigging_weight_kg: float | None = param("standing-rigging wire weight for the windage "
                                            "(ORC eq. 5.31; None: aero default 0.0065 x "
                                            "displacement)", "kg", None, min=0.0, max=10000.0)
    rigging_non_round: bool = param("non-round (rod/profiled) rigging: windage Cd 0.25 "
                                    "instead of 1.0 (ORC Table 5.10)", "", False)
    x_mast_m: float | None = param("mast position aft of FP (None: J aft of the bow)", "m",
                                   None, min=-10.0, max=45.0)
    config: RigConfig = field(default_factory=RigConfig)


@dataclass(frozen=True, kw_only=True)
class Mainsail:
    """Mainsail girths (ORC 5.2.1). ``None`` girths get the triangular-main defaults."""

    mhb_m: float = param("MHB, head width", "m", 0.15, min=0.0, max=15.0)
    muw_m: float | None = param("MUW, upper (7/8) girth", "m", None, min=0.0, max=25.0)
    mtw_m: float | None = param("MTW, three-quarter girth", "m", None, min=0.0, max=25.0)
    mhw_m: float | None = param("MHW, half girth", "m", None, min=0.0, max=25.0)
    mqw_m: float | None = param("MQW, quarter girth", "m", None,
                                min=0.0, max=25.0, min_exclusive=True)
    boom_depth_m: float = param("BD, boom depth (penalised above 0.06 E)", "m", 0.15,
                                min=0.0, max=2.0)
    battens: str = param("batten configuration", "", "standard",
                         choices=("standard", "full", "none"))


@dataclass(frozen=True, kw_only=True)
class Headsail:
    """Jib or genoa (ORC 5.2.2)."""

    name: str = param("sail name, unique in the boat", "")
    hlu_m: float = param("HLU, luff length", "m", min=0.5, max=80.0)
    hlp_m: float = param("HLP, luff perpendicular (LPG)", "m", min=0.1, max=40.0)
    hhb_m: float = param("HHB, head width", "m", 0.05, min=0.0, max=5.0)
    huw_m: float | None = param("HUW, upper girth (None: triangular)", "m", None, min=0.0, max=40.0)
    htw_m: float | None = param("HTW, three-quarter girth (None: triangular)", "m", None,
                                min=0.0, max=40.0)
    hhw_m: float | None = param("HHW, half girth (None: triangular)", "m", None, min=0.0, max=40.0)
    hqw_m: float | None = param("HQW, quarter girth (None: triangular)", "m", None,
                                min=0.0, max=40.0)
    battens: bool = param("battened headsail", "", False)
    roller_furling: bool | None = param("on a roller furler (None: rig.config)", "", None)


@dataclass(frozen=True, kw_only=True)
class Spinnaker:
    """Spinnaker (ORC 5.2.3). Give the girths, or an area, or neither (default area)."""

    name: str = param("sail name, unique in the boat", "")
    type: str = param("spinnaker type", "",
                      choices=("symmetric", "asymmetric_pole", "asymmetric_centreline"))
    slu_m: float | None = param("SLU, luff length", "m", None, min=0.5, max=80.0)
    sle_m: float | None = param("SLE, leech length (None: SLU)", "m", None, min=0.0, max=80.0)
    sfl_m: float | None = param("SFL, foot length", "m", None, min=0.2, max=50.0)
    shw_m: float | None = param("SHW, half width", "m", None, min=0.0, max=50.0)
    area_m2: float | None = param("sail area when girths are not measured", "m^2", None,
                                  min=0.5, max=3000.0)


@dataclass(frozen=True, kw_only=True)
class FlyingHeadsail:
    """Headsail set flying: code zero and the like (ORC 5.2.5)."""

    name: str = param("sail name, unique in the boat", "")
    hlu_m: float = param("luff length", "m", min=0.5, max=80.0)
    hlp_m: float | None = param("luff perpendicular", "m", None, min=0.1, max=50.0)
    hfl_m: float | None = param("foot length", "m", None, min=0.0, max=50.0)
    hhw_m: float | None = param("half width", "m", None, min=0.0, max=50.0)
    area_m2: float | None = param("sail area when girths are not measured", "m^2", None,
                                  min=0.5, max=2000.0)
    battens: bool = param("battened", "", False)
    tack_m: float | None = param("tack position forward of the stem (None: on the stem)", "m",
                                 None, min=0.0, max=10.0)


@dataclass(frozen=True, kw_only=True)
class Mizzen:
    """Mizzen and its staysail (ketch and yawl rigs)."""

    py_m: float = param("PY, mizzen luff", "m", min=0.5, max=50.0)
    ey_m: float = param("EY, mizzen foot", "m", min=0.3, max=20.0)
    bay_m: float = param("BAY, mizzen boom height above sheer", "m", 1.2, min=0.0, max=6.0)
    x_mast_m: float | None = param("mizzen mast position aft of FP", "m", None, min=-10.0, max=45.0)
    staysail_area_m2: float = param("mizzen staysail area (0: none)", "m^2", 0.0,
                                    min=0.0, max=1000.0)


@dataclass(frozen=True, kw_only=True)
class MassProperties:
    """Mass properties for the dynamics. ``None``: documented defaults.

    Defaults (see ``docs/boat.md``): mass = canoe-body volume x seawater density plus keel
    and rudder volume; LCG = LCB; VCG from the GZ slope if no inclining test; radii of
    gyration: roll 0.38 BMAX (hull + rig typical; Fossen 2021 ch. 7 ship values span
    0.33-0.40 B), pitch from ORC eq. 6.71-6.73, yaw equal to pitch.
    """

    mass_kg: float | None = param("total mass in sailing trim, crew included", "kg", None,
                                  min=20.0, max=2.5e5)
    lcg_m: float | None = param("longitudinal centre of gravity aft of FP", "m", None,
                                min=-5.0, max=45.0)
    vcg_m: float | None = param("vertical centre of gravity above the waterline", "m", None,
                                min=-6.0, max=10.0)
    r_roll_m: float | None = param("radius of gyration in roll", "m", None, min=0.05, max=20.0)
    r_pitch_m: float | None = param("radius of gyration in pitch", "m", None, min=0.1, max=30.0)
    r_yaw_m: float | None = param("radius of gyration in yaw", "m", None, min=0.1, max=30.0)


@dataclass(frozen=True, kw_only=True)
class Dynamics:
    """Overrides of the added-mass and damping estimates (``None``: estimated, see docs/sim.md).

    Added masses are given as positive magnitudes (Fossen's -X_udot etc.).
    """

    x_udot_kg: float | None = param("surge added mass", "kg", None, min=0.0, max=1.0e6)
    y_vdot_kg: float | None = param("sway added mass", "kg", None, min=0.0, max=1.0e6)
    z_wdot_kg: float | None = param("heave added mass", "kg", None, min=0.0, max=1.0e6)
    k_pdot_kgm2: float | None = param("roll added inertia", "kg m^2", None, min=0.0, max=1.0e8)
    m_qdot_kgm2: float | None = param("pitch added inertia", "kg m^2", None, min=0.0, max=1.0e8)
    n_rdot_kgm2: float | None = param("yaw added inertia", "kg m^2", None, min=0.0, max=1.0e8)
    roll_damping_quadratic: float | None = param("quadratic roll damping K_pp", "kg m^2", None,
                                                 min=0.0, max=1.0e9)
    yaw_damping_quadratic: float | None = param("quadratic yaw damping N_rr", "kg m^2", None,
                                                min=0.0, max=1.0e9)


@dataclass(frozen=True, kw_only=True)
class Boat:
    """A complete boat: the ORC input set plus mass properties for the dynamics."""

    name: str = param("boat name")
    hull: Hull = field(default_factory=Hull)
    keel: Keel | None = None
    rudders: tuple[Rudder, ...] = ()
    centreboard: Centreboard | None = None
    water_ballast: WaterBallast | None = None
    hydrofoil: Hydrofoil | None = None
    trim_tab: TrimTab | None = None
    propeller: Propeller | None = None
    stability: Stability = field(default_factory=Stability)
    crew: Crew = field(default_factory=Crew)
    rig: Rig | None = None
    mainsail: Mainsail = field(default_factory=Mainsail)
    headsails: tuple[Headsail, ...] = ()
    spinnakers: tuple[Spinnaker, ...] = ()
    flying_headsails: tuple[FlyingHeadsail, ...] = ()
    mizzen: Mizzen | None = None
    mass: MassProperties = field(default_factory=MassProperties)
    dynamics: Dynamics = field(default_factory=Dynamics)
    division: str = param("ORC division for the non-manual power factor (ORC Table 3.1)", "",
                          "performance", choices=("performance", "cruiser_racer"))
    dynamic_allowance: bool = param("dynamic allowance applies (ORC 3.6: IMS Appendix 1 "
                                    "cruiser/racer, or older than 30 years)", "", False)
    description: str = param("free text: source of the data, what is invented", "", "",
                             max_len=4000)
    source_file: str = param("path of the file this boat was loaded from (set by the loader)",
                             "", "")

    @property
    def rudder(self) -> Rudder | None:
        """The (first) rudder, or None."""
        return self.rudders[0] if self.rudders else None
