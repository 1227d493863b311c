"""Sail geometry (ORC 5.2) against values computed by hand from the doc's formulas."""

from __future__ import annotations

import math

import pytest
from yachtsim.forces.aero import sail_geometry as sg


def test_girth_heights_triangle_are_quarter_points():
    # triangular main: MHW = E/2 -> MHWH = P/2 (eq. 5.1 first line, correction term 0);
    # MQW = 3E/4: MQWH = MHWH/2 + (3E/4 - (E + E/2)/2) / MHWH * (E/2) = P/4 + 0 = P/4
    p, e = 16.0, 6.0
    h = sg.main_girth_heights(p, e, 0.75 * e, 0.5 * e, 0.25 * e, 0.125 * e)
    assert h == pytest.approx((4.0, 8.0, 12.0, 14.0))


def test_girth_heights_with_roach_by_hand():
    # P = 10, E = 4, MHW = 2.4: MHWH = 5 + (2.4 - 2)/10 * 4 = 5.16
    # MQW = 3.2: MQWH = 5.16/2 + (3.2 - (4 + 2.4)/2)/5.16 * (4 - 2.4) = 2.58 + 0 = 2.58
    # MTW = 1.4: MTWH = (5.16 + 10)/2 + (1.4 - 1.2)/(10 - 5.16) * 2.4 = 7.58 + 0.099174 = 7.679174
    # MUW = 0.8: MUWH = (7.679174 + 10)/2 + (0.8 - 0.7)/(10 - 7.679174) * 1.4 = 8.839587 + 0.060323
    h = sg.main_girth_heights(10.0, 4.0, 3.2, 2.4, 1.4, 0.8)
    assert h[1] == pytest.approx(5.16)
    assert h[0] == pytest.approx(2.58)
    assert h[2] == pytest.approx(7.679174, abs=1e-6)
    assert h[3] == pytest.approx(8.899910, abs=1e-6)


def test_main_area_triangle_roach_zero_and_ce():
    # triangle (MHB = 0): area = P E / 2 = 48, roach (5.3) = 0, CE = P/3 + 0.024 P
    g = sg.mainsail_geometry(16.0, 6.0, 0.0, (4.5, 3.0, 1.5, 0.75))
    assert g.area_m2 == pytest.approx(48.0)
    assert g.roach == pytest.approx(0.0, abs=1e-12)
    assert g.ceh_m == pytest.approx(16.0 / 3 + 0.024 * 16.0)
    # horizontal centroid of a right triangle: E/3 aft of the luff
    assert g.x_ce_from_mast_m == pytest.approx(2.0)


def test_roach_by_hand():
    # P = 10, MQW 3.2, MHW 2.4, MTW 1.4, MUW 0.8, MHB 0.2:
    # upper 3/4 (5.4) = 10/8 (3.2 + 4.8 + 2.1 + 0.8 + 0.1) = 13.75
    # ROACH (5.3) = (13.75 / (0.375 * 10 * 3.2) - 1)/0.844 = (1.1458333 - 1)/0.844 = 0.172788
    assert sg.roach_of(10.0, 3.2, 2.4, 1.4, 0.8, 0.2) == pytest.approx(0.172788, abs=1e-6)


def test_default_girths_give_ceh_040p():
    # ORC 5.2.1: the present default girths give CEH = 0.40 P
    g = sg.mainsail_geometry(16.6, 5.6, 0.0, (None, None, None, None))
    assert g.ceh_m / 16.6 == pytest.approx(0.40, abs=0.005)
    assert g.default_girths


def test_boom_depth_rule():
    # BD limit 0.06 E = 0.36 for E = 6; BD = 0.50 adds 2 E (BD - 0.06 E) = 12 * 0.14 = 1.68
    g0 = sg.mainsail_geometry(16.0, 6.0, 0.0, (4.5, 3.0, 1.5, 0.75), boom_depth_m=0.30)
    g1 = sg.mainsail_geometry(16.0, 6.0, 0.0, (4.5, 3.0, 1.5, 0.75), boom_depth_m=0.50)
    assert g0.boom_penalty_m2 == 0.0
    assert g1.area_m2 - g0.area_m2 == pytest.approx(1.68)


def test_mast_shadow_strip():
    # strip 1.5 x 0.2 = 0.3 m wide from 12 m to P = 16 m of a wide (rectangular-ish) main:
    # shadow = 0.3 * 4 = 1.2 m^2 when the girths are all wider than the strip
    g = sg.mainsail_geometry(16.0, 6.0, 2.0, (5.0, 4.0, 3.0, 2.5), hounds_above_boom_m=12.0,
                             mast_d_m=(0.2, 0.2))
    assert g.mast_shadow_m2 == pytest.approx(1.2, rel=1e-9)
    g2 = sg.mainsail_geometry(16.0, 6.0, 2.0, (5.0, 4.0, 3.0, 2.5))
    assert g2.area_m2 - g.area_m2 == pytest.approx(1.2)


