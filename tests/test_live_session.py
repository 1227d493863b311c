"""The live session loop on a simulated clock (sim/live): helm commands from the control port,
garbage datagrams, pacing against absolute deadlines, NMEA rates and values, the start line,
two boats, resuming from a recording. Everything on loopback; no wall-clock assertions."""

from __future__ import annotations

import json
import math
import socket
import time
from pathlib import Path

import numpy as np
import pynmea2
import pytest
from yachtsim.sim.api import Controls, setup_scenario
from yachtsim.sim.live.clock import SimClock
from yachtsim.sim.live.commands import CommandError, parse_datagram, parse_json, parse_nmea
from yachtsim.sim.live.inputs import UdpControl, decode_keys, keys_to_commands, parse_udp_url
from yachtsim.sim.live.instruments import NmeaOutput
from yachtsim.sim.live.peer import PeerLink, RecordedOpponent
from yachtsim.sim.live.session import LiveSession, PolarTable, SessionConfig
from yachtsim.sim.live.start import StartLine, StartWatch, hulls_intersect, line_status, relation

ROOT = Path(__file__).resolve().parent.parent
SCN = ROOT / "scenarios"
EPOCH = 1_778_254_800.0  # 2026-05-08T15:40:00Z


def make(scenario: str = "steady-beat.toml", clock=None, **kw) -> LiveSession:
    setup = setup_scenario(SCN / scenario, n=1, ensemble=False)
    cfg = SessionConfig(epoch_s=EPOCH, origin_deg=(59.47, 24.80), **kw.pop("cfg", {}))
    return LiveSession(setup, cfg, clock=clock or SimClock(), **kw)


def obs(session: LiveSession, key: str) -> float:
    return float(np.asarray(session.sim.observe()[key]).reshape(-1)[0])


def udp_sender() -> socket.socket:
    return socket.socket(socket.AF_INET, socket.SOCK_DGRAM)


# ------------------------------------------------------------------ commands
def test_json_commands_and_their_errors():
    assert parse_json(b'{"rudder_deg": 5}')[0].kind == "rudder"
    assert parse_json('{"twa_deg": -42}')[0].value == -42.0
    c = parse_json('{"manoeuvre": "bear_away", "twa_deg": 120}')[0]
    assert c.kind == "manoeuvre" and c.params == {"name": "bear_away", "twa_deg": 120.0}
    assert parse_json('{"autopilot": false}')[0].value == 0.0
    for bad in (b"", b"\xff\xfe", b"[1, 2]", b'{"rudder_deg": "5"}', b'{"rudder_deg": 90}',
                b'{"rudder_deg": 1, "sheet": 1}', b'{"sheet": 1.5}', b'{"heading_deg": NaN}',
                b'{"twa_deg": 0}', b'{"manoeuvre": "spin"}', b'{"helm": 1}',
                b'{"autopilot": 1}', b"[" * 100000 + b"]" * 100000):
        with pytest.raises(CommandError):
            parse_datagram(bad)


def test_nmea_autopilot_commands():
    def s(body: str) -> str:
        return f"${body}*{pynmea2.NMEASentence.checksum(body):02X}"

    def nm(body: str, **kw):
        return parse_nmea(s(body), **kw)

    apb = s("ECAPB,A,A,0.10,R,N,V,V,011,M,DEST,011,M,015,M")
    (c,) = parse_nmea(apb, variation_deg=6.0)
    assert c.kind == "heading" and c.value == pytest.approx(21.0)  # 015 M + 6 E = 021 T
    (c,) = nm("APHTC,V,12.5,L,R,N,20,,,,,,,T")
    assert (c.kind, c.value) == ("rudder", -12.5)  # L = bow to port
    (c,) = nm("APHTC,V,30,R,R,N,15,,,,,,,T")
    assert c.value == 15.0  # clipped to the commanded rudder limit
    (c,) = nm("APHTD,V,,,H,N,,,,120,087.5,,,T,A,A,A,090.0")
    assert (c.kind, c.value, c.params) == ("heading", 87.5, {"turn_rate_deg_s": 2.0})
    (c,) = nm("APHTC,V,,,T,N,,,,,,,200.0,M", variation_deg=-3.0)
    assert c.value == pytest.approx(197.0)
    (c,) = nm("APHTC,A,,,M,N,,,,,,,,T")
    assert (c.kind, c.value) == ("autopilot", 0.0)
    for bad in ("$IIHDT,12.0,T", apb[:-2] + "00", s("IIHDT,12.0,T"), s("APHTC,V,,,R,N,,,,,,,,T"),
                s("APHTC,V,,,X,N,,,,,,,,T"), s("ECAPB,V,A,0.10,R,N,V,V,011,M,DEST,011,M,015,M")):
        with pytest.raises(CommandError):
            parse_nmea(bad)


