"""Manoeuvres end to end: a tack (turn, speed loss, recovery), its mirror image, zig-zag,
determinism, and the `yachtsim run` command."""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from yachtsim.sim.api import execute, setup_scenario
from yachtsim.sim.scenario import scenario_from_dict

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parent.parent


def tack_scn(side: str = "beat", duration: float = 45.0):
    return scenario_from_dict({
        "boat": "boats/yd41.toml", "duration_s": duration, "dt_s": 0.05,
        "wind": {"tws_kn": 12.0},
        "initial": {"mode": "steady", "twa_deg": side, "sail_set": "main+jib"},
        "manoeuvres": [{"type": "tack", "t_s": 8.0}],
        "gates": {"tack_within_s": 20.0, "head_to_wind": True,
                  "speed_recovered_pct": 95.0, "speed_recovered_within_s": 35.0}},
        ROOT / "scenarios" / "t.toml")


@lru_cache(maxsize=2)
def tack(side: str = "beat"):
    return execute(setup_scenario(tack_scn(side)))


def test_tack_turns_through_twice_the_beat_angle_with_loss_and_recovery():
    r = tack()
    rec = r.records
    beat = r.setup.twa0_rad[0]
    hd = np.unwrap(np.radians(rec["heading_deg"][:, 0]))
    turn = np.degrees(hd[-1] - hd[0])
    assert turn == pytest.approx(2 * np.degrees(beat), abs=8.0)  # to starboard: + heading
    spd = rec["speed_kn"][:, 0]
    polar = r.setup.polar_speed_ms[0] / 0.514444
    assert spd.min() < 0.9 * polar  # the tack costs speed
    assert spd[-1] > 0.95 * polar  # and it comes back
    assert rec["twa_deg"][-1, 0] == pytest.approx(-np.degrees(beat), abs=4.0)
    assert all(bool(v.all()) for v in r.gates.values()), r.gates
    assert r.summary["distance_lost_m"][0] > 0.0


@pytest.mark.slow
def test_port_and_starboard_tacks_are_mirror_images():
    a = tack("beat").records
    b = tack("-beat").records
    for key in ("speed_kn", "north_m", "pitch_deg"):
        assert np.allclose(a[key], b[key], atol=1e-6), key
    for key in ("heel_deg", "twa_deg", "rudder_deg", "yaw_rate_deg_s", "east_m", "leeway_deg"):
        assert np.allclose(a[key], -b[key], atol=1e-6), key


def test_same_inputs_give_same_numbers():
    s = tack_scn(duration=12.0)
    r1 = execute(setup_scenario(s))
    r2 = execute(setup_scenario(s))
    for k in r1.records:
        assert np.array_equal(r1.records[k], r2.records[k]), k


@pytest.mark.slow
def test_cli_run_json_log_and_overwrite_refusal(tmp_path, capsys, monkeypatch):
    p = tmp_path / "short.toml"
    p.write_text(
        'boat = "boats/yd41.toml"\nduration_s = 14.0\ndt_s = 0.05\n'
        '[wind]\ntws_kn = 12.0\n[initial]\ntwa_deg = "beat"\nsail_set = "main+jib"\n'
        '[[manoeuvres]]\ntype = "tack"\nt_s = 4.0\n[gates]\nhead_to_wind = true\n'
        'peak_heel_max_deg = 40.0\n')
    out = tmp_path / "run.mcap"
    rc = main(["run", str(p), "-o", str(out), "--json"])
    obj = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert obj["gates"] == {"head_to_wind": True, "peak_heel_max_deg": True}
    assert isinstance(obj["distance_lost_m"], float)
    assert out.exists() and out.stat().st_size > 1000
    from yachtsim.logs.mcap_reader import read_track

    tr = read_track(out)["boat"]
    assert tr["t_s"][-1] == pytest.approx(14.0)
    assert np.any(tr["twa_deg"] < 0) and tr["twa_deg"][0] > 0
    # deterministic: the same scenario gives the same log bytes
    out2 = tmp_path / "run2.mcap"
    assert main(["run", str(p), "-o", str(out2), "--json"]) == 0
    capsys.readouterr()
    assert out.read_bytes() == out2.read_bytes()
    # an existing file is not overwritten without --force
    rc = main(["run", str(p), "-o", str(out), "--json"])
    assert rc == 2
    assert "already exists" in capsys.readouterr().err
    # without -o the log goes to runs/<scenario>-<UTC>.mcap under the current folder
    monkeypatch.chdir(tmp_path)
    rc = main(["run", str(p), "--dt", "0.1"])
    text = capsys.readouterr().out
    assert rc == 0 and "PASS  head_to_wind" in text and "boat lengths" in text
    logs = list((tmp_path / "runs").glob("short-*.mcap"))
    assert len(logs) == 1


