"""Residuary resistance: ORC RR surfaces (axes!), composite length, DSYHS vs Sysser 01."""

from __future__ import annotations

import csv
import functools
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.hydro import build_hydro, dsyhs, residuary, resistance_orc

ROOT = Path(__file__).resolve().parent.parent
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"


@functools.cache
def yd41_model(rr: str = "orc"):
    return build_hydro(load_boat(YD41), rr_method=rr)


def _raw_cell(fn: float, row_label: float, col_label: float) -> float:
    """Read one cell straight from the CSV text: block ``Fn=fn``, row labelled ``row_label``
    (first column), column whose header is ``col_label``."""
    rows = list(csv.reader((ROOT / "forces/data/orc_rr_surfaces_fn_lvr_btr.csv").read_text()
                           .splitlines()))
    for i, r in enumerate(rows):
        if "Fn=" in r and abs(float(r[r.index("Fn=") + 1]) - fn) < 1e-9:
            header = [float(c) for c in rows[i + 1][1:] if c]
            j = min(range(len(header)), key=lambda k: abs(header[k] - col_label))
            for rr in rows[i + 2:]:
                if abs(float(rr[0]) - row_label) < 1e-9:
                    return float(rr[1 + j])
    raise AssertionError("cell not found")


def test_surface_lookup_matches_raw_cells_rows_are_lvr():
    # Fn 0.35 block, row label LVR 4.5, column label BTR 3.15: the raw CSV cell
    raw = _raw_cell(0.35, 4.5, 3.15)
    assert residuary.rr_surface_value(0.35, 4.5, 3.15) == pytest.approx(raw, rel=1e-12)
    # and a second cell far from the diagonal (LVR 8.4, BTR 2.66) at Fn 0.5
    raw2 = _raw_cell(0.5, 8.4, 2.66)
    assert residuary.rr_surface_value(0.5, 8.4, 2.66) == pytest.approx(raw2, rel=1e-12)


def test_surface_axes_not_swapped():
    # With the axes swapped, value(lvr=a, btr=b) would read the cell (row b, column a).
    # Row label 4.5 / column label 7.05 differs strongly from row 7.05 / column 4.5 ...
    a, b = 4.5, 7.05
    correct = _raw_cell(0.4, a, b)
    swapped = _raw_cell(0.4, b, a)
    assert abs(correct - swapped) > 0.1 * abs(correct)
    assert residuary.rr_surface_value(0.4, a, b) == pytest.approx(correct, rel=1e-12)
    # ... and the physics: RR per tonne falls steeply with LVR (slender hulls), weakly with BTR
    s = residuary.load_rr_surfaces()
    i = int(np.argmin(np.abs(s.fn - 0.4)))
    d_lvr = abs(s.values[i, -1, 20] - s.values[i, 0, 20]) / s.values[i, 0, 20]
    d_btr = abs(s.values[i, 20, -1] - s.values[i, 20, 0]) / s.values[i, 20, 0]
    assert d_lvr > 3 * d_btr


def test_surface_clamped_outside_ranges():
    # ORC 6.3.1: outside the LVR/BTR ranges the value of the closest surface point is used
    assert residuary.rr_surface_value(0.3, 2.0, 1.0) == pytest.approx(
        residuary.rr_surface_value(0.3, 3.0, 2.5))
    assert residuary.rr_surface_value(0.3, 12.0, 11.0) == pytest.approx(
        residuary.rr_surface_value(0.3, 9.0, 9.0))


def test_surface_continuous_across_fn_nodes_and_zero_at_rest():
    fn_nodes = residuary.load_rr_surfaces().fn
    for fn in fn_nodes[[0, 5, 11, 23]]:
        lo = residuary.rr_surface_value(fn - 1e-7, 5.5, 4.0)
        hi = residuary.rr_surface_value(fn + 1e-7, 5.5, 4.0)
        assert hi == pytest.approx(lo, rel=1e-4)
    assert residuary.rr_surface_value(0.0, 5.5, 4.0) == 0.0
    # the boat's precomputed curve: continuous and increasing through the Table 6.1 edges
    m = yd41_model()
    v = np.linspace(0.3, 1.1, 3000) * np.sqrt(9.80665 * m.lsm1_m) * 0.5
    rr = resistance_orc(m, v, 0.0, 0.0, 0.0, twa_rad=np.pi).components["residuary_canoe"]
    jumps = np.abs(np.diff(rr)) / np.maximum(rr[1:], 1.0)
    assert jumps.max() < 0.01
    assert np.all(np.diff(rr) > -1e-9)