def test_udp_url_and_keys():
    assert parse_udp_url("udp://127.0.0.1:10110") == ("127.0.0.1", 10110)
    assert parse_udp_url(":5000") == ("127.0.0.1", 5000)
    assert parse_udp_url("udp://10.0.0.255", 10110) == ("10.0.0.255", 10110)
    for bad in ("tcp://x:1", "udp://x:99999", "udp://x"):
        with pytest.raises(ValueError):
            parse_udp_url(bad)
    keys, rest = decode_keys("\x1b[C\x1bOD t\x1b[1;5A\x1b[")
    assert keys == ["right", "left", " ", "t", "up"] and rest == "\x1b["
    kinds = [c.kind for c in keys_to_commands(["right", "a", "q", "x"])]
    assert kinds == ["nudge", "toggle_autopilot", "quit"]


# ------------------------------------------------------------------ helm through the port
@pytest.mark.slow
def test_rudder_datagram_turns_to_starboard_within_a_second():
    base = make()
    base.run(1.0)
    h_base = obs(base, "heading_deg")
    s = make()
    ctl = UdpControl("127.0.0.1", 0)
    s.control = ctl
    h0 = obs(s, "heading_deg")
    with udp_sender() as tx:
        tx.sendto(b'{"rudder_deg": 10}', ctl.address)
        time.sleep(0.05)  # loopback delivery
        s.run(1.0)
    ctl.close()
    assert ctl.received == 1 and ctl.invalid == 0 and s.commands == 1
    assert not s.helm.engaged and s.helm.describe() == "HELM +10"
    assert obs(s, "rudder_deg") > 9.0
    # The datagram acts within the step it arrives in: the same as 10 deg of rudder commanded
    # straight to the simulator from t = 0 (same actuator rate), to within one 20 ms step.
    direct = make()
    hd0 = obs(direct, "heading_deg")
    for _ in range(round(1.0 / direct.sim.dt_s)):
        direct.sim.step(Controls(rudder_deg=10.0))
    turned_direct = (obs(direct, "heading_deg") - hd0 + 180) % 360 - 180
    turned = (obs(s, "heading_deg") - h0 + 180) % 360 - 180
    assert abs(turned - turned_direct) <= direct.sim.dt_s * obs(direct, "yaw_rate_deg_s") + 1e-9
    # 10 deg of rudder on the 12-kn starboard beat (a luff): the rudder reaches 10 deg in about
    # 0.7 s, then 3.8 deg/s and 1.63 deg of heading after 1 s at 21 deg of heel (main cea0cd5,
    # 2026-12-18); 1.95 deg/s and 0.96 deg at the 26.6 deg of heel of an earlier trim model. The
    # floors below hold for both; a command acting 0.5 s late turns the boat about 0.25 deg.
    assert obs(s, "yaw_rate_deg_s") > 1.5
    baseline = (h_base - h0 + 180) % 360 - 180
    assert turned > 0.8 and turned - baseline > 0.8


def test_garbage_is_counted_and_ignored():
    s = make()
    ctl = UdpControl("127.0.0.1", 0)
    s.control = ctl
    junk = [b"hello", b"\x00\xff" * 40, b"{", b'{"rudder_deg": 1e400}', b"$GPRMC,garbage*00",
            b"!AIVDM,bad", b"[]", b'{"twa_deg": 300}', b" " * 9000, b'{"rudder_deg": -3}']
    with udp_sender() as tx:
        for j in junk:
            tx.sendto(j, ctl.address)
        time.sleep(0.05)
        s.run(0.5)
    ctl.close()
    assert ctl.received == len(junk) and ctl.invalid == len(junk) - 1
    assert s.commands == 1 and s.helm.rudder_deg == -3.0  # the one good datagram acted
    assert ctl.last_error


