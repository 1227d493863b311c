"""Righting moment, ORC VPP section 4.4 (eqs. 4.28-4.33).

``RM = RM_hull + RM_crew + RMV + RM_movable_ballast + RM_DSS`` (eq. 4.28), all odd in heel.

* Hull: ``displacement g GZ(phi)`` from the GZ curve in sailing trim (``stability.gz_m``),
  else from an inclining-test VCG (``vcg_m``, main-dimension hydrostatics, see
  :func:`metacentric_height_m`), else from RM at 1 deg (``rm1_Nm``, with ``rm25_Nm`` shaping
  it), else the ORC default RM (eq. 4.33). Without a curve the shape is
  ``GM sin(phi) cos(pi phi / (2 LPS))``. Beyond the last tabulated heel the curve is
  continued to zero at the limit of positive stability (``lps_deg``; default 103 deg, 90 deg
  for a sportboat: the eq. 4.33 floors) and to 180 deg.
* Crew: eqs. 4.30-4.31 (LSM0 > 4.9 m: all but two on the rail at the average half-beam of the
  occupied deck length, 0.53 m each; helmsman and trimmer at 70 % of the half beam; smaller
  boats all on the rail), sportboat hiking (+0.5 m) and trapeze (+1.2 m) arms, scaled by the
  crew position in [-1, 1] (ORC 2019 optimisation parameter).
* RMV: eq. 4.32, read as ``5.955e-5/3 DSPL LSM1 (1 - 6.25 (B/sqrt(AMS1) - 2.1)) SLR phi``
  with DSPL in kg, LSM in m, phi in degrees, SLR = V[kn]/sqrt(LSM[ft]), the result in kg m
  (times g). The doc prints the bracket as "1 - 6.25 B/sqrt(AMS1) - 2.1", which would give
  RMV of -12 % of RM at 20 deg for the YD-41; the reading used gives -3 %.
* Movable ballast: canting keel (``keel.max_cant_deg`` with ``keel.ballast_kg``) canted to
  windward, CG at 0.85 of the fin span below the root (bulb); water ballast (ORC 3.4.4) in
  the windward tank at 0.9 x the crew arm and 0.5 x the aft freeboard high
  (:mod:`forces.stability.ballast`).
* DSS: lift ``q A CL`` at the lateral arm, capped at ``dss_max_fraction`` of the hull RM at 25
  deg (ORC 4.4: "capped at a percentage of the typical sailing righting moment").
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from yachtsim.forces.boat.derive import HullParameters, crew_weight_kg
from yachtsim.forces.boat.model import Boat
from yachtsim.forces.constants import DEG, KNOT, RHO_WATER, G
from yachtsim.forces.errors import UserError
from yachtsim.forces.interp import Cubic, cubic1, cubic_arrays, pchip
from yachtsim.forces.jit import njit

FT = 0.3048

# ORC eq. 4.33 regression coefficients
A_DEFAULT_RM = (-0.00410481856369339, -0.0000399900056441, -0.0001700878169134,
                0.00001918314177143, 0.00360273975568493)


@dataclass(frozen=True)
class StabilityModel:
    """Precomputed righting-moment data of one boat (SI)."""

    heel_nodes_rad: np.ndarray  # GZ table, 0..pi
    gz_nodes_m: np.ndarray
    gz: Cubic  # the C1 (PCHIP) GZ interpolant through the nodes, 0..pi (forces.interp)
    displacement_kg: float
    crew_kg: float
    crew_moment_kgm: float  # crew weight x arm, upright (eq. 4.30/4.31 without cos)
    crew_arm_m: float  # CARM
    rmv_coef: float  # RMV = rmv_coef * V * phi (N m per (m/s rad))
    ballast_kg: float
    ballast_depth_m: float
    cant_rad: float
    dss_coef: float  # 0.5 rho A CL arm
    dss_cap_nm: float
    rm4_m: float
    lps_deg: float
    source: str
    water_ballast_moment_kgm: float = 0.0  # ORC 3.4.4: tank weight x 0.9 crew arm
    water_ballast_height_kgm: float = 0.0  # tank weight x its height above the boat's CG
    notes: tuple[str, ...] = ()

    @cached_property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The model flattened for the compiled kernel (:func:`stability_arrays`)."""
        return stability_arrays(self)


