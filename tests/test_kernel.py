"""The compiled kernel (forces/jit.py): the per-point wind, the cache-folder fallback for a
read-only install, and states the kernel must survive (NaN in, NaN out, no crash)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from yachtsim.forces.jit import cache_dir_fallback, user_cache_dir
from yachtsim.forces.wind import apparent_wind_body, relative_air1

ROOT = Path(__file__).resolve().parent.parent


def test_relative_air1_equals_apparent_wind_body():
    rng = np.random.default_rng(3)
    for _ in range(50):
        e = rng.uniform([-0.6, -0.2, 0.0], [0.6, 0.2, 6.3])
        nu = rng.uniform(-2, 4, 6)
        pt = np.array([rng.uniform(-6, 6), rng.uniform(-1, 1), rng.uniform(-20, 1)])
        tws, twd, oz = rng.uniform(0, 12), rng.uniform(0, 6.3), rng.uniform(-0.5, 1)
        v, h = apparent_wind_body(tws, twd, e, nu, pt, oz)
        got = relative_air1(tws, twd, *e, *nu, *pt, oz)
        np.testing.assert_allclose(got[:3], v, rtol=1e-12, atol=1e-12)
        assert abs(got[3] - float(h)) < 1e-12


def test_cache_dir_fallback_for_a_read_only_package(tmp_path):
    pkg = tmp_path / "site" / "forces"
    pkg.mkdir(parents=True)
    env = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    assert cache_dir_fallback(pkg, env) is None  # writable: numba's own __pycache__
    pkg.chmod(0o555)
    try:
        if os.access(pkg, os.W_OK):  # root ignores the mode bits: nothing to test
            return
        assert cache_dir_fallback(pkg, env) == str(tmp_path / "cache" / "yachtsim" / "numba")
        # the user's own choice wins
        assert cache_dir_fallback(pkg, {**env, "NUMBA_CACHE_DIR": "/x"}) is None
    finally:
        pkg.chmod(0o755)
    assert user_cache_dir({"XDG_CACHE_HOME": "/c"}) == Path("/c/yachtsim/numba")


def test_read_only_install_compiles_into_the_user_cache(tmp_path):
    """A copy of the package whose folders cannot be written (the check sees them read-only):
    importing the kernel sets NUMBA_CACHE_DIR to the user cache folder."""
    code = ("import os, yachtsim.forces.jit as j; print(os.environ.get('NUMBA_CACHE_DIR', ''))")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    env["PYTHONPATH"] = str(ROOT)
    # the folder check through os.access: simulate a read-only package with a sitecustomize
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(
        "import os\n_a = os.access\n"
        "def access(p, mode, *a, **k):\n"
        "    if mode == os.W_OK and 'forces' in str(p):\n        return False\n"
        "    return _a(p, mode, *a, **k)\n"
        "os.access = access\n")
    env["PYTHONPATH"] = os.pathsep.join([str(site), str(ROOT)])
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == str(tmp_path / "cache" / "yachtsim" / "numba")
    env.pop("XDG_CACHE_HOME")
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == str(tmp_path / "mine")


def test_nan_state_gives_nan_not_a_crash():
    from yachtsim.forces.boat import load_boat
    from yachtsim.sim.dynamics import Env, build_dynamics

    d = build_dynamics(load_boat(ROOT / "scenarios" / "boats" / "yd41.toml"))
    x = np.zeros((2, 12))
    x[:, 2] = d.restoring.down0_m
    x[:, 6] = 3.0
    x[1, 3] = np.nan
    x[1, 6] = np.inf
    act = {"rudder": np.zeros(2), "tab": np.zeros(2), "flat": np.ones(2), "reef": np.ones(2),
           "crew": np.zeros(2), "sheet": np.ones(2), "cant": np.zeros(2),
           "sail_set": np.zeros(2)}
    from yachtsim.forces.wind import WindField

    env = Env(WindField(tws_ms=6.0), n=2, tws_scale=np.ones(2), twd_offset_rad=np.zeros(2),
              current_ned_ms=np.zeros((2, 3)))
    xd = d.rhs(0.0, x, act, env)
    assert np.isfinite(xd[0]).all()
    assert not np.isfinite(xd[1]).all()
