"""`yachtsim replay`: recorded log -> run log (MCAP/rrd) and JSON report; argument errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from yachtsim.logs.imports import import_log
from yachtsim.sim.estimation import estimate_state
from yachtsim.sim.estimation.synthetic import kinematic_track
from yachtsim.sim.replay import compare_tracks, helm_for, parse_time, recorded_wind

from yachtsim.cli.main import main

DATA = Path(__file__).parent / "data"


def _json(capsys) -> dict:
    return json.loads(capsys.readouterr().out)


def test_replay_json_report_of_a_real_csv(capsys):
    rc = main(["replay", str(DATA / "tallinn-2024-05-15-excerpt.csv"), "--json"])
    assert rc == 0
    out = _json(capsys)
    assert out["samples"] == 43
    assert out["skipped"] == {}
    assert out["import"]["invalid_fields"]["sog_mps out of range [0, 40]"] == 8
    assert out["import"]["gaps"]["count"] >= 2
    assert out["estimation"]["heading_source"] in ("cog", "compass")


def test_replay_writes_a_run_log_the_reader_and_importer_read_back(tmp_path, capsys):
    mcap = tmp_path / "r.mcap"
    rrd = tmp_path / "r.rrd"
    rc = main(["replay", str(DATA / "tallinn-2024-05-08-excerpt.csv"), "-o", str(mcap),
               "--rerun", str(rrd), "--json", "--auto-offset"])
    assert rc == 0
    out = _json(capsys)
    assert [m["kind"] for m in out["estimation"]["manoeuvres"]] == ["tack", "tack"]
    from yachtsim.logs.mcap_reader import read_run

    run = read_run(mcap)
    rec = run.tracks["recorded"]
    assert rec["t_s"].size == out["samples"] == 330
    assert run.start_epoch_ns == 1715182717 * 10**9  # the log's first UTC time
    assert abs(run.origin_lat_deg - 59.4739719) < 1e-6
    assert rrd.stat().st_size > 1000
    # our own MCAP imports again as a log, with the same positions
    track2, rep2 = import_log(mcap)
    track1, _ = import_log(DATA / "tallinn-2024-05-08-excerpt.csv")
    assert rep2.samples == 330
    est1 = estimate_state(track1)
    assert np.allclose(track2.lat_deg, track1.lat_deg, atol=2e-4)  # smoothed vs raw, ~20 m
    assert np.allclose(track2.t_s, est1.t_s)
    # never overwrite without --force
    assert main(["replay", str(DATA / "tallinn-2024-05-08-excerpt.csv"), "-o", str(mcap)]) == 2
    assert "already exists" in capsys.readouterr().err


def test_replay_with_a_recorded_opponent_on_the_same_timeline(tmp_path, capsys):
    # the opponent: the same race log, a different file -> same UTC timeline, offset 0
    mcap = tmp_path / "two.mcap"
    rc = main(["replay", str(DATA / "tallinn-2024-05-08-excerpt.csv"), "--opponent",
               str(DATA / "tallinn-2023-09-27-excerpt.gpx"), "-o", str(mcap), "--json"])
    assert rc == 0
    out = _json(capsys)
    # 2023-09-27 14:31:56 UTC minus 2024-05-08 15:38:37 UTC
    assert out["opponent"]["time_offset_s"] == pytest.approx(1695825116 - 1715182717)
    from yachtsim.logs.mcap_reader import read_run

    assert set(read_run(mcap).tracks) == {"recorded", "opponent"}


def test_user_errors_are_one_line_exit_2(tmp_path, capsys):
    log = str(DATA / "tallinn-2024-05-08-excerpt.csv")
    assert main(["replay", str(tmp_path / "missing.nmea")]) == 2
    assert "no such log" in capsys.readouterr().err
    assert main(["replay", log, "--branch-at", "99999"]) == 2
    assert "outside the log" in capsys.readouterr().err
    assert main(["replay", log, "--branch-at", "yesterday"]) == 2
    assert "ISO-8601" in capsys.readouterr().err
    bad = tmp_path / "m.toml"
    bad.write_text("[time]\n")
    assert main(["replay", log, "--mapping", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("yachtsim: error:") == 2  # no time column, no channels


def test_parse_time_seconds_and_iso():
    track, _ = import_log(DATA / "tallinn-2024-05-08-excerpt.csv")
    assert parse_time("12.5", track) == 12.5
    assert parse_time("2024-05-08T15:40:00Z", track) == pytest.approx(83.0)
    assert parse_time("2024-05-08T18:40:00+03:00", track) == pytest.approx(83.0)
    assert parse_time("2024-05-08T15:40:00", track) == pytest.approx(83.0)


def test_compare_tracks_gain_along_wind_course_and_start_line():
    # wind from north (TWD 0); simulated boat 10 m further north and 5 m east at the end
    t = np.arange(0.0, 11.0)
    rec = {"t_s": t, "north_m": t * 3.0, "east_m": np.zeros_like(t)}
    sim = {"t_s": t, "north_m": t * 4.0, "east_m": t * 0.5}
    c = compare_tracks(rec, sim, 0.0, True, 12.5, course_deg=90.0,
                       start_line=((35.0, -100.0), (35.0, 100.0)), gun_s=10.0)
    assert c["distance_gained_m"] == pytest.approx(10.0)
    assert c["distance_gained_boat_lengths"] == pytest.approx(0.8)
    assert c["course_gained_m"] == pytest.approx(5.0)
    # line at north 35 m: recorded at 30 m is 5 m behind, simulated at 40 m is 5 m over
    assert c["start"]["recorded_to_line_m"] == pytest.approx(5.0)
    assert c["start"]["simulated_to_line_m"] == pytest.approx(-5.0)
    down = compare_tracks(rec, sim, 0.0, False, 12.5)
    assert down["distance_gained_m"] == pytest.approx(-10.0)  # downwind: north is lost ground


def test_helm_choices_and_recorded_wind():
    track, truth = kinematic_track(seed=2)
    est = estimate_state(track)
    tws, twd, shifts = recorded_wind(est, 100.0, 60.0)
    assert tws == pytest.approx(truth.tws_mps, abs=0.15)
    assert np.degrees(np.angle(np.exp(1j * (twd - truth.twd_rad)))) == pytest.approx(0, abs=1.5)
    assert len(shifts) == 6
    assert helm_for("tack", track, est, 100.0).path == "tack"
    h = helm_for("twa:50", track, est, 100.0)  # starboard tack: +50
    assert h.target_rad == pytest.approx(np.radians(50.0))
    assert helm_for("twa:-150", track, est, 100.0).path == "gybe"  # 42 + 150 > 180: via 180
    assert helm_for("twa:-30", track, est, 100.0).path == "tack"
    from yachtsim.sim.replay import ReplayError

    with pytest.raises(ReplayError, match="downwind|upwind"):
        helm_for("gybe", track, est, 100.0)
    with pytest.raises(ReplayError, match="rudder"):
        helm_for("keep-rudder", track, est, 100.0)


def test_gpx_without_wind_needs_wind_for_a_branch(capsys):
    gpx = str(DATA / "tallinn-2023-09-27-excerpt.gpx")
    assert main(["replay", gpx, "--branch-at", "60", "--whatif", "tack"]) == 2
    assert "no wind" in capsys.readouterr().err
    assert main(["replay", gpx, "--wind", "10,300", "--json"]) == 0
    out = _json(capsys)
    assert out["estimation"]["wind_source"] == "given"
    assert out["samples"] == 150 and out["skipped"] == {}
    assert main(["replay", gpx, "--wind", "10"]) == 2
    assert "--wind" in capsys.readouterr().err
