"""The scalar fast path (batch of one) equals the vectorised path exactly (forces/aero/fast.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.aero import aero_forces_body, aero_orc, build_aero
from yachtsim.forces.boat import load_boat

BOATS = Path(__file__).resolve().parent.parent / "scenarios" / "boats"


@pytest.mark.parametrize("boat", sorted(p.stem for p in BOATS.glob("*.toml")))
def test_fast_path_matches_vectorised(boat):
    m = build_aero(load_boat(BOATS / f"{boat}.toml"))
    rng = np.random.default_rng(7)
    n = 60
    euler = np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.1, 0.1, n),
                             rng.uniform(0, 2 * np.pi, n)])
    nu = np.column_stack([rng.uniform(-0.5, 5, n), rng.uniform(-1, 1, n),
                          rng.uniform(-0.3, 0.3, n), rng.uniform(-0.5, 0.5, n),
                          rng.uniform(-0.2, 0.2, n), rng.uniform(-0.3, 0.3, n)])
    twd = rng.uniform(0, 2 * np.pi, n)
    twd[:4] = euler[:4, 2] + np.array([0.0, 1e-4, np.pi, np.pi - 1e-4])  # head to wind, run
    flat = rng.uniform(0.05, 1.1, n)
    reef = rng.uniform(-0.1, 1.1, n)
    tws = rng.uniform(0, 15, n)
    k = np.arange(n) % len(m.sail_sets)
    F, M, P = aero_forces_body(m, k, flat, reef, tws, twd, euler, nu, 5.0, 0.7)
    for i in range(n):
        f1, m1, p1 = aero_forces_body(m, int(k[i]), float(flat[i]), float(reef[i]),
                                      float(tws[i]), float(twd[i]), euler[i], nu[i], 5.0, 0.7)
        np.testing.assert_allclose(f1, F[i], rtol=1e-9, atol=1e-7)
        np.testing.assert_allclose(m1, M[i], rtol=1e-9, atol=1e-6)
        for key in ("aws_ms", "awa_rad", "cl", "cd", "zce_m", "ce_body_m", "rfm", "ftj"):
            np.testing.assert_allclose(p1[key], P[key][i], rtol=1e-9, atol=1e-9)


def test_fast_path_shapes():
    m = build_aero(load_boat(BOATS / "yd41.toml"))
    F, M, p = aero_forces_body(m, 0, 1.0, 1.0, 5.0, 0.5, np.zeros(3), np.zeros(6), 5.0, 0.5)
    assert F.shape == (3,) and M.shape == (3,) and p["aws_ms"].shape == ()
    F, M, p = aero_forces_body(m, np.array([0]), 1.0, 1.0, 5.0, 0.5, np.zeros((1, 3)),
                               np.zeros((1, 6)), 5.0, 0.5)
    assert F.shape == (1, 3) and p["aws_ms"].shape == (1,) and p["ce_body_m"].shape == (1, 3)


@pytest.mark.parametrize("boat", sorted(p.stem for p in BOATS.glob("*.toml")))
def test_orc_fast_path_matches_vectorised(boat):
    m = build_aero(load_boat(BOATS / f"{boat}.toml"))
    rng = np.random.default_rng(11)
    n = 60
    twa = rng.uniform(0, np.pi, n)
    twa[:2] = (0.0, np.pi)
    heel = rng.uniform(0, 0.6, n)
    vs = rng.uniform(0, 5, n)
    tws = rng.uniform(0, 15, n)
    flat = rng.uniform(0.05, 1.1, n)
    reef = rng.uniform(-0.1, 1.1, n)
    k = np.arange(n) % len(m.sail_sets)
    r = aero_orc(m, k, tws, twa, vs, heel, flat, reef)
    for i in range(n):
        r1 = aero_orc(m, int(k[i]), float(tws[i]), float(twa[i]), float(vs[i]),
                      float(heel[i]), float(flat[i]), float(reef[i]))
        for f in dataclasses.fields(r1):
            if f.name == "parts":
                continue
            np.testing.assert_allclose(getattr(r1, f.name), getattr(r, f.name)[i], rtol=1e-9,
                                       atol=1e-9, err_msg=f.name)
        assert set(r1.parts) == set(r.parts)
        for key, val in r1.parts.items():
            np.testing.assert_allclose(val, r.parts[key][i], rtol=1e-9, atol=1e-9, err_msg=key)


def test_relative_wind_equals_forces_wind():
    from yachtsim.forces.aero.resolution import relative_wind_xy
    from yachtsim.forces.wind import apparent_wind_body

    rng = np.random.default_rng(3)
    n, k = 50, 4
    e = np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.2, 0.2, n),
                         rng.uniform(0, 6.3, n)])
    nu = rng.uniform(-2, 4, (n, 6))
    pts = np.zeros((n, k, 3))
    pts[..., 0] = rng.uniform(-6, 6, (n, k))
    pts[..., 2] = rng.uniform(-20, 1, (n, k))
    tws, twd, oz = rng.uniform(0, 12, n), rng.uniform(0, 6.3, n), rng.uniform(-0.5, 1, n)
    fx, fy = relative_wind_xy(tws, twd, e, nu, pts, oz)
    v, _ = apparent_wind_body(tws[:, None], twd[:, None], e[:, None, :], nu[:, None, :], pts,
                              oz[:, None])
    np.testing.assert_allclose(fx, v[..., 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fy, v[..., 1], rtol=1e-12, atol=1e-12)
