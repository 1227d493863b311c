"""`yachtsim forces`: end to end through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from yachtsim.cli.main import main

YD41 = str(Path(__file__).resolve().parent.parent / "scenarios" / "boats" / "yd41.toml")


def test_forces_json(capsys):
    rc = main(["forces", YD41, "--tws-kn", "12", "--twa-deg", "40", "--speed-kn", "6.5",
               "--heel-deg", "20", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("drive_N", "drag_N", "heeling_moment_Nm", "righting_moment_Nm",
                "drag_components_N", "righting_moment_components_Nm", "residuals"):
        assert key in out
    assert out["drag_N"] == pytest.approx(sum(out["drag_components_N"].values()), rel=1e-9)
    assert out["residuals"]["drive_minus_drag_N"] == pytest.approx(
        out["drive_N"] - out["drag_N"])
    assert out["righting_moment_Nm"] == pytest.approx(
        sum(out["righting_moment_components_Nm"].values()))
    assert out["drive_N"] > 0 and out["heeling_force_N"] > 0
    assert out["drag_components_N"]["induced_appendages"] > 0


def test_forces_text_and_options(capsys):
    rc = main(["forces", YD41, "--tws-kn", "16", "--twa-deg", "-150", "--speed-kn", "8",
               "--heel-deg", "5", "--leeway-deg", "1", "--crew", "0", "--rr", "dsyhs2008"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "residuary_canoe" in text and "residuals" in text and "main+asym" in text


def test_forces_user_errors(capsys):
    assert main(["forces", YD41, "--tws-kn", "12", "--twa-deg", "40", "--speed-kn", "6",
                 "--heel-deg", "120"]) == 2
    assert "--heel-deg" in capsys.readouterr().err
    assert main(["forces", YD41, "--tws-kn", "12", "--twa-deg", "40", "--speed-kn", "6",
                 "--heel-deg", "10", "--sail", "nosuch"]) == 2
