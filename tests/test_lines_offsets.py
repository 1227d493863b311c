"""ORC offsets files (Appendix A.2): parser, writer, round trip, malformed-file messages."""

from __future__ import annotations

import numpy as np
import pytest
from yachtsim.forces.errors import UserError
from yachtsim.forces.lines.offsets import (
    FT100,
    OffsetsFile,
    Station,
    format_offsets,
    parse_offsets,
    read_offsets,
)

GOOD = """ 12:00:00,  01/02/21,   12,   1,   TEST,                   CLASS,10221
    1000,   1000,      0,      0
    9000,   9000,     25,     25
       2,  10000,      0,      0
      1000,  3,  3,  1,   1
      -500,         0,  0
         0,       800,  0
       900,      1000,  1
      9000,  5,  3,  2,   2
     -1500,         0,  0
     -1200,        60,  0
      -600,      -200,  9
      -300,         0,  0
       700,       900,  1
"""


def _two_station_file(**kw: object) -> OffsetsFile:
    st = [Station(x_m=1.0, side=3, code=1, z_m=np.array([-0.5, 0.0, 0.9]),
                  y_m=np.array([0.0, 0.8, 1.0]), ptc=np.array([0, 0, 1])),
          Station(x_m=9.0, side=3, code=2, z_m=np.array([-0.3, 0.0, 0.7]),
                  y_m=np.array([0.0, 0.85, 0.9]), ptc=np.array([0, 0, 1]))]
    return OffsetsFile(stations=tuple(st), loa_m=10.0, **kw)  # type: ignore[arg-type]


def test_parse_metric_file() -> None:
    off = parse_offsets(GOOD, "good.off")
    assert off.units == "mm" and not off.us_variant
    assert len(off.stations) == 2
    s0, s1 = off.stations
    assert s0.x_m == pytest.approx(1.0) and s0.code == 1 and s0.side == 3
    np.testing.assert_allclose(s0.z_m, [-0.5, 0.0, 0.9])
    np.testing.assert_allclose(s0.y_m, [0.0, 0.8, 1.0])
    assert list(s1.ptc) == [0, 0, 9, 0, 1]  # a trailing-edge poke-through kept as read
    assert off.loa_m == pytest.approx(10.0)
    assert off.line3[2] == pytest.approx(0.025)  # FAPV correction, metres
    xf, xa, cf, ca = off.freeboard_stations()
    assert (xf, xa) == (pytest.approx(1.0), pytest.approx(9.0))
    assert ca == pytest.approx(0.025)


def test_imperial_by_machine_code_and_us_variant() -> None:
    imp = GOOD.replace("   12,   1,", "   12,   0,", 1)
    off = parse_offsets(imp, "imp.off")
    assert off.units == "ft100"
    # X = 1000 hundredths of feet = 10 ft = 3.048 m
    assert off.stations[0].x_m == pytest.approx(1000 * FT100)
    lines = GOOD.splitlines()
    lines[1] = "   -99,   1200,   9000,      4"
    lines[2] = "   500,      2,      0,      0"
    us = parse_offsets("\n".join(lines), "us.off")
    assert us.us_variant and us.units == "ft100"
    assert us.line2 == (-99.0, 1200.0, 9000.0, 4.0)  # raw IOR fields kept


def test_double_rudder_line() -> None:
    text = GOOD + "600, 9500, 1200, 400, 250, 48, 30, 8.0\n"
    off = parse_offsets(text, "dr.off")
    d = off.double_rudder
    assert d is not None
    assert d.y_offset_m == pytest.approx(0.6) and d.span_m == pytest.approx(1.2)
    assert d.angle_deg == pytest.approx(8.0)
    again = parse_offsets(format_offsets(off), "dr2.off")
    assert again.double_rudder == d


