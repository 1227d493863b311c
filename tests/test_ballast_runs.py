"""ORC 3.4 run sequences (vpp/runs.py): the runs as the doc lists them, the best run per
point with its name in every output, and which run wins at the beat and the run in 8 and
20 kn on the shipped canting-keel boat, with the righting moments that explain it by hand."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import G
from yachtsim.vpp.polar_io import polar_from_table, read_polar
from yachtsim.vpp.runs import Run, merge_runs, run_boat, run_sequence

BOATS = Path(__file__).resolve().parents[1] / "scenarios" / "boats"


def canting():
    return load_boat(BOATS / "canting.toml")


def test_sequences_as_the_doc_lists_them():
    b = canting()
    # 3.4.4 tanks + canting keel: the four runs; the daggerboard follows the keel (3.4.2)
    assert [r.name for r in run_sequence(b)] == [
        "keel_centre+board_up+tank_empty", "keel_canted+board_down+tank_empty",
        "keel_centre+board_up+tank_full", "keel_canted+board_down+tank_full"]
    # canting keel alone (3.4.1): CL / fully canted
    nb = dataclasses.replace(b, centreboard=None, water_ballast=None)
    assert [(r.name, r.keel_canted) for r in run_sequence(nb)] == [
        ("keel_centre", False), ("keel_canted", True)]
    # daggerboard alone (3.4.2): up / down
    fixed = dataclasses.replace(b.keel, max_cant_deg=0.0)
    db = dataclasses.replace(nb, keel=fixed, centreboard=b.centreboard)
    assert [r.board for r in run_sequence(db)] == ["up", "down"]
    # water ballast alone (3.4.4): with / without
    wb = dataclasses.replace(nb, keel=fixed, water_ballast=b.water_ballast)
    assert [r.water_ballast for r in run_sequence(wb)] == [False, True]
    # fresh water ballast (2016): windward upwind, aboard on the centreline downwind
    fresh = dataclasses.replace(wb, water_ballast=dataclasses.replace(b.water_ballast,
                                                                      kind="fresh"))
    rs = run_sequence(fresh)
    assert [(r.water_ballast, r.upwind_only, r.downwind_only) for r in rs] == [
        (True, True, False), ("centre", False, True)]
    # a fixed board (retract fraction 0) gives no board-up run; a plain boat one run
    stuck = dataclasses.replace(db, centreboard=dataclasses.replace(b.centreboard,
                                                                     retract_fraction=0.0))
    assert [r.name for r in run_sequence(stuck)] == ["standard"]


def test_board_up_keeps_the_unretracted_part():
    b = canting()
    cb = dataclasses.replace(b.centreboard, retract_fraction=0.75)
    up = run_boat(dataclasses.replace(b, centreboard=cb), Run(name="x", board="up"))
    assert up.centreboard.span_m == pytest.approx(0.25 * 2.60)
    assert run_boat(b, Run(name="x", board="up")).centreboard is None
    assert run_boat(b, Run(name="x", board="down")).centreboard.span_m == 2.60


def test_canted_run_mhsd_from_keel_board_and_rudder():
    from yachtsim.forces.hydro import build_hydro
    from yachtsim.forces.hydro.induced import mhsd_reduced_draft

    b = canting()
    cl = build_hydro(dataclasses.replace(b, centreboard=None))
    can = build_hydro(b, keel_canted=True)
    hp = can.hp
    # keel on CL: the hull's MHSD, at most 19 % of LSM1 (ORC 6.5 table for canting keels)
    assert cl.te_app_m == pytest.approx(min(hp.mhsd_m, 0.19 * hp.lsm1_m))
    # canted: the deepest of keel at 38 deg, board down and aft rudder, then the cut-off
    keel = mhsd_reduced_draft(hp.ams1_m2, 0.38 + 3.6 * math.cos(math.radians(38)), hp.btr)
    board = mhsd_reduced_draft(hp.ams1_m2, 0.38 + 2.6, hp.btr)
    rud = 2.0 * math.cos(math.radians(12))
    assert can.te_app_m == pytest.approx(min(max(keel, board, rud), 0.19 * hp.lsm1_m))
    # a shallower boat below the cut-off shows the canted MHSD itself
    small = dataclasses.replace(b, keel=dataclasses.replace(b.keel, span_m=1.2),
                                centreboard=None)
    s_cl, s_can = build_hydro(small), build_hydro(small, keel_canted=True)
    k2 = mhsd_reduced_draft(hp.ams1_m2, 0.38 + 1.2 * math.cos(math.radians(38)), hp.btr)
    assert s_can.te_app_m == pytest.approx(max(k2, rud))
    assert s_can.te_app_m < s_cl.te_app_m


def _fake(speed, beat_vmg, run_vmg):
    tws, twa = np.array([8.0, 20.0]), np.array([60.0, 150.0])
    return polar_from_table(tws, twa, {"speed_kn": np.array(speed, float)},
                            beat={"angle_deg": np.array([42.0, 40.0]),
                                  "vmg_kn": np.array(beat_vmg, float),
                                  "speed_kn": 1.4 * np.array(beat_vmg, float)},
                            run={"angle_deg": np.array([150.0, 145.0]),
                                 "vmg_kn": np.array(run_vmg, float),
                                 "speed_kn": 1.2 * np.array(run_vmg, float)}, boat="fake")


def test_merge_keeps_the_best_allowed_run_and_names_it(tmp_path):
    a = _fake([[6.0, 5.0], [8.0, np.nan]], [4.0, 5.0], [4.5, 9.0])
    b = _fake([[6.5, 6.0], [7.0, 12.0]], [4.2, np.nan], [4.0, 8.0])
    runs = [Run(name="a"), Run(name="b", upwind_only=True)]
    infos = [{"name": "a", "mhsd_m": 2.0}, {"name": "b", "mhsd_m": 2.5}]
    p = merge_runs([a, b], runs, infos)
    # b is upwind only: its 150 deg speeds and its run VMG are never used
    assert p.speed_kn[0, 0] == 6.5 and p.speed_kn[0, 1] == 5.0 and p.speed_kn[1, 0] == 8.0
    assert not p.converged[1, 1]  # a did not converge there and b may not be used
    assert p.meta["run_config"] == [["b", "a"], ["a", None]]
    assert p.meta["beat_run_config"] == ["b", "a"] and p.beat["vmg_kn"].tolist() == [4.2, 5.0]
    assert p.meta["run_run_config"] == ["a", "a"] and p.run["vmg_kn"].tolist() == [4.5, 9.0]
    d = json.loads(p.to_json_text())
    assert d["run_config"] == [["b", "a"], ["a", None]] and d["runs"][1]["mhsd_m"] == 2.5
    assert d["speed_by_run_kn"]["b"] == [[6.5, None], [7.0, None]]
    from yachtsim.vpp.exports import csv_text

    text = csv_text(p)
    assert "config_60,b,a" in text and "config_150,a," in text and "config_beat,b,a" in text
    f = tmp_path / "p.csv"
    f.write_text(text)
    back = read_polar(f)  # the reader skips the block
    assert back.speed_kn[0, 0] == pytest.approx(6.5)


@pytest.fixture(scope="module")
def certificate_json(tmp_path_factory):
    """`yachtsim certificate --json` of both shipped boats on the full default grid (the
    issue: they solve it with every point converged and appear in the certificate)."""
    from yachtsim.cli.main import main

    out = {}
    for name in ("canting", "foiler"):
        f = tmp_path_factory.mktemp(name) / "c.txt"
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            rc = main(["certificate", str(BOATS / f"{name}.toml"), "-o", str(f), "--json"])
        out[name] = (rc, json.loads(buf.getvalue()), f.read_text())
    return out


@pytest.mark.slow
@pytest.mark.parametrize("name", ["canting", "foiler"])
def test_full_default_grid_converges_and_certificate_lists_runs(certificate_json, name):
    rc, d, text = certificate_json[name]
    assert rc == 0 and d["polar"]["n_not_converged"] == 0
    pol = d["polar"]
    assert all(all(row) for row in pol["converged"])
    assert all(all(c is not None for c in row) for row in pol["run_config"])
    assert "VPP runs (ORC 3.4" in text and "MHSD" in text
    assert np.isfinite(d["handicap"]["gph_s_per_nm"])
    if name == "foiler":
        regimes = {r for row in pol["regime"] for r in row}
        assert regimes == {"displacement", "semifoiling", "foiling"}
        assert pol["takeoff_speed_kn"] == pytest.approx(11.337, abs=1e-3)
        # ORC 3.5.2: able to fly only where a semifoiling run reaches take-off; foiling
        # points are all above take-off
        tws = pol["tws_kn"]
        for i, row in enumerate(pol["regime"]):
            for j, r in enumerate(row):
                if r == "foiling":
                    assert pol["able_to_fly"][i] and pol["speed_kn"][i][j] >= 11.337
        assert not pol["able_to_fly"][tws.index(6.0)]


@pytest.mark.slow
def test_which_run_wins_at_8_and_20_kn(certificate_json):
    """Beat and run of the Open 50 (canting keel 2600 kg, daggerboard, 1025 kg tank).

    Righting moments at 20 deg heel by hand (N m): the canted keel adds
    2600 g 0.85 x 3.6 (sin 38 cos 20 - (1 - cos 38) sin 20) = 39 481, the full tank
    1025 g (0.9 x 2.59895 cos 20 - 0.6 sin 20) = 20 031 for 1025 kg more to carry; the crew
    (3 x 90 kg: one on the rail at 2.599 m, two at 0.7 x the half beam, eq. 4.30) only
    (2.599 x 90 + 0.7 x 5.2 x 90) g cos 20 = 5 174. So:
    * beat, 8 and 20 kn: the boat is stiffness-limited upwind (6 t, a small crew): everything
      that adds righting moment pays; keel canted + board down + tank full wins;
    * run, 8 kn: the heeling moment is small, righting moment buys nothing, the lightest
      least-drag configuration wins: keel on CL, board up, tank empty;
    * run, 20 kn: the A2 heels the boat hard; the canted keel adds righting moment without
      weight, the tank's extra 1025 kg costs more than its moment gains: keel canted (board
      down with it, ORC 3.4.2), tank empty.
    """
    b = canting()
    pol = certificate_json["canting"][1]["polar"]
    i8, i20 = pol["tws_kn"].index(8.0), pol["tws_kn"].index(20.0)
    k = 2600 * G * 0.85 * 3.6 * (math.sin(math.radians(38)) * math.cos(math.radians(20))
                                 - (1 - math.cos(math.radians(38))) * math.sin(math.radians(20)))
    assert k == pytest.approx(39481, rel=1e-4)
    tank = 1025 * G * (0.9 * 2.598952 * math.cos(math.radians(20))
                       - 0.6 * math.sin(math.radians(20)))
    assert tank == pytest.approx(20031, rel=1e-4)
    from yachtsim.forces.hydro import build_hydro

    crew = build_hydro(b).stability.crew_moment_kgm
    assert crew == pytest.approx(2.598952 * 90 + 0.7 * 5.2 * 90, rel=1e-6)
    beat, run = pol["beat_run_config"], pol["run_run_config"]
    assert beat[i8] == beat[i20] == "keel_canted+board_down+tank_full"
    assert run[i8] == "keel_centre+board_up+tank_empty"
    assert run[i20] == "keel_canted+board_down+tank_empty"
    vb = pol["beat_vmg_by_run_kn"]
    # the margins: more righting moment is worth more upwind in 20 kn than in 8
    full, empty = vb["keel_canted+board_down+tank_full"], vb["keel_canted+board_down+tank_empty"]
    assert full[i8] > empty[i8] and full[i20] - empty[i20] > full[i8] - empty[i8]
    # the handicap uses the best run: the certificate's beat VMG is the best of the runs
    assert pol["beat_vmg_kn"][i20] == pytest.approx(max(v[i20] for v in vb.values() if v[i20]))
