"""ORC chapter 6 resistance at the model level: trends, hand values, invariants."""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.boat.model import Propeller, TrimTab
from yachtsim.forces.constants import KNOT
from yachtsim.forces.hydro import COMPONENTS, build_hydro, induced, resistance_orc, transom
from yachtsim.forces.hydro.rail_under import rail_under_drag

ROOT = Path(__file__).resolve().parent.parent
BOATS = ROOT / "scenarios" / "boats"


@functools.cache
def model(name: str = "yd41.toml"):
    return build_hydro(load_boat(BOATS / name))


def test_all_components_present_and_broadcast():
    m = model()
    v = np.linspace(0.5, 5.0, 7)[:, None]
    heel = np.radians([0.0, 15.0, 30.0])[None, :]
    r = resistance_orc(m, v, heel, 3000.0, 6.0, twa_rad=0.8)
    assert set(r.components) == set(COMPONENTS)
    for c in r.components.values():
        assert c.shape == (7, 3)
    assert r.total_N.shape == (7, 3)
    assert np.allclose(r.total_N, sum(r.components.values()))
    assert np.all(np.isfinite(r.total_N))


@pytest.mark.parametrize("name", ["yd41.toml", "orc40.toml", "sportboat.toml"])
def test_drag_rises_with_speed(name):
    m = model(name)
    v = np.linspace(0.2, 1.0, 200) * 1.6 * math.sqrt(9.80665 * m.lsm1_m) * 0.5
    for heel in (0.0, 0.35):
        r = resistance_orc(m, v, heel, 0.0, 5.0, twa_rad=np.radians(40))
        assert np.all(np.diff(r.total_N) > 0)


def test_induced_drag_rises_with_side_force_and_leeway():
    m = model()
    fs = np.linspace(0.0, 8000.0, 50)
    r = resistance_orc(m, 3.3, np.radians(20), fs, 6.0, twa_rad=np.radians(40))
    ind = r.components["induced_appendages"] + r.components["induced_hull"]
    assert np.all(np.diff(ind) > 0)
    assert np.all(np.diff(r.leeway_rad) > 0)
    assert np.all(np.diff(r.total_N) > 0)
    # DI ~ F^2: doubling the side force far from zero gives about 4x
    r2 = resistance_orc(m, 3.3, np.radians(20), [3000.0, 6000.0], 6.0, twa_rad=0.7)
    ia = r2.components["induced_appendages"]
    assert 3.5 < ia[1] / ia[0] < 4.5


def test_induced_drag_formula_and_corrections():
    # eq. 6.33: DI = F^2/(rho pi V^2 Te^2) = 4000^2/(1025 pi 9 4) = 138.00 N
    assert induced.induced_drag(np.array(4000.0), np.array(3.0), 2.0, 1025.0) == pytest.approx(
        16e6 / (1025 * math.pi * 9 * 4))
    # rudder area: 0 upright, 2 sin(3 phi): 1 at 10 deg, 2 at and beyond 30 deg
    assert induced.rudder_area_factor(np.radians([0, 10, 30, 45])) == pytest.approx(
        [0.0, 1.0, 2.0, 2.0])
    # heel multiplier fades out when drive/side force exceeds 0.4
    assert induced.heel_multiplier(0.0, 0.1) == pytest.approx(1.2)
    assert induced.heel_multiplier(0.0, 0.45) == pytest.approx(1.0)
    assert 1.0 < induced.heel_multiplier(0.0, 0.3) < 1.2
    # funsteady (6.44): TWS 20 kn, Vol 2 m^3: 1 - ((20-10)/5)^2/200 = 0.98; bounded by 0.9
    assert induced.funsteady(20 * KNOT, 2.0) == pytest.approx(0.98)
    assert induced.funsteady(60 * KNOT, 0.5) == pytest.approx(0.9)
    # keel-root factor (6.35-6.43): deep root -> 1; root at the surface with no wave -> 0.5
    assert induced.keel_root_factor(0.0, 0.3, 1.0, 10.0, 6.0, 1025, 9.81) == pytest.approx(1.0)
    assert induced.keel_root_factor(0.0, 0.2, 0.0, 10.0, 6.0, 1025, 9.81) == pytest.approx(0.5)
    # twin daggerboards (trough weight 0): no reduction
    assert induced.keel_root_factor(0.0, 0.2, 0.0, 10.0, 6.0, 1025, 9.81, 0.0) == 1.0
    # E_w (6.43) at 10 kn: 10 (1 - 0.8375 * 1.174^(-0.00248*3162.28)) = 7.6213
    assert induced.wave_energy_ew(10.0) == pytest.approx(7.6213, rel=1e-3)