def test_writer_parser_round_trip_metric_and_imperial(tmp_path) -> None:
    off = parse_offsets(GOOD, "good.off")
    text = format_offsets(off)
    assert format_offsets(parse_offsets(text, "a")) == text  # fixed point
    # columns of Appendix A.2: X in 1-10, NPT 12-14, SID 16-18, SCD 20-22
    st_line = text.splitlines()[4]
    assert st_line[:10].strip() == "1000" and st_line[11:14].strip() == "3"
    assert st_line[15:18].strip() == "3" and st_line[19:22].strip() == "1"
    pt_line = text.splitlines()[5]
    assert pt_line[:10].strip() == "-500" and pt_line[22:25].strip() == "0"
    back = parse_offsets(text, "b")
    for a, b in zip(off.stations, back.stations, strict=True):
        np.testing.assert_allclose(a.z_m, b.z_m, atol=5e-4)
        np.testing.assert_allclose(a.y_m, b.y_m, atol=5e-4)
        assert list(a.ptc) == list(b.ptc)
    imp = format_offsets(off, units="ft100")
    back_i = parse_offsets(imp, "i")
    assert back_i.units == "ft100"
    for a, b in zip(off.stations, back_i.stations, strict=True):
        np.testing.assert_allclose(a.z_m, b.z_m, atol=0.5 * FT100 + 1e-9)
    p = tmp_path / "x.off"
    p.write_text(text)
    with pytest.raises(UserError, match="at least 5 stations"):  # two stations are no hull
        read_offsets(p)


def test_writer_of_in_memory_hull_rounds_to_mm() -> None:
    off = _two_station_file()
    back = parse_offsets(format_offsets(off), "m")
    np.testing.assert_allclose(back.stations[1].y_m, [0.0, 0.85, 0.9], atol=5e-4)


def _replace_line(n: int, new: str) -> str:
    lines = GOOD.splitlines()
    lines[n - 1] = new
    return "\n".join(lines) + "\n"


MALFORMED = [
    ("", "bad.off:1: expected header line 1"),
    (" 12:00:00, 01/02/21\n", "bad.off:1: expected header line 1 with at least 4"),
    (_replace_line(1, " 12:00:00, 01/02/21, 12, X1, T"), "bad.off:1: expected a number for MACH"),
    (_replace_line(2, "  1000, 1000, 0"), "bad.off:2: expected header line 2: 4 numbers"),
    (_replace_line(4, "  2.5, 10000, 0, 0"), "bad.off:4: expected NST"),
    (_replace_line(4, "  0, 10000, 0, 0"), "bad.off:4: expected NST"),
    (_replace_line(5, "  1000, three, 3, 1"), "bad.off:5: expected station 1 of 2: header"),
    (_replace_line(5, "  -10, 3, 3, 1"), "bad.off:5: expected station 1: X >= 0"),
    (_replace_line(5, "  1000, 3, 7, 1"), "bad.off:5: expected station 1: SID"),
    (_replace_line(5, "  1000, 3, 3, 9"), "bad.off:5: expected station 1: SCD"),
    (_replace_line(6, "  -500, 0, 17"), "bad.off:6: expected station 1 (line 5): point 1 of 3"),
    (_replace_line(7, "  0"), "bad.off:7: expected station 1 (line 5): point 2 of 3"),
    (_replace_line(9, "       900,  5,  3,  2,   2"), "bad.off:9: expected station 2: X not "
     "less than the previous"),
    (_replace_line(9, "      9000,  9,  3,  2,   2"), "bad.off:15: expected station 2 (line 9): "
     "point 6 of 9 'Z, Y, PTC', got the end of the file"),
    (GOOD + "1, 2, 3\n", "bad.off:15: expected the end of the file or one double-rudder line"),
    (GOOD + "1,2,3,4,5,6,7,8\n1,2,3,4,5,6,7,8\n", "bad.off:16: expected the end of the file"),
]


@pytest.mark.parametrize(("text", "message"), MALFORMED)
def test_malformed_files_name_file_line_and_expectation(text: str, message: str) -> None:
    with pytest.raises(UserError) as exc:
        parse_offsets(text, "bad.off")
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(message), msg


def test_missing_file_is_a_user_error(tmp_path) -> None:
    with pytest.raises(UserError, match="no such offsets file"):
        read_offsets(tmp_path / "none.off")