def default_rm1_kgm(hp: HullParameters, sa_m2: float, ha_m: float) -> float:
    """ORC eq. 4.33: default RM at 1 deg (kg m): 1.05575 (a0 + a1 BTR + a2 VOL^(1/3)/L
    + a3 SA HA / B^3 + a4 B / VOL^(1/3)) DSPM L, with L = LSM1, B = effective beam."""
    a0, a1, a2, a3, a4 = A_DEFAULT_RM
    vol3 = hp.volume_m3 ** (1.0 / 3.0)
    b = hp.b_eff_m
    lsm = hp.lsm1_m
    return 1.05575 * (a0 + a1 * hp.btr + a2 * vol3 / lsm + a3 * sa_m2 * ha_m / b**3
                      + a4 * b / vol3) * hp.displacement_kg * lsm


def upwind_sail_area_and_arm(boat: Boat, hp: HullParameters) -> tuple[float, float]:
    """Simple upwind sail area and heeling arm HA of eq. 4.33 (the aero model has the exact
    ORC areas): main 0.5 P E x 1.15 (roach) with CE at 0.39 P + BAS, the largest headsail
    0.5 HLU HLP with CE at 0.39 I; ``HA = CEH + HBI + 0.45 DHKA`` (DHKA = Tmax)."""
    r = boat.rig
    if r is None:
        return 0.0, 0.0
    am = 0.5 * r.p_m * r.e_m * 1.15
    hs = max(boat.headsails, key=lambda h: h.hlu_m * h.hlp_m, default=None)
    aj = 0.5 * hs.hlu_m * hs.hlp_m if hs else 0.5 * r.i_m * r.j_m
    ceh = (am * (0.39 * r.p_m + r.bas_m) + aj * 0.39 * r.i_m) / (am + aj)
    return am + aj, ceh + r.hbi_m + 0.45 * hp.draft_max_m


def metacentric_height_m(hp: HullParameters, vcg_m: float) -> float:
    """GM (m) from a VCG above the waterline with main-dimension hydrostatics: centre of
    buoyancy 0.424 Tc below the waterline (elliptic sections), ``BM = I_T / Vol`` with the
    waterplane inertia ``I_T = (0.096 + 0.89 Cwp^2)/12 LWL BWL^3`` (exact for a rectangle)."""
    it = (0.096 + 0.89 * hp.cwp**2) / 12.0 * hp.lwl_m * hp.bwl_m**3
    bm = it / hp.volume_m3
    return -0.424 * hp.tc_m + bm - vcg_m


def gz_shape(heel_rad: np.ndarray, lps_rad: float) -> np.ndarray:
    """Default GZ shape per unit GM: ``sin(phi) cos(pi phi / (2 LPS))`` (zero at the LPS)."""
    return np.sin(heel_rad) * np.cos(0.5 * np.pi * heel_rad / lps_rad)


def _extend_to_180(h: np.ndarray, gz: np.ndarray, lps_deg: float) -> tuple[np.ndarray,
                                                                             np.ndarray]:
    """Continue a tabulated GZ curve linearly to 0 at the LPS, then to a negative minimum of
    -0.25 max(GZ) halfway to 180 deg and back to 0 at 180 deg."""
    lps = math.radians(lps_deg)
    hmax = float(h[-1])
    if hmax >= math.pi - 1e-9:
        return h, gz
    gmax = float(np.max(gz))
    ext_h = [lps] if lps > hmax + 1e-6 else []
    ext_g = [0.0] if ext_h else []
    mid = 0.5 * (max(lps, hmax) + math.pi)
    ext_h += [mid, math.pi]
    ext_g += [-0.25 * gmax, 0.0]
    return np.concatenate([h, ext_h]), np.concatenate([gz, ext_g])


def crew_moment(boat: Boat, hp: HullParameters, crew_kg: float) -> tuple[float, float, str]:
    """Crew weight x arm (kg m, upright) of ORC eqs. 4.30-4.31, the rail arm CARM and a note."""
    c = boat.crew
    body = c.body_weight_kg
    n = crew_kg / body
    half_b = hp.beam_max_m / 2.0
    ext = {"none": 0.0, "hiking": 0.5, "trapeze": 0.5}[c.hiking]
    big = hp.lsm0_m > 4.9
    n_rail = max(n - 2.0, 0.0) if big else n
    if c.arm_m is not None:
        carm = c.arm_m
        how = "crew.arm_m given"
    else:
        # average half-beam over the occupied deck length, deck plan y = B/2 (1 - (2x/LOA)^2)
        occ = n_rail * 0.53
        carm = half_b * (1.0 - (occ / hp.loa_m) ** 2 / 3.0)
        how = f"CARM = average half-beam over {occ:.2f} m of deck"
    w_rail = n_rail * body
    moment = (carm + ext) * w_rail
    if c.hiking == "trapeze" and c.n_trapeze > 0:
        n_tr = min(c.n_trapeze, n_rail)
        moment += (1.2 - 0.5) * n_tr * body  # trapeze crew 1.2 m outside instead of 0.5
    if big:
        moment += 0.7 * 2.0 * half_b * body * min(n, 2.0) / 2.0  # eq. 4.30 second term
    return moment, carm, how