def test_rail_under_hand_value():
    # eq. 6.60: 0.0004 * 1000 N * (40 - 30)^2 = 40 N; zero up to 30 deg
    assert rail_under_drag(np.array(1000.0), np.radians(40.0)) == pytest.approx(40.0)
    assert rail_under_drag(np.array(1000.0), np.radians(29.0)) == 0.0


def test_raw_hand_value():
    # eq. 6.62 for the YD-41 at 3.3 m/s, TWS 12 kn, TWA 40 deg (feet/pounds, see waves.py):
    # L = 0.3194 (2*11.534721 + 12.111457) = 11.236779 m = 36.86607 ft
    # f(Vt) 25/45-ft baselines at 12 kn: 9.975 + (11.86607/20)(7.481 - 9.975) = 8.495301
    # f(L30) = 0.5059 log10(36.86607/30) + 1 = 1.045281 ; f(beta) = 1
    # bracket = 0.00146 + 0.010395 (0.238640 - 0.25) + (5.23^-3.533578 - 5.23^-3.327)/8.494
    #           + 0.000166 (7.95 - 4.443) + 0.00191 (0.314364 - 0.325) = 0.00176507
    # R = 0.64*2*64*36.86607*8.495301*0.55*1.045281*0.00176507 = 26.0347 lbf = 115.808 N
    m = model()
    r = resistance_orc(m, 3.3, 0.0, 0.0, 12 * KNOT, twa_rad=np.radians(40))
    assert float(r.components["waves"]) == pytest.approx(115.808, rel=1e-4)
    # no RAW downwind (f(beta) clipped at 0), more RAW in more wind
    r2 = resistance_orc(m, 3.3, 0.0, 0.0, [12 * KNOT, 20 * KNOT], twa_rad=[np.pi, 0.7])
    assert r2.components["waves"][0] == 0.0 and r2.components["waves"][1] > 115.808


def test_pitch_gyradius():
    # eq. 6.71-6.73 YD-41: LSMH = 0.3194 (2*11.534721 + 12.111457) = 11.236779,
    # KYY = 0.222 (12.111457 + 11.236779)/2 = 2.591654, KYY/LSMH = 0.230640
    # GYR = 0.230640 + 0.008 (2 spreader sets: 0.002 x (6 - 2)) = 0.238640
    m = model()
    assert m.gyr == pytest.approx(0.238640, abs=1e-6)
    assert m.kyy_m == pytest.approx(0.238640 * 11.236779, rel=1e-5)


def test_transom_continuous_and_hoerner():
    fn = np.linspace(0.15, 0.8, 2000)
    imm = transom.transom_immersion(fn, 3.0, 9.0, 0.0, -0.05)
    assert np.all(np.isfinite(imm))
    assert np.abs(np.diff(imm)).max() < 0.01  # no jump at the regime change (a2 = 1)
    # Hoerner: A_tr = 0.7*1.5*0.1 = 0.105, AMS1 0.8: Cd = 0.029 (0.13125)^1.5/sqrt(0.05)
    q = np.array(1000.0)
    d = transom.transom_drag(q, np.array(0.1), 1.5, 0.8, np.array(0.05 * 1000 * 0.8))
    assert float(d) == pytest.approx(0.029 * 0.13125**1.5 / math.sqrt(0.05) * 1000 * 0.8)
    m = model("orc40.toml")  # immersed transom
    r = resistance_orc(m, np.linspace(1.0, 6.0, 400), 0.1, 0.0, 5.0)
    assert np.abs(np.diff(r.components["transom"])).max() < 5.0


