"""Round trip (issue 15, item 4): a tack logged by our own simulator (YD-41, 12 kn, no
current; a paddle wheel and a masthead wind unit on it) is estimated with the boat's own
leeway model and branched with keep-heading from 20 s before the tack. Goals: current under
0.05 kn, TWS within 0.2 kn, TWA within 1 deg, the branch within 0.5 m of the recording 15 s
later. And the branch boat: printed, recorded, scaled to a polar."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.sim.estimation import EstimatorConfig, detect_manoeuvres, estimate_state

KN = 1852 / 3600
ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def boat():
    pytest.importorskip("yachtsim.sim.api")
    from yachtsim.forces.boat import load_boat

    return load_boat(ROOT / "scenarios" / "boats" / "yd41.toml")


@pytest.fixture(scope="module")
def logs(boat):
    from yachtsim.sim.estimation.synthetic import simulated_track

    return {noise: simulated_track(boat, duration_s=120.0, tack_times_s=(60.0,), noise=noise,
                                   seed=2) for noise in (False, True)}


def _ang(a):
    return np.angle(np.exp(1j * np.asarray(a)))


@pytest.mark.slow
@pytest.mark.parametrize("noise", [False, True])
def test_round_trip_of_the_simulators_own_tack(boat, logs, noise):
    from yachtsim.sim.estimation.leeway import leeway_model_for
    from yachtsim.sim.replay import branch

    track, tru = logs[noise]
    lm = leeway_model_for(boat, 12.0)
    est = estimate_state(track, EstimatorConfig(leeway_model=lm), origin=(59.47, 24.80))
    cur = math.hypot(np.median(est.current_n_mps), np.median(est.current_e_mps)) / KN
    assert cur < 0.05
    assert abs(np.mean(est.tws_mps - tru["tws_mps"])) / KN < 0.2
    assert abs(math.degrees(np.mean(_ang(est.twa_rad - tru["twa_rad"])))) < 1.0
    if not noise:
        assert math.degrees(np.sqrt(np.mean(_ang(est.twa_rad - tru["twa_rad"]) ** 2))) < 1.0
    assert [m.kind for m in detect_manoeuvres(est)] == ["tack"]
    res = branch(track, est, boat, 40.0, "keep-heading", duration_s=15.0, dt_s=0.05)
    sep = res.comparison["series"][-1]["separation_m"]
    assert res.comparison["series"][-1]["t_s"] == pytest.approx(55.0)
    assert sep < 0.5
    # the instrument model (K = 10) instead: the leeway it gets wrong is booked as current
    est_k = estimate_state(track, EstimatorConfig(), origin=(59.47, 24.80))
    cur_k = math.hypot(np.median(est_k.current_n_mps), np.median(est_k.current_e_mps)) / KN
    assert cur_k > 2 * cur


@pytest.mark.slow
def test_the_branch_boat_is_printed_recorded_and_warned_about(tmp_path, capsys):
    """Through the CLI on a short synthetic MCAP: without --boat the branch sails the
    default and says so; with --boat it names that boat; the JSON keeps branch.series and
    branch.initial, adds the boat and the keep-heading baseline."""
    import json

    from yachtsim.logs.mcap_writer import write_run
    from yachtsim.sim.estimation.synthetic import kinematic_track
    from yachtsim.sim.replay import recorded_run_track

    from yachtsim.cli.main import main

    pytest.importorskip("yachtsim.sim.api")
    track, _ = kinematic_track(seed=4, duration_s=120.0, tack_times_s=(80.0,))
    e = estimate_state(track)
    p = tmp_path / "log.mcap"
    write_run(p, {"boat": recorded_run_track(track, e)}, origin_lat_deg=e.origin_lat_deg,
              origin_lon_deg=e.origin_lon_deg)
    assert main(["replay", str(p), "--branch-at", "40", "--whatif", "tack", "--duration", "10",
                 "--mark", f"{e.origin_lat_deg + 0.01},{e.origin_lon_deg}", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    b = r["branch"]
    assert b["boat"]["source"] == "default" and b["boat"]["name"] == "YD-41"
    assert any("no --boat" in n for n in b["notes"])
    assert {"tws_kn", "twa_deg", "current_n_kn", "current_e_kn"} <= set(b["initial"])
    assert {"t_s", "gained_m", "separation_m", "mark_gained_m"} <= set(b["series"][0])
    assert b["baseline"]["whatif"] == "keep-heading"
    v = b["vs_baseline"]
    assert {"distance_gained_m", "mark_gained_m", "series"} <= set(v)
    # along one axis the gains add up: (what-if - record) = (what-if - baseline) +
    # (baseline - record)
    assert b["distance_gained_m"] == pytest.approx(
        v["distance_gained_m"] + b["baseline"]["distance_gained_m"], abs=0.05)
    assert v["separation_m"] > 5.0  # tacked 40 s before the record: another place
    assert main(["replay", str(p), "--branch-at", "40", "--duration", "5",
                 "--boat", str(ROOT / "scenarios" / "boats" / "sportboat.toml")]) == 0
    out = capsys.readouterr().out
    assert "boat " in out and "(file)" in out and "warning: the branch sails the default" \
        not in out


@pytest.mark.slow
def test_default_boat_scaled_to_the_polar(boat):
    """--polar without --boat: the YD-41's rig scaled so that its steady speed at the
    branch's wind matches the polar (the club cruiser's 5.1 kn at 8.6 kn and 42 deg,
    against the YD-41's 7.5 kn)."""
    from yachtsim.sim.branch_boat import branch_boat
    from yachtsim.sim.estimation import Targets
    from yachtsim.sim.estimation.leeway import steady_points
    from yachtsim.vpp.polar_io import read_polar

    tg = Targets.from_polar(read_polar(ROOT / "tests" / "data" / "club-cruiser-speed-guide.csv"))
    bb = branch_boat(None, tg, 8.6, 42.0, "club-cruiser-speed-guide.csv")
    want = float(tg.speed(8.6, 42.0)[0])
    assert bb.source == "default scaled to polar" and 0.5 < bb.rig_scale < 0.9
    assert steady_points(bb.boat, (8.6,), (42.0,))[0][2] == pytest.approx(want, abs=0.1)
    assert bb.boat.rig.p_m == pytest.approx(boat.rig.p_m * bb.rig_scale)
    assert bb.boat.hull == boat.hull  # the hull is the default's
    assert "scaled" in bb.notes[0]
