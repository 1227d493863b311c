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
SHARED = Path("/work/shared/data")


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


@pytest.mark.parametrize(
    "rel",
    ["tracks/tallinn-2024-05-08-race.csv", "tracks/tallinn-2024-05-15-race.csv",
     "tracks/tallinn-2023-09-27-race.gpx", "nmea/signalk-gofree-merrimac.nmea.log"],
)
def test_full_shared_logs_import(rel):
    p = SHARED / rel
    if not p.exists():
        pytest.skip("shared data folder not present")
    track, rep = import_log(p)
    assert rep.samples > 100 and len(track) == rep.samples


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
    track, rep = read_nmea(p)
    assert track.t_s.tolist() == [0.0, 2.0]
    assert any("no date" in w for w in rep.warnings)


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
        "100;59.0;24.0;3.0;10\n"
        "102;59.0;24.0;;5\n"  # empty field
        "101;59.0;24.0;3.2;x\n"  # unsorted, bad number
        "101;59.0;24.0;3.3;7\n"  # duplicate time
        "nan;59;24;1;1\n"  # bad time
        "103;59.0\n"  # wrong field count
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
