"""The Foxglove / Lichtblick layout shipped as package data (logs/foxglove-layout.json)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from yachtsim.logs.foxglove_layout import (
    LAYOUT_FILE,
    foxglove_layout,
    layout_text,
    mosaic_panels,
)

ROOT = Path(__file__).resolve().parents[1]


def test_the_shipped_file_is_the_builders_output_and_package_data() -> None:
    assert LAYOUT_FILE.read_text() == layout_text()
    assert json.loads(LAYOUT_FILE.read_text()) == foxglove_layout()
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert re.search(r'"yachtsim\.logs" = \[[^\]]*"\*\.json"', pyproject)


def test_every_panel_of_the_layout_is_configured_and_the_tabs_hold_plots() -> None:
    lay = foxglove_layout()
    cfg = lay["configById"]
    top = mosaic_panels(lay["layout"])
    assert set(top) == {"3D!boat", "map!boat", "Tab!plots"}
    tabs = cfg["Tab!plots"]["tabs"]
    assert [t["title"] for t in tabs] == ["Sailing", "Forces"]
    in_tabs = [p for t in tabs for p in mosaic_panels(t["layout"])]
    assert set(top) | set(in_tabs) == set(cfg)  # nothing configured that is not shown
    for pid in cfg:
        assert re.fullmatch(r"(3D|map|Tab|Plot)![a-z_]+", pid), pid
        assert cfg[pid].get("foxglovePanelTitle") or pid.startswith("Tab!"), pid


def test_3d_panel_follows_the_boat_and_plots_are_grouped_by_unit() -> None:
    cfg = foxglove_layout()["configById"]
    d3 = cfg["3D!boat"]
    assert d3["followTf"] == "boat" and d3["followMode"] == "follow-position"
    assert d3["topics"]["/boat/scene"]["visible"] is True
    assert cfg["map!boat"]["followTopic"] == "/boat/fix"
    units = {"_kn": "[kn]", "_deg": "[deg]", "_N": "[N]", "_Nm": "[N m]"}
    for pid, c in cfg.items():
        if not pid.startswith("Plot!"):
            continue
        title = c["foxglovePanelTitle"]
        found = {u for suf, u in units.items() for p in c["paths"]
                 if p["value"].endswith(suf)}
        if not found:  # trim: dimensionless controls
            assert "[0..1]" in title, title
            continue
        assert len(found) == 1, (title, found)  # one unit per plot
        assert found.pop() in title, title
    for must in ("speed_kn", "heel_deg", "twa_deg", "rudder_deg"):
        assert any(p["value"] == f"/boat/state.{must}" for c in cfg.values()
                   for p in c.get("paths", [])), must


def test_another_boat_name() -> None:
    cfg = foxglove_layout("m000")["configById"]
    assert cfg["3D!boat"]["followTf"] == "m000"
    assert all(p["value"].startswith("/m000/") for c in cfg.values() for p in c.get("paths", []))
