"""`yachtsim live` end to end, as separate processes on loopback: NMEA out of a real-time run,
a control datagram in, two processes with --peer seeing each other's AIS target, the keyboard
through a pseudo-terminal, the Foxglove server answering a WebSocket subscribe, the live MCAP
replayed by `yachtsim replay` and resumed with --from/--at, and the one-line user errors."""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyais
import pynmea2
import pytest

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
SCN = ROOT / "scenarios"


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def listener() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.setblocking(False)
    return s


def live(*args: str, **kw) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "yachtsim", "live", *args], env=env,
                            cwd=kw.pop("cwd", None), **kw)


def drain(sock: socket.socket, into: list[tuple[float, str]]) -> None:
    while True:
        try:
            data = sock.recv(65535)
        except BlockingIOError:
            return
        now = time.monotonic()
        into += [(now, x) for x in data.decode("ascii").split("\r\n") if x]


# --------------------------------------------------------------------------- errors
@pytest.mark.parametrize("argv, expected", [
    (["--duration", "0"], "--duration = 0.0"),
    (["--from", "x.mcap"], "--from LOG and --at TIME go together"),
    (["--follow"], "--follow: needs --peer"),
    (["--control", "tcp://127.0.0.1:5"], "--control = tcp://127.0.0.1:5: must be udp://"),
    (["--nmea", "udp://127.0.0.1:70000"], "the port must be 1..65535"),
    (["--foxglove", "8765", "--no-log"], "--foxglove serves the MCAP log's channels"),
    (["--mmsi", "42"], "--mmsi = 42: MMSI 42: must have nine digits"),
    (["--realtime", "0"], "--realtime = 0.0"),
])
def test_user_errors_are_one_line(argv, expected, capsys):
    rc = main(["live", str(SCN / "steady-beat.toml"), *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and expected in err[0], err


def test_scenario_start_line_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text((SCN / "start-yd41.toml").read_text().replace(
        "committee_m = [10.0, 150.0]", "committee_m = [1.0, -148.0]").replace(
        'boat = "boats/yd41.toml"', f'boat = "{SCN / "boats" / "yd41.toml"}"'))
    assert main(["live", str(bad), "--no-log", "--duration", "1"]) == 2
    assert "the line is 2.2 m long; allowed 5 to 5000 m" in capsys.readouterr().err
    both = tmp_path / "both.toml"
    both.write_text(bad.read_text().replace("pin_m = [0.0, -150.0]",
                                            "pin_m = [0.0, -150.0]\npin_deg = [59.4, 24.8]"))
    assert main(["live", str(both), "--no-log"]) == 2
    assert "give exactly one of them" in capsys.readouterr().err


# --------------------------------------------------------------------------- a real-time run
@pytest.mark.slow
def test_realtime_run_sends_nmea_and_obeys_a_control_datagram(tmp_path):
    rx = listener()
    ctl_port = free_port()
    p = live(str(SCN / "steady-beat.toml"), "--duration", "6", "--nmea",
             f"udp://127.0.0.1:{rx.getsockname()[1]}", "--control", f"udp://127.0.0.1:{ctl_port}",
             "-o", str(tmp_path / "s.mcap"), "--json", stdout=subprocess.PIPE)
    lines: list[tuple[float, str]] = []
    sent_at = None
    deadline = time.monotonic() + 60
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
        while p.poll() is None and time.monotonic() < deadline:
            select.select([rx], [], [], 0.05)
            drain(rx, lines)
            n_rmc = sum(1 for _t, x in lines if x[3:6] == "RMC")
            if sent_at is None and n_rmc >= 3:  # 2 s into the session
                tx.sendto(b'{"rudder_deg": 10}', ("127.0.0.1", ctl_port))
                tx.sendto(b"not json at all", ("127.0.0.1", ctl_port))
                sent_at = time.monotonic()
    out, _ = p.communicate(timeout=30)
    drain(rx, lines)
    rx.close()
    rep = json.loads(out)
    assert p.returncode == 0 and rep["stop"] == "duration reached"
    assert rep["control"]["received"] == 2 and rep["control"]["invalid"] == 1
    msgs = [(t, pynmea2.parse(x, check=True)) for t, x in lines]  # every line parses
    count: dict[str, int] = {}
    for _t, m in msgs:
        count[m.sentence_type] = count.get(m.sentence_type, 0) + 1
    # 6 s of sim time plus the sample at 0: 10 Hz, 2 Hz (MWV twice: R and T), 1 Hz
    assert count["HDT"] == count["RSA"] == count["XDR"] == 61
    assert count["VHW"] == count["VPW"] == 13 and count["MWV"] == 26
    assert count["RMC"] == count["ZDA"] == count["GGA"] == 7
    assert rep["nmea"]["sentences"]["HDT"] == 61 and rep["nmea"]["send_errors"] == 0
    # after the command the rudder goes to 10 and the heading increases (turn to starboard)
    rsa = [(t, float(m.rsa_starboard)) for t, m in msgs if m.sentence_type == "RSA"]
    hdt = [(t, float(m.heading)) for t, m in msgs if m.sentence_type == "HDT"]
    before = [h for t, h in hdt if t < sent_at]
    after = [r for t, r in rsa if t > sent_at]
    assert max(after) == pytest.approx(10.0, abs=0.05)
    turned = (hdt[-1][1] - before[-1] + 180) % 360 - 180
    assert turned > 3.0
    assert (tmp_path / "s.mcap").is_file()


@pytest.mark.slow
def test_two_processes_see_each_other_as_ais_targets(tmp_path):
    """The follower sails 8 s of sim time once it has heard the master; the master sails until
    both have seen the other's AIS position and static reports and the follower is done (at
    most 120 s of sim time), then is stopped with SIGTERM: the test waits on those conditions,
    not on a wall-clock guess of how long the two start-ups take on a loaded machine."""
    na, nb = listener(), listener()
    pa, pb = free_port(), free_port()
    b = live(str(SCN / "start-yd41-b.toml"), "--follow", "--duration", "8", "--realtime", "4",
             "--peer", f"udp://127.0.0.1:{pa}", "--peer-listen", str(pb), "--peer-wait", "120",
             "--nmea", f"udp://127.0.0.1:{nb.getsockname()[1]}", "--no-log", "--json",
             stdout=subprocess.PIPE)
    a = live(str(SCN / "start-yd41.toml"), "--duration", "120", "--realtime", "4", "--peer",
             f"udp://127.0.0.1:{pb}", "--peer-listen", str(pa), "--nmea",
             f"udp://127.0.0.1:{na.getsockname()[1]}", "-o", str(tmp_path / "a.mcap"),
             "--json", stdout=subprocess.PIPE)
    la: list[tuple[float, str]] = []
    lb: list[tuple[float, str]] = []
    seen: dict[str, set[int]] = {"a": set(), "b": set()}  # AIS message types of the other boat

    def note(lines: list[tuple[float, str]], start: int, key: str) -> None:
        for _t, x in lines[start:]:
            if x.startswith("!AIVDM"):
                seen[key].add(pyais.decode(x).asdict()["msg_type"])

    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and a.poll() is None:
        select.select([na, nb], [], [], 0.1)
        n0a, n0b = len(la), len(lb)
        drain(na, la)
        drain(nb, lb)
        note(la, n0a, "a")
        note(lb, n0b, "b")
        if b.poll() is not None and {18, 24} <= seen["a"] and {18, 24} <= seen["b"]:
            break
    if a.poll() is None:
        a.send_signal(signal.SIGTERM)  # stops like Ctrl-C: the log and the report are complete
    ra, rb = json.loads(a.communicate(timeout=60)[0]), json.loads(b.communicate(timeout=60)[0])
    drain(na, la)
    drain(nb, lb)
    for s in (na, nb):
        s.close()

    def targets(lines):
        return [pyais.decode(x).asdict() for _t, x in lines if x.startswith("!AIVDM")]

    ta, tb = targets(la), targets(lb)
    assert {m["mmsi"] for m in ta} == {123456702} and {m["mmsi"] for m in tb} == {123456701}
    pos_b = [m for m in ta if m["msg_type"] == 18]
    assert pos_b and all(abs(m["lat"] - 59.47) < 0.01 for m in pos_b)
    assert any(m["msg_type"] == 24 and m.get("shipname") == "YD-41 2" for m in ta)
    assert any(m["msg_type"] == 24 and m.get("ship_type") == 36 for m in tb)
    assert rb["peer"]["role"] == "follower" and rb["peer"]["other"] == "YD-41 1"
    assert "following the master's time, wind, start line and origin" in rb["notes"]
    assert ra["peer"]["other"] == "YD-41 2" and ra["peer"]["invalid"] == 0
    # the follower started at a sim time of the master's (a 10 Hz sample time), having waited
    assert abs(rb["t_start_s"] * 10 - round(rb["t_start_s"] * 10)) < 1e-6
    # the master's log holds both boats and the race channel
    from yachtsim.logs.mcap_reader import read_track

    tr = read_track(tmp_path / "a.mcap")
    assert set(tr) == {"boat", "peer"}
    assert np.nanmax(tr["boat"]["race.time_to_gun_s"]) <= 180.0
    assert np.all(tr["boat"]["race.opposite_tacks"][np.isfinite(tr["boat"]["race.opposite_tacks"])]
                  == 1.0)


@pytest.mark.slow
def test_keyboard_through_a_pseudo_terminal(tmp_path):
    import pty

    master, slave = pty.openpty()
    log = tmp_path / "k.mcap"
    p = live(str(SCN / "steady-beat.toml"), "--duration", "60", "-o", str(log), stdin=slave,
             stdout=slave, stderr=subprocess.DEVNULL, close_fds=True)
    os.close(slave)
    screen = b""

    def read_until(token: bytes, timeout: float = 40.0) -> bool:
        nonlocal screen
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            r, _, _ = select.select([master], [], [], 0.1)
            if r:
                try:
                    screen += os.read(master, 65536)
                except OSError:
                    return token in screen
            if token in screen:
                return True
        return False

    try:
        assert read_until(b"keys: arrows"), screen[-400:]
        os.write(master, b" ")  # centre: take the helm
        assert read_until(b"HELM +0")
        os.write(master, b"\x1b[C\x1bOC\x1b[C")  # right x 3 (both cursor-key modes)
        assert read_until(b"HELM +6")
        os.write(master, b"a")
        assert read_until(b"AP TWA")
        os.write(master, b"q")
        assert p.wait(timeout=20) == 0
    finally:
        if p.poll() is None:
            p.kill()
        read_until(b"session", 2.0)
        os.close(master)
    assert b"quit (q)" in screen
    from yachtsim.logs.mcap_reader import read_track

    tr = read_track(log)["boat"]
    cmd = tr["controls.rudder_cmd_deg"]
    assert np.any(np.abs(cmd - 6.0) < 0.01) and np.any(np.abs(cmd) < 0.01)  # 0 then 6 held


def test_keyboard_without_a_terminal_is_off():
    from yachtsim.sim.live.inputs import Keyboard

    r, w = os.pipe()
    try:
        kb = Keyboard(fd=r)
        assert not kb.available and kb.poll() == []
        kb.close()
    finally:
        os.close(r)
        os.close(w)


# --------------------------------------------------------------------------- Foxglove
def test_foxglove_server_answers_a_subscribe():
    from websockets.sync.client import connect
    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.live.clock import SimClock
    from yachtsim.sim.live.livelog import LiveLog
    from yachtsim.sim.live.session import LiveSession, SessionConfig

    setup = setup_scenario(SCN / "steady-beat.toml", n=1, ensemble=False)
    with tempfile.TemporaryDirectory() as d:
        log = LiveLog(setup, Path(d) / "f.mcap", foxglove=("127.0.0.1", 0),
                      origin_deg=(59.47, 24.8), start_epoch_ns=1_778_254_800 * 10**9)
        s = LiveSession(setup, SessionConfig(epoch_s=1_778_254_800.0), clock=SimClock(),
                        log=log)
        try:
            s.run(1.0)  # the channels exist once the first records are flushed
            port = log.foxglove_port
            with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"],
                         open_timeout=5) as ws:
                chans = {}
                end = time.monotonic() + 5
                while "/boat/state" not in chans and time.monotonic() < end:
                    msg = json.loads(ws.recv(timeout=2))
                    if msg.get("op") == "advertise":
                        chans.update({c["topic"]: c for c in msg["channels"]})
                assert {"/boat/state", "/tf", "/boat/fix"} <= set(chans)
                assert chans["/boat/state"]["encoding"] == "json"
                ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                    {"id": 7, "channelId": chans["/boat/state"]["id"]}]}))
                time.sleep(0.2)
                s.run(1.0)
                got = []
                end = time.monotonic() + 5
                while len(got) < 3 and time.monotonic() < end:
                    m = ws.recv(timeout=2)
                    if isinstance(m, bytes) and m[0] == 0x01:  # message data
                        assert int.from_bytes(m[1:5], "little") == 7
                        got.append(json.loads(m[13:]))
                assert len(got) >= 3 and "speed_kn" in got[0]
                assert got[-1]["t_s"] > got[0]["t_s"]
        finally:
            log.close()


