"""Coefficient tables and their selection (ORC Tables 5.1-5.9, eqs. 5.5-5.9, 5.42-5.49)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from yachtsim.forces.aero import coefficients as co
from yachtsim.forces.aero.collective import eff_span_corr, f_cdmult, kheff, twist_factor
from yachtsim.forces.boat.model import RigConfig


def _at(table: np.ndarray, beta_deg: float) -> float:
    return float(np.interp(beta_deg, co.AWA_GRID_DEG, table))


def test_mainsail_high_cl_at_28():
    c = co.mainsail_coefficients("H", 1.0, False)
    assert _at(c.cl, 28.0) == pytest.approx(1.42681)
    assert _at(c.cd0, 28.0) == pytest.approx(0.02586)
    assert c.kp == pytest.approx(0.01379)


def test_f_coef_fractionality_085():
    # eq. 5.5: 1/0.85 - 1 = 0.1764706; pi/0.6 * 0.1764706 = 0.9239978 rad;
    # sin = 0.7980172; sqrt = 0.8933181
    assert co.f_coef(0.85) == pytest.approx(0.8933181, abs=1e-6)
    assert co.f_coef(1.0) == 0.0  # masthead: no backstay effect
    assert co.f_coef(0.7) == pytest.approx(1.0)  # 1/0.7 - 1 > 0.3: clipped, sin(pi/2)


def test_medium_blends_by_hand():
    f = co.f_coef(0.85)
    m = co.mainsail_coefficients("M", 0.85, False)
    # eq. 5.6 at 28 deg: 1.34698 (1 - f/2) + 1.42681 f/2
    assert _at(m.cl, 28) == pytest.approx(1.34698 * (1 - f / 2) + 1.42681 * f / 2)
    j = co.jib_coefficients("M", 0.85, False, False)
    # eq. 5.9 at 15 deg: 1.0 f + 1.1 (1 - f)
    assert _at(j.cl, 15) == pytest.approx(1.0 * f + 1.1 * (1 - f))


def test_low_tech_and_roller_furling_deltas():
    base = co.mainsail_coefficients("H", 1.0, False)
    lt = co.mainsail_coefficients("H", 1.0, True)
    assert _at(base.cl, 12) - _at(lt.cl, 12) == pytest.approx(0.0284)
    assert _at(lt.cd0, 12) - _at(base.cd0, 12) == pytest.approx(0.0028)
    assert _at(lt.cl, 90) == _at(base.cl, 90)
    j = co.jib_coefficients("H", 1.0, False, False)
    jf = co.jib_coefficients("H", 1.0, True, False)
    jl = co.jib_coefficients("H", 1.0, False, True)
    assert _at(j.cl, 20) - _at(jf.cl, 20) == pytest.approx(0.10)
    assert _at(j.cl, 20) - _at(jl.cl, 20) == pytest.approx(0.033)


def test_flying_headsail_0625_at_35():
    c = co.flying_coefficients(0.625, battens=False)
    assert _at(c.cl, 35) == pytest.approx(1.440)
    assert _at(c.cd0, 35) == pytest.approx(0.095)
    # halfway between the 0.55 and 0.625 columns at 35 deg: (1.485 + 1.440)/2
    h = co.flying_coefficients(0.5875, battens=False)
    assert _at(h.cl, 35) == pytest.approx(1.4625)
    assert _at(h.cd0, 35) == pytest.approx(0.085)
    # battens: x kcl 1.060, x kcd 0.830 at 35 deg
    b = co.flying_coefficients(0.625, battens=True)
    assert _at(b.cl, 35) == pytest.approx(1.440 * 1.060)
    assert _at(b.cd0, 35) == pytest.approx(0.095 * 0.830)


def test_spinnaker_tables():
    s = co.spinnaker_coefficients("symmetric")
    a = co.spinnaker_coefficients("asymmetric_centreline")
    p = co.spinnaker_coefficients("asymmetric_pole")
    assert _at(s.cl, 67) == pytest.approx(1.026)
    assert _at(a.cd0, 130) == pytest.approx(0.475)
    assert _at(p.cd0, 130) == pytest.approx(0.620)
    assert (s.kp, a.kp, p.kp) == (0.02639, 0.02648, 0.02648)


def _cfg(**kw) -> RigConfig:
    return dataclasses.replace(RigConfig(), **kw)


@pytest.mark.parametrize("kw, main, jib", [
    ({"backstay": False, "forestay_adjust": "none"}, "L", "L"),
    ({"backstay": False, "forestay_adjust": "fwd"}, "L", "H"),
    ({"backstay": True, "forestay_adjust": "none"}, "M", "L"),
    ({"backstay": True, "forestay_adjust": "fwd"}, "L", "H"),
    ({"backstay": True, "forestay_adjust": "aft"}, "M", "M"),
    ({"backstay": True, "forestay_adjust": "fwd_aft"}, "M", "H"),
    ({"backstay": False, "running_backstays": True, "forestay_adjust": "aft"}, "L", "H"),
    ({"backstay": True, "running_backstays": True}, "H", "H"),
    ({"backstay": True, "inner_forestay_adjustable": True}, "H", "H"),
])
def test_rig_table_selection(kw, main, jib):
    cfg = _cfg(**kw)
    assert co.table_cell(cfg, "main")[0] == main
    assert co.table_cell(cfg, "jib")[0] == jib


def test_rig_table_warning_and_error_cells():
    w = co.table_cell(_cfg(backstay=False, running_backstays=True, forestay_adjust="none"), "main")
    assert w[2] is not None and w[3] is None and w[0] == "L"
    e = co.table_cell(_cfg(backstay=False, forestay_adjust="aft"), "main")
    assert e[3] is not None and "forestay_adjust" in e[3]


def test_eff_span_corr_masthead_150_overlap():
    # eq. 5.42: 1.1 + 0.08 (0.2 - 0.2) + 0.5 (0.68 + 0.31 + 0.075*1.5 - 1.1)
    #         = 1.1 + 0.5 * 0.0025 = 1.10125
    assert eff_span_corr(0.2, 1.0, 1.5) == pytest.approx(1.10125)
    assert eff_span_corr(0.2, 1.0, 1.5) == pytest.approx(1.10, abs=0.005)


def test_kheff_2023_end_points():
    assert float(kheff(20.0)) == pytest.approx(1.45)
    assert float(kheff(80.0)) == pytest.approx(0.80, abs=0.002)
    k = kheff(np.arange(20.0, 81.0))
    assert np.all(np.diff(k) <= 1e-12)  # falling from 20 to 80 deg


def test_f_cdmult_and_twist():
    assert float(f_cdmult(1.0)) == pytest.approx(1.06)
    assert float(f_cdmult(0.9)) == pytest.approx(1.0)
    # between breakpoints on the PCHIP (C1): secants per unit FLAT -0.1 (0.55-0.60), -0.14
    # (0.60-0.65), -0.26 (0.65-0.70); slopes 2/(1/-0.1 + 1/-0.14) = -0.11667 at 0.60 and
    # 2/(1/-0.14 + 1/-0.26) = -0.18200 at 0.65; Hermite midpoint
    # 0.5 (1.055 + 1.048) + 0.05 (-0.11667 + 0.18200) / 8 = 1.051908
    assert float(f_cdmult(0.625)) == pytest.approx(
        0.5 * (1.055 + 1.048) + 0.05 * (2 / (1 / -0.1 + 1 / -0.14)
                                        - 2 / (1 / -0.14 + 1 / -0.26)) / 8)
    # the table's minimum at FLAT 0.90 is kept with a zero slope (no kink to stick to)
    e = 1e-6
    assert abs(float(f_cdmult(0.9 + e) - f_cdmult(0.9 - e))) < 1e-9
    # eq. 5.49 at flat 0.5, frac 0.8: 1 - 0.406*0.5 - 0.902*0.5*0.2 = 0.7068
    assert float(twist_factor(0.5, 0.8)) == pytest.approx(0.7068)
    assert math.isclose(float(twist_factor(1.0, 0.5)), 1.0)


def test_flying_coefficients_continuous_in_ratio():
    # 5.2.5: no jump between neighbouring HHW/HLP (e.g. across the 0.73 column)
    for r in (0.55, 0.625, 0.73, 0.807):
        a = co.flying_coefficients(r - 1e-6, False)
        b = co.flying_coefficients(r + 1e-6, False)
        assert np.abs(a.cl - b.cl).max() < 1e-4
        assert np.abs(a.cd0 - b.cd0).max() < 1e-4
        assert abs(a.kp - b.kp) < 1e-6