def test_composite_length_table_6_1():
    # Fn 0.2: 0.6 RRLSM1 + 0.4 RRLSM6 = 0.6*10 + 0.4*12 = 10.8
    assert residuary.composite_length(0.2, 10.0, 11.0, 12.0) == pytest.approx(10.8)
    # Fn 0.35: 0.5 RRLSM4 + 0.5 RRLSM6 = 11.5 ; Fn 0.45: 0.15*10 + 0.85*11 = 10.85
    assert residuary.composite_length(0.35, 10.0, 11.0, 12.0) == pytest.approx(11.5)
    assert residuary.composite_length(0.45, 10.0, 11.0, 12.0) == pytest.approx(10.85)
    # between the columns: PCHIP (C1), not the doc's straight lines. Fn 0.375: secants per
    # unit Fn -10 (0.30-0.35), -10 (0.35-0.40), -3 (0.40-0.45); slopes -10 at 0.35 and
    # 2 / (1/-10 + 1/-3) = -4.615 at 0.40; Hermite midpoint
    # 11.25 + 0.05 (-10 + 4.615) / 8 = 11.2163 (the straight line gives 11.25)
    assert residuary.composite_length(0.375, 10.0, 11.0, 12.0) == pytest.approx(
        11.25 + 0.05 * (-10.0 - 2.0 / (1 / -10.0 + 1 / -3.0)) / 8.0)
    # no slope break at the phase boundaries (Fn 0.3, 0.35, 0.4, 0.45, 0.5)
    e = 1e-7
    for f in (0.3, 0.35, 0.4, 0.45, 0.5):
        left = (residuary.composite_length(f, 10.0, 11.0, 12.0)
                - residuary.composite_length(f - e, 10.0, 11.0, 12.0)) / e
        right = (residuary.composite_length(f + e, 10.0, 11.0, 12.0)
                 - residuary.composite_length(f, 10.0, 11.0, 12.0)) / e
        assert right == pytest.approx(left, abs=1e-4)


def test_surface_c1_across_lvr_btr_and_fn_nodes():
    # first derivatives continuous across grid lines of all three axes (bilinear had kinks)
    e = 1e-6
    for fn, lvr, btr, axis in ((0.4, 5.1, 4.0, 1), (0.45, 5.5, 4.12, 2), (0.35, 5.55, 4.0, 0)):
        x = np.array([fn, lvr, btr])

        def f(dx, _x=x, _a=axis):
            y = _x.copy()
            y[_a] += dx
            return float(residuary.rr_surface_value(*y))

        left = (f(0.0) - f(-e)) / e
        right = (f(e) - f(0.0)) / e
        assert right == pytest.approx(left, rel=1e-3, abs=1e-3)


def test_material_length_factor_upwind_only():
    m = yd41_model()  # YD-41: hull.material "standard" = cored, factor 0.990
    v = 3.5
    up = resistance_orc(m, v, 0.0, 0.0, 5.0, twa_rad=np.radians(40)).components
    dn = resistance_orc(m, v, 0.0, 0.0, 5.0, twa_rad=np.radians(150)).components
    # a 1 % shorter length -> higher Fn -> more RR at this speed
    assert up["residuary_canoe"] > dn["residuary_canoe"] * 1.005
    assert up["viscous_canoe"] == pytest.approx(dn["viscous_canoe"])


