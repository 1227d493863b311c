"""The one polar reader (vpp.polar_io.read_polar): our formats round trip, third-party
tables and speed guides read, and every malformed file is one clear line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.errors import UserError
from yachtsim.vpp.exports import csv_text, expedition_text, pol_text
from yachtsim.vpp.polar_io import polar_from_table, read_polar, vmg_optima

TWS = np.array([6.0, 10.0])
TWA = np.array([40.0, 60.0, 90.0, 120.0, 150.0, 180.0])
SPEED = np.array([[4.8, 5.9, 6.3, 6.0, 4.9, 4.1], [6.2, 7.3, 7.7, 7.9, 6.9, 6.0]])


def _polar():
    return polar_from_table(TWS, TWA, {"speed_kn": SPEED}, boat="test")


@pytest.mark.parametrize("name,fmt", [("p.csv", csv_text), ("p.pol", pol_text),
                                      ("p.exp.txt", expedition_text)])
def test_our_formats_round_trip(tmp_path, name, fmt):
    path = tmp_path / name
    path.write_text(fmt(_polar()))
    q = read_polar(path)
    np.testing.assert_array_equal(q.tws_kn, TWS)
    cols = np.isin(q.twa_deg, TWA)
    np.testing.assert_allclose(q.speed_kn[:, cols], SPEED, atol=0.005)


def test_json_round_trip(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(_polar().to_json_text())
    q = read_polar(path)
    np.testing.assert_allclose(q.speed_kn, SPEED)
    np.testing.assert_allclose(q.beat["angle_deg"], _polar().beat["angle_deg"])


def test_third_party_semicolon_table_with_bom_and_empty_cell(tmp_path):
    path = tmp_path / "third.pol"
    path.write_text("\ufeffTWA/TWS;6;10\n0;0;0\n40;4.8;6.2\n90;6.3;\n150;4.9;6.9\n")
    q = read_polar(path)
    assert q.twa_deg.tolist() == [40.0, 90.0, 150.0]
    assert np.isnan(q.speed_kn[1, 1]) and not q.converged[1, 1]


def test_speed_guide_csv(tmp_path):
    path = tmp_path / "guide.csv"
    path.write_text("TWS,TWA,BTV,VMG,AWS,AWA,Heel,Reef,Flat\n"
                    "6,42,5.1,3.79,10.2,24,12,1,1\n6,150,5.0,-4.33,2.5,120,3,1,1\n"
                    "10,40,6.4,4.9,15.0,22,20,1,0.9\n10,155,6.9,-6.25,4.6,130,4,1,1\n")
    q = read_polar(path)
    assert q.tws_kn.tolist() == [6.0, 10.0]
    assert q.grid["heel_deg"][1, 0] == 20.0 and q.grid["flat"][1, 0] == 0.9


def test_vmg_optimum_by_hand():
    # speed constant 6 kn between 30 and 60 deg: VMG = 6 cos(TWA) is largest at 30 deg
    a, s, _ra, _rs = vmg_optima(np.array([30.0, 45.0, 60.0]), np.array([[6.0, 6.0, 6.0]]))
    assert a[0] == pytest.approx(30.0) and s[0] == pytest.approx(6.0)


@pytest.mark.parametrize("text,msg", [
    ("", "empty polar file"),
    ("hello world\n1 2\n", "not a polar table"),
    ("TWA\\TWS\t6\t8\n40\t5\tx\n", "not a number"),
    ("TWA\\TWS\t8\t6\n40\t5\t5\n", "increasing"),
    ("TWA\\TWS\t6\n40\t5\n40\t5\n", "given twice"),
    ("TWA\\TWS\t6\n40\t500\n", "0-100 kn"),
])
def test_bad_files_are_one_line(tmp_path: Path, text, msg):
    path = tmp_path / "bad.pol"
    path.write_text(text)
    with pytest.raises(UserError) as err:
        read_polar(path)
    assert msg in str(err.value) and str(path) in str(err.value)
    assert "\n" not in str(err.value)
