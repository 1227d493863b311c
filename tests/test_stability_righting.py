"""Righting moment (ORC 4.4): hand values for RMV, crew RM, default RM; invariants."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.boat.model import Stability
from yachtsim.forces.constants import KNOT
from yachtsim.forces.hydro import build_hydro, righting_arm_m, righting_moment
from yachtsim.forces.stability import default_rm1_kgm

BOATS = Path(__file__).resolve().parent.parent / "scenarios" / "boats"
G = 9.80665


def yd41():
    return load_boat(BOATS / "yd41.toml")


def test_hull_rm_from_gz_curve_and_odd():
    m = build_hydro(yd41())
    # GZ 0.73 m at 20 deg: RM = 6500 * 9.80665 * 0.73 = 46532.55 N m
    rm = righting_moment(m, np.radians([20.0, -20.0]), 0.0, 0.0)
    assert rm.hull_Nm[0] == pytest.approx(46532.554, rel=1e-6)
    assert rm.total_Nm[1] == pytest.approx(-rm.total_Nm[0])
    # continued to the limit of positive stability and to 180 deg
    gz = righting_arm_m(m, np.radians([60.0, m.stability.lps_deg, 175.0]))
    assert gz[0] > 0 and gz[1] == pytest.approx(0.0, abs=1e-9) and gz[2] < 0
    assert m.rm4_m == pytest.approx(0.43 * 2.3)  # eq. 4.29


def test_crew_rm_hand_value():
    # ORC eq. 4.1: CW = 25.8 * 11.35832^1.4262 = 825.48 kg -> 9.27511 crew of 89 kg
    # LSM0 > 4.9 m: 7.27511 on the rail over 7.27511*0.53 = 3.8558 m of deck;
    # CARM = 2.1 (1 - (3.8558/12.5)^2/3) = 2.033395 m (average half-beam, parabolic deck)
    # eq. 4.30: (2.033395*7.27511*89 + 0.7*2*2.1*89) = 1316.59 + 261.66 = 1578.25 kg m
    m = build_hydro(yd41())
    rm = righting_moment(m, np.radians([0.0, 20.0]), 0.0, 1.0)
    assert rm.crew_Nm[0] == pytest.approx(1578.25 * G, rel=2e-4)
    assert rm.crew_Nm[1] == pytest.approx(1578.25 * G * math.cos(math.radians(20)), rel=2e-4)
    # crew position scales it (-1 full to leeward)
    rm2 = righting_moment(m, np.radians(20.0), 0.0, -0.5)
    assert rm2.crew_Nm == pytest.approx(-0.5 * rm.crew_Nm[1])


def test_crew_small_boat_and_sportboat_extensions():
    b = yd41()
    small = dataclasses.replace(b, hull=dataclasses.replace(b.hull, lsm0_m=4.5),
                                crew=dataclasses.replace(b.crew, weight_kg=178.0, arm_m=1.0))
    # LSM0 < 4.9: all crew on the rail (eq. 4.31): 178 kg x 1.0 m
    assert righting_moment(build_hydro(small), 0.0, 0.0, 1.0).crew_Nm == pytest.approx(178 * G)
    hik = dataclasses.replace(small, crew=dataclasses.replace(small.crew, hiking="hiking"))
    assert righting_moment(build_hydro(hik), 0.0, 0.0, 1.0).crew_Nm == pytest.approx(
        178 * 1.5 * G)
    trap = dataclasses.replace(small, crew=dataclasses.replace(small.crew, hiking="trapeze",
                                                               n_trapeze=1))
    # one of two crew on the trapeze at +1.2 m, the other hiking at +0.5 m
    assert righting_moment(build_hydro(trap), 0.0, 0.0, 1.0).crew_Nm == pytest.approx(
        (178 * 1.5 + 89 * 0.7) * G)


def test_rmv_hand_value():
    # eq. 4.32 YD-41 at 6 kn, 20 deg: B/sqrt(AMS1) = 3.4662/sqrt(1.051) = 3.381055
    # bracket 1 - 6.25 (3.381055 - 2.1) = -7.006595 ; SLR = 6/sqrt(11.534721/0.3048) = 0.975338
    # RMV = 5.955e-5/3 * 6500 * 11.534721 * (-7.006595) * 0.975338 * 20 = -203.4104 kg m
    m = build_hydro(yd41())
    rm = righting_moment(m, np.radians(20.0), 6 * KNOT, 1.0)
    assert float(rm.rmv_Nm) == pytest.approx(-203.4104 * G, rel=1e-5)
    assert float(righting_moment(m, np.radians(20.0), 0.0, 1.0).rmv_Nm) == 0.0


def test_default_rm_4_33_hand_value():
    # YD-41 without stability data. SA = 0.5*16.6*5.6*1.15 + 0.5*16.9*5.4 = 99.082 m^2,
    # HA = 7.157419 + 1.8 + 0.45*2.3 = 9.992419 m
    # x = a0 + a1*6.402805 + a2*1.822154/11.534721 + a3*99.082*9.992419/3.4662^3
    #     + a4*3.4662/1.822154 = 0.00292165 ; RM1 = 1.05575 * x * 6500 * 11.534721 = 231.2651 kg m
    b = dataclasses.replace(yd41(), stability=Stability())
    m = build_hydro(b)
    from yachtsim.forces.boat import hull_parameters

    assert default_rm1_kgm(hull_parameters(b), 99.082, 9.992419) == pytest.approx(231.2651,
                                                                                   rel=1e-5)
    rm1 = float(righting_moment(m, math.radians(1.0), 0.0, 0.0).hull_Nm)
    assert rm1 == pytest.approx(231.2651 * G, rel=2e-3)
    # LPS: the 4.33 floor of 103 deg (90 deg for a sportboat)
    assert m.stability.lps_deg == 103.0
    assert float(righting_arm_m(m, math.radians(103.0))) == pytest.approx(0.0, abs=1e-9)
    assert float(righting_arm_m(m, math.radians(100.0))) > 0


def test_canting_keel_and_dss():
    b = yd41()
    k = dataclasses.replace(b.keel, max_cant_deg=40.0, ballast_kg=2000.0)
    mc = build_hydro(dataclasses.replace(b, keel=k), keel_canted=True)
    rm = righting_moment(mc, np.radians(20.0), 3.0, 1.0)
    # 2000 g 0.85*1.9 (sin40 cos20 - (1 - cos40) sin20)
    exp = 2000 * G * 1.615 * (math.sin(math.radians(40)) * math.cos(math.radians(20))
                              - (1 - math.cos(math.radians(40))) * math.sin(math.radians(20)))
    assert float(rm.ballast_Nm) == pytest.approx(exp)
    st = dataclasses.replace(b.stability, dss_area_m2=0.5, dss_arm_m=2.0)
    md = build_hydro(dataclasses.replace(b, stability=st))
    d = righting_moment(md, np.radians([10.0, 10.0]), [1.0, 20.0], 1.0).dss_Nm
    # 0.5 rho A CL arm V^2 cos(phi) = 0.5*1025*0.5*0.3*2*1*cos10 at 1 m/s; capped at high speed
    assert d[0] == pytest.approx(0.5 * 1025 * 0.5 * 0.3 * 2 * math.cos(math.radians(10)))
    # cap: 0.25 x the hull RM at 25 deg on the C1 (PCHIP) GZ curve: secants per degree
    # 0.033 (10-20) 0.023 (20-30) 0.014 (30-40); slopes at 20 and 30 deg (harmonic means)
    # 2 / (1/0.033 + 1/0.023) = 0.027107, 2 / (1/0.023 + 1/0.014) = 0.017405; midpoint of
    # the Hermite cubic: (0.73 + 0.96)/2 + 10 (0.027107 - 0.017405)/8 = 0.857128 m
    gz25 = 0.845 + 10 * (2 / (1 / 0.033 + 1 / 0.023) - 2 / (1 / 0.023 + 1 / 0.014)) / 8
    assert d[1] == pytest.approx(0.25 * 6500 * G * gz25)


def test_vcg_gives_gm_from_main_dimensions():
    # I_T = (0.096 + 0.89*0.711173^2)/12 * 11.9 * 3.18^3 = 0.0455111*11.9*32.1574 = 17.4159 m^4
    # BM = 17.4159/6.05 = 2.87866 ; KB = -0.424*0.40 = -0.1696 ; GM = 2.70906 - VCG(0.3)
    from yachtsim.forces.boat import hull_parameters
    from yachtsim.forces.stability.righting import metacentric_height_m

    hp = hull_parameters(yd41())
    assert metacentric_height_m(hp, 0.3) == pytest.approx(2.40906, rel=1e-4)
    m = build_hydro(dataclasses.replace(yd41(), stability=Stability(vcg_m=0.3)))
    rm1 = float(righting_moment(m, math.radians(1.0), 0.0, 0.0).hull_Nm)
    assert rm1 == pytest.approx(6500 * G * 2.40906 * math.sin(math.radians(1.0)), rel=1e-3)


def test_water_ballast_run():
    # ORC 3.4.4: 400 kg in the windward tank at 0.9 x CARM (2.033395 m) and 0.5 x the aft
    # freeboard (1.5 m) above the waterline (the YD-41 gives no VCG: the reference is the
    # waterline, forces.stability.ballast), and a heavier boat
    b = yd41()
    b = dataclasses.replace(b, stability=dataclasses.replace(b.stability,
                                                             water_ballast_kg=400.0))
    m0 = build_hydro(b)
    m1 = build_hydro(b, water_ballast=True)
    rm0 = righting_moment(m0, np.radians(20.0), 3.0, 1.0)
    rm1 = righting_moment(m1, np.radians(20.0), 3.0, 1.0)
    assert float(rm1.ballast_Nm) == pytest.approx(
        400 * G * (0.9 * 2.033395 * math.cos(math.radians(20))
                   - 0.75 * math.sin(math.radians(20))), rel=2e-4)
    assert float(rm0.ballast_Nm) == 0.0
    from yachtsim.forces.hydro import resistance_orc

    r0 = resistance_orc(m0, 3.5, 0.3, 4000.0, 6.0).components["residuary_canoe"]
    r1 = resistance_orc(m1, 3.5, 0.3, 4000.0, 6.0).components["residuary_canoe"]
    assert r1 > r0
