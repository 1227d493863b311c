"""VPP fidelity (issue 14): the sea state, the residuary route, smooth tables, no optima at
breakpoints, and the polar outputs routers read."""

from __future__ import annotations

import dataclasses
import functools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.errors import UserError
from yachtsim.forces.hydro import build_hydro, induced, resistance_orc

ROOT = Path(__file__).resolve().parent.parent
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"


@functools.cache
def yd41():
    return load_boat(YD41)


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "yachtsim", *args], capture_output=True,
                          text=True, cwd=ROOT)


# ---- sea state ---------------------------------------------------------------------------
def test_flat_water_turns_off_the_added_resistance_in_waves_only():
    orc = build_hydro(yd41(), sea="orc")
    flat = build_hydro(yd41(), sea="flat")
    args = (3.5, np.radians(20.0), 8000.0, 6.0, np.radians(40.0))
    r_orc = resistance_orc(orc, *args).components
    r_flat = resistance_orc(flat, *args).components
    assert float(r_orc["waves"]) > 50.0  # ORC 6.8 at 12 kn upwind: a real share of the drag
    assert float(r_flat["waves"]) == 0.0
    for k in r_orc:
        if k != "waves":
            assert float(r_flat[k]) == pytest.approx(float(r_orc[k]), rel=1e-12), k
    assert flat.sea == "flat" and orc.sea == "orc"
    with pytest.raises(UserError, match="sea = 'rough'"):
        build_hydro(yd41(), sea="rough")


def test_rr_method_from_the_boat_file_and_overridden_by_the_caller():
    b = dataclasses.replace(yd41(), hull=dataclasses.replace(yd41().hull,
                                                             rr_method="dsyhs2008"))
    assert build_hydro(b).rr_method == "dsyhs2008"
    assert build_hydro(b, rr_method="orc").rr_method == "orc"
    assert build_hydro(yd41()).rr_method == "orc"  # the default route
    with pytest.raises(UserError, match="rr_method"):
        build_hydro(yd41(), rr_method="holtrop")


def test_rr_method_field_is_checked_by_the_loader(tmp_path):
    text = YD41.read_text().replace("[hull]\n", "[hull]\nrr_method = \"holtrop\"\n", 1)
    f = tmp_path / "b.toml"
    f.write_text(text)
    with pytest.raises(UserError, match="rr_method"):
        load_boat(f)


@pytest.mark.slow
def test_cli_sea_and_rr_method_reach_the_solve_and_its_metadata():
    r = _cli("polar", str(YD41), "--tws-kn", "12", "--twa-deg", "52", "--sea", "flat",
             "--rr-method", "dsyhs2008", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["sea"] == "flat" and d["rr_method"] == "dsyhs2008"
    bad = _cli("polar", str(YD41), "--sea", "rough")
    assert bad.returncode == 2 and "--sea" in bad.stderr


@pytest.mark.slow
def test_sea_state_changes_upwind_speed_not_downwind():
    from yachtsim.vpp.grids import solve_polar
    from yachtsim.vpp.model import BoatForces

    m = BoatForces(yd41())
    orc = solve_polar(m, tws_kn=(12,), twa_deg=(52, 150))
    flat = solve_polar(m, tws_kn=(12,), twa_deg=(52, 150), sea="flat")
    assert flat.meta["sea"] == "flat" and orc.meta["sea"] == "orc"
    assert flat.speed_kn[0, 0] > orc.speed_kn[0, 0] * 1.001  # less drag upwind
    assert flat.speed_kn[0, 1] == pytest.approx(orc.speed_kn[0, 1], rel=1e-6)  # f(beta) = 0
    assert flat.beat["vmg_kn"][0] > orc.beat["vmg_kn"][0]


# ---- smooth tables -----------------------------------------------------------------------
def test_induced_heel_multiplier_is_c1_and_keeps_its_points():
    e = 1e-6
    assert float(induced.heel_multiplier(np.radians(10.0), 0.1)) == pytest.approx(1.10)
    assert float(induced.heel_multiplier(np.radians(20.0), 0.1)) == pytest.approx(1.00)
    for deg in (0.0, 10.0, 20.0):
        h = np.radians(deg)
        left = (induced.heel_multiplier(h, 0.1) - induced.heel_multiplier(h - e, 0.1)) / e
        right = (induced.heel_multiplier(h + e, 0.1) - induced.heel_multiplier(h, 0.1)) / e
        assert float(right) == pytest.approx(float(left), abs=1e-4)