# --------------------------------------------------------------------------- record, resume
@pytest.mark.slow
def test_live_log_replays_and_resumes(tmp_path, capsys):
    from yachtsim.logs.mcap_reader import read_run
    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.live.clock import SimClock
    from yachtsim.sim.live.livelog import LiveLog
    from yachtsim.sim.live.session import LiveSession, SessionConfig
    from yachtsim.sim.live.start import StartLine

    log = tmp_path / "rec.mcap"
    setup = setup_scenario(SCN / "steady-beat.toml", n=1, ensemble=False)
    epoch = 1_778_254_800.0
    ll = LiveLog(setup, log, origin_deg=(59.47, 24.8), start_epoch_ns=int(epoch * 1e9),
                 metadata={"live": {"role": "master"}})
    s = LiveSession(setup, SessionConfig(epoch_s=epoch), clock=SimClock(), log=ll,
                    start_line=StartLine((60.0, -150.0), (70.0, 150.0), 10.0))
    try:
        s.run(20.0)
    finally:
        ll.close()
    run = read_run(log)
    assert run.complete and run.start_epoch_ns == int(epoch * 1e9)
    assert run.metadata["live"]["role"] == "master"
    tr = run.tracks["boat"]
    assert tr["race.time_to_gun_s"][0] == pytest.approx(10.0)
    assert np.nanmin(tr["race.time_to_gun_s"]) == pytest.approx(-10.0)
    assert main(["replay", str(log), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["samples"] >= 190
    # resume from t = 10 s of the recording: the recorded state, the recorded clock
    assert main(["live", str(SCN / "steady-beat.toml"), "--from", str(log), "--at", "10",
                 "--duration", "2", "--realtime", "50", "--no-log", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["duration_s"] == pytest.approx(2.0) and res["stop"] == "duration reached"
    from yachtsim.sim.live.resume import resume_point

    rp = resume_point(str(log), "10")
    i = int(np.searchsorted(tr["t_s"], 10.0))
    assert rp.epoch_s == pytest.approx(epoch + 10.0, abs=0.11)
    assert rp.origin_deg[0] == pytest.approx(59.47, abs=0.01)
    speed = float(np.hypot(rp.state.nu[0, 0], rp.state.nu[0, 1]))
    assert speed == pytest.approx(tr["speed_kn"][i] * 0.514444, rel=0.05)
    assert float(np.degrees(rp.state.eta[0, 5])) == pytest.approx(tr["heading_deg"][i], abs=2.0)
    with pytest.raises(ValueError, match="outside the log"):
        resume_point(str(log), "999")


@pytest.mark.slow
def test_foxglove_port_in_use_is_a_user_error(tmp_path, capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        out = tmp_path / "x.mcap"
        rc = main(["live", str(SCN / "steady-beat.toml"), "--foxglove", str(port), "-o",
                   str(out), "--duration", "1", "--json"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"--foxglove {port}: cannot start the server" in err[0]
    assert list(tmp_path.iterdir()) == []  # no log, no partial file


@pytest.mark.slow
def test_sigterm_ends_the_session_with_a_valid_log(tmp_path):
    import signal

    from yachtsim.logs.mcap_reader import read_run

    rx = listener()
    log = tmp_path / "t.mcap"
    p = live(str(SCN / "steady-beat.toml"), "--nmea", f"udp://127.0.0.1:{rx.getsockname()[1]}",
             "-o", str(log), "--json", stdout=subprocess.PIPE)
    lines: list[tuple[float, str]] = []
    deadline = time.monotonic() + 60
    while sum(1 for _t, x in lines if x[3:6] == "RMC") < 3 and time.monotonic() < deadline:
        select.select([rx], [], [], 0.1)
        drain(rx, lines)
    p.send_signal(signal.SIGTERM)
    out, _ = p.communicate(timeout=30)
    rx.close()
    assert p.returncode == 128 + signal.SIGTERM
    rep = json.loads(out)
    assert rep["stop"] == "SIGTERM" and rep["duration_s"] >= 2.0 and rep["log"] == str(log)
    run = read_run(log)
    assert run.complete and "interrupted" in run.metadata
    assert run.tracks["boat"]["t_s"][-1] >= 2.0