def build_stability(boat: Boat, hp: HullParameters, keel_canted: bool = False,
                    water_ballast_kg: float = 0.0, ballast_windward: bool = True
                    ) -> StabilityModel:
    """Precompute the righting-moment model of ``boat`` (ORC 4.4). ``water_ballast_kg`` > 0:
    the tank is full (its weight is in ``hp``), in the windward tank (``ballast_windward``)
    or on the centreline (fresh water ballast downwind, ORC 3.4.4)."""
    st = boat.stability
    notes: list[str] = []
    disp = hp.displacement_kg
    sport = boat.crew.sportboat
    lps_deg = st.lps_deg if st.lps_deg is not None else (90.0 if sport else 103.0)
    if st.gz_m:
        arr = np.array(st.gz_m, float)
        h, gz = np.radians(arr[:, 0]), arr[:, 1]
        if h[0] > 0:
            h, gz = np.concatenate([[0.0], h]), np.concatenate([[0.0], gz])
        if st.lps_deg is None:
            # a curve that stays positive: LPS at least 30 deg past the last point
            lps_deg = max(lps_deg, float(np.degrees(h[-1])) + 30.0) if gz[-1] > 0 else lps_deg
        source = "gz_curve"
    else:
        if st.vcg_m is not None and st.rm1_Nm is None:
            gm = metacentric_height_m(hp, st.vcg_m)
            source = "vcg"
            notes.append(f"stability: GM = {gm:.2f} m from VCG {st.vcg_m:.2f} m and the "
                         "main-dimension hydrostatics (KB 0.424 Tc below WL, BM from Cwp)")
            if gm <= 0:
                raise UserError(f"{boat.source_file}: stability.vcg_m = {st.vcg_m}: gives "
                                f"GM = {gm:.2f} m <= 0 (the boat capsizes)")
        elif st.rm1_Nm is not None:
            gm = st.rm1_Nm / (disp * G * math.sin(DEG))
            source = "rm1"
        else:
            sa, ha = upwind_sail_area_and_arm(boat, hp)
            rm1 = default_rm1_kgm(hp, sa, ha) * G
            gm = max(rm1, 1.0) / (disp * G * math.sin(DEG))
            source = "default_rm_4.33"
            notes.append(f"stability: default RM@1 (ORC eq. 4.33) = {rm1:.0f} N m, "
                         f"LPS {lps_deg:.0f} deg (the 4.33 floor)")
        h = np.radians(np.linspace(0.0, lps_deg, 207))
        gz = gm * gz_shape(h, math.radians(lps_deg))
        if st.rm1_Nm is not None and st.rm25_Nm is not None:
            # blend the shape so that RM(25) matches
            g25 = gm * float(gz_shape(np.array(25 * DEG), math.radians(lps_deg)))
            target = st.rm25_Nm / (disp * G)
            k = target / g25 if g25 > 0 else 1.0
            ramp = np.clip(h / (25 * DEG), 0.0, 1.0)
            gz = gz * (1.0 + (k - 1.0) * ramp)
    h, gz = _extend_to_180(h, gz, lps_deg)
    cw = crew_weight_kg(boat, hp)
    moment, carm, how = crew_moment(boat, hp, cw)
    notes.append(f"crew: {cw:.0f} kg, {how}")
    # RMV (eq. 4.32), per (V in m/s) and phi in rad -> N m
    shape = 1.0 - 6.25 * (hp.b_eff_m / math.sqrt(hp.ams1_m2) - 2.1)
    lsm_ft = hp.lsm1_m / FT
    rmv_coef = (5.955e-5 / 3.0 * disp * hp.lsm1_m * shape / KNOT / math.sqrt(lsm_ft)
                / DEG * G)
    k = boat.keel
    ballast = k.ballast_kg if (k is not None and k.ballast_kg is not None) else 0.0
    cant = math.radians(k.max_cant_deg) if (k is not None and keel_canted) else 0.0
    depth = 0.85 * k.span_m if k is not None else 0.0
    gz_c = pchip(h, gz, "hold")
    gz25 = float(gz_c(25 * DEG))
    dss_coef = 0.5 * RHO_WATER * st.dss_area_m2 * st.dss_cl * st.dss_arm_m
    wb_a = wb_b = 0.0
    if water_ballast_kg > 0:
        from yachtsim.forces.stability.ballast import tank, tank_moment_terms

        t = tank(boat, hp.loa_m, hp.lwl_m, carm)
        if t is not None:
            t = dataclasses.replace(t, mass_kg=water_ballast_kg)
            wb_a, wb_b = tank_moment_terms(t, ballast_windward)
            where = (f"windward tank, arm {t.arm_m:.2f} m, VCG {t.vcg_m:.2f} m"
                     if ballast_windward else "on the centreline")
            notes.append(f"water ballast: {water_ballast_kg:.0f} kg, {where} (ORC 3.4.4)")
    return StabilityModel(
        heel_nodes_rad=h, gz_nodes_m=gz, gz=gz_c, displacement_kg=disp, crew_kg=cw,
        crew_moment_kgm=moment, crew_arm_m=carm, rmv_coef=rmv_coef, ballast_kg=ballast,
        ballast_depth_m=depth, cant_rad=cant, dss_coef=dss_coef,
        dss_cap_nm=st.dss_max_fraction * disp * G * gz25, rm4_m=0.43 * hp.draft_max_m,
        water_ballast_moment_kgm=wb_a, water_ballast_height_kgm=wb_b,
        lps_deg=lps_deg, source=source, notes=tuple(notes))