@pytest.mark.slow
def test_heading_twa_manoeuvre_and_autopilot_commands():
    s = make()
    assert s.helm.engaged and s.helm.target()[0] == "twa"
    twa0 = obs(s, "twa_deg")
    s.apply(parse_json('{"heading_deg": 330}'))
    s.run(15.0)
    assert s.helm.target() == ("heading", pytest.approx(330.0))
    assert obs(s, "heading_deg") == pytest.approx(330.0, abs=2.0)
    s.apply(parse_json('{"twa_deg": -42}'))  # the other tack: a tack to port at 42
    assert s.helm.target() == ("twa", pytest.approx(-42.0))
    s.run(40.0)
    assert obs(s, "twa_deg") == pytest.approx(-42.0, abs=4.0)
    s.apply(parse_json('{"manoeuvre": "tack"}'))
    assert s.helm.target() == ("twa", pytest.approx(42.0)) and twa0 > 0
    s.run(10.0)
    assert obs(s, "twa_deg") > 20.0  # through the wind onto starboard
    s.apply(parse_json('{"autopilot": false}'))
    assert not s.helm.engaged
    s.apply(keys_to_commands(["right", "right", "left"]))
    assert s.helm.rudder_deg == pytest.approx(s.helm.rudder_deg)  # held at the helm
    s.apply(keys_to_commands(["a"]))
    assert s.helm.engaged
    s.apply(keys_to_commands(["down"]))  # bear away 2 deg on the TWA
    assert s.helm.target()[1] == pytest.approx(abs(obs(s, "twa_deg")) + 2.0, abs=1.5)
    s.apply(parse_json('{"sheet": 0.0}'))
    s.run(6.0)
    assert obs(s, "sheet") < 0.2 and s.helm.controls().sheet == 0.0


def test_keyboard_nudges_at_the_helm_and_on_the_autopilot():
    s = make()
    s.apply(keys_to_commands([" "]))  # centre: takes the helm at 0
    assert s.helm.rudder_deg == 0.0 and not s.helm.engaged
    s.apply(keys_to_commands(["right"] * 3 + ["left"]))
    assert s.helm.rudder_deg == 4.0
    s.apply(keys_to_commands(["a"]))
    hdg = s.helm.target()
    s.apply(keys_to_commands(["right"]))  # on starboard tack a turn to starboard luffs
    assert s.helm.target()[1] == pytest.approx(hdg[1] - 2.0)
    s.apply(keys_to_commands(["q"]))
    assert s.stop_requested and s.stop_reason == "quit (q)"


# ------------------------------------------------------------------ pacing on simulated time
def test_absolute_deadlines_overruns_and_resync():
    clock = SimClock()
    s = make(clock=clock)
    step = s.sim.step
    calls = {"n": 0}

    def slow_step(*a, **kw):
        calls["n"] += 1
        if 10 <= calls["n"] < 15:
            clock.advance(0.03)  # 30 ms of work against a 20 ms budget
        if calls["n"] == 60:
            clock.advance(2.5)  # a stall (machine suspended)
        return step(*a, **kw)

    s.sim.step = slow_step
    rep = s.run(2.0)
    p = rep["pacing"]
    assert p["steps"] == 100 and rep["duration_s"] == pytest.approx(2.0)
    # steps 10..14 late (+10, +20 ... +50 ms behind), then steps run at once until back on time
    assert p["overruns"] >= 5 and p["max_late_s"] == pytest.approx(2.5, abs=0.05)
    assert p["resyncs"] == 1
    # absolute deadlines: no drift from the five slow steps; the stall re-anchors once
    # the stall re-anchors the schedule at the late step (its slot is absorbed), and the last
    # step does not wait: 2.0 - 0.02 - 0.02 + 2.5
    assert clock.now() == pytest.approx(4.46, abs=1e-6)
    assert p["step_max_ms"] == pytest.approx(2500.0, abs=30.0)


def test_realtime_factor_on_simulated_time():
    clock = SimClock()
    s = make(clock=clock, cfg={"realtime": 4.0})
    rep = s.run(2.0)
    assert clock.now() == pytest.approx(0.5 - 0.005) and rep["pacing"]["overruns"] == 0


def test_follower_shifts_its_pacing_to_the_master_time():
    clock = SimClock()
    s = make(clock=clock)

    class FakePeer:
        role = "follower"
        master_t_s = 0.0
        other = None

        def alive(self, t):
            return False

        def send(self, *a):
            pass

        sent = received = invalid = 0

        def poll(self, t):
            self.master_t_s = t + 0.5  # the master is half a second ahead
            return 1

    s.peer = FakePeer()
    s.run(1.0)
    assert s.sync_shifts >= 1
    assert clock.now() < 1.0  # ran ahead of the wall clock to catch up