def test_appendage_rr_hand_value():
    # one keel strip: 0.1 m^3 at 0.1 L depth, chord 0.04 L (no long-chord reduction):
    # Rr = value x volume x rho g / 1000 -> weight kk = 0.1 * 1025 * 9.80665 / 1000 = 1.005182
    e = residuary.AppendageRRElement(volume_m3=0.1, depth_m=1.0, chord_m=0.4, bulb_fraction=0.0)
    kk, kb = residuary.appendage_rr_weights([e], 10.0, 1025.0, 9.80665)
    assert kk == pytest.approx(1.0051816, rel=1e-6) and kb == 0.0
    # chord 0.10 L: halfway down the 0.05 -> 0.15 LSM1 reduction -> half
    e2 = residuary.AppendageRRElement(volume_m3=0.1, depth_m=1.0, chord_m=1.0, bulb_fraction=0)
    assert residuary.appendage_rr_weights([e2], 10.0, 1025.0, 9.80665)[0] == pytest.approx(
        0.5 * 1.0051816, rel=1e-6)
    # bulb chord-ratio rule: <= 1 keel, >= 1.5 bulb, linear between
    assert residuary.bulb_fraction_from_chord_ratio(1.0) == 0.0
    assert residuary.bulb_fraction_from_chord_ratio(1.25) == pytest.approx(0.5)
    assert residuary.bulb_fraction_from_chord_ratio(2.0) == 1.0


SYSSER = dsyhs.DsyhsHull(lwl_m=1.6, bwl_m=0.5072, tc_m=0.12704, volume_m3=0.0376136,
                         wetted_area_m2=0.642534, awp_m2=0.558566, lcb_fpp_m=0.53664 * 1.6,
                         lcf_fpp_m=0.55328 * 1.6, cp=0.5644135, cm=0.646)


@pytest.mark.parametrize("method", ["1998", "2008"])
def test_dsyhs_against_sysser01_towing_tank(method):
    # measured upright total resistance of the Sysser 01 model (fresh water, 15 deg C:
    # rho 999.1, nu 1.1386e-6); friction ITTC-57 on 0.7 LWL + the DSYHS residuary fit.
    # Cm of Sysser 01 is not in the data file: 0.646 assumed (the Series 1 parent value).
    d = np.loadtxt(ROOT / "tests/data/sysser01_towing_tank_upright.csv", delimiter=",",
                   skiprows=3)
    v, r_meas = d[:, 0], d[:, 1]
    fn = v / np.sqrt(9.80665 * 1.6)
    total, _ = dsyhs.bare_hull_resistance(v, SYSSER, method, rho=999.1, nu=1.1386e-6)
    sel = fn >= 0.149  # Fn 0.15 .. 0.60 (at Fn 0.10 the fit is 14-21 % high)
    err = np.abs(total[sel] / r_meas[sel] - 1.0)
    assert err.max() < 0.06, err


def test_dsyhs_validity_reported():
    import dataclasses

    assert dsyhs.validity_report(dataclasses.replace(SYSSER, cm=0.70)) == []
    assert len(dsyhs.validity_report(SYSSER)) == 1  # Cm 0.646 < 0.65
    m = yd41_model()  # YD-41: Cp 0.484, Cm 0.826 are outside the series
    assert any("Cp" in s for s in m.validity)


def test_dsyhs_selectable_in_model():
    mo = yd41_model("orc")
    m8 = yd41_model("dsyhs2008")
    r8 = resistance_orc(m8, 3.0, 0.0, 0.0, 0.0).components["residuary_canoe"]
    ro = resistance_orc(mo, 3.0, 0.0, 0.0, 0.0).components["residuary_canoe"]
    assert r8 > 0 and ro > 0 and r8 != pytest.approx(ro)


def test_heeled_rr_and_wsa_hand_values():
    # K&S 1998 heeled wetted area at 20 deg, BWL/Tc = 4, Cm = 0.7:
    # 1 + 0.01 (1.850 - 1.200*4 - 0.109*16 + 5.364*0.7) = 1 + 0.01*(-0.9392) = 0.990608
    h = dsyhs.DsyhsHull(lwl_m=10, bwl_m=3.2, tc_m=0.8, volume_m3=5, wetted_area_m2=25,
                        awp_m2=20, lcb_fpp_m=5.3, lcf_fpp_m=5.5, cp=0.55, cm=0.7)
    heel, fac = dsyhs.heeled_wsa_factor_table(h)
    assert fac[4] == pytest.approx(0.990608, abs=1e-6)
    assert heel[4] == pytest.approx(np.radians(20))
    # heel scaling 6 phi^1.7 at 20 deg = 6 * 0.349066^1.7 = 6 * 0.167087 = 1.00252
    assert dsyhs.heel_rr_scale(np.radians(20.0)) == pytest.approx(1.00252, abs=1e-5)
