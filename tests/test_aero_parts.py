"""SHAPE/POWER (5.18-5.21), blanketing (5.6), twist (5.39-5.40, 5.49) and a ketch rig."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.aero import aero_forces_body, aero_orc, build_aero
from yachtsim.forces.aero import blanketing as bkf
from yachtsim.forces.aero.collective import sail_set_coefficients
from yachtsim.forces.aero.spinnaker_shape import shape_power, spinnaker_constants
from yachtsim.forces.boat import load_boat
from yachtsim.forces.boat.model import Mizzen
from yachtsim.forces.constants import KNOT

BOATS = Path(__file__).resolve().parent.parent / "scenarios" / "boats"


def _sp(c, awa_deg, aws_kn):
    s, p = shape_power(c.area_m2, c.ref_lo_m2, c.ref_hi_m2, c.power_k, np.array(awa_deg),
                       np.array(aws_kn * KNOT))
    return float(s), float(p)


def test_shape_function_by_hand():
    # yd41 asymmetric on a sprit, 150 m^2: SPLc = 0.9 TPS = 4.59; head-angle corrector
    # atan(2.5 * 5.1 / 16.2) = atan(0.787037) = 0.666787;
    # Ref = 1.04625 * 16.2 * 4.59 / 0.666787 = 77.797058 / 0.666787 = 116.6746;
    # Shape_factor = 1 - 3 (116.6746/150 - 1)^2 = 1 - 3 * 0.0492592 = 0.851922
    c = spinnaker_constants(150.0, False, 16.2, 5.1, 5.1, 11.0, 16.6, 1.4)
    assert c.ref_lo_m2 == pytest.approx(116.6746, abs=1e-4)
    assert _sp(c, 90.0, 4.0)[0] == pytest.approx(0.851922, abs=1e-6)
    assert _sp(c, 90.0, 5.5)[0] == pytest.approx(1 - 0.5 * 0.148078, abs=1e-6)
    assert _sp(c, 90.0, 7.0)[0] == 1.0
    # a spinnaker no bigger than the reference area has no SHAPE loss
    small = spinnaker_constants(100.0, False, 16.2, 5.1, 5.1, 11.0, 16.6, 1.4)
    assert _sp(small, 90.0, 3.0)[0] == 1.0


def test_shape_pole_blends_ispc_between_80_and_90_deg():
    c = spinnaker_constants(150.0, True, 16.2, 5.1, 5.1, 11.0, 16.6, 1.4)
    # ISPc = ISP - 0.16 LSM1 = 14.44 above 90 deg: a smaller reference area, more loss
    assert c.ref_hi_m2 < c.ref_lo_m2
    s80, s85, s90 = (_sp(c, a, 3.0)[0] for a in (80.0, 85.0, 90.0))
    assert s90 < s85 < s80


def test_power_function_by_hand():
    # area 120, sprit TPS 6: SPLc 5.4, ISPc = min(16.2, 0.95 * 18) = 16.2;
    # k = 1.488 * 5.4 * 16.2 / 120 = 1.084752; AWAfact(90) = 0.5196 * 90^0.1274 = 0.921788;
    # fsp = 1 - 1.084752 * 0.921788 - 0.17 = -0.169911; POWER = 1 + 0.169911^1.5 = 1.070038
    c = spinnaker_constants(120.0, False, 16.2, 6.0, 6.0, 11.0, 16.6, 1.4)
    assert c.power_k == pytest.approx(1.084752, abs=1e-6)
    assert _sp(c, 90.0, 10.0)[1] == pytest.approx(1.070038, abs=2e-5)
    # below 28 deg AWAfact = 0.794; the yd41 150 m^2 sail gets no POWER (fsp > 0)
    big = spinnaker_constants(150.0, False, 16.2, 5.1, 5.1, 11.0, 16.6, 1.4)
    assert _sp(big, 90.0, 10.0)[1] == 1.0
    # capped at 1.28
    tiny = spinnaker_constants(60.0, False, 16.2, 8.0, 8.0, 11.0, 16.6, 1.4)
    assert _sp(tiny, 120.0, 10.0)[1] == pytest.approx(1.28)


def test_blanketing_shapes():
    b = bkf.main_shape()
    assert b[90] == pytest.approx(0.0) and b[135] == pytest.approx(0.5)
    assert b[180] == pytest.approx(1.0)  # bk_main(180) = 1 - f_m
    j = bkf.jib_shape()
    assert j[135] == 0.0 and j[180] == pytest.approx(1.0) and j[157] == pytest.approx(22 / 45)
    base = bkf.mizzen_staysail_base()
    assert base[45] == 0.0 and base[50] == pytest.approx(1 - (10 / 15) ** 2) and base[70] == 1.0


def test_jib_blanketing_of_an_overlapping_genoa_at_180():
    m = build_aero(load_boat(BOATS / "orc40.toml"))
    inv = m.inventory()["sails"]
    a_m, a_j = inv[0]["area_m2"], inv[1]["area_m2"]
    # f_j = (A_jib - min(A_jib, A_fore))/A_jib, A_fore = 0.5 IG J = 0.5 * 15.10 * 4.60 = 34.73
    f_j = (a_j - 34.73) / a_j
    c = sail_set_coefficients(m, np.array([0]), np.array([180.0]), np.array([5.0]),
                              np.array([1.0]), np.array([1.0]))
    # CD0max(180) = (1.34483 A_m + 0.90 (1 - f_j) A_j) / (A_m + A_j)  (5.36)
    assert c["cd0max"][0] == pytest.approx((1.34483 * a_m + 0.9 * (1 - f_j) * a_j)
                                           / (a_m + a_j), rel=1e-9)


def test_twist_function_and_jib_twist():
    m = build_aero(load_boat(BOATS / "yd41.toml"))
    k = np.array([0, 0])
    c = sail_set_coefficients(m, k, np.array([30.0, 30.0]), np.array([5.0, 5.0]),
                              np.array([1.0, 0.5]), np.array([1.0, 1.0]))
    # eq. 5.49, frac = 16.2/18 = 0.9: 1 - 0.406*0.5 - 0.902*0.5*0.1 = 0.7519
    assert c["zce_m"][1] / c["zce_m"][0] == pytest.approx(0.7519)
    # eq. 5.40: at the minimum jib (reef = RED/2 = 0.5) Zce is lowered by 0.05 IG = 0.81 m
    # beyond the area-weighted centre of the reduced sails
    c2 = sail_set_coefficients(m, np.array([0]), np.array([30.0]), np.array([5.0]),
                               np.array([1.0]), np.array([0.5]))
    c3 = dataclasses.replace(m, ig_m=0.0)
    c3 = sail_set_coefficients(c3, np.array([0]), np.array([30.0]), np.array([5.0]),
                               np.array([1.0]), np.array([0.5]))
    assert c3["zce_m"][0] - c2["zce_m"][0] == pytest.approx(0.81)


def test_flat_min():
    from yachtsim.forces.aero import flat_min

    assert flat_min(0.9) == pytest.approx(0.378)


@pytest.fixture(scope="module")
def ketch():
    b = load_boat(BOATS / "yd41.toml")
    return build_aero(dataclasses.replace(
        b, mizzen=Mizzen(py_m=9.0, ey_m=3.2, bay_m=1.0, x_mast_m=10.0, staysail_area_m2=35.0)))


def test_ketch_sets_and_staysail(ketch):
    m = ketch
    assert "mizzen" in m.slots and "mizzen_staysail" in m.slots
    s_main = m.slots.index("main")
    stay = m.slots.index("mizzen_staysail")
    jibset, spiset = m.sail_set_index("main+jib"), m.sail_set_index("main+asym")
    assert m.area_full[jibset, stay] == 0.0 and m.area_full[spiset, stay] == 35.0
    f_m = 1.16 * 35.0 / m.area_full[spiset, s_main]
    bk180 = m.tab[spiset, s_main, 180, 2] - m.c_const[spiset, s_main] * m.tab[spiset, s_main,
                                                                            180, 3]
    assert bk180 == pytest.approx(1 - f_m)
    assert any("mizzen" in w for w in m.warnings)


def test_ketch_mirror_and_zero_wind(ketch):
    rng = np.random.default_rng(5)
    n = 40
    e = np.column_stack([rng.uniform(-0.4, 0.4, n), np.zeros(n), np.zeros(n)])
    nu = np.column_stack([rng.uniform(0, 3, n), rng.uniform(-0.3, 0.3, n), np.zeros(n),
                          rng.uniform(-0.2, 0.2, n), np.zeros(n), rng.uniform(-0.1, 0.1, n)])
    twd = rng.uniform(-math.pi, math.pi, n)
    k = np.arange(n) % len(ketch.sail_sets)
    F, M, _ = aero_forces_body(ketch, k, 1.0, 1.0, 7.0, twd, e, nu, 5.0, 0.5)
    e2, nu2 = e * [-1, 1, 1], nu * [1, -1, 1, -1, 1, -1]
    F2, M2, _ = aero_forces_body(ketch, k, 1.0, 1.0, 7.0, -twd, e2, nu2, 5.0, 0.5)
    np.testing.assert_allclose(F2, F * [1, -1, 1], atol=1e-8)
    np.testing.assert_allclose(M2, M * [-1, 1, -1], atol=1e-7)
    r = aero_orc(ketch, np.arange(len(ketch.sail_sets)), 0.0, 1.0, 0.0, 0.0, 1.0, 1.0)
    assert np.all(r.drive_N == 0)


def test_whisker_pole_and_spinnaker_flying_sets():
    b = load_boat(BOATS / "yd41.toml")
    cfg = dataclasses.replace(b.rig.config, whisker_pole=True)
    spi = dataclasses.replace(b.spinnakers[0], area_m2=None, slu_m=16.0, sle_m=15.0, sfl_m=9.0,
                              shw_m=6.5)
    m = build_aero(dataclasses.replace(b, rig=dataclasses.replace(b.rig, config=cfg),
                                       spinnakers=(spi,)))
    assert "main+jib (whisker pole)" in m.sail_sets
    assert "main+asym (flying)" in m.sail_sets  # SHW/SFL = 0.722 < 0.85 (5.2.5)
    k = m.sail_set_index("main+asym (flying)")
    assert m.set_kind[k] == "flying" and m.reef_min[k] == pytest.approx(0.91)
    # the flying run uses Table 5.9 at HHW/HLP = SHW/SFL
    from yachtsim.forces.aero.coefficients import flying_coefficients

    fc = flying_coefficients(6.5 / 9.0, False)
    slot = m.slots.index("offwind")
    np.testing.assert_allclose(m.tab[k, slot, :, 0], fc.cl)
    kw = m.sail_set_index("main+jib (whisker pole)")
    r = aero_orc(m, kw, 6.0, np.radians(120.0), 3.0, 0.05, 1.0, 1.0)
    assert float(r.drive_N) > 0
    assert m.twa_min_rad[m.sail_set_index("jib downwind")] == pytest.approx(math.radians(60))


def test_boat_without_headsail_and_without_rig():
    b = load_boat(BOATS / "yd41.toml")
    m = build_aero(dataclasses.replace(b, headsails=()))
    assert m.sail_sets == ("main", "main+asym")
    r = aero_orc(m, 0, 6.0, 0.8, 3.0, 0.1, 1.0, 0.5)
    assert float(r.parts["rfm"]) == 0.5  # main-only set: reef scales the mainsail
    assert float(aero_orc(m, 0, 6.0, 1.6, 3.0, 0.1, 1.0, 1.0).drive_N) > 0
    from yachtsim.forces.errors import UserError

    with pytest.raises(UserError, match="rig"):
        build_aero(dataclasses.replace(b, rig=None))


def test_ketch_inventory_lists_mizzen(ketch):
    names = [s["name"] for s in ketch.inventory()["sails"]]
    assert "mizzen" in names and "mizzen staysail" in names