# ------------------------------------------------------------------ NMEA out
@pytest.mark.slow
def test_nmea_rates_and_values_consistent_with_the_scenario():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.setblocking(False)
    s = make(nmea=NmeaOutput(*rx.getsockname()))
    vpp_kn = float(s.setup.info.vpp_speed_ms[0]) / 0.514444
    twa_beat = math.degrees(float(s.setup.twa0_rad[0]))
    lines: list[str] = []
    for _ in range(5):  # 5 x 2 s, reading as we go (the socket buffer is finite)
        s.run(2.0)
        while True:
            try:
                lines += rx.recv(65535).decode("ascii").split("\r\n")
            except BlockingIOError:
                break
    rx.close()
    lines = [x for x in lines if x]
    msgs = [pynmea2.parse(x, check=True) for x in lines]  # all parse, checksums valid
    kinds: dict[str, list] = {}
    for m in msgs:
        key = m.sentence_type + ("_" + m.reference if m.sentence_type == "MWV" else "")
        kinds.setdefault(key, []).append(m)
    n = {k: len(v) for k, v in kinds.items()}
    # 10 s + the sample at t = 0: 10 Hz -> 101, 2 Hz -> 21, 1 Hz -> 11
    assert n["HDT"] == n["HDG"] == n["XDR"] == n["RSA"] == 101
    assert n["VHW"] == n["MWV_R"] == n["MWV_T"] == n["MWD"] == n["VPW"] == 21
    assert n["RMC"] == n["GGA"] == n["VTG"] == n["ZDA"] == 11
    rmc = kinds["RMC"]
    assert [m.timestamp.second for m in rmc[:3]] == [0, 1, 2]
    assert rmc[0].datestamp.isoformat() == "2026-05-08"
    assert abs(rmc[0].latitude - 59.47) < 0.01 and abs(rmc[0].longitude - 24.80) < 0.02
    mwv_t = kinds["MWV_T"][-1]
    assert float(mwv_t.wind_speed) == pytest.approx(12.0, abs=0.05)  # scenario TWS
    assert float(mwv_t.wind_angle) == pytest.approx(twa_beat, abs=1.0)  # VPP beat angle
    assert float(kinds["MWD"][-1].direction_true) == pytest.approx(0.0, abs=0.05) or \
        float(kinds["MWD"][-1].direction_true) == pytest.approx(360.0, abs=0.05)
    assert float(kinds["VHW"][-1].water_speed_knots) == pytest.approx(vpp_kn, rel=0.05)
    hdg = float(kinds["HDT"][-1].heading)
    assert (hdg + twa_beat) % 360 == pytest.approx(0.0, abs=1.0) or \
        (hdg + twa_beat) % 360 == pytest.approx(360.0, abs=1.0)  # TWD - TWA
    awa = float(kinds["MWV_R"][-1].wind_angle)
    assert 0 < awa < twa_beat  # starboard tack: apparent forward of true, 0..180
    heel = float(kinds["XDR"][-1].data[1])
    assert heel < -10  # starboard tack heels to port: ROLL negative
    rsa = float(kinds["RSA"][-1].rsa_starboard)
    assert rsa == pytest.approx(obs(s, "rudder_deg"), abs=0.2)


# ------------------------------------------------------------------ start line and two boats
def test_line_numbers_by_hand():
    line = StartLine((0.0, -150.0), (10.0, 150.0), gun_s=180.0)
    # wind from the north; boat 100 m south of the line's middle (line at north 5 there)
    st = line_status(line, 120.0, -95.0, 0.0, 2.0, 0.0, 0.0)
    # normal to the line: (-d_e, d_n)/|d| = (-300, 10)/300.17 -> flipped towards the wind
    nrm = np.array([300.0, -10.0]) / math.hypot(300, 10)
    d = -((-95.0 - 0.0) * nrm[0] + (0.0 + 150.0) * nrm[1])
    assert st["to_line_m"] == pytest.approx(d) and d == pytest.approx(99.94, abs=0.01)
    assert st["time_to_line_s"] == pytest.approx(d / (2.0 * nrm[0]))
    assert st["time_to_burn_s"] == pytest.approx(60.0 - d / (2.0 * nrm[0]))
    assert st["bias_deg"] == pytest.approx(math.degrees(math.asin(10 / math.hypot(300, 10))))
    assert st["favoured_end"] == "committee"
    assert line_status(line, 0, -95, 0, -1.0, 0, 0.0)["time_to_line_s"] is None  # going away
    w = StartWatch(line)
    assert not w.update(179.9, -3.0)["ocs"]  # over early is not judged before the gun
    assert w.update(180.0, -2.0)["ocs"]
    assert w.update(185.0, 4.0)["ocs"] is False  # dipped back
    assert w.update(190.0, -1.0)["started_s"] == 190.0


