"""Added-mass, inertia, restoring and damping estimates of the simulator (sim.mass & co)."""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import RHO_WATER
from yachtsim.sim.dynamics import build_dynamics
from yachtsim.sim.mass import lamb_k, lewis_coefficients, plate_ca

BOAT = "scenarios/boats/yd41.toml"


@lru_cache(maxsize=1)
def dyn():
    return build_dynamics(load_boat(BOAT))


def test_lewis_semicircle_and_plate_limits():
    # H = 1 and sigma = pi/4: the semicircle, a1 = a3 = 0, C22 = C33 = 1
    a1, a3 = lewis_coefficients(np.array([1.0]), np.array([math.pi / 4]))
    assert abs(a1[0]) < 1e-9 and abs(a3[0]) < 1e-9
    # DNV-RP-H103 Table A-2 values at the table points, infinite plate -> 1
    assert plate_ca(1.0) == pytest.approx(0.579)
    assert plate_ca(4.0) == pytest.approx(0.872)
    assert plate_ca(0.25) == pytest.approx(0.872)  # symmetric in b/a
    assert 0.947 < plate_ca(20.0) < 1.0


def test_lamb_spheroid_coefficients():
    k1, k2 = lamb_k(1.0, 1.0)  # sphere: 1/2 both ways
    assert (k1, k2) == (0.5, 0.5)
    k1, k2 = lamb_k(10.0, 1.0)  # L/D = 10: Lamb (Hydrodynamics, sec. 373) k1 = 0.021, k2 = 0.960
    assert k1 == pytest.approx(0.021, abs=0.002)
    assert k2 == pytest.approx(0.960, abs=0.003)


def test_surge_added_mass_soding_hand_value():
    # Soding: 2.7 rho V^(5/3) / L^2 = 2.7 * 1025 * 6.05^(5/3) / 11.9^2
    #       = 2767.5 * 20.10 / 141.61 = 392.6 kg
    d = dyn()
    assert d.mass.m_a[0, 0] == pytest.approx(2.7 * 1025 * 6.05 ** (5 / 3) / 11.9**2, rel=1e-6)
    assert d.mass.m_a[0, 0] == pytest.approx(392.6, abs=1.0)


def test_added_mass_matrix_is_physical():
    d = dyn()
    ma = d.mass.m_a
    assert np.allclose(ma, ma.T)
    assert np.all(np.linalg.eigvalsh(d.mass.m_total) > 0)
    # a keel below the CG couples sway and roll with the sign of a lever below the origin
    assert ma[1, 3] < 0.0


def test_keel_strip_added_mass_hand_value():
    d = dyn()
    keel = d.mass.parts["keel"]
    # mean chord 0.89 m, span 1.9 m: b/a = 2*1.9/0.89 = 4.27 -> CA = 0.877 (Table A-2 interp.)
    # integral of CA rho pi c^2/4 over the span (c linear 1.00 -> 0.78):
    # int c^2 ds = span (c0^2 + c0 c1 + c1^2)/3 = 1.9 * 2.3884 / 3 = 1.5127 m^3
    ca = plate_ca(2 * 1.9 / 0.89)
    hand = ca * RHO_WATER * math.pi / 4 * 1.5127
    assert keel[1, 1] == pytest.approx(hand, rel=0.01)


def test_boat_file_overrides_added_mass():
    b = load_boat(BOAT)
    b2 = dataclasses.replace(b, dynamics=dataclasses.replace(b.dynamics, y_vdot_kg=5000.0,
                                                             roll_damping_quadratic=1234.0))
    d2 = build_dynamics(b2, aero=None, hydro=None)
    assert d2.mass.m_a[1, 1] == 5000.0
    assert d2.damping.k_pp == 1234.0


def test_restoring_matches_gz_input_and_hydrostatics():
    d = dyn()
    rs = d.restoring
    # GZ(10 deg) = 0.40 m from the boat file: K = -W GZ
    assert rs.gz(np.radians(10.0)) == pytest.approx(0.40, abs=1e-6)
    assert rs.gz(-np.radians(10.0)) == pytest.approx(-0.40, abs=1e-6)
    # heave stiffness rho g Awp
    assert rs.k_heave_N_m == pytest.approx(RHO_WATER * 9.80665 * d.hp.awp_m2)
    assert 5.0 < rs.gm_l_m < 60.0  # longitudinal GM of a yacht: a few LWL/2


def test_canting_keel_righting_moment_hand_value():
    from yachtsim.sim.restoring import restoring_tau

    b = load_boat(BOAT)
    keel = dataclasses.replace(b.keel, max_cant_deg=40.0, ballast_kg=2500.0)
    d = build_dynamics(dataclasses.replace(b, keel=keel), aero=None, hydro=None)
    rs = d.restoring
    # bulb 2500 kg at 0.85 x 1.9 = 1.615 m below the axis, canted 30 deg to starboard, upright:
    # K = 2500 * 9.80665 * 1.615 * sin(30 deg) = 19 797 N m (starboard down, i.e. rights a
    # boat heeled to port on starboard tack)
    eta = np.zeros((1, 6))
    eta[0, 2] = rs.down0_m
    k0 = restoring_tau(rs, eta, 0.0, 0.0)[0, 3]
    k1 = restoring_tau(rs, eta, 0.0, math.radians(30.0))[0, 3]
    assert k1 - k0 == pytest.approx(2500 * 9.80665 * 1.615 * 0.5, rel=1e-9)
    # the cant actuator's range comes from keel.max_cant_deg
    from yachtsim.sim.actuators import default_specs

    assert default_specs(d.boat)["cant"].hi == pytest.approx(math.radians(40.0))


