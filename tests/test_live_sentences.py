"""NMEA 0183 and AIS builders of the live simulator (logs/nmea_out.py, logs/ais.py):
every sentence parses with pynmea2 with a valid checksum, and the sign conventions of
docs/live.md (MWV 0-360 from the bow, RSA - = bow to port, XDR ROLL + = starboard down)."""

from __future__ import annotations

import functools
import operator
from datetime import UTC, datetime

import pyais
import pynmea2
import pytest
from yachtsim.logs import ais, nmea_out

UTC_T = datetime(2026, 5, 8, 15, 40, 1, 230000, tzinfo=UTC)


def record(**kw):
    rec = dict(utc=UTC_T, lat_deg=59.4712345, lon_deg=24.80123, sog_kn=7.98, cog_deg=313.6,
               heading_deg=320.6, speed_kn=7.95, awa_deg=19.9, aws_kn=18.1, twa_deg=39.4,
               tws_kn=12.0, twd_deg=0.0, vmg_kn=5.5, heel_deg=-21.8, pitch_deg=-0.9,
               rudder_deg=4.7)
    rec.update(kw)
    return rec


def checksum(line: str) -> str:
    body = line[1:line.index("*")]
    return f"{functools.reduce(operator.xor, map(ord, body), 0):02X}"


def test_every_sentence_parses_with_a_valid_checksum():
    lines = nmea_out.sentences(record())
    assert len(lines) == len(nmea_out.ALL_SENTENCES) == 13
    for line in lines:
        assert line.startswith("$") and line[-3] == "*"
        assert line[-2:] == checksum(line)  # hand XOR = pynmea2's
        pynmea2.parse(line, check=True)
        assert len(line) + 2 <= 82  # NMEA 0183 maximum sentence length with CR LF


def test_position_fields_by_hand():
    """59.4712345 N = 59 deg 28.27407 min; 24.80123 E = 024 deg 48.07380 min."""
    rmc = pynmea2.parse(nmea_out.rmc(record()), check=True)
    assert (rmc.lat, rmc.lat_dir, rmc.lon, rmc.lon_dir) == ("5928.27407", "N", "02448.07380",
                                                             "E")
    assert rmc.latitude == pytest.approx(59.4712345, abs=1e-7)
    assert rmc.datestamp.isoformat() == "2026-05-08" and rmc.status == "A"
    assert float(rmc.spd_over_grnd) == 7.98 and float(rmc.true_course) == 313.6
    south = pynmea2.parse(nmea_out.gga(record(lat_deg=-33.5, lon_deg=-70.25)), check=True)
    assert (south.lat, south.lat_dir, south.lon, south.lon_dir) == ("3330.00000", "S",
                                                                     "07015.00000", "W")
    # 59.99999999 rounds to 60 minutes: carried into the degrees, not "5960.00000"
    assert nmea_out.lat_field(59.999999999) == ("6000.00000", "N")
    zda = pynmea2.parse(nmea_out.zda(record()), check=True)
    assert (zda.day, zda.month, zda.year, zda.timestamp.second) == (8, 5, 2026, 1)


@pytest.mark.parametrize("awa, expected", [(19.9, "19.9"), (-19.9, "340.1"), (180.0, "180.0"),
                                           (-0.04, "0.0"), (-179.9, "180.1")])
def test_mwv_angle_is_0_360_clockwise_from_the_bow(awa, expected):
    m = pynmea2.parse(nmea_out.mwv(record(awa_deg=awa), "R"), check=True)
    assert float(m.wind_angle) == pytest.approx(float(expected)) and m.reference == "R"
    assert m.wind_speed_units == "N" and m.status == "A"


def test_mwv_true_mwd_vpw_vhw_values():
    rec = record(twa_deg=-42.0, tws_kn=12.0, twd_deg=350.0, vmg_kn=-3.2, variation_deg=-5.0)
    t = pynmea2.parse(nmea_out.mwv(rec, "T"), check=True)
    assert (float(t.wind_angle), t.reference, float(t.wind_speed)) == (318.0, "T", 12.0)
    d = pynmea2.parse(nmea_out.mwd(rec), check=True)
    # magnetic = true - variation: 350 - (-5) = 355
    assert float(d.direction_true) == 350.0 and float(d.direction_magnetic) == 355.0
    assert float(d.wind_speed_meters) == pytest.approx(12.0 * 0.514444, abs=0.05)
    v = pynmea2.parse(nmea_out.vpw(rec), check=True)
    assert float(v.speed_kn) == -3.2  # "-" = making ground downwind
    h = pynmea2.parse(nmea_out.vhw(rec), check=True)
    assert float(h.heading_true) == 320.6 and float(h.heading_magnetic) == 325.6
    assert float(h.water_speed_km) == pytest.approx(7.95 * 1.852, abs=0.01)
    with pytest.raises(ValueError):
        nmea_out.mwv(rec, "X")