def test_cli_user_errors(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text('boat = "boats/yd41.toml"\nduration_s = 5\n[wind]\ntws = 3\n')
    assert main(["run", str(p), "--json"]) == 2
    err = capsys.readouterr().err
    assert "wind.tws = 3: unknown key (did you mean 'tws_kn'?)" in err
    assert main(["run", str(tmp_path / "missing.toml")]) == 2


def test_cli_failed_gate_exits_1(tmp_path, capsys):
    p = tmp_path / "fail.toml"
    p.write_text('boat = "boats/yd41.toml"\nduration_s = 2.0\ndt_s = 0.1\n[wind]\n'
                 'tws_kn = 12.0\n[initial]\ntwa_deg = 45.0\nsail_set = "main+jib"\n'
                 '[gates]\npeak_heel_max_deg = 1.0\n')
    assert main(["run", str(p), "--no-log"]) == 1
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if "peak_heel_max_deg" in ln)
    # each gate prints its measured value against its limit
    assert line.split()[0] == "FAIL" and line.rstrip().endswith("deg <= 1 deg")
    assert float(line.split()[2]) > 1.0
    assert main(["run", str(p), "--no-log", "--json"]) == 1
    obj = json.loads(capsys.readouterr().out)
    gv = obj["gate_values"]["peak_heel_max_deg"]
    assert gv["passed"] is False and gv["limit"] == 1.0 and gv["value"] > 1.0



def test_auto_trim_holds_the_sails_through_the_tack_and_starts_on_the_table():
    """The crew does not power up the sails while luffing through a tack (the old ORC-mode
    table let the reef out from 0.70 to 1.0 in every luff), and a steady start sits on the
    table: the trim does not move before the manoeuvre."""
    rec = tack().records
    t = rec["t_s"][:, 0]
    pre = t < 8.0
    for key in ("flat", "reef", "crew"):
        assert np.ptp(rec[key][pre, 0]) < 1e-6, key
    f0, r0 = rec["flat"][0, 0], rec["reef"][0, 0]
    luff = np.abs(rec["awa_deg"][:, 0]) < abs(rec["awa_deg"][0, 0])  # closer than the beat
    assert luff.sum() > 20
    assert np.max(rec["reef"][luff, 0]) < r0 + 1e-6
    assert np.max(rec["flat"][luff, 0]) < f0 + 1e-6
    # afterwards it follows the apparent wind, at the crew's rates (small changes here)
    assert np.max(np.abs(rec["flat"][:, 0] - f0)) < 0.05
    assert np.max(np.abs(rec["reef"][:, 0] - r0)) < 0.05
    # the crew crosses to the new windward rail (signed: starboard rail +1 -> port rail -1)
    assert rec["crew"][0, 0] > 0 > rec["crew"][-1, 0]


def test_sails_cross_over_in_a_finite_time():
    """The sails follow the apparent wind across in clip(4 E / AWS, 2, 6) s, flogging while
    they do (before, they switched sides at once)."""
    rec = tack().records
    side = rec["sails_side"][:, 0]
    t = rec["t_s"][:, 0]
    assert side[0] == 1.0 and side[-1] == -1.0
    crossing = t[(np.abs(side) < 0.999)]
    assert 2.0 - 0.2 <= crossing[-1] - crossing[0] <= 6.0 + 0.2


@pytest.mark.slow
def test_strong_wind_tack_keeps_its_speed_and_settles():
    """20 kn: the tack keeps at least 55 % of its entry speed (it fell to 25 % with 40 deg of
    heel before the Munk, restoring, trim and autopilot fixes), no lasting overshoot."""
    from yachtsim.sim.manoeuvre_table import manoeuvre_table

    (r,) = manoeuvre_table(ROOT / "scenarios" / "boats" / "yd41.toml", (20.0,), ("tack",),
                           after_s=40.0)
    assert r["min_speed_pct"] >= 55.0
    assert r["peak_heel_above_steady_deg"] < 5.0
    assert r["overshoot_deg"] < 3.0 and r["settle_s"] < 10.0


def test_progress_shows_sim_time_and_eta(monkeypatch, capsys):
    from yachtsim.cli import run as run_cli

    clock = iter([0.0, 3.0, 6.0])
    monkeypatch.setattr("time.perf_counter", lambda: next(clock))
    show = run_cli._progress_printer(True, 0.02)
    show(1000, 4000)  # 3 s of wall for 20 of 80 s simulated
    err = capsys.readouterr().err
    assert "sim   20.0 / 80.0 s" in err and "ETA   9.0 s" in err