def test_righting_moment_scalar_equals_the_array_function():
    """The one-boat path of the restoring uses forces.stability.righting_moment_scalar: the
    same ORC 4.28 righting moment as the VPP's array function."""
    from yachtsim.forces.stability import righting_moment, righting_moment_scalar

    d = dyn()
    s = d.restoring.stability
    rng = np.random.default_rng(2)
    for h, v, c in zip(rng.uniform(-1.2, 1.2, 40), rng.uniform(-2, 6, 40),
                       rng.uniform(-1, 1, 40), strict=True):
        ref = float(righting_moment(s, np.array([h]), np.array([v]), np.array([c])).total_Nm[0])
        assert righting_moment_scalar(s, float(h), float(v), float(c)) == pytest.approx(
            ref, rel=1e-12, abs=1e-9)


def test_added_mass_method_reproduces_the_published_fujin_set():
    """The estimator (Lewis-form double-body strips, Lamb's end correction: the method of the
    Masuyama group, whose Fujin set the reference notes quote) applied to the Fujin model's own
    particulars (LWL 1.311 m, BWL 0.364 m, hull draft 0.069 m, Cb 0.432, Cp 0.563, Cwp 0.676,
    fresh water) against its published hull values: mz 39.71 kg, Jyy 1.628 kg m^2, my 4.42 kg,
    Jzz 0.3326 kg m^2 (within 25 %: the data are a third-party transcription). So the YD-41's
    ratios outside the ranges quoted from other boats (mz/m 3.7 against 2.0-2.6, Jzz/Izz 0.12
    against 0.24-0.97) come from its shape: mz/m grows with B/T (YD-41 7.95, Fujin 5.3:
    2.6 x 7.95 / 5.3 = 3.9) and my/m, Jzz/Izz fall with it (docs/sim.md)."""
    from yachtsim.forces.boat import hull_parameters
    hp0 = hull_parameters(load_boat(BOAT))
    L, B, T, cb, cp, cwp = 1.311, 0.364, 0.069, 0.432, 0.563, 0.676
    cm = cb / cp
    hp = dataclasses.replace(hp0, lwl_m=L, bwl_m=B, tc_m=T, cp=cp, cm=cm, cwp=cwp,
                             ams1_m2=cm * B * T, volume_m3=cb * L * B * T, lcb_m=L / 2,
                             lcf_m=L / 2, loa_m=L, displacement_kg=15.3)
    from yachtsim.forces.hydro.added_mass import hull_sections, lamb_k, lewis_c22_c33

    sec = hull_sections(hp)
    c22, c33 = lewis_c22_c33(sec)
    rho = 1000.0
    x = sec.x_m - L / 2
    a33 = rho * np.pi * sec.beam_m**2 / 8 * c33 * sec.dx_m * lamb_k(L, B)[1]
    a22 = rho * np.pi * sec.draft_m**2 / 2 * c22 * sec.dx_m * lamb_k(L, 2 * T)[1]
    assert a33.sum() == pytest.approx(39.71, rel=0.25)
    assert (a33 * x**2).sum() == pytest.approx(1.628, rel=0.25)
    assert a22.sum() == pytest.approx(4.42, rel=0.25)
    assert (a22 * x**2).sum() == pytest.approx(0.3326, rel=0.25)
    # and the YD-41's own ratios follow its proportions: the published 2.0-2.6 for mz/m
    # scaled by B/T (7.95 / 5.3), the published my/m, Jxx/Ixx ranges as they are
    d = dyn()
    m = d.mass.mass_kg
    ixx = d.mass.inertia_kgm2[0]
    a = d.mass.added
    bt = d.hp.bwl_m / d.hp.tc_m
    assert 2.0 * bt / 5.3 < a["z_wdot_kg"] / m < 2.6 * bt / 5.3
    assert 0.29 < a["y_vdot_kg"] / m < 0.82
    assert 0.13 < a["k_pdot_kgm2"] / ixx < 0.8
    assert 0.04 < a["x_udot_kg"] / m < 0.13


def test_munk_couple_of_the_heeled_double_body():
    """forces.hydro.added_mass: the canoe body's upright lateral added mass is the
    simulator's hull sway added mass (one implementation); heeled, the double body is deeper
    and m_y grows; the couple turns a hull making leeway to starboard on starboard tack (bow to
    windward). The simulator's Kirchhoff term is off: no added-mass moment without rotation."""
    from yachtsim.forces.hydro.added_mass import (
        lateral_added_mass_kg,
        munk_yaw_moment,
    )
    from yachtsim.sim.dynamics import coriolis_exact

    d = dyn()
    ca = d.hydro_model.canoe_added_mass
    assert ca.my_upright_kg == pytest.approx(d.mass.parts["hull_sway"][1, 1], rel=1e-9)
    my = lateral_added_mass_kg(ca, np.radians([0.0, 10.0, 20.0, 30.0]))
    assert np.all(np.diff(my) > 0) and my[2] > 3 * my[0]
    # starboard tack: sliding to port (v < 0) -> N > 0
    assert munk_yaw_moment(ca, 4.0, -0.4, np.radians(-20.0)) > 0
    assert not d.options.munk
    nu = np.array([[4.0, -0.4, 0.15, 0.0, 0.0, 0.0]])
    assert np.allclose(coriolis_exact(d, nu, nu), 0.0)
