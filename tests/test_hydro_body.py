"""State-based body forces for the simulator: symmetry, shapes, rudder, stall."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.hydro import build_hydro, hydro_forces_body
from yachtsim.forces.hydro.lift import foil_coefficients

BOATS = Path(__file__).resolve().parent.parent / "scenarios" / "boats"
MIRROR_NU = np.array([1, -1, 1, -1, 1, -1.0])
MIRROR_F = np.array([1, -1, 1.0])
MIRROR_M = np.array([-1, 1, -1.0])


@functools.cache
def model(name: str = "yd41.toml", twin: bool = False):
    b = load_boat(BOATS / name)
    if twin:
        b = dataclasses.replace(b, rudders=(dataclasses.replace(
            b.rudders[0], twin=True, lateral_offset_m=1.0, inclination_deg=12.0,
            z_root_m=0.05),))
    return build_hydro(b)


def _random_states(n, seed=1):
    rng = np.random.default_rng(seed)
    nu = np.column_stack([rng.uniform(-1, 5, n), rng.uniform(-1.5, 1.5, n),
                          rng.uniform(-0.2, 0.2, n), rng.uniform(-0.3, 0.3, n),
                          rng.uniform(-0.1, 0.1, n), rng.uniform(-0.3, 0.3, n)])
    eu = np.column_stack([rng.uniform(-0.8, 0.8, n), rng.uniform(-0.1, 0.1, n),
                          rng.uniform(0, 6, n)])
    return nu, eu, rng.uniform(-0.6, 0.6, n)


@pytest.mark.parametrize("name,twin", [("yd41.toml", False), ("yd41.toml", True),
                                       ("orc40.toml", False), ("sportboat.toml", False)])
def test_mirror_symmetry(name, twin):
    m = model(name, twin)
    nu, eu, d = _random_states(300)
    F, M, p = hydro_forces_body(m, nu, eu, d, 0.0, 6.0, 0.3)
    eu2 = eu * np.array([-1, 1, -1.0])
    F2, M2, p2 = hydro_forces_body(m, nu * MIRROR_NU, eu2, -d, 0.0, 6.0, 0.3)
    assert np.allclose(F2, F * MIRROR_F, atol=1e-8 * (1 + np.abs(F).max()))
    assert np.allclose(M2, M * MIRROR_M, atol=1e-8 * (1 + np.abs(M).max()))
    assert np.allclose(p2["leeway_rad"], -p["leeway_rad"])


def test_shapes():
    m = model()
    nu, eu, d = _random_states(4, seed=3)
    f1, m1, p1 = hydro_forces_body(m, nu[0], eu[0], d[0], 0.02, 6.0, 0.2)
    assert f1.shape == (3,) and m1.shape == (3,) and p1["leeway_rad"].shape == ()
    f1, m1, _ = hydro_forces_body(m, nu[:1], eu[:1], d[:1])
    assert f1.shape == (1, 3) and m1.shape == (1, 3)
    F, _, p = hydro_forces_body(m, nu.reshape(2, 2, 6), eu.reshape(2, 2, 3), d.reshape(2, 2))
    assert F.shape == (2, 2, 3) and p["clr_x_m"].shape == (2, 2)


def test_zero_velocity_zero_force():
    m = model()
    F, M, _ = hydro_forces_body(m, np.zeros(6), np.array([0.3, 0.0, 1.0]), 0.2)
    assert np.allclose(F, 0.0) and np.allclose(M, 0.0)


def test_rudder_turns_the_boat_to_starboard():
    m = model()
    nu = np.array([3.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    d = np.radians([-10.0, -5.0, 0.0, 5.0, 10.0])
    _, M, p = hydro_forces_body(m, np.tile(nu, (5, 1)), np.zeros((5, 3)), d)
    # positive rudder: yaw moment to starboard (N > 0), increasing with the angle
    assert np.all(np.diff(M[:, 2]) > 0) and M[2, 2] == pytest.approx(0.0, abs=1e-6)
    assert np.all(p["rudder_drag_N"][[0, 4]] > p["rudder_drag_N"][2])


def test_rudder_stall_full_range():
    m = model()
    d = np.radians(np.linspace(0.0, 90.0, 91))
    nu = np.tile([3.0, 0.0, 0.0, 0.0, 0.0, 0.0], (91, 1))
    _, _, p = hydro_forces_body(m, nu, np.zeros((91, 3)), d)
    lift = -p["rudder_lift_N"]  # to port for positive rudder
    k = int(np.argmax(np.abs(lift)))
    assert 10 <= k <= 22  # stall near 12-20 deg
    assert abs(lift[45]) < abs(lift[k])  # lift falls after the stall ...
    assert abs(lift[90]) < 0.05 * abs(lift[k])  # ... to ~0 at 90 deg, where drag is largest
    assert p["rudder_drag_N"][90] == pytest.approx(p["rudder_drag_N"].max())
    # coefficient model: CL ~ a alpha at small angles, continuous through +-pi
    cl, cd, _ = foil_coefficients(np.array([0.01, np.pi - 1e-6, -np.pi + 1e-6]), 4.0, 0.01,
                                  0.3, 0.035, 1.8, 0.05)
    assert cl[0] == pytest.approx(0.04, rel=1e-3)
    assert abs(cl[1]) < 1e-5 and abs(cl[2]) < 1e-5


def test_side_force_and_clr_vs_leeway():
    m = model()
    lee = np.radians(np.linspace(0.5, 8, 20))
    nu = np.column_stack([3 * np.cos(lee), -3 * np.sin(lee), np.zeros((20, 4))])
    F, _, p = hydro_forces_body(m, nu, np.tile([-0.3, 0, 0], (20, 1)), 0.0)
    assert np.all(np.diff(F[:, 1]) > 0)  # sliding to port -> lift to starboard, growing
    hp = m.hp
    assert np.all((p["clr_x_m"] > 0.2 * hp.lwl_m) & (p["clr_x_m"] < 0.7 * hp.lwl_m))
    # induced drag grows with leeway
    assert np.all(np.diff(p["induced_N"]) > 0)


def test_array_origin_matches_scalar_origin():
    m = model()
    nu, eu, d = _random_states(8, seed=5)
    F, M, p = hydro_forces_body(m, nu, eu, d, 0.0, np.full(8, 6.0), np.full(8, 0.3))
    F2, M2, p2 = hydro_forces_body(m, nu, eu, d, 0.0, 6.0, 0.3)
    assert np.allclose(F, F2) and np.allclose(M, M2)
    assert np.allclose(p["clr_x_m"], p2["clr_x_m"], equal_nan=True)
    # the same motion described about an origin 1 m further forward: the velocity there is
    # nu + omega x (1, 0, 0) = (u, v + r, w - q, p, q, r); same force, M' = M - (1,0,0) x F
    nu3 = nu.copy()
    nu3[:, 1] += nu[:, 5]
    nu3[:, 2] -= nu[:, 4]
    F3, M3, _ = hydro_forces_body(m, nu3, eu, d, 0.0, 5.0, 0.3)
    assert np.allclose(F3, F2)
    assert np.allclose(M3[:, 2], M2[:, 2] - F2[:, 1], atol=1e-9 * np.abs(M2).max())
    assert np.allclose(M3[:, 1], M2[:, 1] + F2[:, 2], atol=1e-9 * np.abs(M2).max())


def test_hull_keel_lift_reverse_of_orc_procedure():
    from yachtsim.forces.hydro import hull_keel_lift, resistance_orc

    m = model()
    lee = np.radians([1.0, 2.0, 4.0])
    lift, clr = hull_keel_lift(m, 3.3, lee, np.radians(20.0))
    assert np.all(np.diff(lift) > 0) and np.all(lift > 0)
    # near-linear at small leeway: 4 deg gives about 4x the 1 deg lift
    assert 3.8 < lift[2] / lift[0] < 4.4
    # the ORC leeway for that side force is smaller (ORC adds the heeled rudder area:
    # 2 sin(60 deg) x rudder area at 20 deg) but of the same order
    orc = resistance_orc(m, 3.3, np.radians(20.0), lift, 6.0).leeway_rad
    assert np.all((orc < lee) & (orc > 0.5 * lee))
    assert np.all(np.abs(clr - m.hp.lcb_m) < 0.1 * m.hp.lwl_m)


def test_rudder_lift_hand_value():
    # YD-41 rudder: A = 0.4025 m^2, AR = 2*1.15^2/0.4025 = 6.571429, sweep 5 deg:
    # a = 2 pi 6.5714/(2 + cos5 sqrt(4 + 6.5714^2/cos^4 5)) = 4.644044 per rad
    # inflow 0.9 V, V = 3 m/s: q A = 0.5*1025*2.7^2*0.4025 = 1503.790 N
    # delta 2 deg, no drift, no downwash: stall weight w = 0.999776 (stall 18.8 deg, width 2)
    # CL = (w a + (1 - w) 1.8) sin(2deg) cos(2deg) = 0.161955 -> L = 243.545 N (to port)
    m = model()
    _, _, p = hydro_forces_body(m, np.array([3.0, 0, 0, 0, 0, 0]), np.zeros(3), np.radians(2))
    assert float(p["rudder_lift_N"]) == pytest.approx(243.545, rel=1e-5)


def _variants():
    from yachtsim.forces.boat.model import Centreboard, TrimTab

    b = load_boat(BOATS / "yd41.toml")
    cb = Centreboard(root_chord_m=0.5, tip_chord_m=0.4, span_m=1.2, kind="centreboard")
    dag = dataclasses.replace(cb, kind="daggerboard", x_root_le_m=3.0)
    bil = dataclasses.replace(cb, kind="bilgeboards", lateral_offset_m=1.2,
                              inclination_deg=10.0, z_root_m=-0.1)
    cant = dataclasses.replace(b.keel, max_cant_deg=40.0, ballast_kg=2000.0)
    return {
        "no_keel_centreboard": dataclasses.replace(b, keel=None, centreboard=cb),
        "no_rudder": dataclasses.replace(b, rudders=()),
        "canting_dagger": dataclasses.replace(b, keel=cant, centreboard=dag),
        "canting_bilge": dataclasses.replace(b, keel=cant, centreboard=bil),
        "trim_tab": dataclasses.replace(b, trim_tab=TrimTab(chord_m=0.25, span_m=1.5)),
    }


@pytest.mark.parametrize("name", list(_variants()))
def test_appendage_variants_run_and_mirror(name):
    from yachtsim.forces.hydro import resistance_orc

    b = _variants()[name]
    for canted in (False, True):
        m = build_hydro(b, keel_canted=canted)
        r = resistance_orc(m, [1.0, 3.0, 5.0], 0.3, 3000.0, 7.0, twa_rad=0.8)
        assert np.all(np.isfinite(r.total_N)) and np.all(r.total_N > 0)
        nu, eu, d = _random_states(50, seed=7)
        F, M, _ = hydro_forces_body(m, nu, eu, d, 0.05)
        F2, M2, _ = hydro_forces_body(m, nu * MIRROR_NU, eu * np.array([-1, 1, -1.0]), -d,
                                      -0.05)
        assert np.all(np.isfinite(F)) and np.all(np.isfinite(M))
        if canted and b.keel is not None and b.keel.max_cant_deg > 0:
            # a keel canted to starboard is not mirror symmetric (one model per tack)
            assert not np.allclose(F2, F * MIRROR_F, atol=1e-6)
            continue
        assert np.allclose(F2, F * MIRROR_F, atol=1e-6)
        assert np.allclose(M2, M * MIRROR_M, atol=1e-6)
    if name == "trim_tab":
        # the tab changes the keel lift
        _, _, p0 = hydro_forces_body(m, np.array([3.0, 0, 0, 0, 0, 0]), np.zeros(3), 0.0, 0.0)
        _, _, p1 = hydro_forces_body(m, np.array([3.0, 0, 0, 0, 0, 0]), np.zeros(3), 0.0, 0.1)
        assert float(p1["lift_hull_keel_N"]) < float(p0["lift_hull_keel_N"]) - 100
