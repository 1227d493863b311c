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


def test_added_mass_ratios_are_physical():
    d = dyn()
    m = d.mass.mass_kg
    ixx, iyy, izz = d.mass.inertia_kgm2
    a = d.mass.added
    # published sailing-yacht sets (reference notes): mx/m 0.04-0.13, my/m 0.3-0.8,
    # Jxx/Ixx 0.1-0.8, Jzz/Izz 0.2-1, mz/m 2-3, Jyy/Iyy 1.4
    assert 0.02 < a["x_udot_kg"] / m < 0.15
    assert 0.2 < a["y_vdot_kg"] / m < 1.0
    assert 1.0 < a["z_wdot_kg"] / m < 5.0
    assert 0.03 < a["k_pdot_kgm2"] / ixx < 0.8
    assert 0.3 < a["m_qdot_kgm2"] / iyy < 3.0  # infinite-frequency value of a flat hull
    assert 0.05 < a["n_rdot_kgm2"] / izz < 1.0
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
