"""QA: physics sanity of the finished force models at the states the simulator integrates
through (tacks, gybes, knock-downs, stopping, going astern or sideways).

Defect fixed in the QA pass: ``hydro_forces_body`` jumped by ~3.4 kN (YD-41, 6.4 kn) when
the heel crossed 90 deg, because the immersed span of a foil lying along the surface switched
from "all wet" to "all dry" (and a foil pointing up out of the water with its root wet was
counted fully wet). The immersion is now continuous (``forces.hydro.body.wet_span1``).
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.aero import aero_forces_body, build_aero
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import KNOT
from yachtsim.forces.hydro import build_hydro, hydro_forces_body, resistance_orc, righting_arm_m
from yachtsim.forces.hydro.body import IMMERSION_BAND_M, wet_span1

BOATS = Path(__file__).resolve().parents[1] / "scenarios" / "boats"
NAMES = ("yd41", "orc40", "sportboat")


@cache
def _models(name: str):
    boat = load_boat(BOATS / f"{name}.toml")
    return build_aero(boat), build_hydro(boat)


def _random_states(n: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    eu = np.column_stack([rng.uniform(-3.1, 3.1, n), rng.uniform(-0.2, 0.2, n),
                          rng.uniform(0.0, 2 * np.pi, n)])
    nu = np.column_stack([rng.uniform(-3, 8, n), rng.uniform(-4, 4, n), rng.uniform(-.5, .5, n),
                          rng.uniform(-.5, .5, n), rng.uniform(-.2, .2, n),
                          rng.uniform(-.5, .5, n)])
    return rng, eu, nu


@pytest.mark.parametrize("name", NAMES)
def test_hydro_continuous_through_90_deg_heel(name) -> None:
    _, hm = _models(name)
    phi = np.linspace(-math.pi, math.pi, 20001)  # step 0.018 deg
    nu = np.zeros((phi.size, 6))
    nu[:, 0], nu[:, 1] = 3.3, -0.3
    eu = np.zeros((phi.size, 3))
    eu[:, 0] = phi
    F, M, _ = hydro_forces_body(hm, nu, eu, 0.0)
    assert np.isfinite(F).all() and np.isfinite(M).all()
    # before the fix: 3405 N (YD-41) / 3843 N (ORC-40) in one 0.018-deg step at 90 deg
    assert np.abs(np.diff(F, axis=0)).max() < 60.0
    assert np.abs(np.diff(M, axis=0)).max() < 120.0


def test_wet_span_hand_values() -> None:
    band = IMMERSION_BAND_M
    # root 1 m deep, pointing down: all wet, CP at 45 % span (unchanged)
    assert wet_span1(1.0, 1.0, 2.0)[0] == pytest.approx(2.0)
    assert wet_span1(1.0, 1.0, 2.0)[1] == pytest.approx(0.9)
    # root 0.5 m above the water, pointing down at 45 deg, span 2: the old static-waterplane
    # answer dry = 0.5 / 0.7071 = 0.7071 m; the band adds band^2 / 8 / 0.7071 (the ramp's
    # triangle) to the wet length
    g = math.sqrt(0.5)
    wet, cp = wet_span1(-0.5, g, 2.0)
    assert wet == pytest.approx(2.0 - 0.5 / g + band / 2 / g, rel=1e-9)
    assert cp == pytest.approx(2.0 - 0.55 * wet)
    # root 0.5 m deep, pointing UP at 30 deg from the surface (depth gradient -0.5): wet for
    # 1.0 m of its 2 m (+ band / 2 / 0.5); it was counted fully wet before
    wet, cp = wet_span1(0.5, -0.5, 2.0)
    assert wet == pytest.approx(1.0 + band / 2 / 0.5, rel=1e-9)
    assert cp == pytest.approx(0.45 * wet)
    # lying along the surface: continuous in the gradient
    w0 = [float(wet_span1(0.0, x, 2.0)[0])
          for x in (-1e-4, -1e-8, 0.0, 1e-8, 1e-4)]
    assert max(w0) - min(w0) < 1e-2


@pytest.mark.parametrize("name", NAMES)
def test_mirror_symmetry_and_scalar_path_at_random_and_edge_states(name) -> None:
    am, hm = _models(name)
    n = 200
    rng, eu, nu = _random_states(n)
    twd = rng.uniform(0, 2 * np.pi, n)
    tws = rng.uniform(0, 15, n)
    ss = rng.integers(0, len(am.sail_sets), n)
    rud = rng.uniform(-0.6, 0.6, n)
    ox, oz = 6.0, 0.3
    # mirror: TWA -> -TWA (psi' = 2 TWD - psi), (phi, v, p, r, delta) -> -(...)
    eu2 = eu * [-1, 1, 1]
    eu2[:, 2] = (2 * twd - eu[:, 2]) % (2 * np.pi)
    nu2 = nu * [1, -1, 1, -1, 1, -1]
    Fa, Ma, _ = aero_forces_body(am, ss, 1.0, 1.0, tws, twd, eu, nu, ox, oz)
    Fa2, Ma2, _ = aero_forces_body(am, ss, 1.0, 1.0, tws, twd, eu2, nu2, ox, oz)
    Fh, Mh, _ = hydro_forces_body(hm, nu, eu, rud, 0.0, ox, oz)
    Fh2, Mh2, _ = hydro_forces_body(hm, nu2, eu2, -rud, 0.0, ox, oz)
    for a in (Fa, Ma, Fh, Mh):
        assert np.isfinite(a).all()
    np.testing.assert_allclose(Fa2, Fa * [1, -1, 1], atol=1e-6)
    np.testing.assert_allclose(Ma2, Ma * [-1, 1, -1], atol=1e-5)
    np.testing.assert_allclose(Fh2, Fh * [1, -1, 1], atol=1e-6)
    np.testing.assert_allclose(Mh2, Mh * [-1, 1, -1], atol=1e-5)
    # the batch-of-one fast paths equal the vectorised ones, edge states included
    edge_nu = [[0, 0, 0, 0, 0, 0], [-2, 0, 0, 0, 0, 0], [0, 2, 0, 0, 0, 0], [1e-9, 0, 0, 0, 0, 0],
               [3, 0, 0, 0, 0, 0.5], [0, 0, 0, 0, 0, 1.0]]
    edge_phi = [0.0, math.pi / 2, -math.pi / 2 + 1e-9, 3.0, -math.pi]
    for phi in edge_phi:
        e = np.array([phi, 0.0, 0.0])
        for v in edge_nu:
            v = np.array(v, float)
            for twa in (0.0, math.pi, 1e-9, -0.8):
                f1, m1, _ = aero_forces_body(am, 0, 1.0, 1.0, 6.0, twa, e, v, ox, oz)
                fb, mb, _ = aero_forces_body(am, np.array([0, 0]), 1.0, 1.0, 6.0, twa,
                                             np.array([e, e]), np.array([v, v]), ox, oz)
                assert np.isfinite(f1).all() and np.isfinite(m1).all()
                np.testing.assert_allclose(f1, fb[0], atol=1e-6)
                np.testing.assert_allclose(m1, mb[0], atol=1e-5)
            for d in (0.0, 0.6, -1.5):
                h1, k1, _ = hydro_forces_body(hm, v, e, d)
                hb, kb, _ = hydro_forces_body(hm, np.array([v, v]), np.array([e, e]),
                                              np.array([d, d]))
                assert np.isfinite(h1).all() and np.isfinite(k1).all()
                np.testing.assert_allclose(h1, hb[0], atol=1e-6)
                np.testing.assert_allclose(k1, kb[0], atol=1e-5)


@pytest.mark.parametrize("name", NAMES)
def test_zero_wind_zero_aero_and_drag_rises_with_speed(name) -> None:
    am, hm = _models(name)
    _, eu, nu = _random_states(50, seed=2)
    F, M, _ = aero_forces_body(am, 0, 1.0, 1.0, 0.0, 0.3, eu, 0.0 * nu, 6.0, 0.0)
    assert np.abs(F).max() == 0.0 and np.abs(M).max() == 0.0
    u = np.linspace(0.05, 12.0, 600)
    nu = np.zeros((u.size, 6))
    nu[:, 0] = u
    F, _, _ = hydro_forces_body(hm, nu, np.zeros((u.size, 3)), 0.0)
    assert (F[:, 0] < 0).all() and (np.diff(F[:, 0]) < 0).all()
    F, _, _ = hydro_forces_body(hm, -nu, np.zeros((u.size, 3)), 0.0)  # astern: drag forward
    assert (F[:, 0] > 0).all()
    r = resistance_orc(hm, u, 0.35, 0.0, 6.0)
    assert (np.diff(r.total_N) > 0).all()


def test_yd41_figures_a_sailor_knows() -> None:
    _, hm = _models("yd41")
    # hull righting moment at 20 deg: 6500 kg x 9.81 x GZ(20) = 0.73 m -> 46 548 N m
    gz = float(righting_arm_m(hm, math.radians(20.0)))
    assert gz == pytest.approx(0.73)
    # viscous drag of the canoe body upright at 6.5 kn (ORC 6.2): V = 3.344 m/s,
    # Re = 0.85 V LSM1 / nu = 0.85 * 3.344 * 11.535 / 1.1892e-6 = 2.757e7,
    # Cf = 0.066 / (log10 Re - 2.03)^2 = 0.066 / 5.410^2 = 0.0022547,
    # R = 1/2 rho V^2 S Cf 1.05 = 0.5 * 1025 * 3.344^2 * 28.2 * 0.0022547 * 1.05 = 382.6 N
    r = resistance_orc(hm, 6.5 * KNOT, 0.0, 0.0, 0.0)
    assert float(r.components["viscous_canoe"]) == pytest.approx(382.6, rel=0.002)
    # a few hundred newtons of viscous drag, total upright drag below 1 kN at 6.5 kn
    assert 500.0 < float(r.total_N) < 1000.0


def test_yd41_beat_signs_in_body_axes() -> None:
    """Starboard tack, TWS 12 kn, TWA 45, 6.5 kn, heel 20 deg to port, leeway 6.6 deg: the
    sails push to port and heel the boat to port (K < 0), drive forward and pitch the bow down;
    the keel pushes to starboard and, being below the origin, also heels to port. Yaw: the sails'
    side force ahead of the origin turns the bow to port, away from the wind (N < 0); the hull
    turns it to starboard, into the wind (N > 0: the heeled canoe body's Munk moment,
    forces.hydro.added_mass, 5.2 kN m here, outweighs the keel's and the rudder's lever)."""
    am, hm = _models("yd41")
    vs, heel, lee = 6.5 * KNOT, math.radians(20.0), math.radians(6.6)
    nu = np.array([vs * math.cos(lee), -vs * math.sin(lee), 0.0, 0.0, 0.0, 0.0])
    eu = np.array([-heel, 0.0, 0.0])  # heading north, wind from 45 deg
    Fa, Ma, _ = aero_forces_body(am, 0, 1.0, 1.0, 12 * KNOT, math.radians(45.0), eu, nu,
                                 6.36, 0.0)
    Fh, Mh, _ = hydro_forces_body(hm, nu, eu, 0.0, 0.0, 6.36, 0.0)
    assert Fa[0] > 1000 and Fa[1] < -5000 and Ma[0] < -40000 and Ma[1] < 0 and Ma[2] < 0
    assert Fh[0] < 0 and Fh[1] > 4000 and Mh[0] < 0 and Mh[2] > 0
    # aero heeling arm about the waterline ~ the CE height (ORC CEH 8.76 m)
    assert 7.5 < -Ma[0] / -Fa[1] < 9.5


def test_forces_cli_body_model_follows_the_tack(capsys) -> None:
    """`yachtsim forces --twa-deg -45` printed the starboard-tack body forces."""
    import json

    from yachtsim.cli.main import main

    out = {}
    for twa in ("45", "-45"):
        assert main(["forces", str(BOATS / "yd41.toml"), "--tws-kn", "12", "--twa-deg", twa,
                     "--speed-kn", "6.5", "--heel-deg", "20", "--json"]) == 0
        out[twa] = json.loads(capsys.readouterr().out)["body_model"]
    s, p = out["45"], out["-45"]
    assert s["F_N"][1] > 0 and "starboard tack" in s["frame"] and "port tack" in p["frame"]
    np.testing.assert_allclose(p["F_N"], np.array(s["F_N"]) * [1, -1, 1], atol=1e-6)
    np.testing.assert_allclose(p["M_Nm"], np.array(s["M_Nm"]) * [-1, 1, -1], atol=1e-6)
