"""`yachtsim sails BOAT [--json]` end to end."""

from __future__ import annotations

import json
from pathlib import Path

from yachtsim.cli.main import main

BOATS = Path(__file__).resolve().parent.parent / "scenarios" / "boats"


def test_sails_text(capsys):
    assert main(["sails", str(BOATS / "yd41.toml")]) == 0
    out = capsys.readouterr().out
    assert "mainsail M (f_coef 0.7413)" in out
    assert "jib L (Table 5.4)" in out
    assert "asymmetric spinnaker on centreline (Table 5.7)" in out
    assert "fractionality I/(P+BAS) 0.900" in out


def test_sails_json(capsys):
    assert main(["sails", str(BOATS / "yd41.toml"), "--json"]) == 0
    inv = json.loads(capsys.readouterr().out)
    names = [s["name"] for s in inv["sail_sets"]]
    assert names == ["main+jib", "main+asym", "jib downwind"]
    main_sail = inv["sails"][0]
    assert 0.39 < main_sail["ceh_over_p"] < 0.42
    assert inv["sails"][2]["area_m2"] == 150.0
    assert inv["warnings"] == []


def test_sails_rig_error_exits_2(tmp_path, capsys):
    text = (BOATS / "yd41.toml").read_text().replace(
        "backstay = true", 'backstay = false\nforestay_adjust = "aft"')
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert main(["sails", str(f)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "Table 5.2" in err


def test_sails_rig_warning_printed(tmp_path, capsys):
    text = (BOATS / "yd41.toml").read_text().replace(
        "backstay = true", "backstay = false\nrunning_backstays = true")
    f = tmp_path / "warn.toml"
    f.write_text(text)
    assert main(["sails", str(f)]) == 0
    assert "warning:" in capsys.readouterr().out
