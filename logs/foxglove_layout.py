"""The Foxglove / Lichtblick layout shipped with the package (``logs/foxglove-layout.json``).

The layout is the one Foxglove Studio and Lichtblick import ("Layouts > Import from file"):
``{"configById": {panel id: config}, "globalVariables", "userNodes", "playbackConfig",
"layout": mosaic tree of panel ids}``. It reads the topics of a yachtsim run log
(``docs/logs.md``) for one boat called ``boat``:

* a 3-D panel whose display frame follows ``boat`` (position; the camera keeps the ``map``
  frame's orientation, north up), with the boat's meshes (``/boat/scene``) and a grid fixed to
  the water (``map``) that shows the boat moving;
* the map of ``/boat/fix``;
* plots grouped by unit, in tabs: speeds [kn], wind angles [deg], heel / leeway / rudder
  [deg], heading [deg], trim [0..1]; forces [N] and moments [N m] on the body axes.

`foxglove_layout` builds it; the shipped file is its output for ``boat`` (a test keeps them
equal). Plot paths use Foxglove message-path syntax on the JSON channels (``/boat/state.speed_kn``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

LAYOUT_FILE = Path(__file__).with_name("foxglove-layout.json")

#: (panel id suffix, title, [(field path below /<boat>/, legend label, colour)])
PLOTS: tuple[tuple[str, str, tuple[tuple[str, str, str], ...]], ...] = (
    ("speed", "Speeds [kn]", (("state.speed_kn", "STW (- astern)", "#ff6e46"),
                              ("state.sog_kn", "SOG", "#5aaaff"),
                              ("state.vmg_kn", "VMG", "#82dc78"),
                              ("state.tws_kn", "TWS", "#a0a0a0"),
                              ("state.aws_kn", "AWS", "#f0c83c"))),
    ("wind_angles", "Wind angles [deg], + = wind from stbd",
     (("state.twa_deg", "TWA", "#ff6e46"), ("state.awa_deg", "AWA", "#5aaaff"))),
    ("attitude", "Heel, leeway, rudder [deg], + = stbd",
     (("state.heel_deg", "heel (+ stbd down)", "#ff6e46"),
      ("state.leeway_deg", "leeway (+ to stbd)", "#82dc78"),
      ("state.rudder_deg", "rudder (+ bow to stbd)", "#5aaaff"))),
    ("heading", "Heading, COG [deg]", (("state.heading_deg", "heading", "#ff6e46"),
                                       ("state.cog_deg", "COG", "#5aaaff"))),
    ("trim", "Trim [0..1]: FLAT, REEF, sheet (1 = in)",
     (("controls.flat", "FLAT", "#ff6e46"), ("controls.reef", "REEF", "#5aaaff"),
      ("controls.sheet", "sheet", "#82dc78"))),
    ("forces", "Total forces [N]: X fwd, Y stbd, Z down",
     (("forces.total_X_N", "X drive", "#ff9628"), ("forces.total_Y_N", "Y side", "#50a0ff"),
      ("forces.total_Z_N", "Z vertical", "#78dc78"))),
    ("moments", "Total moments [N m]: K roll, M pitch, N yaw",
     (("forces.total_K_Nm", "K roll (+ stbd down)", "#ff9628"),
      ("forces.total_M_Nm", "M pitch (+ bow up)", "#50a0ff"),
      ("forces.total_N_Nm", "N yaw (+ bow to stbd)", "#78dc78"))),
    ("aero_hydro_x", "Drive X [N]: aero, hydro",
     (("forces.aero_X_N", "aero", "#ff9628"), ("forces.hydro_X_N", "hydro", "#50a0ff"))),
    ("aero_hydro_k", "Roll K [N m]: aero, hydro, restoring",
     (("forces.aero_K_Nm", "aero", "#ff9628"), ("forces.hydro_K_Nm", "hydro", "#50a0ff"),
      ("forces.restoring_K_Nm", "restoring", "#78dc78"))),
)
TABS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Sailing", ("speed", "wind_angles", "attitude", "heading", "trim")),
    ("Forces", ("forces", "moments", "aero_hydro_x", "aero_hydro_k")),
)


def _column(ids: list[str]) -> Any:
    """A mosaic column of panels, equal heights."""
    if len(ids) == 1:
        return ids[0]
    return {"direction": "column", "first": ids[0], "second": _column(ids[1:]),
            "splitPercentage": round(100.0 / len(ids), 3)}


def _plot(title: str, boat: str, series: tuple[tuple[str, str, str], ...]) -> dict[str, Any]:
    return {
        "foxglovePanelTitle": title,
        "paths": [{"value": f"/{boat}/{path}", "label": label, "color": colour,
                   "enabled": True, "timestampMethod": "receiveTime"}
                  for path, label, colour in series],
        "showLegend": True, "legendDisplay": "floating", "showPlotValuesInLegend": True,
        "isSynced": True, "xAxisVal": "timestamp", "sidebarDimension": 240,
    }


def foxglove_layout(boat: str = "boat") -> dict[str, Any]:
    """The layout (a JSON-ready dict) for the run log topics of ``boat``."""
    config: dict[str, Any] = {
        "3D!boat": {
            "foxglovePanelTitle": f"3-D: following {boat}",
            "followTf": boat,
            "followMode": "follow-position",
            "cameraState": {"distance": 45.0, "perspective": True, "phi": 62.0,
                            "thetaOffset": 135.0, "target": [0.0, 0.0, 0.0],
                            "targetOffset": [0.0, 0.0, 6.0],
                            "targetOrientation": [0.0, 0.0, 0.0, 1.0], "fovy": 45.0,
                            "near": 0.5, "far": 5000.0},
            "scene": {"backgroundColor": "#12181f", "enableStats": False},
            "transforms": {},
            "topics": {f"/{boat}/scene": {"visible": True}, f"/{boat}/pose": {"visible": False}},
            "layers": {"water-grid": {"visible": True, "frameLocked": True, "label": "Water",
                                      "instanceId": "water-grid", "layerId": "foxglove.Grid",
                                      "frameId": "map", "size": 1000, "divisions": 100,
                                      "lineWidth": 1, "color": "#3c78a0",
                                      "position": [0.0, 0.0, 0.0], "rotation": [0.0, 0.0, 0.0],
                                      "order": 1}},
            "imageMode": {},
            "publish": {"type": "point", "poseTopic": "/move_base_simple/goal",
                        "pointTopic": "/clicked_point", "poseEstimateTopic": "/initialpose",
                        "poseEstimateXDeviation": 0.5, "poseEstimateYDeviation": 0.5,
                        "poseEstimateThetaDeviation": 0.26179939},
        },
        "map!boat": {"foxglovePanelTitle": "Map", "layer": "map", "zoomLevel": 16,
                     "disabledTopics": [], "followTopic": f"/{boat}/fix",
                     "topicColors": {f"/{boat}/fix": "#e6503c"}},
    }
    for key, title, series in PLOTS:
        config[f"Plot!{key}"] = _plot(title, boat, series)
    config["Tab!plots"] = {"activeTabIdx": 0, "tabs": [
        {"title": name, "layout": _column([f"Plot!{k}" for k in keys])} for name, keys in TABS]}
    return {
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": {"direction": "row", "splitPercentage": 60.0,
                   "first": {"direction": "column", "first": "3D!boat", "second": "map!boat",
                             "splitPercentage": 65.0},
                   "second": "Tab!plots"},
    }


def layout_text(boat: str = "boat") -> str:
    """`foxglove_layout` as the text of the shipped file (sorted keys, 2-space indent)."""
    return json.dumps(foxglove_layout(boat), indent=2, sort_keys=True) + "\n"


def mosaic_panels(node: Any) -> list[str]:
    """Every panel id a mosaic tree (or a Tab panel's tab layout) names."""
    if node is None:
        return []
    if isinstance(node, str):
        return [node]
    return mosaic_panels(node.get("first")) + mosaic_panels(node.get("second"))