def test_mdl_limit_by_hand():
    # eq. 5.30: 0.036 (IG RM25/25)^0.25, IG = 16, RM25 = 10000 kg m: (6400)^0.25 = 8.944272
    assert sg.mdl_max_m(16.0, 10000.0) == pytest.approx(0.036 * 8.944272, rel=1e-6)


def test_jib_area_triangle_and_ce():
    # eq. 5.8 with straight-leech girths and HHB = 0: 0.1125 HLU LPG (1.445 + 2*0.75 + 2*0.5
    # + 1.5*0.25 + 0.125) = 0.1125 * 4.445 HLU LPG = 0.5000625 HLU LPG
    g = sg.headsail_geometry("j", 16.0, 5.0, 0.0, (None, None, None, None), 0.0)
    assert g.area_m2 == pytest.approx(0.5000625 * 80.0)
    # vertical luff: the shape is the triangle tack (0,0), luff top (16,0), clew (1.6, 5)
    # whose centroid along the luff is (0 + 16 + 1.6)/3 = 5.8667 (the trapezoid rule is exact)
    assert g.ceh_m == pytest.approx(17.6 / 3)
    assert g.x_ce_from_tack_m == pytest.approx(5.0 / 3)


def test_spinnaker_area_and_defaults():
    # eq. 5.11: SL (SFL + 4 SHW)/6 = 17 (9 + 36)/6 = 127.5
    assert sg.spinnaker_area(17.0, 9.0, 9.0) == pytest.approx(127.5)
    # eqs. 5.15-5.17, ISP 16.2, J 5.1, SPL 5.1, TPS 5.1: SL = 0.95 sqrt(16.2^2+5.1^2)
    # = 0.95 * 16.98382 = 16.134629; SFL = max(9.18, 9.18, 8.16) = 9.18; SHW = 6.885;
    # area = 16.134629 * (9.18 + 27.54)/6 = 98.7439
    sl, sfl, shw, a = sg.default_spinnaker(16.2, 5.1, 5.1, 5.1, symmetric=False)
    assert sl == pytest.approx(16.134629, abs=1e-5)
    assert (sfl, shw) == pytest.approx((9.18, 6.885))
    assert a == pytest.approx(98.7439, abs=1e-3)
    # asymmetric: 1.6 TPS governs with a long sprit: TPS 7 -> SFL = 11.2
    assert sg.default_spinnaker(16.2, 5.1, 5.1, 7.0, symmetric=False)[1] == pytest.approx(11.2)


def test_flying_headsail_legacy_conversion_and_default():
    # legacy code zero SLU = SLE = 15, SFL 8, SHW 5: A_old = 0.5*30*(8+20)/6 = 70, x0.94 = 65.8
    a = sg.legacy_code_zero_area(15.0, 15.0, 8.0, 5.0)
    assert a == pytest.approx(65.8)
    # HLP = Area / [0.1125 HLU (2.544444 + 4 MFR)], MFR = 0.625:
    #     = 65.8/(1.6875*5.044444) = 65.8/8.5125 = 7.72981
    hlp = sg.flying_hlp_from_area(a, 15.0, 0.625)
    assert hlp == pytest.approx(7.72981, abs=1e-5)
    # and the virtual girths reproduce that area through eq. 5.22
    girths = sg.flying_virtual_girths(hlp, 0.625)
    assert sg.headsail_area(15.0, hlp, *girths, k_lp=1.4444444) == pytest.approx(a, rel=1e-6)
    # eq. 5.24: ISP/6 (4 TPS r + TPS) = 16/6 (4*5*0.6 + 5) = 45.3333
    assert sg.flying_default_area(16.0, 5.0, 0.6) == pytest.approx(16.0 / 6 * 17.0)


def test_headsail_luff_angle_projection():
    g0 = sg.headsail_geometry("j", 16.0, 5.0, 0.0, (None,) * 4, 0.0)
    ang = math.atan2(5.0, 16.0)
    g1 = sg.headsail_geometry("j", 16.0, 5.0, 0.0, (None,) * 4, ang)
    c, s = math.cos(ang), math.sin(ang)
    assert g1.ceh_m == pytest.approx(g0.ceh_m * c - g0.x_ce_from_tack_m * s)