@dataclass(frozen=True)
class RMResult:
    """Righting-moment components (N m), all odd in heel (ORC eq. 4.28)."""

    hull_Nm: np.ndarray
    crew_Nm: np.ndarray
    rmv_Nm: np.ndarray
    ballast_Nm: np.ndarray
    dss_Nm: np.ndarray
    total_Nm: np.ndarray

    def components(self) -> dict[str, np.ndarray]:
        return {"hull": self.hull_Nm, "crew": self.crew_Nm, "rmv": self.rmv_Nm,
                "movable_ballast": self.ballast_Nm, "dss": self.dss_Nm}


def _stab(model: object) -> StabilityModel:
    return model if isinstance(model, StabilityModel) else model.stability  # type: ignore


def righting_arm_m(model: object, heel_rad: np.ndarray) -> np.ndarray:
    """GZ (m) in sailing trim, odd in heel, defined over (-pi, pi]: the C1 (PCHIP)
    interpolant ``StabilityModel.gz`` of the GZ nodes (``forces.interp``), so the righting
    moment has a continuous slope through every tabulated heel (no equilibrium sticks to a
    table point). The simulator's restoring uses the same interpolant
    (``StabilityModel.gz``; ``gz.scalar(abs(phi))`` for one float)."""
    s = _stab(model)
    h = np.asarray(heel_rad, float)
    a = np.abs(h)
    a = np.where(a > np.pi, 2 * np.pi - a, a)
    return np.sign(h) * s.gz(a)


def limit_of_positive_stability_deg(model: object) -> float:
    """Heel (deg) where the GZ curve in sailing trim (the C1 interpolant) first falls
    through zero past its peak: the limit of positive stability the certificate prints."""
    s = _stab(model)
    h = np.radians(np.arange(1.0, 180.01, 0.05))
    gz = s.gz(h)
    neg = np.flatnonzero((gz[1:] <= 0.0) & (gz[:-1] > 0.0))
    if neg.size == 0:
        return 180.0
    k = int(neg[0])
    return float(np.degrees(h[k] + (h[k + 1] - h[k]) * gz[k] / (gz[k] - gz[k + 1])))


STAB_COLS = ("gz_slope_lo", "gz_slope_hi", "displacement_kg", "crew_moment_kgm", "rmv_coef",
             "ballast_kg", "ballast_depth_m", "cant_rad", "water_ballast_moment_kgm", "dss_coef",
             "dss_cap_nm", "water_ballast_height_kgm")


