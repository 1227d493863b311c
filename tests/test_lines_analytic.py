"""Lines processing against closed forms: a rectangular barge and a Wigley hull; ORC formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
from yachtsim.forces.lines.draft import f2, f3, f4, reduced_draft
from yachtsim.forces.lines.hydrostatics import Plane, upright
from yachtsim.forces.lines.lengths import beam_depth, lsm
from yachtsim.forces.lines.lpp import default_crew_kg
from yachtsim.forces.lines.offsets import OffsetsFile, Station, format_offsets, parse_offsets
from yachtsim.forces.lines.stability import gz_curve
from yachtsim.forces.lines.stripping import strip

L, B, T, D = 20.0, 4.0, 1.0, 3.0  # barge: length, beam, draft, depth (bottom at z = 0)


def barge(n: int = 11) -> OffsetsFile:
    st = [Station(x_m=float(x), side=3, code=0, z_m=np.array([0.0, 0.0, D]),
                  y_m=np.array([0.0, B / 2, B / 2]), ptc=np.array([0, 0, 1]))
          for x in np.linspace(0.0, L, n)]
    return OffsetsFile(stations=tuple(st), loa_m=L)


def wigley(n: int = 41, m: int = 61, length: float = 10.0, beam: float = 1.0,
           draft: float = 0.625) -> OffsetsFile:
    """y = B/2 (1 - xi^2)(1 - (z/T)^2) below the waterline z = 0, vertical sides above."""
    st = []
    for x in np.linspace(0.0, length, n):
        xi = 2 * x / length - 1
        zz = np.concatenate([np.linspace(-draft, 0.0, m), [0.5]])
        yy = 0.5 * beam * (1 - xi**2) * np.where(zz < 0, 1 - (zz / draft) ** 2, 1.0)
        st.append(Station(x_m=float(x), side=3, code=0, z_m=zz, y_m=yy,
                          ptc=np.r_[np.zeros(m, int), 1]))
    return OffsetsFile(stations=tuple(st), loa_m=length)


def test_barge_hydrostatics_closed_form() -> None:
    sh = strip(barge())
    u = upright(sh, Plane(c0=T))
    assert sh.components == ()  # nothing to strip
    assert u.volume_total_m3 == pytest.approx(L * B * T, rel=1e-9)  # 80 m^3
    assert u.lcb_m == pytest.approx(L / 2, rel=1e-9)
    assert u.vcb_m == pytest.approx(T / 2, rel=1e-9)
    assert u.awp_m2 == pytest.approx(L * B, rel=1e-6)
    assert u.lcf_m == pytest.approx(L / 2, rel=1e-6)
    assert u.lwl_m == pytest.approx(L) and u.bwl_m == pytest.approx(B, rel=1e-6)
    assert (u.cp, u.cm, u.cwp) == (pytest.approx(1.0), pytest.approx(1.0), pytest.approx(1.0))
    # wetted: bottom + two sides, L (B + 2T) = 20 * 6 = 120 m^2 (end faces not counted)
    assert u.wetted_canoe_m2 == pytest.approx(L * (B + 2 * T), rel=1e-6)


def test_barge_lengths_closed_form() -> None:
    sh = strip(barge())
    pl = Plane(c0=T)
    # uniform s5 over L: LSM = 3.9232 L / sqrt(12) = 1.13253 L for any exponent
    assert lsm(sh, pl, 0.25, 20.0) == pytest.approx(3.9232 * L / math.sqrt(12), rel=1e-6)
    lsm0 = 3.9232 * L / math.sqrt(12)
    bd = beam_depth(sh, pl, lsm0)
    # B = 3.45 sqrt(2/3 * int b^3 / int b), b the half-breadth B/2: 3.45 B / sqrt(6)
    assert bd.b_eff_m == pytest.approx(3.45 * B / math.sqrt(6), rel=1e-6)
    k = 10 / lsm0
    assert bd.ams1_m2 == pytest.approx(B * T, rel=1e-6)
    assert bd.ams2_m2 == pytest.approx(B * (1 - math.exp(-k * T)) / k, rel=1e-6)
    assert bd.t_eff_m == pytest.approx(2.07 * bd.ams2_m2 / bd.b_eff_m, rel=1e-12)


@pytest.mark.parametrize("heel_deg", [5.0, 10.0, 20.0, 25.0])
def test_barge_gz_wall_sided_formula(heel_deg: float) -> None:
    # wall-sided: GZ = sin(phi) (GM + BM tan^2(phi) / 2), BM = B^2 / (12 T) = 1.3333 m,
    # KB = T/2, KG = 1.2 m -> GM = 0.5 + 1.3333 - 1.2 = 0.6333 m (valid for tan(phi) < 2T/B)
    kg = 1.2
    sh = strip(barge())
    res = gz_curve(sh.full, L * B * T, L / 2, kg, heel_deg=np.array([heel_deg]))
    bm = B**2 / (12 * T)
    gm = T / 2 + bm - kg
    ph = math.radians(heel_deg)
    assert res.converged.all()
    assert res.gz_m[0] == pytest.approx(math.sin(ph) * (gm + 0.5 * bm * math.tan(ph) ** 2),
                                        rel=1e-6)
    assert abs(res.trim_slope[0]) < 1e-9  # symmetric fore and aft: no trim


def test_barge_gz_full_range_properties() -> None:
    sh = strip(barge())
    res = gz_curve(sh.full, L * B * T, L / 2, 1.2)
    assert res.heel_deg[0] == 0 and res.heel_deg[-1] == 180 and res.converged.all()
    assert abs(res.gz_m[0]) < 1e-9 and abs(res.gz_m[-1]) < 1e-9
    assert res.gz_m[1] > 0 and res.lps_deg is not None and 60 < res.lps_deg < 180
    # at 90 deg the box floats on its side: draft V / (L D) = 1.333 m, so B is at
    # z_B = D / 2 = 1.5 m and GZ = z_B - KG = 0.3 m exactly
    i90 = int(np.flatnonzero(res.heel_deg == 90)[0])
    assert res.gz_m[i90] == pytest.approx(D / 2 - 1.2, abs=1e-6)


def test_wigley_volume_and_cp_closed_form() -> None:
    length, beam, draft = 10.0, 1.0, 0.625
    sh = strip(parse_offsets(format_offsets(wigley()), "w.off"))
    u = upright(sh, Plane(c0=0.0))
    # V = 4/9 L B T = 2.7778 m^3; Cp = 2/3, Cm = 2/3, Cwp = 2/3, LCB = L/2
    assert u.volume_canoe_m3 == pytest.approx(4 / 9 * length * beam * draft, rel=2e-3)
    assert u.cp == pytest.approx(2 / 3, rel=2e-3)
    assert u.cm == pytest.approx(2 / 3, rel=2e-3)
    assert u.cwp == pytest.approx(2 / 3, rel=2e-3)
    assert u.lcb_m == pytest.approx(length / 2, rel=1e-4)
    assert u.ams1_m2 == pytest.approx(2 / 3 * beam * draft, rel=2e-3)


def test_wigley_lsm_closed_form() -> None:
    # s5 = A^t with A = Amax (1 - xi^2) (no attenuation, a = 0): variance of xi under
    # (1 - xi^2)^t is 1/(2t + 3) -> LSM = 3.9232 (L/2) / sqrt(2t + 3)
    sh = strip(wigley(n=81))
    for t in (0.25, 0.3, 0.45):
        expect = 3.9232 * 5.0 / math.sqrt(2 * t + 3)
        assert lsm(sh, Plane(0.0), t, 10.0, a=0.0) == pytest.approx(expect, rel=3e-3)


def test_reduced_draft_formula() -> None:
    # an immersed ellipse of aspect BTR (S = pi/4 BTR xxb^2, depth xxb) has no reduced draft
    btr = 5.0
    assert reduced_draft(np.array([1.0]), np.array([math.pi / 4 * btr]), btr)[0] == \
        pytest.approx(0.0, abs=1e-9)
    # hand computation, BTR = 5, xxb = 1 (S = pi * 5 / 4), xxy = 3:
    # xxr1 = 0.5 (3 + sqrt(9 + 6.25 - 1)) = 3.387459; xxr2 = sqrt(3.387459^2 - 1.75)
    # = 3.118478; xxy1 = 3.118478 - 0.25 * 5.25 / 3.118478 = 2.697594
    xxr1 = 0.5 * (3 + math.sqrt(14.25))
    xxr2 = math.sqrt(xxr1**2 - 1.75)
    hand = xxr2 - 1.3125 / xxr2
    assert hand == pytest.approx(2.697594, abs=1e-6)
    got = reduced_draft(np.array([3.0]), np.array([math.pi * 5 / 4]), btr)[0]
    assert got == pytest.approx(hand, rel=1e-12)


def test_bulb_wing_functions_and_crew_weight() -> None:
    assert f2(0.30) == pytest.approx(-0.06 + 0.19 * 0.15)  # -0.0315
    assert f2(0.10) == pytest.approx(-0.06 * 0.10 / 0.15)  # -0.04
    assert f3(0.25) == pytest.approx(0.05 * 0.25 / 0.5)  # 0.025
    assert f3(1.00) == pytest.approx(0.05 + 0.02 * 0.5)  # 0.06
    assert f4(0.3) == pytest.approx(0.3) and f4(0.825) == pytest.approx(1.0)
    assert f4(1.0) == 1.0 and f4(0.1) == 0.3
    # ORC eq. 4.1: 25.8 * 11^1.4262 = 25.8 * 30.567 = 788.6 kg, capped at half the light ship
    assert default_crew_kg(11.0, 5000.0) == pytest.approx(25.8 * 11.0**1.4262)
    assert default_crew_kg(11.0, 5000.0) == pytest.approx(788.6, abs=0.2)
    assert default_crew_kg(11.0, 1000.0) == 500.0


def _keel_file(tip: list[tuple[float, float, int]]):
    from yachtsim.forces.lines.offsets import OffsetsFile, Station

    hull = [(-0.45, 0.0, 0), (-0.45, 0.3, 0), (-0.2, 1.0, 0), (0.5, 1.5, 1)]

    def st(x: float, pts: list[tuple[float, float, int]]) -> Station:
        a = np.array(pts, float)
        return Station(x_m=x, side=3, code=0, z_m=a[:, 0], y_m=a[:, 1],
                       ptc=a[:, 2].astype(int))

    keel = tip + [(-0.5, 0.06, 0)] + hull[1:]
    sts = [st(0.0, hull), st(1.0, hull)] + [st(1.5 + 0.2 * i, keel) for i in range(4)] \
        + [st(3.0, hull), st(4.0, hull)]
    return OffsetsFile(stations=tuple(sts), loa_m=4.0)


def test_winglet_bulb_and_plain_fin_detection() -> None:
    from yachtsim.forces.lines.draft import bulb_wing

    wing = [(-2.0, 0.0, 0), (-2.0, 0.08, 0), (-1.92, 0.5, 0), (-1.90, 0.5, 0), (-1.88, 0.06, 0)]
    bw = bulb_wing(strip(_keel_file(wing)), Plane(0.0), 1.8)
    assert bw.flag_wing and not bw.flag_bulb and bw.maxw_m == pytest.approx(1.0)
    # widest point (10-deg test) at depth 1.92: DeltaD/MHSD = (2 - 1.92)/(0.5 * 1.0)
    # * f3(1.0 / 2.0) = 0.16 * 0.05 = 0.008 -> DeltaD = 0.0144 m (full: 1.92 + 0.5 > 2)
    assert bw.tmaxw_m == pytest.approx(1.92)
    assert bw.delta_d_m == pytest.approx(0.16 * 0.05 * 1.8, rel=1e-9)
    bulb = [(-2.0, 0.0, 0), (-1.95, 0.15, 0), (-1.85, 0.22, 0), (-1.75, 0.15, 0), (-1.7, 0.06, 0)]
    bb = bulb_wing(strip(_keel_file(bulb)), Plane(0.0), 1.8)
    assert bb.flag_bulb and not bb.flag_wing and bb.maxw_m == pytest.approx(0.44)
    assert -0.025 * bb.dhk0_m <= bb.delta_d_m < 0 and 0.3 <= bb.upbulbf < 1.0
    fin = bulb_wing(strip(_keel_file([(-2.0, 0.0, 0), (-2.0, 0.05, 0)])), Plane(0.0), 1.8)
    assert not fin.flag_bulb and not fin.flag_wing and fin.delta_d_m == 0.0
