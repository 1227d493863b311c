"""The one C1 interpolation (forces.interp): hand values, scipy agreement, continuity of the
first derivative across breakpoints, extrapolation, and the GZ interpolant built on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces import interp

ROOT = Path(__file__).resolve().parent.parent


def test_pchip_hand_values():
    # x = 0, 1, 2; y = 0, 1, 3: secants m0 = 1, m1 = 2
    # interior slope (equal intervals, weights 3, 3): 6 / (3/1 + 3/2) = 1.3333
    # end slopes: ((2 + 1) 1 - 1 * 2) / 2 = 0.5 and ((2 + 1) 2 - 1 * 1) / 2 = 2.5
    d = interp.pchip_slopes(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 3.0]))
    assert d == pytest.approx([0.5, 4.0 / 3.0, 2.5])
    c = interp.pchip(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 3.0]))
    # Hermite at t = 0.5 of [0, 1] (y0 0, y1 1, d0 0.5, d1 4/3):
    # 0 + 0.5 * 0.5 + 0.25 (3 - 1 - 4/3) + 0.125 (-2 + 0.5 + 4/3) = 0.395833
    assert float(c(0.5)) == pytest.approx(0.3958333333, rel=1e-9)
    assert c.scalar(0.5) == pytest.approx(0.3958333333, rel=1e-9)


def test_pchip_equals_scipy_and_never_overshoots():
    from scipy.interpolate import PchipInterpolator

    x = np.array([0.0, 7, 9, 12, 28, 60, 90, 120, 150, 180])
    y = np.array([0.0, 0.862, 1.052, 1.164, 1.347, 1.353, 1.267, 0.931, 0.388, -0.112])
    c = interp.pchip(x, y)
    xx = np.linspace(0.0, 180.0, 2001)
    assert np.abs(c(xx) - PchipInterpolator(x, y)(xx)).max() < 1e-12
    assert c(xx).max() <= y.max() + 1e-12  # the table's maximum stays the maximum


def test_first_derivative_continuous_across_breakpoints():
    x = np.array([0.0, 10, 20, 30, 40, 60])
    y = np.array([0.0, 0.40, 0.73, 0.96, 1.10, 0.9])
    c = interp.pchip(x, y)
    e = 1e-6
    for k in x[1:-1]:
        left = (float(c(k)) - float(c(k - e))) / e
        right = (float(c(k + e)) - float(c(k))) / e
        assert right == pytest.approx(left, abs=1e-4)
    # linear interpolation has a kink at 10: slope 0.040 -> 0.033 per unit (the defect fixed)
    lin = lambda v: np.interp(v, x, y)  # noqa: E731
    assert (lin(10 + e) - lin(10)) / e - (lin(10) - lin(10 - e)) / e < -0.005


def test_extrapolation_hold_and_linear_and_channels():
    x = np.array([0.0, 1.0, 2.0])
    y = np.stack([[0.0, 1.0, 3.0], [1.0, 1.0, 1.0]], axis=1)
    hold = interp.pchip(x, y, "hold")
    assert hold(np.array([-1.0, 5.0])).tolist() == [[0.0, 1.0], [3.0, 1.0]]
    lin = interp.pchip(x, y, "linear")
    # end slope 2.5 (first channel): 3 + 2.5 * 3 = 10.5; start slope 0.5: 0 - 0.5 = -0.5
    assert lin(np.array([5.0, -1.0]))[:, 0] == pytest.approx([10.5, -0.5])
    assert lin.derivative(np.array([5.0]))[0, 0] == pytest.approx(2.5)
    with pytest.raises(ValueError):
        interp.pchip(x, y[:, 0], "cubic")
    with pytest.raises(ValueError):
        interp.hermite(np.array([0.0, 0.0]), np.zeros(2), np.zeros(2))


def test_resample_on_a_grid_is_exact_and_hermite_eval_agrees():
    x = np.array([0.0, 7, 9, 12, 28, 60, 90])
    y = np.array([0.05, 0.032, 0.031, 0.037, 0.25, 0.35, 0.73])
    c = interp.pchip(x, y)
    grid = np.arange(0.0, 91.0)
    r = interp.resample(c, grid)
    xx = np.linspace(0.0, 90.0, 777)
    assert np.abs(r(xx) - c(xx)).max() < 1e-13
    yv, dv = interp.on_uniform_grid(x, y, grid)
    i, t = interp.locate_uniform(0.0, 1.0, grid.size, xx)
    h = interp.hermite_eval(yv[i], yv[i + 1], dv[i], dv[i + 1], t)
    assert np.abs(h - c(xx)).max() < 1e-13


def test_gz_interpolant_is_c1_and_the_simulator_can_share_it():
    from yachtsim.forces.boat import load_boat
    from yachtsim.forces.hydro import build_hydro
    from yachtsim.forces.stability import righting_arm_m, righting_arm_scalar

    m = build_hydro(load_boat(ROOT / "scenarios/boats/yd41.toml"))
    e = 1e-6
    for deg in (10.0, 20.0, 30.0):  # the YD-41 GZ table points (gz_m, 10 deg apart)
        h = np.radians(deg)
        left = (righting_arm_m(m, h) - righting_arm_m(m, h - e)) / e
        right = (righting_arm_m(m, h + e) - righting_arm_m(m, h)) / e
        assert right == pytest.approx(left, rel=1e-3)
    # the table values themselves are kept (0.73 m at 20 deg), the curve is odd in heel
    assert float(righting_arm_m(m, np.radians(20.0))) == pytest.approx(0.73, rel=1e-12)
    assert float(righting_arm_m(m, -0.3)) == pytest.approx(-float(righting_arm_m(m, 0.3)))
    for h in (-2.0, -0.3, 0.0, 0.2, 0.7, 3.0):
        assert righting_arm_scalar(m, h) == pytest.approx(float(righting_arm_m(m, h)),
                                                          rel=1e-12, abs=1e-15)
