"""CLI foundations: --help/--version, boat check (text and JSON), user errors exit 2 with
one line, and heavy libraries not imported for the quick commands."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from yachtsim import __version__
from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert __version__ in capsys.readouterr().out


def test_help_lists_commands(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "boat" in out


def test_boat_check_json(capsys):
    assert main(["boat", "check", str(YD41), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["name"] == "YD-41"
    assert data["displacement_kg"] == pytest.approx(6500.0)
    areas = data["sail_areas_m2"]
    assert isinstance(areas, dict) and areas
    assert all(isinstance(v, float) and v > 0 for v in areas.values())
    # the main of the YD-41 has P = 16.6, E = 5.6: a triangle is 46.5 m^2, roach adds area
    assert 46.0 < areas["mainsail"] < 70.0
    assert "asym" in areas


def test_boat_check_text(capsys):
    assert main(["boat", "check", str(YD41)]) == 0
    out = capsys.readouterr().out
    assert "YD-41" in out and "BTR" in out and "crew weight" in out


def test_misspelled_key_is_one_line_exit_2(tmp_path, capsys):
    text = YD41.read_text().replace("lwl_m = 11.90", "lwll_m = 11.90")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["boat", "check", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "bad.toml" in err[0] and "hull.lwll_m" in err[0] and "unknown key" in err[0]
    assert "Traceback" not in err[0]


def test_missing_file_exit_2(capsys):
    assert main(["boat", "check", "no/such/boat.toml"]) == 2
    assert "no such boat file" in capsys.readouterr().err


def test_quick_commands_do_not_import_heavy_libraries():
    code = (
        "import sys\n"
        "from yachtsim.cli.main import build_parser\n"
        "build_parser()\n"
        "heavy = [m for m in ('rerun', 'foxglove', 'scipy.optimize', 'filterpy', 'matplotlib',"
        " 'mcap') if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ""
