"""Viscous resistance (ORC 6.1) and propeller drag (ORC 6.2): hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from yachtsim.forces.boat.model import Propeller
from yachtsim.forces.hydro import propeller, viscous


def test_canoe_friction_line_hand_value():
    # ORC eq. 6.2, V = 3 m/s, LSM1 = 10 m, nu = 1.1892e-6:
    # Re = 0.85*3*10/1.1892e-6 = 2.14430e7, log10 Re = 7.331285
    # Cf = 0.066/(7.331285 - 2.03)^2 = 0.066/28.10362 = 0.00234845
    assert viscous.cf_canoe(np.array(3.0), 10.0) == pytest.approx(0.00234845, rel=1e-5)
    # R = 0.5*1025*3^2*25 m^2*Cf*1.05 = 115312.5*0.00246587 = 284.346 N
    assert viscous.canoe_viscous(np.array(3.0), 25.0, 10.0, 1025.0) == pytest.approx(
        284.346, rel=1e-5)


def test_strip_friction_and_form_factors():
    # ORC eq. 6.3 at Rn = 2e6 (log10 = 6.30103):
    # 0.0000853*1576.31 - 0.0025252*250.17 + 0.0278513*39.7030 - 0.1363492*6.30103 + 0.2539752
    # = 0.134459 - 0.631730 + 1.105781 - 0.859141 + 0.253975 = 0.0033466
    assert viscous.cf_strip(np.array(2e6)) == pytest.approx(0.0033466, rel=1e-4)
    assert viscous.cf_strip(np.array(1e7)) == pytest.approx(0.0029062, rel=1e-4)
    # eq. 6.4: 1.75*0.12 + 30*0.12^4 = 0.21 + 0.0062208 = 0.2162208; capped at tcr 0.18
    assert viscous.form_factor_fin(0.12) == pytest.approx(0.2162208)
    assert viscous.form_factor_fin(0.30) == pytest.approx(viscous.form_factor_fin(0.18))
    # eq. 6.6 at t 0.2: -13.1753*0.008 + 9.3842*0.04 - 0.7581*0.2 + 0.1442 = 0.2625456
    assert viscous.form_factor_bulb(0.2) == pytest.approx(0.2625456, rel=1e-6)
    assert viscous.form_factor_bulb(0.4) == pytest.approx(viscous.form_factor_bulb(0.25))
    # eq. 6.7 increment capped at CL 0.5: 0.0016*0.5 + 0.0032*0.25 = 0.0016
    assert viscous.lift_drag_increment(np.array(0.9)) == pytest.approx(0.0016)
    assert viscous.lift_drag_increment(np.array(0.25)) == pytest.approx(0.0006)


def test_strip_drag_hand_value():
    # one strip, chord 1 m, planform 1 m^2, t/c 0.12, V such that Rn = 2e6:
    # V = 2e6*1.1892e-6 = 2.3784 m/s; wetted = 1*(1.977 + 0.52*0.12) = 2.0394 m^2
    # R = cf (1 + kf) A q = 0.0033466 * 1.2162208 * 2.0394 * 0.5*1025*2.3784^2
    #   = 0.0040702 * 2.0394 * 2899.12 = 24.065 N
    v = 2e6 * 1.1892e-6
    cd = viscous.strip_drag_coefficients(np.array(v), np.array([1.0]),
                                         viscous.form_factor_fin(0.12))
    wet = viscous.wetted_from_planform(1.0, 0.12)
    r = float(cd[0] * wet * 0.5 * 1025 * v * v)
    assert r == pytest.approx(24.065, rel=1e-3)
    st = viscous.foil_strips(1.0, 0.6, 2.0, 0.12)
    assert st.planform_m2 == pytest.approx(1.6)  # (1.0 + 0.6)/2 * 2.0
    assert st.chord_m[0] == pytest.approx(0.96) and st.chord_m[-1] == pytest.approx(0.64)


def test_trim_tab_credit():
    # eqs. 6.13-6.15: F = 1000 N, q = 1000 Pa, A = 2 m^2 -> CL = 0.75*0.5 = 0.375
    # CD - 0.0034 = 0.0097*0.140625 + 0.00029*0.375 = 0.00147281; x 0.33 = 0.00048603
    assert viscous.trim_tab_cd_diff(np.array(1000.0), np.array(1000.0), 2.0) == pytest.approx(
        0.00048603, rel=1e-4)


def test_propeller_shaft_folding_two_blade():
    # eq. 6.17: IPA = (0.04 + sin^3 10deg) * PSD (ESL - ST2 - PHL) = 0.0452360 * 0.025*0.4
    #         = 0.000452360;  eq. 6.18: + 0.65 (0.9*0.08)^2 = 0.0033696 -> PIPA 0.00382196
    p = Propeller(installation="shaft", blade_type="folding", blades=2, prd_m=0.45,
                  phd_m=0.08, phl_m=0.10, psd_m=0.025, psa_deg=10.0, esl_m=0.5)
    assert propeller.pipa_m2(p, 10.0) == pytest.approx(0.00382196, rel=1e-5)
    # ESL < PRD halves it; twin doubles it
    p2 = Propeller(installation="shaft", blade_type="folding", blades=2, prd_m=0.6,
                   phd_m=0.08, phl_m=0.10, psd_m=0.025, psa_deg=10.0, esl_m=0.5, twin=True)
    ipa2 = (0.04 + math.sin(math.radians(10)) ** 3) * 0.025 * 0.4
    assert propeller.pipa_m2(p2, 10.0) == pytest.approx(2 * 0.5 * (ipa2 + 0.0033696), rel=1e-5)
    # PHD capped at 3.5 PSD for folding, 4.0 PSD for feathering
    big = dict(installation="shaft", blades=3, prd_m=0.45, phd_m=0.5, phl_m=0.1, psd_m=0.025,
               psa_deg=0.0, esl_m=0.5)
    ipa = 0.04 * 0.025 * 0.4
    assert propeller.pipa_m2(Propeller(blade_type="folding", **big), 10) == pytest.approx(
        ipa + 0.70 * (0.9 * 0.0875) ** 2)
    assert propeller.pipa_m2(Propeller(blade_type="feathering", **big), 10) == pytest.approx(
        ipa + 0.70 * (0.9 * 0.1) ** 2)
    assert propeller.pipa_m2(Propeller(blade_type="solid", **big), 10) == pytest.approx(
        ipa + 0.12 * 0.45**2)


def test_propeller_strut_aperture_tractor():
    # strut, solid 3 blades: 0.06*0.3*(0.35 - 0.045) + 0.12*0.4^2 = 0.00549 + 0.0192 = 0.02469
    p = Propeller(installation="strut", blade_type="solid", blades=3, prd_m=0.4, st1_m=0.3,
                  st4_m=0.09, st5_m=0.35)
    assert propeller.pipa_m2(p, 10.0) == pytest.approx(0.02469)
    # ST4 capped by eq. 6.26: L = 10 -> 0.04 - 0.11 + 0.15 + 0.05 = 0.13 m
    assert propeller.st4_limit_m(10.0) == pytest.approx(0.13)
    pf = Propeller(installation="strut", blade_type="folding", blades=2, st1_m=0.3,
                   st4_m=0.5, st5_m=0.35)
    assert propeller.pipa_m2(pf, 10.0) == pytest.approx(
        0.06 * 0.3 * (0.35 - 0.065) + 0.40 * (0.8 * 0.13) ** 2)
    # aperture: least of 0.07 PRD^2 = 0.0112 and 0.07 (APH/1.125)^2 = 0.0049778
    pa = Propeller(installation="aperture", prd_m=0.4, aph_m=0.3)
    assert propeller.pipa_m2(pa, 10.0) == pytest.approx(0.07 * (0.3 / 1.125) ** 2)
    assert propeller.pipa_m2(Propeller(installation="tractor"), 10.0) == 0.0
    assert propeller.pipa_m2(None, 10.0) == 0.0
