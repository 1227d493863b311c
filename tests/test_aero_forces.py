"""Aero forces: hand values, invariants (mirror, zero wind, continuity, de-powering), and the
agreement of the ORC view with the 3-D body view."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.aero import aero_forces_body, aero_orc, build_aero
from yachtsim.forces.aero.collective import sail_set_coefficients
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import RHO_AIR
from yachtsim.forces.errors import UserError
from yachtsim.forces.wind import apparent_wind_orc

BOATS = Path(__file__).resolve().parent.parent / "scenarios" / "boats"


@pytest.fixture(scope="module")
def yd41():
    return build_aero(load_boat(BOATS / "yd41.toml"))


@pytest.fixture(scope="module")
def models():
    out = {}
    for f in sorted(BOATS.glob("*.toml")):
        out[f.stem] = build_aero(load_boat(f))
    return out


def test_sail_sets_of_yd41(yd41):
    assert yd41.sail_sets == ("main+jib", "main+asym", "jib downwind")
    assert yd41.set_kind == ("jib", "spinnaker", "downwind")


def test_collective_clmax_by_hand(yd41):
    # main+jib at beta = 28 deg, full sails: bk = 1 for both, so (5.35)
    # CLmax = (CL_main A_main + CL_jib A_jib)/(A_main + A_jib).
    # main M with f_coef(0.9) = sqrt(sin(pi/0.6 * 0.11111)) = 0.741300:
    #   1.34698 (1 - 0.370650) + 1.42681 * 0.370650 = 1.376569; jib L at 28: 1.45 (27..50)
    inv = yd41.inventory()
    a_m, a_j = inv["sails"][0]["area_m2"], inv["sails"][1]["area_m2"]
    c = sail_set_coefficients(yd41, np.array([0]), np.array([28.0]), np.array([5.0]),
                              np.array([1.0]), np.array([1.0]))
    expect = (1.376569 * a_m + 1.45 * a_j) / (a_m + a_j)
    assert c["clmax"][0] == pytest.approx(expect, abs=2e-6)
    # CD0max (5.36): main M 0.03259 (1 - 0.37065) + 0.02586 * 0.37065 = 0.030096 (28 deg is
    # a Table 5.1 breakpoint); jib at 28 on the PCHIP of Table 5.4 (27: 0.037, 50: 0.25):
    # secants 0.006/7 (20-27), 0.213/23 (27-50), 0.01 (50-60); slopes (weighted harmonic
    # means) d27 = 90 / (53/(0.006/7) + 37/(0.213/23)) = 0.0013672,
    # d50 = 99 / (43/(0.213/23) + 56/0.01) = 0.0096650; Hermite at t = 1/23 of the 23-deg
    # interval: 0.037 + t 23 d27 + t^2 (3*0.213 - 2*23 d27 - 23 d50)
    #           + t^3 (-2*0.213 + 23 d27 + 23 d50) = 0.039022
    d27 = 90 / (53 / (0.006 / 7) + 37 / (0.213 / 23))
    d50 = 99 / (43 / (0.213 / 23) + 56 / 0.01)
    t = 1 / 23
    cd_jib = (0.037 + t * 23 * d27 + t**2 * (3 * 0.213 - 2 * 23 * d27 - 23 * d50)
              + t**3 * (-2 * 0.213 + 23 * d27 + 23 * d50))
    assert cd_jib == pytest.approx(0.039022, abs=1e-6)
    assert c["cd0max"][0] == pytest.approx((0.030096 * a_m + cd_jib * a_j) / (a_m + a_j),
                                           abs=2e-6)


def test_orc_resolution_by_hand(yd41):
    # CR = CL sin b - CD cos b, CH = CL cos b + CD sin b (5.50-5.51); forces x q A (5.52-5.53)
    r = aero_orc(yd41, 0, 6.0, np.radians(45.0), 3.0, np.radians(15.0), 0.8, 0.9)
    b = float(r.awa_rad)
    q = 0.5 * RHO_AIR * float(r.aws_ms) ** 2
    a = float(r.area_m2)
    p = r.parts
    assert float(p["sails_drive_N"]) == pytest.approx(q * a * (r.cl * np.sin(b) - r.cd * np.cos(b)))
    assert float(p["sails_heeling_force_N"]) == pytest.approx(
        q * a * (r.cl * np.cos(b) + r.cd * np.sin(b)))
    # 5.57: HMA_sails = FHA_sails (HBI + ZCE)
    assert float(p["sails_heeling_moment_Nm"]) == pytest.approx(
        float(p["sails_heeling_force_N"]) * float(r.ceh_m))
    # apparent wind of eqs. 7.1-7.3 at the set's reference height
    aws, awa = apparent_wind_orc(6.0, np.radians(45.0), 3.0, np.radians(15.0),
                                 yd41.z_ref_m[0])
    assert float(r.aws_ms) == pytest.approx(float(aws))
    # reef 0.9 = RED 1.8: ftj 0.8, rfm 1
    assert float(p["ftj"]) == pytest.approx(0.8) and float(p["rfm"]) == 1.0


def test_windage_element_by_hand(yd41):
    # rigging: d = 2 sqrt(4 WT / I / 7850 / pi) (5.31), WT = 0.0065 * 6500 = 42.25 kg, I = 16.2:
    # d = 2 sqrt(169 / 16.2 / 7850 / pi) = 0.0411345; A = I d = 0.666378; Cd = 1.0 * 1.2 (5.33)
    # in the beam-on apparent wind: D = q Cd A (|cos b| + sin b)/1 with front = side areas
    w = yd41.windage
    assert w.info["rigging_diameter_m"] == pytest.approx(0.0411345, abs=1e-6)
    r = aero_orc(yd41, 0, 6.0, np.radians(90.0), 0.0, 0.0, 1.0, 1.0)
    z = float(r.parts["rigging_z_m"])
    assert z == pytest.approx(1.8 + 8.1)
    aws = float(r.parts["rigging_aws_ms"])
    assert float(r.parts["rigging_heeling_force_N"]) == pytest.approx(
        0.5 * RHO_AIR * aws**2 * 1.2 * 16.2 * 0.0411345, rel=1e-5)
    assert float(r.parts["rigging_drive_N"]) == pytest.approx(0.0, abs=1e-9)


def test_zero_wind_zero_force(models):
    for m in models.values():
        n = len(m.sail_sets)
        r = aero_orc(m, np.arange(n), 0.0, 1.0, 0.0, 0.2, 1.0, 1.0)
        assert np.all(r.drive_N == 0) and np.all(r.heeling_moment_Nm == 0)
        F, M, _ = aero_forces_body(m, np.arange(n), 1.0, 1.0, 0.0, 0.5, np.zeros(3),
                                   np.zeros(6), 5.0, 0.5)
        assert np.all(F == 0) and np.all(M == 0)


def _states(n: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    euler = np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.05, 0.05, n),
                             rng.uniform(0, 2 * np.pi, n)])
    nu = np.column_stack([rng.uniform(0, 4, n), rng.uniform(-0.5, 0.5, n),
                          rng.uniform(-0.2, 0.2, n), rng.uniform(-0.3, 0.3, n),
                          rng.uniform(-0.1, 0.1, n), rng.uniform(-0.2, 0.2, n)])
    return euler, nu, rng.uniform(0, 2 * np.pi, n)


def _mirror(euler, nu, twd):
    # mirror about the boat's centreplane with heading 0: (TWA, phi, v, p, r) -> negatives
    e = euler.copy()
    e[:, 0] *= -1
    psi = e[:, 2].copy()
    e[:, 2] = -psi
    n = nu.copy()
    n[:, [1, 3, 5]] *= -1
    return e, n, -twd


def test_mirror_symmetry_body(models):
    euler, nu, twd = _states(200)
    em, nm, twdm = _mirror(euler, nu, twd)
    for m in models.values():
        k = np.arange(200) % len(m.sail_sets)
        F, M, _ = aero_forces_body(m, k, 0.8, 0.9, 7.0, twd, euler, nu, 5.0, 0.6)
        Fm, Mm, _ = aero_forces_body(m, k, 0.8, 0.9, 7.0, twdm, em, nm, 5.0, 0.6)
        np.testing.assert_allclose(Fm, F * [1, -1, 1], atol=1e-8)
        np.testing.assert_allclose(Mm, M * [-1, 1, -1], atol=1e-7)


def test_body_equals_orc_upright(models):
    # upright, no rotation, no leeway, body origin on the waterline: Fx = FRA, -Fy = FHA,
    # -Mx = HMA on starboard tack, away from the simulator's luffing tapers
    for m in models.values():
        for k in range(len(m.sail_sets)):
            twa = np.radians(np.array([50.0, 70.0, 95.0, 130.0, 160.0]))
            r = aero_orc(m, k, 6.0, twa, 2.5, 0.0, 0.85, 0.95)
            e = np.zeros((5, 3))
            nu = np.zeros((5, 6))
            nu[:, 0] = 2.5
            F, M, _ = aero_forces_body(m, k, 0.85, 0.95, 6.0, twa, e, nu, 5.0, 0.0)
            np.testing.assert_allclose(F[:, 0], r.drive_N, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(-F[:, 1], r.heeling_force_N, rtol=1e-9)
            np.testing.assert_allclose(-M[:, 0], r.heeling_moment_Nm, rtol=1e-9)


def test_batch_of_mixed_sail_sets_equals_single_calls(models):
    m = models["orc40"]
    n = len(m.sail_sets)
    euler, nu, twd = _states(n, seed=3)
    F, M, _ = aero_forces_body(m, np.arange(n), 0.9, 0.8, 8.0, twd, euler, nu, 6.0, 0.4)
    for i in range(n):
        Fi, Mi, _ = aero_forces_body(m, i, 0.9, 0.8, 8.0, twd[i], euler[i], nu[i], 6.0, 0.4)
        np.testing.assert_allclose(Fi, F[i], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(Mi, M[i], rtol=1e-12, atol=1e-9)
    r = aero_orc(m, np.arange(n)[:, None], 7.0, np.radians([[40.0, 100.0]]), 3.0, 0.1, 1.0, 1.0)
    assert r.drive_N.shape == (n, 2)
    r1 = aero_orc(m, 1, 7.0, np.radians(100.0), 3.0, 0.1, 1.0, 1.0)
    assert float(r1.drive_N) == pytest.approx(r.drive_N[1, 1])


def _sweep_awa_body(m, k, awa_deg, tws=6.0, vs=3.0):
    # boat heading north at vs; true wind chosen so the apparent wind at the sail reference
    # point has the given AWA (calm-air construction: wind relative velocity = target - boat)
    a = np.radians(awa_deg)
    n = a.size
    e = np.zeros((n, 3))
    nu = np.zeros((n, 6))
    nu[:, 0] = vs
    # true wind velocity (NED) = apparent (from a, speed tws) + boat velocity
    app = -tws * np.column_stack([np.cos(a), np.sin(a)])
    tru = app + np.column_stack([np.full(n, vs), np.zeros(n)])
    spd = np.hypot(tru[:, 0], tru[:, 1])
    twd = np.arctan2(-tru[:, 1], -tru[:, 0])
    # tws at 10 m that gives `spd` at the reference height
    from yachtsim.forces.wind import wind_at_height

    ref = spd / wind_at_height(1.0, m.z_ref_m[k])
    return aero_forces_body(m, k, 1.0, 1.0, ref, twd, e, nu, 5.0, 0.0)


def test_continuity_through_head_to_wind_and_dead_downwind(models):
    for m in models.values():
        for k in range(len(m.sail_sets)):
            for centre in (0.0, 180.0):
                awa = centre + np.linspace(-2.0, 2.0, 401)
                F, M, p = _sweep_awa_body(m, k, awa)
                step = np.abs(np.diff(F, axis=0)).max()
                scale = np.abs(F).max()
                assert step < 0.01 * scale, (m.boat_name, m.sail_sets[k], centre, step)
                assert np.abs(np.diff(M, axis=0)).max() < 0.01 * np.abs(M).max() + 1e-9


def test_luffing_sails_give_drag_not_lift(yd41):
    F, M, p = _sweep_awa_body(yd41, 0, np.array([0.0, 1.0, 3.0]))
    assert np.all(np.abs(p["cl"]) < 0.45)  # lift ramps from 0 at AWA 0
    assert p["cl"][0] == 0.0
    assert F[0, 0] < 0  # head to wind: pure drag, pushing aft


def test_continuity_across_crossovers_and_table_breakpoints(models):
    # fine AWA sweep through every table breakpoint: forces change smoothly
    for m in models.values():
        for k in range(len(m.sail_sets)):
            awa = np.linspace(5.0, 175.0, 3401)
            F, _, _ = _sweep_awa_body(m, k, awa)
            assert np.abs(np.diff(F, axis=0)).max() < 0.01 * np.abs(F).max()


@pytest.mark.parametrize("twa_deg", [35.0, 45.0, 60.0, 90.0])
def test_depowering_monotone_upwind(models, twa_deg):
    for m in models.values():
        for k in range(len(m.sail_sets)):
            flats = np.linspace(0.1, 1.0, 46)
            r = aero_orc(m, k, 8.0, np.radians(twa_deg), 3.0, 0.2, flats, 1.0)
            assert np.all(np.diff(r.heeling_moment_Nm) >= -1e-9)
            assert np.all(np.diff(r.heeling_force_N) >= -1e-9)
            reefs = np.linspace(0.0, 1.0, 51)
            r = aero_orc(m, k, 8.0, np.radians(twa_deg), 3.0, 0.2, 1.0, reefs)
            assert np.all(np.diff(r.heeling_moment_Nm) >= -1e-9), (m.sail_sets[k])


def test_red_scheme(yd41):
    r = aero_orc(yd41, 0, 8.0, 0.8, 3.0, 0.2, 1.0, np.array([1.0, 0.75, 0.5, 0.25]))
    np.testing.assert_allclose(r.parts["ftj"], [1.0, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(r.parts["rfm"], [1.0, 1.0, 1.0, 0.5])
    # minimum jib: LPG = 0.85 J, luff reduced below 1.05 J: area x (0.85 J / LPG)(0.85/1.05)
    a = r.area_m2
    inv = yd41.inventory()["sails"]
    am, aj = inv[0]["area_m2"], inv[1]["area_m2"]
    assert a[0] == pytest.approx(am + aj)
    assert a[2] == pytest.approx(am + aj * (0.85 * 5.1 / 5.4) * (0.85 / 1.05))
    assert a[3] == pytest.approx(am * 0.25 + aj * (0.85 * 5.1 / 5.4) * (0.85 / 1.05))


def test_spinnaker_reef_minimum(models):
    m = models["orc40"]
    k = m.sail_set_index("main+code0")
    r = aero_orc(m, k, 8.0, 1.5, 3.0, 0.1, 1.0, 0.5)
    assert float(r.parts["reef"]) == pytest.approx(0.91)


def test_rig_error_cell_raises_user_error():
    b = load_boat(BOATS / "yd41.toml")
    cfg = dataclasses.replace(b.rig.config, backstay=False, forestay_adjust="aft")
    bad = dataclasses.replace(b, rig=dataclasses.replace(b.rig, config=cfg))
    with pytest.raises(UserError) as ei:
        build_aero(bad)
    msg = str(ei.value)
    assert "yd41.toml" in msg and "rig.config.forestay_adjust" in msg


def test_rig_warning_cell_reported():
    b = load_boat(BOATS / "yd41.toml")
    cfg = dataclasses.replace(b.rig.config, backstay=False, running_backstays=True)
    m = build_aero(dataclasses.replace(b, rig=dataclasses.replace(b.rig, config=cfg)))
    assert any("warning" in w for w in m.warnings)


def test_flying_headsail_blend_between_jib_and_spinnaker(models):
    m = models["orc40"]
    inv = {s["name"]: s for s in m.inventory()["sails"]}
    c0 = inv["code0"]
    assert c0["hhw_over_hlp"] == pytest.approx(4.6 / 8.2)
    assert "Table 5.9" in c0["coefficients"]
