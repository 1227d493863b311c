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


# ---- polars that routers and handicaps use -------------------------------------------------
@functools.cache
def small_polar():
    from yachtsim.vpp.grids import solve_polar

    return solve_polar(YD41, tws_kn=(6, 12, 20), twa_deg=(52, 90, 120, 150))


@pytest.mark.slow
def test_pol_has_one_header_line_the_optima_and_reads_back(tmp_path):
    from yachtsim.vpp.exports import pol_text
    from yachtsim.vpp.polar_io import read_polar

    p = small_polar()
    text = pol_text(p)
    lines = text.splitlines()
    assert lines[0].split("\t") == ["TWA\\TWS", "6", "12", "20"]  # the one header line
    assert not any(ln.startswith(("!", "#")) for ln in lines)  # no comment lines
    assert lines[1] == "0\t0\t0\t0"
    rows = {float(ln.split("\t")[0]): ln.split("\t")[1:] for ln in lines[1:]}
    for i in range(3):  # each TWS's own beat and run optimum is a row with its solved speed
        for d in (p.beat, p.run):
            a = round(float(d["angle_deg"][i]), 1)
            assert float(rows[a][i]) == pytest.approx(float(d["speed_kn"][i]), abs=0.006)
    angles = sorted(rows)
    assert angles == sorted(set(angles))
    f = tmp_path / "yd.pol"
    f.write_text(text)
    q = read_polar(f)
    assert q.tws_kn.tolist() == [6.0, 12.0, 20.0]
    j = int(np.flatnonzero(q.twa_deg == 90.0)[0])
    assert q.speed_kn[:, j] == pytest.approx(p.speed_kn[:, 1], abs=0.006)
    # the reader finds the beat optimum on the table: at the solved optimum (within 0.5 deg)
    assert q.beat["angle_deg"] == pytest.approx(p.beat["angle_deg"], abs=0.6)


@pytest.mark.slow
def test_router_table_cells_next_to_a_non_converged_point_stay_empty():
    import copy

    from yachtsim.vpp.exports import router_table

    p = copy.deepcopy(small_polar())
    p.converged[1, 1] = False  # TWS 12, TWA 90: not converged
    angles, table = router_table(p)
    k90 = int(np.flatnonzero(angles == 90.0)[0])
    assert np.isnan(table[1, k90])
    # an optimum angle of another TWS between 52 and 120 at TWS 12 is not interpolated
    inside = [k for k, a in enumerate(angles) if 52 < a < 120 and a != 90.0]
    assert all(np.isnan(table[1, k]) for k in inside)