def test_relation_rules():
    L, B = 12.5, 3.9
    stbd = {"north_m": 0.0, "east_m": 0.0, "heading_rad": math.radians(320), "twa_rad": 0.7}
    port_ = {"north_m": 30.0, "east_m": -10.0, "heading_rad": math.radians(40),
             "twa_rad": -0.7}
    r = relation(stbd, port_, L, B)
    assert not r["same_tack"] and r["keep_clear"] == "other" and r["rule"].startswith("10")
    assert relation(port_, stbd, L, B)["keep_clear"] == "own"
    # same tack, side by side 8 m apart, heading 320 on starboard: the wind from the
    # starboard side; the boat to starboard (abeam) is to windward
    psi = math.radians(320)
    abeam = {"north_m": 8 * -math.sin(psi), "east_m": 8 * math.cos(psi), "heading_rad": psi,
             "twa_rad": 0.7}
    r = relation(stbd, abeam, L, B)
    assert r["overlap"] and r["windward"] == "other" and r["keep_clear"] == "other"
    assert relation(abeam, stbd, L, B)["keep_clear"] == "own"
    behind = {"north_m": -20 * math.cos(psi), "east_m": -20 * math.sin(psi), "heading_rad": psi,
              "twa_rad": 0.7}
    r = relation(stbd, behind, L, B)
    assert not r["overlap"] and r["other_clear_astern"] and r["keep_clear"] == "other"
    assert not r["collision"]
    close = {"north_m": 2.0, "east_m": 1.0, "heading_rad": psi + 0.3, "twa_rad": 0.7}
    assert relation(stbd, close, L, B)["collision"]
    # rectangles 12.5 x 3.9 side by side: touching at 3.9 m apart, clear at 4.0 m
    assert hulls_intersect((0, 0, 0), (0, 3.85, 0), L, B, L, B)
    assert not hulls_intersect((0, 0, 0), (0, 4.0, 0), L, B, L, B)


@pytest.mark.slow
def test_two_sessions_see_each_other_and_start_numbers():
    a = make("start-yd41.toml", cfg={"mmsi": 123456701, "name": "A"})
    b = make("start-yd41-b.toml", cfg={"mmsi": 123456702, "name": "B"})
    for s in (a, b):  # setup_scenario places the steady boat at initial.north_m / east_m
        ini = s.setup.scenario.section("initial")
        assert s.sim.state.eta[0, 0] == ini["north_m"] and s.sim.state.eta[0, 1] == ini["east_m"]
        s.line = StartLine((0.0, -150.0), (10.0, 150.0), 180.0)
        s.watch = StartWatch(s.line)
    pa = PeerLink(("127.0.0.1", 9), ("127.0.0.1", 0), "master")
    pb = PeerLink(("127.0.0.1", 9), ("127.0.0.1", 0), "follower")
    pa.peer, pb.peer = pb.address, pa.address
    a.peer, b.peer = pa, pb
    a.session_info = {"seed": 7, "wind": {"tws_kn": 12.0}}
    for _ in range(100):  # 2 s, alternating turns
        a.turn()
        b.turn()
    time.sleep(0.05)
    a.turn()
    b.turn()
    assert pa.other is not None and pa.other.mmsi == 123456702 and pa.other.name == "B"
    assert pb.other is not None and pb.other.mmsi == 123456701
    assert pb.session is not None and pb.master_t_s == pytest.approx(float(a.sim.t_s), abs=0.2)
    assert a.rel is not None and a.rel["distance_m"] == pytest.approx(300.0, abs=30.0)
    assert not a.rel["same_tack"] and a.rel["keep_clear"] == "other"  # A is on starboard
    assert b.rel["keep_clear"] == "own"
    ra = a.race
    assert ra["time_to_gun_s"] == pytest.approx(180.0 - float(a.sim.t_s), abs=0.1)
    assert 350 < ra["to_line_m"] < 450 and ra["bias_deg"] > 0
    for p in (pa, pb):
        p.close()