def test_appendage_options_change_the_right_components():
    base = load_boat(BOATS / "yd41.toml")
    m0 = build_hydro(base)
    r0 = resistance_orc(m0, 3.0, 0.3, 4000.0, 6.0)
    prop = dataclasses.replace(base, propeller=Propeller(blade_type="solid", blades=3))
    r1 = resistance_orc(build_hydro(prop), 3.0, 0.3, 4000.0, 6.0)
    assert r0.components["propeller"] == 0.0 and r1.components["propeller"] > 0
    tab = dataclasses.replace(base, trim_tab=TrimTab(chord_m=0.2, span_m=1.5))
    r2 = resistance_orc(build_hydro(tab), 3.0, 0.3, 4000.0, 6.0)
    assert r2.components["trim_tab"] < 0
    twin = dataclasses.replace(base, rudders=(dataclasses.replace(
        base.rudders[0], twin=True, lateral_offset_m=1.0, inclination_deg=15.0, z_root_m=0.1),))
    mt = build_hydro(twin)
    # windward twin rudder leaves the water with heel: less rudder wetted area at 30 deg
    ru = resistance_orc(mt, 3.0, [0.0, np.radians(30)], 0.0, 0.0).components["viscous_rudder"]
    assert ru[1] < ru[0]


def test_mhsd_reduced_draft_hand_value():
    # ORC eqs. 4.16-4.20, YD-41: S = AMS1 = 1.051, depth Tmax = 2.3, BTR = 6.402805
    # xxb = sqrt(4*1.051/(pi*6.402805)) = 0.457163 ; xxy/xxb = 5.031026
    # xxr1 = 0.5 (5.031026 + sqrt(5.031026^2 + 0.25*6.402805^2 - 1)) = 5.454909
    # xxr2 = sqrt(5.454909^2 - 0.5 (1 + 0.5*6.402805)) = 5.258834
    # xxy1 = 0.457163 (5.258834 - 0.25 (0.25*6.402805^2 - 1)/5.258834) = 2.203136
    # MHSD = 0.92 * 2.203136 = 2.026885
    assert induced.mhsd_reduced_draft(1.051, 2.3, 6.402805) == pytest.approx(2.026885, rel=1e-5)
    m = model()
    assert m.te_app_m == pytest.approx(2.026885, rel=1e-5)


def test_gyradius_adjustments():
    from yachtsim.forces.boat.model import Mizzen
    from yachtsim.forces.hydro import pitch_radius_of_gyration_m

    b = load_boat(BOATS / "yd41.toml")
    base = model()
    assert pitch_radius_of_gyration_m(b) == pytest.approx(base.kyy_m)
    # mizzen: +0.002 (item 4); carbon rudder: -0.003 (item 6); lifelines -0.005 (item 9)
    mz = build_hydro(dataclasses.replace(b, mizzen=Mizzen(py_m=8.0, ey_m=3.0)))
    assert mz.gyr - base.gyr == pytest.approx(0.002)
    cr = build_hydro(dataclasses.replace(b, hull=dataclasses.replace(
        b.hull, carbon_rudder=True, light_lifelines=True)))
    assert cr.gyr - base.gyr == pytest.approx(-0.008)
    # carbon mast (item 2): lighter than the default aluminium mast -> smaller gyradius
    cm = build_hydro(dataclasses.replace(b, rig=dataclasses.replace(
        b.rig, config=dataclasses.replace(b.rig.config, carbon_mast=True))))
    assert -0.02 < cm.gyr - base.gyr < 0.0
