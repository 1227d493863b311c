"""Import of NMEA 0183, CSV (column mapping), GPX: real excerpts and hostile inputs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.logs.imports import ImportSetupError, import_log
from yachtsim.logs.imports.csvlog import builtin_mappings, parse_mapping, read_csv
from yachtsim.logs.imports.nmea import read_nmea

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize(
    "name,fmt,min_samples",
    [
        ("tallinn-2024-05-08-excerpt.csv", "csv:tallinn", 300),
        ("tallinn-2024-05-15-excerpt.csv", "csv:tallinn", 40),
        ("tallinn-2023-09-27-excerpt.gpx", "gpx", 150),
        ("merrimac-excerpt.nmea", "nmea0183", 30),
    ],
)
def test_every_shipped_excerpt_imports_with_a_report(name, fmt, min_samples):
    track, rep = import_log(DATA / name)
    assert rep.format == fmt
    assert rep.samples == len(track) >= min_samples
    assert np.all(np.diff(track.t_s) > 0)
    assert np.isfinite(track.lat_deg).sum() > 0.9 * len(track)
    d = rep.to_dict()
    assert set(d) >= {"samples", "skipped", "duplicates", "unsorted", "gaps", "rates_hz"}


@pytest.mark.parametrize("name,n", [("tallinn-2024-05-08-race.csv", 939),
                                    ("tallinn-2024-05-15-race.csv", 1005)])
def test_full_race_logs_import(name, n):
    """The two whole race logs shipped in tests/data (the real data the manoeuvre counts
    are made on): every row is a sample; the 05-15 log's boat-speed column ("speed") is
    read by the built-in mapping, the 05-08 log has none and says nothing about it."""
    track, rep = import_log(DATA / name)
    assert rep.samples == len(track) == n
    assert track.has("stw_mps") == ("05-15" in name)
    assert not any("speed" in w for w in rep.warnings)


def test_tallinn_csv_values_signs_and_units():
    track, rep = import_log(DATA / "tallinn-2024-05-08-excerpt.csv")
    # first row: 2024-05-08 15:38:37 UTC, sog 5.985 kn, cog 249.6, awa 30 with tack = +1
    assert track.epoch_s == pytest.approx(1715182717.0)
    assert track.sog_mps[0] == pytest.approx(5.985338956054664 * 1852 / 3600)
    assert math.degrees(track.cog_rad[0]) == pytest.approx(249.61141291565445)
    assert math.degrees(track.awa_rad[0]) == pytest.approx(30.0)  # starboard: positive
    # a port-tack row (tack = -1) has a negative AWA
    assert (track.awa_rad < 0).any()
    assert rep.empty_fields["hdg"] > 0  # real empty heading fields are counted


def test_tallinn_0515_excerpt_reports_gaps_empty_and_out_of_range():
    track, rep = import_log(DATA / "tallinn-2024-05-15-excerpt.csv")
    assert len(rep.gaps) >= 2  # the excerpt is three separate pieces of the race
    assert rep.empty_fields["twa"] >= 1
    assert sum(v for k, v in rep.invalid_fields.items() if k.startswith("sog")) == 8
    assert np.nanmax(track.sog_mps) < 40


def test_merrimac_nmea_contents():
    track, rep = read_nmea(DATA / "merrimac-excerpt.nmea")
    assert rep.skipped["AIS/encapsulated (not own-boat data)"] > 100
    assert any(k.startswith("unsupported sentence") for k in rep.skipped)
    # $GPRMC,195719,A,5310.8115,N,00525.7025,E,...,160414: 2014-04-16 19:57:19 UTC
    assert track.epoch_s == pytest.approx(1397678239.0)
    assert track.lat_deg[0] == pytest.approx(53 + 10.8115 / 60)
    assert track.lon_deg[0] == pytest.approx(5 + 25.7025 / 60)
    # $WIMWV,297.6,R,5.6,N: wind 62.4 deg on the port bow -> AWA -62.4 deg
    assert math.degrees(track.awa_rad[0]) == pytest.approx(-62.4, abs=0.5)
    # $SDHDG,181.7,,,0.6,E: magnetic 181.7 + variation 0.6 E -> true 182.3
    assert math.degrees(track.hdg_rad[0]) == pytest.approx(182.3, abs=0.2)
    # XDR heel 0.5 deg read although the sentence has a misaligned first field
    assert math.degrees(np.nanmedian(track.heel_rad)) == pytest.approx(0.5)
    assert rep.invalid_fields["XDR TRIM: bad value"] > 0  # "-1.-3" is not a number


def _cs(body: str) -> str:
    x = 0
    for ch in body:
        x ^= ord(ch)
    return f"${body}*{x:02X}"


def test_nmea_hostile_input_never_crashes(tmp_path):
    lines = [
        "garbage line",
        "",
        _cs("GPVHW,10.0,T,,M,5.0,N,,K"),  # before any time: counted
        _cs("GPRMC,120000,A,5928.00,N,02448.00,E,6.0,45.0,080524,,"),
        _cs("GPRMC,120000,A,5928.00,N,02448.00,E,6.0,45.0,080524,,"),  # same time: one sample
        "$GPRMC,120001,A,5928.01,N,02448.01,E,6.0,45.0,080524,,*00",  # bad checksum
        _cs("GPRMC,120002,A,59XX.01,N,02448.01,E,6.0,45.0,080524,,"),  # malformed field
        _cs("GPRMC,120003,V,,,,,,,080524,,"),  # void fix
        _cs("IIMWV,45.0,R,12.0,N,A"),
        _cs("IIMWV,400.0,T,,N,V"),  # status V
        _cs("IIVWT,40.0,L,9.0,N,,,,"),  # true wind 40 deg from port
        _cs("GPGGA,120005,5928.02,N,02448.02,E,1,08,1.0,0,M,,M,,"),
        _cs("IIHDT,50.0,T"),
        _cs("IIXDR,A,-12.0,D,ROLL,A,2.0,D,PTCH"),
        _cs("IIRSA,-5.0,A,,V"),
        _cs("GPGGA,115959,5928.03,N,02448.03,E,1,08,1.0,0,M,,M,,"),  # earlier: unsorted
        _cs("GPZDA,120010,08,05,2024,00,00"),
        "$GPGSV,1,1,00*79",
        "\\s:signalk*0A\\" + _cs("IIHDM,10.0,M"),  # tag block prefix
        _cs("IIVPW,5.0,N,,M"),
        _cs("IIMWD,,T,,M,,N,,M"),  # all empty
    ]
    p = tmp_path / "x.nmea"
    p.write_text("\n".join(lines) + "\n")
    track, rep = import_log(p)
    assert rep.skipped["bad checksum"] == 1
    assert rep.skipped["malformed RMC"] == 1
    assert rep.skipped["RMC: fix not valid (status V)"] == 1
    assert rep.skipped["MWV: data not valid (status V)"] == 1
    assert rep.skipped["data before the first time stamp"] == 1
    assert rep.skipped["malformed: not an NMEA sentence"] == 1
    assert rep.unsorted == 1
    assert np.all(np.diff(track.t_s) > 0)
    assert track.epoch_s == pytest.approx(1715169599.0)  # 2024-05-08 11:59:59
    i = int(np.flatnonzero(np.isfinite(track.twa_rad))[0])
    assert math.degrees(track.twa_rad[i]) == pytest.approx(-40.0)
    assert np.nanmin(np.degrees(track.heel_rad)) == pytest.approx(-12.0)
    assert np.nanmin(np.degrees(track.rudder_rad)) == pytest.approx(-5.0)
    assert np.nanmax(np.degrees(track.pitch_rad)) == pytest.approx(2.0)


def test_nmea_day_rollover_and_no_date(tmp_path):
    p = tmp_path / "r.nmea"
    p.write_text("\n".join([
        _cs("GPGGA,235959,5928.00,N,02448.00,E,1,08,1.0,0,M,,M,,"),
        _cs("GPGGA,000001,5928.00,N,02448.00,E,1,08,1.0,0,M,,M,,"),
    ]) + "\n")
    with pytest.raises(ImportSetupError, match="no date in the log.*--date YYYY-MM-DD"):
        read_nmea(p)
    track, rep = read_nmea(p, date=(2024, 5, 8))
    assert track.t_s.tolist() == [0.0, 2.0]
    assert track.epoch_s == 1715212799.0  # 2024-05-08T23:59:59Z, then past midnight


def test_csv_unsorted_duplicates_bad_rows_and_user_mapping(tmp_path):
    mapping = tmp_path / "m.toml"
    mapping.write_text(
        'name = "mine"\ndelimiter = ";"\n[time]\ncolumn = "t"\nformat = "epoch_s"\n'
        '[channels.lat]\ncolumn = "la"\n[channels.lon]\ncolumn = "lo"\n'
        '[channels.stw]\ncolumn = "bsp"\nunit = "mps"\n'
        '[channels.heel]\ncolumn = "heel"\nunit = "deg"\nscale = -1\n'
    )
    csvp = tmp_path / "log.csv"
    csvp.write_text(
        "t;la;lo;bsp;heel\n"
        "1700000100;59.0;24.0;3.0;10\n"
        "1700000102;59.0;24.0;;5\n"  # empty field
        "1700000101;59.0;24.0;3.2;x\n"  # unsorted, bad number
        "1700000101;59.0;24.0;3.3;7\n"  # duplicate time
        "nan;59;24;1;1\n"  # bad time
        "1700000103;59.0\n"  # wrong field count
        "\n"
    )
    track, rep = import_log(csvp, mapping=mapping)
    assert rep.format == "csv:mine"
    assert track.t_s.tolist() == [0.0, 1.0, 2.0]
    assert rep.unsorted == 1 and rep.duplicates == 1
    assert rep.empty_fields["bsp"] == 1
    assert rep.invalid_fields["heel: not a number"] == 1
    assert rep.skipped["unreadable time"] == 1 and rep.skipped["wrong number of fields"] == 1
    # duplicate merge keeps the first finite value per channel: stw 3.2, heel from the 2nd row
    assert track.stw_mps[1] == pytest.approx(3.2)
    assert math.degrees(track.heel_rad[1]) == pytest.approx(-7.0)
    assert math.isnan(track.stw_mps[2])


def test_broken_mapping_is_a_user_error_with_one_line_per_problem():
    with pytest.raises(ImportSetupError) as ei:
        parse_mapping('[channels.speed]\ncolumn = "x"\n[channels.hdg]\ncolumn="h"\nunit="grad"\n',
                      "bad.toml")
    assert len(ei.value.problems) == 3  # no time column, unknown channel, bad unit
    assert all(p.startswith("bad.toml: ") for p in ei.value.problems)


def test_builtin_tallinn_mapping_is_package_data():
    m = builtin_mappings()["tallinn"]
    assert m.time_column == "time"
    assert {c.channel for c in m.channels} >= {"lat_deg", "awa_rad", "twd_rad"}


def test_unknown_csv_header_asks_for_a_mapping(tmp_path):
    p = tmp_path / "u.csv"
    p.write_text("a,b\n1,2\n")
    with pytest.raises(ImportSetupError, match="--mapping"):
        read_csv(p)


def test_gpx_skips_bad_points(tmp_path):
    p = tmp_path / "t.gpx"
    p.write_text(
        '<?xml version="1.0"?><gpx xmlns="http://www.topografix.com/GPX/1/1"><trk><trkseg>'
        '<trkpt lat="59.1" lon="24.1"><time>2023-09-27T14:31:56Z</time></trkpt>'
        '<trkpt lat="59.2" lon="24.2"></trkpt>'
        '<trkpt lat="x" lon="24.2"><time>2023-09-27T14:31:57Z</time></trkpt>'
        '<trkpt lat="59.3" lon="24.3"><time>2023-09-27T14:31:58.500Z</time></trkpt>'
        "</trkseg></trk></gpx>"
    )
    track, rep = import_log(p)
    assert len(track) == 2 and track.t_s[-1] == pytest.approx(2.5)
    assert rep.skipped["point without a readable time"] == 1 and rep.skipped["bad lat/lon"] == 1
    broken = tmp_path / "b.gpx"
    broken.write_text("<gpx><trk>")
    track, rep = import_log(broken)
    assert len(track) == 0 and rep.skipped["file is not well-formed XML"] == 1


# ------------------------------------------------------------------ issue 15 / issue 21
def _write_csv(tmp_path, rows, name="log.csv", bom=False, header="time,lat,lon,sog"):
    p = tmp_path / name
    text = header + "\n" + "\n".join(rows) + "\n"
    p.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    return p


_MAP = ('name = "m"\n[time]\ncolumn = "time"\n[channels.lat]\ncolumn = "lat"\n'
        '[channels.lon]\ncolumn = "lon"\n[channels.sog]\ncolumn = "sog"\n')


def test_csv_with_a_byte_order_mark_reads_with_its_mapping(tmp_path):
    m = tmp_path / "m.toml"
    m.write_bytes(b"\xef\xbb\xbf" + _MAP.encode())  # an editor's BOM in the mapping too
    p = _write_csv(tmp_path, [f"2024-05-08T15:38:{s:02d}Z,59.47,24.80,5" for s in range(10)],
                   bom=True)
    track, rep = import_log(p, mapping=m)
    assert len(track) == 10 and rep.warnings == []


def test_clock_step_back_is_caught_not_merged(tmp_path):
    """A clock that steps back 120 s (a GPS re-sync) would interleave two stretches of the
    track, 633 kn between neighbours. With the positions running on across the step (the
    clock jumped, the boat did not) the later rows move later; when the rows after the step
    are somewhere else (two logs joined), the overlapping rows are dropped."""
    m = tmp_path / "m.toml"
    m.write_text(_MAP.replace('column = "time"', 'column = "time"\nformat = "epoch_s"'))

    def log(jump_deg: float):
        rows = []
        for k in range(300):
            t = k if k < 150 else k - 120  # at row 150 the clock goes back 120 s
            lat = 59.47 + k * 2e-5 + (jump_deg if k >= 150 else 0.0)
            rows.append(f"{1715182717 + t},{lat:.6f},24.80,5")
        return import_log(_write_csv(tmp_path, rows), mapping=m)

    for jump, kept in ((0.0, 300), (0.05, 180)):
        track, rep = log(jump)
        assert any("steps back 119 s" in w for w in rep.warnings)  # from the last stamp
        assert len(track) == kept and np.all(np.diff(track.t_s) > 0)
        n = (track.lat_deg - track.lat_deg[0]) * 111e3
        speed_kn = np.abs(np.diff(n)) / np.diff(track.t_s) / KN_
        if jump == 0.0:
            assert speed_kn.max() < 10  # 2.2 m a second throughout
            assert any("moved 120 s later" in w for w in rep.warnings)
        else:
            assert rep.skipped["clock step back (rows overlapping earlier times)"] == 120


KN_ = 1852 / 3600


@pytest.mark.parametrize("year", ["0001", "9999"])
def test_times_in_year_1_or_9999_are_one_clean_error(tmp_path, capsys, year):
    from yachtsim.cli.main import main

    m = tmp_path / "m.toml"
    m.write_text(_MAP)
    p = _write_csv(tmp_path, [f"{year}-05-08T15:38:{s:02d}+03:00,59.47,24.80,5"
                              for s in range(5)])
    track, rep = import_log(p, mapping=m)
    assert len(track) == 0 and rep.skipped["time outside 1980-01-06 to 2100-01-01 UTC"] == 5
    assert main(["replay", str(p), "--mapping", str(m)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "0 usable samples" in err and "Traceback" not in err
    assert "time outside 1980-01-06 to 2100-01-01 UTC" in err
    g = tmp_path / "t.gpx"
    g.write_text('<gpx><trk><trkseg>' + "".join(
        f'<trkpt lat="59.47" lon="24.8"><time>{year}-01-01T00:00:{s:02d}Z</time></trkpt>'
        for s in range(5)) + '</trkseg></trk></gpx>')
    assert main(["replay", str(g)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "usable samples" in err


def test_csv_with_a_5_mb_field_is_one_clean_error(tmp_path, capsys):
    from yachtsim.cli.main import main

    p = tmp_path / "big.csv"
    p.write_text("time,lat,lng,sog,cog,awa,aws,tack\n2024-05-08 15:38:37+00:00,59.4,24.8,"
                 + "9" * 5_000_000 + ",1,1,1,1\n")
    with pytest.raises(ImportSetupError, match="line 2: field larger than field limit"):
        import_log(p)
    assert main(["replay", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "field larger" in err


def test_special_and_oversized_files_are_refused(tmp_path, monkeypatch):
    import os

    fifo = tmp_path / "pipe.nmea"
    os.mkfifo(fifo)
    with pytest.raises(ImportSetupError, match="is a FIFO"):
        import_log(fifo)  # would block for ever
    with pytest.raises(ImportSetupError, match="is a folder"):
        import_log(tmp_path)
    with pytest.raises(ImportSetupError, match="is a device"):
        import_log("/dev/zero")  # would never end
    with pytest.raises(ImportSetupError, match="no such log"):
        import_log(tmp_path / "missing.csv")
    with pytest.raises(ImportSetupError, match="is a device"):
        import_log(DATA / "tallinn-2024-05-08-excerpt.csv", mapping="/dev/zero")
    from yachtsim import files

    monkeypatch.setitem(files.CAPS, "log", 100)
    big = tmp_path / "big.nmea"
    big.write_text("x" * 200)
    with pytest.raises(ImportSetupError, match=r"200 bytes, larger than the 100 bytes"):
        import_log(big)


def test_nmea_zda_mda_rpm_and_date(tmp_path):
    lines = [
        _cs("GPZDA,120000,,,,,"),  # a time without a date: used for the clock, not malformed
        _cs("GPGGA,120000,5928.00,N,02448.00,E,1,08,1.0,0,M,,M,,"),
        _cs("WIMDA,29.9,I,1.01,B,12.0,C,,,,,,,290.0,T,285.0,M,11.5,N,5.9,M"),
        _cs("ERRPM,E,1,2200.0,,A"),
        _cs("IIXDR,T,1800,R,ENGINE#0"),
        _cs("GPGGA,120001,5928.00,N,02448.00,E,1,08,1.0,0,M,,M,,"),
    ]
    p = tmp_path / "x.nmea"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ImportSetupError, match="no date in the log"):
        read_nmea(p)
    track, rep = read_nmea(p, date=(2024, 5, 8))
    assert not any("ZDA" in k for k in rep.skipped) and not any("ZDA" in k for k in
                                                                 rep.invalid_fields)
    assert track.epoch_s == 1715169600.0  # 2024-05-08T12:00:00Z
    assert math.degrees(track.twd_rad[0]) == pytest.approx(290.0)
    assert track.tws_mps[0] == pytest.approx(11.5 * KN_)
    assert track.engine_rpm[0] == pytest.approx(2000.0)  # RPM 2200 and XDR 1800, averaged
    p.write_text("\n".join([_cs("GPZDA,120000,08,05,2014,,")] + lines[1:]) + "\n")
    track, rep = read_nmea(p, date=(2024, 5, 8))  # a GPS week rollover: the log says 2014
    assert track.epoch_s == 1715169600.0
    assert any("replaces the log's own date 2014-05-08" in w for w in rep.warnings)


def test_mapping_time_offset_and_optional_keys(tmp_path):
    m = tmp_path / "m.toml"
    m.write_text(_MAP + '[channels.awa]\ncolumn = "awa"\ntime_offset_s = 37\n'
                 '[channels.stw]\ncolumn = "bsp"\noptional = true\n')
    rows = [f"{1715182717 + s},59.47,24.80,5,{s}" for s in range(100)]
    p = _write_csv(tmp_path, rows, header="time,lat,lon,sog,awa")
    m2 = tmp_path / "m2.toml"
    m2.write_text(m.read_text().replace('column = "time"', 'column = "time"\nformat = "epoch_s"'))
    track, rep = import_log(p, mapping=m2)
    # what the AWA column logged at t happened at t + 37: at t = 50 it shows row 13's value
    assert math.degrees(track.awa_rad[50]) == pytest.approx(13.0)
    assert np.isnan(track.awa_rad[:37]).all()
    assert not any("bsp" in w for w in rep.warnings)  # optional: no warning
    assert any("time offsets applied: awa_rad +37 s" in w for w in rep.warnings)
    bad = tmp_path / "bad.toml"
    bad.write_text(_MAP + '[channels.awa]\ncolumn = "awa"\ntime_offset_s = 1e9\n')
    with pytest.raises(ImportSetupError, match="time_offset_s = 1e.09: allowed -3600 to 3600"):
        import_log(p, mapping=bad)


def test_apply_time_offsets_moves_one_clock_group():
    from yachtsim.logs.imports import apply_time_offsets, offset_channels
    from yachtsim.sim.estimation.synthetic import kinematic_track

    track, _ = kinematic_track(seed=1, noise=False)
    moved = apply_time_offsets(track, {"wind": 10.0})
    assert np.allclose(moved.awa_rad[20:], track.awa_rad[10:-10])
    assert np.allclose(moved.aws_mps[20:], track.aws_mps[10:-10])
    assert np.array_equal(moved.cog_rad, track.cog_rad)  # the GPS stays
    assert offset_channels("wind") == ("awa_rad", "aws_mps", "twa_rad", "tws_mps", "twd_rad")
    assert offset_channels("hdg") == ("hdg_rad",)
    with pytest.raises(KeyError):
        offset_channels("banana")


def test_expedition_log_sparse_and_dense(tmp_path):
    """Expedition's own log: a "!Boat,Utc,..." header naming the channels, then sparse rows
    (boat, Utc as days since 1899-12-30, then channel-number / value pairs, Utc = 0)."""
    head = "!Boat,Utc,Bsp,Awa,Aws,Twa,Tws,Twd,Hdg,Heel,Lat,Lon,Cog,Sog,Depth"
    utc0 = 45420.65  # 2024-05-08 15:36:00 UTC
    rows = []
    for k in range(30):
        u = utc0 + k / 86400.0
        rows.append(f"0,{u:.8f},1,6.5,2,-30.0,3,14.2,7,315.0,8,-18.0,9,59.47,10,24.80,"
                    f"11,{310 + k * 0.1:.1f},12,6.8,13,12.3")
    p = tmp_path / "exp.csv"
    p.write_text(head + "\n!v11.3.4\n" + "\n".join(rows) + "\n")
    track, rep = import_log(p)
    assert rep.format == "expedition" and len(track) == 30
    assert track.epoch_s == pytest.approx(1715182560.0, abs=0.01)
    assert track.stw_mps[0] == pytest.approx(6.5 * KN_)
    assert math.degrees(track.awa_rad[0]) == pytest.approx(-30.0)
    assert math.degrees(track.heel_rad[0]) == pytest.approx(-18.0)
    assert track.lat_deg[0] == pytest.approx(59.47) and math.degrees(track.cog_rad[5]) == \
        pytest.approx(310.5)
    assert rep.skipped["comment/version line (!...)"] == 1
    assert any("Depth" in w for w in rep.warnings)
    # a dense export of the same: one value per header column
    dense = "Boat,Utc,Bsp,Awa,Lat,Lon\n" + "\n".join(
        f"0,{utc0 + k / 86400:.8f},6.0,25.0,59.47,24.8" for k in range(5))
    p.write_text(dense + "\n")
    track, rep = import_log(p)
    assert rep.format == "expedition" and len(track) == 5
    assert math.degrees(track.awa_rad[0]) == pytest.approx(25.0)


def _can(pgn: int, src: int, data: bytes, prio: int = 2) -> str:
    pf = (pgn >> 8) & 0xFF
    ps = pgn & 0xFF if pf >= 240 else 0xFF
    can_id = (prio << 26) | ((pgn >> 16) & 1) << 24 | pf << 16 | ps << 8 | src
    return f"{can_id:08X}#{data.hex().upper()}"


def _i(v: float, n: int, signed: bool) -> bytes:
    return int(round(v)).to_bytes(n, "little", signed=signed)


def test_nmea2000_candump_and_actisense(tmp_path):
    """Frames built from known values: position rapid, COG/SOG, heading, boat speed,
    apparent wind, attitude, rudder, engine; a fast-packet GNSS position (129029)."""
    t0 = 1715182717.0
    lat, lon = 59.47, 24.80
    lines = []
    for k in range(20):
        t = t0 + k * 0.5
        frames = [
            (129025, _i(lat * 1e7, 4, True) + _i((lon + k * 1e-5) * 1e7, 4, True)),
            (129026, bytes([0, 0xFC]) + _i(math.radians(45) * 1e4, 2, False)
             + _i(3.1 * 100, 2, False) + b"\xff\xff"),
            (127250, bytes([0]) + _i(math.radians(40) * 1e4, 2, False) + b"\xff\x7f\xff\x7f"
             + bytes([0xFC])),
            (128259, bytes([0]) + _i(3.0 * 100, 2, False) + b"\xff\xff\xff\xff\xff"),
            (130306, bytes([0]) + _i(7.0 * 100, 2, False)
             + _i((2 * math.pi - math.radians(30)) * 1e4, 2, False) + bytes([0xFA, 0xFF, 0xFF])),
            (127257, bytes([0]) + b"\xff\x7f" + _i(math.radians(2) * 1e4, 2, True)
             + _i(math.radians(-15) * 1e4, 2, True) + b"\xff"),
            (127245, bytes([0, 0xFF]) + b"\xff\x7f" + _i(math.radians(-3) * 1e4, 2, True)
             + b"\xff\xff"),
            (127488, bytes([0]) + _i(1500 / 0.25, 2, False) + b"\xff\xff\xff\xff\xff"),
        ]
        for pgn, data in frames:
            lines.append(f"({t:.6f}) can0 {_can(pgn, 35, data)}")
    p = tmp_path / "cap.log"
    p.write_text("\n".join(lines) + "\n")
    track, rep = import_log(p)
    assert rep.format == "nmea2000:candump" and len(track) == 10  # 1 s samples
    assert track.lat_deg[0] == pytest.approx(lat, abs=1e-7)
    assert math.degrees(track.cog_rad[0]) == pytest.approx(45.0, abs=0.01)
    assert track.sog_mps[0] == pytest.approx(3.1) and track.stw_mps[0] == pytest.approx(3.0)
    assert math.degrees(track.hdg_rad[0]) == pytest.approx(40.0, abs=0.01)
    assert math.degrees(track.awa_rad[0]) == pytest.approx(-30.0, abs=0.01)
    assert track.aws_mps[0] == pytest.approx(7.0)
    assert math.degrees(track.heel_rad[0]) == pytest.approx(-15.0, abs=0.01)
    assert math.degrees(track.pitch_rad[0]) == pytest.approx(2.0, abs=0.01)
    assert math.degrees(track.rudder_rad[0]) == pytest.approx(-3.0, abs=0.01)
    assert track.engine_rpm[0] == pytest.approx(1500.0)
    # fast packet 129029 with relative candump times: its date and time anchor the clock
    days, tod = 19851, 15 * 3600 + 38 * 60 + 37  # 2024-05-08T15:38:37Z
    payload = (bytes([1]) + _i(days, 2, False) + _i(tod * 1e4, 4, False)
               + _i(lat * 1e16, 8, True) + _i(lon * 1e16, 8, True) + bytes(20))
    payload = payload[:43]
    frames = [bytes([0x40, 43]) + payload[:6]]
    rest = payload[6:]
    for i in range(0, len(rest), 7):
        frames.append(bytes([0x40 | (i // 7 + 1)]) + rest[i:i + 7].ljust(7, b"\xff"))
    lines = [f"({1.0 + 0.01 * i:.6f}) can0 {_can(129029, 7, f, 3)}" for i, f in
             enumerate(frames)]
    p.write_text("\n".join(lines) + "\n")
    track, rep = import_log(p)
    assert track.lat_deg[0] == pytest.approx(lat, abs=1e-9)
    assert track.epoch_s == pytest.approx(1715182717.0, abs=1.0)
    # Actisense / canboat text: time, priority, PGN, source, destination, length, bytes
    data = _i(lat * 1e7, 4, True) + _i(lon * 1e7, 4, True)
    txt = "\n".join(f"2024-05-08-15:38:{37 + k:02d}.000,2,129025,1,255,8,"
                    + ",".join(f"{b:02x}" for b in data) for k in range(3))
    q = tmp_path / "acti.n2k"
    q.write_text(txt + "\n")
    track, rep = import_log(q)
    assert rep.format == "nmea2000:actisense" and len(track) == 3
    assert track.epoch_s == pytest.approx(1715182717.5)
    # a relative capture with no time message needs --date
    p.write_text(f"(1.000000) can0 {_can(129025, 35, data)}\n")
    with pytest.raises(ImportSetupError, match="--date"):
        import_log(p)