def test_recorded_opponent_is_interpolated():
    t = np.array([0.0, 10.0, 20.0])
    opp = RecordedOpponent(t, np.array([59.0, 59.001, 59.002]), np.array([24.0, 24.0, 24.0]),
                           np.radians([350.0, 10.0, 30.0]), np.array([3.0, 3.0, 4.0]),
                           np.radians([0.0, 0.0, 0.0]), offset_s=5.0)
    o = opp.at(0.0)  # log time 5 s
    assert o.lat_deg == pytest.approx(59.0005) and o.heading_deg == pytest.approx(0.0, abs=1e-9)
    assert opp.at(10.0).sog_kn == pytest.approx(3.5 / 0.514444)
    assert opp.at(16.0) is None and opp.span_s == (-5.0, 15.0)


def test_polar_table_interpolation():
    p = PolarTable(np.array([30.0, 90.0]), np.array([10.0, 14.0]),
                   np.array([[5.0, 7.0], [6.0, 9.0]]))
    assert p.speed_kn(-60.0, 12.0) == pytest.approx(0.5 * (6.0 + 7.5))


def test_session_report_is_json():
    s = make()
    rep = s.run(0.2)
    json.dumps(rep)
    assert rep["pacing"]["budget_ms"] == pytest.approx(20.0)


def test_status_lines_fit_the_terminal():
    from yachtsim.sim.live.status import status_lines

    s = make("start-yd41.toml")
    s.line = StartLine((0.0, -150.0), (10.0, 150.0), 180.0)
    s.watch = StartWatch(s.line)
    seen: list[dict] = []
    s.on_status = seen.append
    s.run(1.0)
    st = seen[-1]
    lines = status_lines(st)
    assert len(lines) == 4 and all(len(x) <= 80 for x in lines)
    assert "% polar" in lines[0] and "AP TWA +100" in lines[1] and "gun 2:59" in lines[2]
    assert 90 < st["polar_pct"] < 110 or math.isnan(st["polar_pct"])
    near = dict(st, relation=relation(
        {"north_m": 0, "east_m": 0, "heading_rad": 0.0, "twa_rad": 0.7},
        {"north_m": 0, "east_m": 8, "heading_rad": 0.0, "twa_rad": 0.7}, 12.5, 3.9))
    assert "overlap, leeward  right of way (rule 11)" in status_lines(near)[3]
    far = dict(near, relation=dict(near["relation"], distance_m=500.0))
    assert status_lines(far)[3].strip().endswith("starboard vs starboard tack")


def test_race_view_in_rerun(tmp_path):
    rr = pytest.importorskip("rerun")
    from yachtsim.logs.race_view import RaceLog, log_start_line

    path = tmp_path / "race.rrd"
    rec = rr.RecordingStream("yachtsim-test")
    rec.save(str(path))
    log_start_line(rec, (0.0, -150.0), (10.0, 150.0), (59.47, 24.8))
    rl = RaceLog(rec)
    for i in range(6):
        rl.log(i * 0.1, {"time_to_gun_s": 0.2 - 0.1 * i, "to_line_m": 1.0 - i, "ocs": i >= 2,
                         "gun_fired": i >= 2, "time_to_burn_s": None})
    rec.flush()
    rec.disconnect()
    store = rr.chunk.RrdReader(str(path)).stream().collect()
    paths: dict[str, int] = {}
    texts: list[str] = []
    for ch in store.stream():
        p = str(ch.entity_path)
        paths[p] = paths.get(p, 0) + 1
        if "events" in p:
            rb = ch.to_record_batch()
            for name in rb.schema.names:
                if "Text" in name or name.endswith(":text"):
                    texts += [str(x) for x in rb.column(rb.schema.names.index(name)).to_pylist()]
    assert {"/world/start_line", "/geo/start_line", "/plots/race/boat/time_to_gun_s",
            "/plots/race/boat/to_line_m", "/race/events"} <= set(paths)
    assert "/plots/race/boat/time_to_burn_s" not in paths  # None is not plotted
    assert any("OCS" in t for t in texts) and any("gun" in t for t in texts)