@pytest.mark.slow
def test_targets_and_expedition_and_csv_read_back_and_feed_handicap(tmp_path):
    from yachtsim.vpp.exports import write_polar_file
    from yachtsim.vpp.polar_io import read_polar

    p = small_polar()
    for name in ("yd.targets.txt", "yd.csv"):  # files that carry the optima themselves
        q = read_polar(write_polar_file(p, tmp_path / name))
        assert q.beat["speed_kn"][1] == pytest.approx(p.beat["speed_kn"][1], abs=0.006), name
        assert q.run["angle_deg"][2] == pytest.approx(p.run["angle_deg"][2], abs=0.06), name
    for name in ("yd.exp.txt", "yd.pol"):  # optima found again on the table (PCHIP, 0.1 deg):
        # the VMG curve is flat near its top, so the VMG is what must come back; on this
        # 4-angle table the curve between the run point and 150 deg reads up to 1.4 % more
        # VMG than the solved optimum at 20 kn (the price of reading a coarse table, not of
        # the file: the solved optimum itself is a row of the file, checked above)
        q = read_polar(write_polar_file(p, tmp_path / name))
        assert q.beat["vmg_kn"] == pytest.approx(p.beat["vmg_kn"], rel=3e-3), name
        assert q.run["vmg_kn"] == pytest.approx(p.run["vmg_kn"], rel=1.5e-2), name
        assert np.all(q.run["vmg_kn"] >= p.run["vmg_kn"] * (1 - 1e-3)), name
    t = (tmp_path / "yd.targets.txt").read_text().splitlines()
    assert t[1].split("\t")[:3] == ["TWS", "UpTWA", "UpBSP"]
    assert "sea orc" in t[0]
    q = read_polar(tmp_path / "yd.targets.txt")
    assert q.beat["heel_deg"][1] == pytest.approx(p.beat["heel_deg"][1], abs=0.06)
    assert (tmp_path / "yd.csv").read_text().startswith("# yachtsim polar YD-41: mode orc, sea")
    r = _cli("handicap", str(tmp_path / "yd.pol"), "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["tws_kn"] == [6.0, 12.0, 20.0]


@pytest.mark.slow
def test_summary_and_not_converged_lines_name_points_and_reasons():
    import copy

    from yachtsim.cli.polar import not_converged_lines, summary_line

    p = small_polar()
    s = summary_line(p)
    assert s.startswith("YD-41: 18 points (3 TWS x 4 TWA + beat and run), 0 not converged")
    assert f"{p.beat['vmg_kn'][0]:.2f}" in s and "sea orc" in s
    q = copy.deepcopy(p)
    q.converged[2, 0] = False
    q.status[2][0] = "stalled"
    q.run_converged[0] = False
    lines = not_converged_lines(q)
    assert lines[0].startswith("not converged: TWS 6 kn, run optimum")
    assert "TWS 20 kn, TWA 52 deg: stalled" in lines[1]


@pytest.mark.slow
def test_cli_polar_exit_1_names_the_points(monkeypatch, capsys, tmp_path):
    import copy

    from yachtsim.vpp import grids

    from yachtsim.cli import main as cli_main

    bad = copy.deepcopy(small_polar())
    bad.converged[0, 0] = False
    bad.status[0][0] = "max_iter"
    monkeypatch.setattr(grids, "solve_polar", lambda *a, **k: bad)
    rc = cli_main.main(["polar", str(YD41), "-o", str(tmp_path / "x.json")])
    out = capsys.readouterr()
    assert rc == 1
    assert "not converged: TWS 6 kn, TWA 52 deg: max_iter" in out.err
    assert "1 not converged" in out.out and f"wrote {tmp_path / 'x.json'}" in out.out


@pytest.mark.slow
def test_certificate_header_has_the_particulars():
    from yachtsim.vpp.exports import certificate_text
    from yachtsim.vpp.handicap import compute_handicaps

    p = small_polar()
    text = certificate_text(p, compute_handicaps(p))
    head = text.split("Rated boat velocities")[0]
    for key in ("LOA", "IMS L", "Displacement", "Crew weight", "Limit of positive stability",
                "mainsail", "jib", "asym"):
        assert key in head, key
    assert "12.50 m" in head  # LOA of the YD-41 file
    # the LPS is computed from the GZ curve: the YD-41 table stays positive to 40 deg and is
    # continued to 0 at 103 deg (the default floor)
    assert "103.0 deg" in head


@pytest.mark.slow
def test_plot_kinds(tmp_path):
    from yachtsim.vpp.plots import PLOT_KINDS, polar_png, tws_png

    p = small_polar()
    assert PLOT_KINDS == ("polar", "speed-vs-tws", "heel", "trim")
    assert polar_png(p, tmp_path / "p.png").stat().st_size > 10000
    for k in PLOT_KINDS[1:]:
        assert tws_png(p, tmp_path / f"{k}.png", k).stat().st_size > 10000
    with pytest.raises(ValueError):
        tws_png(p, tmp_path / "x.png", "pie")


@pytest.mark.slow
def test_polar_curve_never_overshoots_the_solved_points():
    from yachtsim.vpp.vmc import polar_curve, splined_speeds

    p = small_polar()
    for i, t in enumerate(p.tws_kn):
        a, v = splined_speeds(p, float(t), step_deg=0.5)
        pts = np.r_[p.beat["speed_kn"][i], p.speed_kn[i], p.run["speed_kn"][i]]
        assert v.max() <= pts.max() + 1e-9
        assert v[-1] == pytest.approx(p.run["speed_kn"][i])
    # zero slope at 180 deg when the last point is there
    f = polar_curve(np.array([140.0, 160.0, 180.0]), np.array([8.0, 9.0, 9.73]))
    assert float(f(180.0)) == pytest.approx(9.73)
    assert float(f(179.99)) <= 9.73


@pytest.mark.slow
def test_scenario_sea_key_and_the_flag_winning_over_it(tmp_path):
    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.scenario import load_scenario

    text = (ROOT / "scenarios" / "tack.toml").read_text()
    f = tmp_path / "flat.toml"
    boat = str(YD41)
    body = "\n".join(ln for ln in text.splitlines() if not ln.startswith("boat"))
    f.write_text(f'boat = "{boat}"\nsea = "flat"\n' + body)
    assert load_scenario(f).sea == "flat"
    assert setup_scenario(f).sim.dyn.hydro_model.sea == "flat"
    assert setup_scenario(f, sea="orc").sim.dyn.hydro_model.sea == "orc"  # the flag wins
    bad = tmp_path / "bad.toml"
    bad.write_text(f'boat = "{boat}"\nsea = "choppy"\n' + body)
    with pytest.raises(UserError, match="sea"):
        load_scenario(bad)
    assert load_scenario(ROOT / "scenarios" / "tack.toml").sea == "orc"  # the default


@pytest.mark.slow
def test_strong_wind_close_hauled_converges_or_says_why():
    # YD-41 at 24 kn: TWA 39 has equilibria only in a narrow band of trims (FLAT at its
    # minimum, REEF 0.55-1): the heavy starting trims must include that band. At TWA 30
    # drag exceeds drive at every speed and trim: non-converged, with that reason.
    from yachtsim.vpp.grids import solve_polar

    from yachtsim.cli.polar import not_converged_lines

    p = solve_polar(YD41, tws_kn=(24,), twa_deg=(30, 39))
    assert p.converged.tolist() == [[False, True]]
    assert p.status[0][0] == "no_equilibrium"
    # flat before reef (ORC 5.1.3): heavily flattened, and the reef only once FLAT is at
    # its minimum (0.42 Flat8)
    f, r = p.grid["flat"][0, 1], p.grid["reef"][0, 1]
    assert f < 0.5 and (r > 0.999 or f == pytest.approx(0.42 * p.meta["solver"]["flat8"]))
    line = not_converged_lines(p)[0]
    assert "TWA 30 deg: no_equilibrium (drag exceeds drive at every speed" in line


@pytest.mark.slow
def test_no_hole_where_a_start_fell_onto_the_slow_root():
    # ORC-40, 5 kn, TWA 76-84 deg: the code zero's first solve from 0.45 TWS fell onto the
    # slow, statically unstable root (0.33 kn) at 78-82 deg and the jib (5.5 kn) showed
    # through: a 9 % hole. Solved again from above the drag hump, the curve is smooth.
    from yachtsim.vpp.grids import solve_polar

    p = solve_polar(ROOT / "scenarios/boats/orc40.toml", tws_kn=(5,), twa_deg=(76, 80, 84))
    v = p.speed_kn[0]
    assert p.sail[0] == ["main+code0"] * 3
    assert v[1] == pytest.approx(0.5 * (v[0] + v[2]), rel=0.005)


@pytest.mark.slow
def test_spinnaker_heel_limit_and_no_search_freeze():
    # YD-41 at 25 kn, TWA 138 deg under the asymmetric: the search used to freeze at FLAT 1
    # (21.9 deg, 15.1 kn; its candidates did not settle in 8 Broyden steps) while FLAT 0.9
    # gives 16.0 kn; the neighbours in TWS bracket it now, and the heel stays near the
    # ORC limit of about 21.5 deg (ORC 5.2.3)
    from yachtsim.vpp.grids import solve_polar

    p = solve_polar(YD41, tws_kn=(24, 25, 26), twa_deg=(138,))
    v = p.speed_kn[:, 0]
    assert v[0] < v[1] < v[2]
    assert np.all(p.grid["heel_deg"][:, 0] < 21.5)


@pytest.mark.slow
def test_optima_do_not_cluster_at_table_breakpoints():
    # With linear tables the YD-41's run optimum sat at AWA 115.0 deg (a SPI_BETA breakpoint)
    # at 12-20 kn, and beat heels at exactly 20.0 / 25.0 deg (the GZ and heel-factor points),
    # and FLAT at 0.90 / 0.95 (f_cdmult's). On a small grid none of them sticks there now.
    from yachtsim.forces.aero.coefficients import SPI_BETA
    from yachtsim.forces.aero.collective import FLAT_TABLE
    from yachtsim.vpp.grids import solve_polar

    p = solve_polar(YD41, tws_kn=(10, 12, 14, 16, 18, 20), twa_deg=(60, 90, 120))
    awa = np.abs(p.run["awa_deg"])
    assert np.min(np.abs(awa[:, None] - np.array(SPI_BETA, float)[None]), axis=1).min() > 0.05
    heels = np.r_[p.beat["heel_deg"], p.grid["heel_deg"].ravel()]
    assert np.min(np.abs(heels[:, None] - np.array([10.0, 20.0, 25.0])[None])) > 0.01
    flats = np.r_[p.beat["flat"], p.grid["flat"].ravel()]
    inner = flats[flats < 0.999]  # FLAT = 1 is the bound, not a breakpoint
    assert np.min(np.abs(inner[:, None] - FLAT_TABLE[None, :-1])) > 1e-3