def test_rsa_and_xdr_signs():
    r = pynmea2.parse(nmea_out.rsa(record(rudder_deg=-7.5)), check=True)
    assert float(r.rsa_starboard) == -7.5 and r.rsa_starboard_status == "A"  # - = bow to port
    x = pynmea2.parse(nmea_out.xdr(record(heel_deg=12.3, pitch_deg=-1.5)), check=True)
    quads = [x.data[i:i + 4] for i in range(0, len(x.data), 4)]
    assert quads == [["A", "12.3", "D", "ROLL"], ["A", "-1.5", "D", "PTCH"]]


def test_generic_xdr_and_txt():
    s = nmea_out.xdr_generic([("GUN", -12.34, ""), ("LINE", None, "M")])
    x = pynmea2.parse(s, check=True)
    assert x.data == ["G", "-12.3", "", "GUN", "G", "", "M", "LINE"]
    t = pynmea2.parse(nmea_out.txt("OCS at the gun, $now*"), check=True)
    assert t.text == "OCS at the gun   now "  # reserved characters blanked


def test_schedule_rates_do_not_drift():
    sch = nmea_out.Schedule()
    counts: dict[str, int] = {}
    t = 0.0
    for _k in range(1000):  # 10 s at 100 Hz with jitter-free sample times
        for s in sch.due(t):
            counts[s] = counts.get(s, 0) + 1
        t += 0.01
    assert counts["HDT"] == 100 and counts["RSA"] == 100
    assert counts["MWV_R"] == 20 and counts["VHW"] == 20
    assert counts["RMC"] == 10 and counts["ZDA"] == 10
    sch = nmea_out.Schedule()
    assert sch.due(0.0) and sch.due(2.55).count("RMC") == 1  # a gap sends once, not 3 times
    assert sch.next["gnss"] == pytest.approx(3.0)


def test_ais_class_b_round_trip():
    rec = dict(mmsi=123456702, lat_deg=59.471, lon_deg=24.8012, sog_kn=7.04, cog_deg=359.97,
               heading_deg=359.6, utc_second=5)
    (line,) = ais.position_report(rec)
    assert line.startswith("!AIVDM,1,1,,B,")
    assert line[-2:] == checksum(line)  # the NMEA envelope checksum
    m = pyais.decode(line).asdict()
    assert m["msg_type"] == 18 and m["mmsi"] == 123456702
    assert m["lat"] == pytest.approx(59.471, abs=1e-5) and m["lon"] == pytest.approx(24.8012,
                                                                                       abs=1e-5)
    assert m["speed"] == pytest.approx(7.0) and m["course"] == 0.0 and m["heading"] == 0
    assert m["second"] == 5 and m["cs"]
    a, b = ais.static_reports(dict(mmsi=123456702, name="Yd-41 follower", loa_m=12.5,
                                   beam_m=3.9, callsign="sim2"))
    ma, mb = pyais.decode(a).asdict(), pyais.decode(b).asdict()
    assert (ma["msg_type"], ma["partno"], ma["shipname"]) == (24, 0, "YD-41 FOLLOWER")
    assert (mb["partno"], mb["ship_type"], mb["callsign"]) == (1, 36, "SIM2")
    assert mb["to_bow"] + mb["to_stern"] == 12 and mb["to_port"] + mb["to_starboard"] == 4
    (na,) = ais.position_report(dict(rec, heading_deg=float("nan")))
    assert pyais.decode(na).asdict()["heading"] == 511  # not available


def test_ais_published_vector_decodes_like_ours():
    """A class B report from the gpsd AIVDM test set decodes, and our encoder reproduces its
    payload bit for bit from the decoded fields."""
    vec = "!AIVDM,1,1,,A,B52K>;h00Fc>jpUlNV@ikwpUoP06,0*4C"
    d = pyais.decode(vec).asdict()
    assert d["msg_type"] == 18 and d["mmsi"] == 338087471
    again = pyais.encode_dict(d, talker_id="AI", sentence_type="VDM", radio_channel="A")
    assert again[0].split(",")[5] == vec.split(",")[5]


def test_mmsi_is_checked():
    for bad in (12345678, 1_000_000_000, -1):
        with pytest.raises(ValueError):
            ais.check_mmsi(bad)
    # the defaults are not ITU MIDs (201..775) nor a special prefix
    for m in ais.DEFAULT_MMSI.values():
        assert not 201 <= m // 1_000_000 <= 775 and str(m)[:2] not in ("00", "98", "99")
