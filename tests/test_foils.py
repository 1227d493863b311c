"""Hydrofoils, ORC 3.5 (forces/hydro/foils.py, vpp/foiling.py): eqs. 3.9-3.12 by hand on
the shipped Skimmer 69 (640 kg, A_foil 0.40 m^2, span 1.6 m, arm 0.7 m), the hull at a
reduced volume, and the semifoiling and flying boat models term by term."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import hull_parameters, load_boat
from yachtsim.forces.constants import KNOT, G
from yachtsim.forces.hydro import build_hydro, foils, resistance_orc, viscous

BOATS = Path(__file__).resolve().parents[1] / "scenarios" / "boats"
W = 640.0 * G  # 6276.256 N


def foiler():
    return load_boat(BOATS / "foiler.toml")


def test_eq_3_9_to_3_12_by_hand():
    # 3.9: 0.6 x 0.5 x 1025 x 5^2 x 0.40 = 3075 N
    assert float(foils.foil_vertical_force_N(0.6, 5.0, 0.40)) == pytest.approx(3075.0)
    # 3.10: the buoyancy carries the rest of the weight
    assert float(foils.hydrostatic_force_N(W, 3075.0)) == pytest.approx(W - 3075.0)
    # 3.11: sqrt(6276.256 / (0.5 1025 0.9 0.40)) = sqrt(34.0176) = 5.83246 m/s = 11.337 kn
    v_to = foils.takeoff_speed_ms(W, 0.40, 0.9)
    assert v_to == pytest.approx(math.sqrt(W / 184.5), rel=1e-12)
    assert v_to == pytest.approx(5.83246, rel=1e-5) and v_to / KNOT == pytest.approx(11.337,
                                                                                   abs=1e-3)
    # at take-off, flying needs exactly CL_max (3.11 is 3.12 at the bound)
    assert float(foils.flying_cl(W, v_to, 0.40)) == pytest.approx(0.9)
    # 3.12 at 8 m/s: 6276.256 / (0.5 1025 64 0.40) = 6276.256 / 13120 = 0.478373
    assert float(foils.flying_cl(W, 8.0, 0.40)) == pytest.approx(0.478373, rel=1e-5)


def test_foil_drag_and_moment_by_hand():
    # induced: W^2 / (q pi b^2), q = 0.5 1025 8^2 = 32800: 6276.256^2 / (32800 pi 2.56)
    di = float(foils.foil_induced_N(W, 8.0, 1.6))
    assert di == pytest.approx(W * W / (32800.0 * math.pi * 2.56))
    assert di == pytest.approx(149.32, abs=0.01)
    # friction: ORC 6.3-6.5 on the mean chord 0.40 / 1.6 = 0.25 m, kf = 1.75 0.12 + 30
    # 0.12^4 = 0.2162208, wetted 0.40 (1.977 + 0.52 0.12) = 0.81576 m^2
    from yachtsim.forces.constants import NU_WATER

    re = 8.0 * 0.25 / NU_WATER
    cf = float(viscous.cf_strip(np.array(re)))
    df = float(foils.foil_friction_N(8.0, 0.40, 1.6, 0.12))
    assert df == pytest.approx(32800.0 * cf * 1.2162208 * 0.81576, rel=1e-5)
    assert 0.002 < cf < 0.006
    # the leeward foil rights the boat by Fz y cos(phi)
    m = float(foils.foil_righting_moment_Nm(W, math.radians(10.0), 0.7))
    assert m == pytest.approx(W * 0.7 * math.cos(math.radians(10.0)))


def test_smooth_cap_is_the_minimum_away_from_the_corner():
    x = np.array([0.0, 0.1, 0.25, 0.5, 1.0, 4.0]) * 1000.0
    y = foils.smooth_cap(x, 500.0)
    assert y[0] == 0.0 and y[1] == pytest.approx(100.0, rel=1e-5)
    assert y[-1] == pytest.approx(500.0, rel=1e-4) and np.all(np.diff(y) > 0)
    assert y[3] == pytest.approx(500.0 / 2 ** 0.125)  # the corner rounded off by 8.3 %


def test_hull_at_volume_main_dimension_model():
    b = foiler()
    hp = hull_parameters(b)
    k = hp.awp_m2 * hp.tc_m / hp.volume_m3
    assert k > 1.0
    for f in (0.75, 0.5):
        h2 = hull_parameters(foils.hull_at_volume(b, hp, f))
        assert h2.volume_m3 == pytest.approx(f * hp.volume_m3)
        assert h2.displacement_kg == pytest.approx(f * hp.displacement_kg)
        assert (h2.tc_m / hp.tc_m) ** k == pytest.approx(f)  # V(T) = V0 (T/Tc)^k
        # block coefficient kept: L B T scales with the volume
        assert h2.lwl_m * h2.bwl_m * h2.tc_m == pytest.approx(
            f * hp.lwl_m * hp.bwl_m * hp.tc_m)
        assert h2.wetted_area_m2 == pytest.approx(
            hp.wetted_area_m2 * math.sqrt(f * h2.lwl_m / hp.lwl_m))
        assert h2.lcb_m == hp.lcb_m and h2.draft_max_m == pytest.approx(
            hp.draft_max_m - (hp.tc_m - h2.tc_m))
    with pytest.raises(ValueError):
        foils.hull_at_volume(b, hp, 0.3)
    # lighter and slenderer: less resistance at the same speed and side force
    r = [float(resistance_orc(build_hydro(foils.hull_at_volume(b, hp, f)), 3.0, 0.1, 300.0,
                              6.0).total_N) for f in (1.0, 0.75, 0.5)]
    assert r[0] > r[1] > r[2]


def _state(n=1):
    z = np.zeros(n, int)
    return (z, np.full(n, 6.0), np.full(n, 1.6), np.full(n, 0.15), np.ones(n), np.ones(n),
            np.ones(n))


def test_semifoiling_model_term_by_term():
    from yachtsim.forces.stability import righting_moment
    from yachtsim.vpp.foiling import FoilForces

    b = foiler()
    m = FoilForces(b, "semifoiling", 0.9)
    # the speed where 0.9 q A = W / 4: the hull floats on 75 % of its volume
    v = math.sqrt(0.25 * W / (0.9 * 0.5 * 1025.0 * 0.40))
    s, tws, twa, heel, flat, reef, crew = _state()
    fz, frac = m.foil_state(np.array([v]))
    assert fz[0] == pytest.approx(0.25 * W, rel=1e-3) and frac[0] == pytest.approx(0.75,
                                                                                   abs=2e-4)
    t = m.orc(s, tws, twa, np.array([v]), heel, flat, reef, crew)
    from yachtsim.forces.aero import aero_orc

    fha = aero_orc(m.aero, s, tws, twa, np.array([v]), heel, flat, reef).heeling_force_N
    a = aero_orc(m.aero, s, tws, twa, np.array([v]), heel, flat, reef)
    hull75 = resistance_orc(m.hulls[1], v, heel, fha, tws, twa_rad=twa, drive_N=a.drive_N).total_N
    exp = hull75 + foils.foil_friction_N(v, 0.4, 1.6, 0.12) + foils.foil_induced_N(fz, v, 1.6)
    assert float(t.drag_N[0]) == pytest.approx(float(exp[0]), rel=2e-3)
    rm = righting_moment(m.hydro, heel, v, crew)
    exp_rm = rm.total_Nm - (1 - frac) * rm.hull_Nm + fz * 0.7 * np.cos(heel)
    assert float(t.righting_moment_Nm[0]) == pytest.approx(float(exp_rm[0]))
    # the lift is capped where the hull reaches 50 % of its volume
    fz_hi, frac_hi = m.foil_state(np.array([20.0]))
    assert fz_hi[0] == pytest.approx(0.5 * W, rel=1e-3) and frac_hi[0] >= 0.5 - 1e-9
    # CL = 0: the displacement run, one hull model and the foil's friction only
    d = FoilForces(b, "semifoiling", 0.0, aero=m.aero)
    assert len(d.hulls) == 1 and float(d.foil_state(np.array([5.0]))[0][0]) == 0.0


def test_flying_model_term_by_term():
    from yachtsim.forces.aero import aero_orc
    from yachtsim.forces.stability import righting_moment
    from yachtsim.vpp.foiling import HULL_COMPONENTS, FoilForces

    b = foiler()
    m = FoilForces(b, "foiling")
    assert m.takeoff_ms == pytest.approx(5.83246, rel=1e-5)
    s, tws, twa, heel, flat, reef, crew = _state()
    v = np.array([7.0])
    t = m.orc(s, tws, twa, v, heel, flat, reef, crew)
    fha = aero_orc(m.aero, s, tws, twa, v, heel, flat, reef).heeling_force_N
    r = resistance_orc(m.hydro, v, heel, fha, tws, twa_rad=twa,
                       drive_N=aero_orc(m.aero, s, tws, twa, v, heel, flat, reef).drive_N)
    hull = sum(r.components[c] for c in HULL_COMPONENTS)
    assert float(hull[0]) > 0.3 * float(r.total_N[0])  # the hull's drag is most of it
    exp = r.total_N - hull + foils.foil_friction_N(v, 0.4, 1.6, 0.12) + \
        foils.foil_induced_N(W, v, 1.6)
    assert float(t.drag_N[0]) == pytest.approx(float(exp[0]))
    rm = righting_moment(m.hydro, heel, v, crew)
    assert float(t.righting_moment_Nm[0]) == pytest.approx(float(
        (rm.crew_Nm + rm.ballast_Nm + rm.dss_Nm + W * 0.7 * np.cos(heel))[0]))
    # the emerged hull's windage: more aero drag than the floating boat's at the same state
    a_fly = aero_orc(m.aero, s, tws, twa, v, heel, flat, reef)
    semi = FoilForces(b, "semifoiling", 0.0)
    a_sea = aero_orc(semi.aero, s, tws, twa, v, heel, flat, reef)
    assert float(a_fly.drive_N[0]) < float(a_sea.drive_N[0])