def stability_arrays(model: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(GZ knots, GZ cubic coefficients, :data:`STAB_COLS`) of a model: the arguments of
    :func:`righting_moment1` (the compiled kernel's form)."""
    s = _stab(model)
    kn, co, lo, hi = cubic_arrays(s.gz)
    sc = np.array([lo, hi, s.displacement_kg, s.crew_moment_kgm, s.rmv_coef, s.ballast_kg,
                   s.ballast_depth_m, s.cant_rad, s.water_ballast_moment_kgm, s.dss_coef,
                   s.dss_cap_nm, s.water_ballast_height_kgm], dtype=float)
    return kn, co, sc


@njit
def righting_arm1(gz_knots: np.ndarray, gz_coef: np.ndarray, sc: np.ndarray,
                  heel_rad: float) -> float:
    """:func:`righting_arm_m` for one float (compiled): the same C1 GZ interpolant."""
    a = abs(heel_rad)
    if a > math.pi:
        a = 2 * math.pi - a
    g = cubic1(gz_knots, gz_coef, sc[0], sc[1], a)
    return g if heel_rad >= 0 else -g


@njit
def righting_moment1(gz_knots: np.ndarray, gz_coef: np.ndarray, sc: np.ndarray,
                     heel_rad: float, speed_ms: float, crew: float) -> float:
    """:func:`righting_moment` ``total_Nm`` for floats, compiled (``forces.jit``): the
    simulator's restoring calls it every RK4 stage."""
    sgn = 1.0 if heel_rad >= 0 else -1.0
    a = abs(heel_rad)
    ca = math.cos(a)
    total = sc[2] * G * righting_arm1(gz_knots, gz_coef, sc, heel_rad)
    total += sgn * crew * sc[3] * G * ca + sgn * sc[4] * abs(speed_ms) * a
    if sc[5] > 0 and sc[7] > 0:
        total += sgn * sc[5] * G * sc[6] * (
            math.sin(sc[7]) * ca - (1 - math.cos(sc[7])) * math.sin(a))
    if sc[8] > 0:  # the windward tank (forces.stability.ballast)
        total += sgn * G * (sc[8] * ca - sc[11] * math.sin(a))
    if sc[9] > 0:
        total += sgn * min(sc[9] * speed_ms * speed_ms * ca, sc[10])
    return total


def righting_arm_scalar(model: object, heel_rad: float) -> float:
    """:func:`righting_arm1` for a model and a Python float."""
    kn, co, sc = _stab(model).arrays
    return righting_arm1(kn, co, sc, float(heel_rad))


def righting_moment_scalar(model: object, heel_rad: float, speed_ms: float,
                           crew: float = 1.0) -> float:
    """:func:`righting_moment1` for a model and Python floats (tested equal to the array
    function, ``tests/test_sim_mass.py``)."""
    kn, co, sc = _stab(model).arrays
    return righting_moment1(kn, co, sc, float(heel_rad), float(speed_ms), float(crew))


def righting_moment(model: object, heel_rad: np.ndarray, speed_ms: np.ndarray,
                    crew: np.ndarray | float = 1.0) -> RMResult:
    """ORC eq. 4.28 righting moment (N m) at heel (rad), speed (m/s) and crew position
    (1 full to windward .. -1 full to leeward). Odd in heel."""
    s = _stab(model)
    h = np.asarray(heel_rad, float)
    v = np.asarray(speed_ms, float)
    sgn = np.where(h >= 0, 1.0, -1.0)
    a = np.abs(h)
    hull = s.displacement_kg * G * righting_arm_m(s, h)
    crew_nm = sgn * np.asarray(crew, float) * s.crew_moment_kgm * G * np.cos(a)
    rmv = sgn * s.rmv_coef * np.abs(v) * a
    if s.ballast_kg > 0 and s.cant_rad > 0:
        bal = sgn * s.ballast_kg * G * s.ballast_depth_m * (
            math.sin(s.cant_rad) * np.cos(a) - (1 - math.cos(s.cant_rad)) * np.sin(a))
    else:
        bal = np.zeros_like(hull)
    if s.water_ballast_moment_kgm > 0:
        bal = bal + sgn * G * (s.water_ballast_moment_kgm * np.cos(a)
                               - s.water_ballast_height_kgm * np.sin(a))
    if s.dss_coef > 0:
        dss = sgn * np.minimum(s.dss_coef * v * v * np.cos(a), s.dss_cap_nm)
    else:
        dss = np.zeros_like(hull)
    total = hull + crew_nm + rmv + bal + dss
    return RMResult(hull_Nm=hull, crew_Nm=crew_nm + 0 * hull, rmv_Nm=rmv + 0 * hull,
                    ballast_Nm=bal, dss_Nm=dss + 0 * hull, total_Nm=total)
