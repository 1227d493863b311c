"""End to end on the real force models: the YD-41 polar, its exports, balanced mode."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.constants import DEG, KNOT

BOAT = str(Path(__file__).parents[1] / "scenarios" / "boats" / "yd41.toml")


@pytest.fixture(scope="module")
def polar_json(tmp_path_factory):
    """`yachtsim polar yd41.toml --json --check-optimality --timings` on the ORC grid."""
    import contextlib
    import io

    from yachtsim.cli.main import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["polar", BOAT, "--json", "--check-optimality", "--timings"])
    d = json.loads(buf.getvalue())
    d["_rc"] = rc
    return d


@pytest.fixture(scope="module")
def model():
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.model import BoatForces

    return BoatForces(load_boat(BOAT))


def test_polar_json_contract(polar_json):
    d = polar_json
    assert d["_rc"] == 0
    assert d["tws_kn"] == [6, 8, 10, 12, 14, 16, 20]
    assert d["twa_deg"] == [52, 60, 75, 90, 110, 120, 135, 150]
    for k in ("speed_kn", "heel_deg", "sail", "converged"):
        assert len(d[k]) == 7 and all(len(r) == 8 for r in d[k]), k
    for k in ("beat_angle_deg", "beat_vmg_kn", "run_angle_deg", "run_vmg_kn"):
        assert len(d[k]) == 7, k
    assert isinstance(d["compute_s"], float) and d["compute_s"] > 0
    assert all(all(r) for r in d["converged"]) and d["n_not_converged"] == 0
    assert max(max(r) for r in d["residual_rel"]) < 1e-6
    assert max(d["beat_residual_rel"]) < 1e-6 and max(d["run_residual_rel"]) < 1e-6
    assert set(d["sail_sets"]) >= {"main+jib", "main+asym"}
    # "jib downwind" is only for boats without a spinnaker
    assert all(s in ("main+jib", "main+asym") for r in d["sail"] for s in r)


def test_optimality(polar_json):
    """Perturbing FLAT, REEF or crew (one at a time, +/- 2 h_min) never raises the speed."""
    gains = np.array(polar_json["optimality_gain"], dtype=float)
    assert np.nanmax(gains) <= 1e-6


def test_physical_trends(polar_json):
    d = polar_json
    sp = np.array(d["speed_kn"], dtype=float)
    # speed rises with the wind at every angle up to 14 kn (de-powering may flatten above)
    assert np.all(np.diff(sp[:5], axis=0) > 0)
    assert np.all(sp[-1] > sp[0])
    beat = np.array(d["beat_angle_deg"])
    assert np.all(np.diff(beat[:4]) < 0)  # the beat angle narrows with the wind
    vmg = np.array(d["beat_vmg_kn"])
    assert np.all(np.diff(vmg[:5]) > 0)
    run = np.array(d["run_angle_deg"])
    assert run[-1] > run[0]
    heel = np.array(d["heel_deg"], dtype=float)
    assert np.all(heel >= 0) and np.all(heel[:, 0][:4] < heel[1:5, 0])
    # the spinnaker never heels much past the soft limit (about 21.5 deg)
    spin = np.array([[s == "main+asym" for s in r] for r in d["sail"]])
    assert np.all(heel[spin] < 22.0)


def test_balanced_mirror_and_close_to_orc(model):
    from yachtsim.vpp.grids import steady_state

    a = steady_state(model, 12 * KNOT, 60 * DEG, mode="balanced")
    b = steady_state(model, 12 * KNOT, -60 * DEG, mode="balanced")
    o = steady_state(model, 12 * KNOT, 60 * DEG, mode="orc")
    assert a.converged and b.converged and o.converged
    assert a.residual_rel < 1e-6
    assert a.phi_rad < 0 and a.v_ms < 0
    assert b.phi_rad == pytest.approx(-a.phi_rad, rel=1e-5)
    assert b.v_ms == pytest.approx(-a.v_ms, rel=1e-5)
    assert b.rudder_rad == pytest.approx(-a.rudder_rad, rel=1e-4, abs=1e-7)
    assert b.speed_ms == pytest.approx(a.speed_ms, rel=1e-6)
    # the two modes share the forces: same order of speed and heel
    assert a.speed_ms == pytest.approx(o.speed_ms, rel=0.1)
    assert abs(a.heel_rad - o.heel_rad) < 5 * DEG


@pytest.mark.slow
def test_exports_and_cli_outputs(tmp_path, capsys, polar_json):
    from yachtsim.vpp.exports import orc_data_vpp, pol_text
    from yachtsim.vpp.handicap import compute_handicaps
    from yachtsim.vpp.polar import Polar

    from yachtsim.cli.main import main

    p = Polar.from_json_dict(polar_json)
    assert p.speed_kn[3, 0] == pytest.approx(polar_json["speed_kn"][3][0])
    pol = pol_text(p).splitlines()
    hdr = [ln for ln in pol if ln.startswith("TWA\\TWS")][0]
    assert hdr.split("\t")[1:] == ["6", "8", "10", "12", "14", "16", "20"]
    od = orc_data_vpp(p)
    assert od["speeds"] == [6, 8, 10, 12, 14, 16, 20] and len(od["52"]) == 7
    assert od["beat_vmg"][3] == pytest.approx(polar_json["beat_vmg_kn"][3], abs=0.006)
    h = compute_handicaps(p)
    assert len(h["windward_leeward_s_per_nm"]) == 7 and h["gph_s_per_nm"] > 0
    out = tmp_path / "yd41.csv"
    png = tmp_path / "yd41.png"
    cross = tmp_path / "cross.png"
    assert main(["polar", BOAT, "--tws-kn", "8,16", "--twa-deg", "60,90,135", "-o", str(out),
                 "--plot", str(png), "--crossover", str(cross)]) == 0
    rows = out.read_text().splitlines()
    assert rows[0].startswith("# yachtsim polar YD-41: mode orc, sea orc")
    assert rows[1] == "twa_deg,8,16" and rows[2].startswith("60,")
    assert png.read_bytes()[:4] == b"\x89PNG" and cross.stat().st_size > 1000
    # never overwrite without --force
    assert main(["polar", BOAT, "--tws-kn", "8", "-o", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert main(["polar", BOAT, "--tws-kn", "0,8"]) == 2
    capsys.readouterr()
    assert main(["polar", BOAT, "--tws-kn", "12", "--twa-deg", "52,90,150", "--vmc", "0,90",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["vmc"]["12"]["vmc_kn"]) == 2 and d["vmc"]["12"]["vmc_kn"][0] > 0


def test_certificate_cli(capsys):
    from yachtsim.cli.main import main

    assert main(["certificate", BOAT]) == 0
    text = capsys.readouterr().out
    for s in ("Beat Angles", "Beat VMG", "Run VMG", "Gybe Angles", "Time Allowances",
              "Windward / Leeward", "All purpose", "Time On Distance", "GPH"):
        assert s in text


def test_vmc(polar_json):
    from yachtsim.vpp.polar import Polar
    from yachtsim.vpp.vmc import vmc

    p = Polar.from_json_dict(polar_json)
    r = vmc(p, 12.0, [0.0, 90.0, 180.0])
    # dead upwind / downwind the VMC is the VMG (two tacks / gybes)
    assert r["vmc_kn"][0] == pytest.approx(polar_json["beat_vmg_kn"][3], rel=2e-3)
    assert r["vmc_kn"][2] == pytest.approx(polar_json["run_vmg_kn"][3], rel=2e-3)
    # on a reach the straight course is at least as good as the polar speed there
    assert r["vmc_kn"][1] >= polar_json["speed_kn"][3][3] - 1e-9


def test_gale_upwind_needs_and_finds_depowering(model):
    """At 25 kn and 45 deg the full-power boat has no equilibrium (heeling moment above the
    righting moment at every heel): the de-powered starts find one, well de-powered."""
    from yachtsim.vpp.equilibrium import Equilibrium
    from yachtsim.vpp.grids import steady_state

    eq = Equilibrium(model, "orc")
    c = np.array([[1.0, 1.0, 1.0, 45 * DEG]] * 4)
    x = np.array([[v, h] for v in (2.0, 3.5) for h in (0.3, 0.7)])
    r, _ = eq.raw(x, c, np.zeros(4, dtype=np.int64), np.full(4, 25 * KNOT))
    assert np.all(r[:, 1] > 0)  # HM > RM everywhere at full power
    st = steady_state(model, 25 * KNOT, 45 * DEG, mode="orc", sail_set="main+jib")
    assert st.converged and st.residual_rel < 1e-6
    assert st.flat * st.reef < 0.7 and st.crew == 1.0


def test_boat_without_spinnaker_uses_jib_downwind():
    """'jib downwind' is a sail set only for boats without spinnaker (the issue), and never
    below its smallest TWA (aero twa_min_rad, 60 deg)."""
    from yachtsim.forces.boat import boat_from_dict, boat_to_dict, load_boat
    from yachtsim.vpp.grids import solve_polar

    d = boat_to_dict(load_boat(BOAT))
    d["spinnakers"] = []
    p = solve_polar(boat_from_dict(d), tws_kn=(8, 16), twa_deg=(52, 150))
    assert "jib downwind" in p.sail_sets
    assert p.converged.all()
    assert p.sail[0][0] == "main+jib" and p.sail[0][1] == "jib downwind"
    k = p.sail_sets.index("jib downwind")
    assert np.all(np.isnan(p.speed_by_sail_kn[k][:, 0]))  # 52 deg: below its 60 deg minimum
    assert p.meta["solver"]["below_twa_min"] == 2


def test_orc_equations_recomputed_from_the_force_functions(polar_json, model):
    """At the 12 kn / 52 deg optimum: FRA = FRW (eq. 3.1) and HMA + RM4 FHA = RM (3.4-3.5),
    with RM4 = 0.43 Tmax (eq. 4.29) = 0.43 * 2.30 = 0.989 m, recomputed directly."""
    from yachtsim.forces.aero import aero_orc
    from yachtsim.forces.hydro import resistance_orc
    from yachtsim.forces.stability import righting_moment

    d = polar_json
    i, j = 3, 0
    v = d["speed_kn"][i][j] * KNOT
    heel = d["heel_deg"][i][j] * DEG
    flat, reef, crew = d["flat"][i][j], d["reef"][i][j], d["crew"][i][j]
    s = model.sail_sets.index(d["sail"][i][j])
    a = aero_orc(model.aero, s, 12 * KNOT, 52 * DEG, v, heel, flat, reef)
    h = resistance_orc(model.hydro, v, heel, a.heeling_force_N, 12 * KNOT, twa_rad=52 * DEG,
                       drive_N=a.drive_N)
    rm = righting_moment(model.hydro, heel, v, crew)
    assert model.rm4_m == pytest.approx(0.989, abs=1e-3)
    assert float(a.drive_N) == pytest.approx(float(h.total_N), rel=1e-6)
    hm = float(a.heeling_moment_Nm) + model.rm4_m * float(a.heeling_force_N)
    assert hm == pytest.approx(float(rm.total_Nm), rel=1e-6)
    assert float(h.leeway_rad) / DEG == pytest.approx(d["leeway_deg"][i][j], rel=1e-6)
