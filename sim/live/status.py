"""The status display of ``yachtsim live``: a few fixed-width lines (at most 80 columns) from the
session's status record, redrawn in place by the CLI a few times a second."""

from __future__ import annotations

import math
from typing import Any


def _n(v: Any, fmt: str, missing: str = "--") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return missing
    return fmt.format(v)


def _clock(s: float | None) -> str:
    if s is None or not math.isfinite(s):
        return "--:--"
    sign = "-" if s < 0 else ""
    a = abs(s)
    return f"{sign}{int(a // 60)}:{int(a % 60):02d}"


def status_lines(st: dict[str, Any]) -> list[str]:
    """Lines of the display (no terminal control characters)."""
    lines = [
        f"t {st['t_s']:7.1f}s  BSP {_n(st['speed_kn'], '{:5.2f}')} kn  "
        f"{_n(st.get('polar_pct'), '{:3.0f}')}% polar  VMG {_n(st['vmg_kn'], '{:5.2f}')}  "
        f"HDG {st['heading_deg']:03.0f}  heel {st['heel_deg']:+5.1f}",
        f"TWA {st['twa_deg']:+4.0f} AWA {st['awa_deg']:+4.0f}  TWS {st['tws_kn']:4.1f} "
        f"AWS {st['aws_kn']:4.1f}  rudder {st['rudder_deg']:+5.1f}  {st['helm']}"
        + ("" if st.get("sheet", 1.0) >= 0.99 else f" sheet {st['sheet']:.2f}"),
    ]
    race = st.get("race") or {}
    if "time_to_gun_s" in race:
        gun = race["time_to_gun_s"]
        flag = ""
        if race.get("ocs"):
            flag = " OCS!"
        elif race.get("started_s") is not None:
            flag = " STARTED"
        lines.append(
            f"gun {_clock(gun)}  line {_n(race.get('to_line_m'), '{:6.1f}')} m  "
            f"to line {_n(race.get('time_to_line_s'), '{:5.1f}')} s  "
            f"burn {_n(race.get('time_to_burn_s'), '{:+6.1f}')} s  "
            f"bias {race.get('bias_deg', 0.0):+4.1f} {race.get('favoured', '')}{flag}")
    rel = st.get("relation")
    if rel and rel["distance_m"] > 10.0 * st.get("loa_m", 12.0):
        lines.append(f"other {rel['distance_m']:6.0f} m at {rel['bearing_deg']:03.0f}  "
                     f"{rel['own_tack']} vs {rel['other_tack']} tack")
    elif rel:
        if rel["same_tack"]:
            pos = "overlap" if rel["overlap"] else (
                "clear astern" if rel["own_clear_astern"] else "clear ahead")
            if rel["overlap"]:
                pos += ", windward" if rel["windward"] == "own" else ", leeward"
        else:
            pos = f"{rel['own_tack']} vs {rel['other_tack']}"
        keep = "KEEP CLEAR" if rel["keep_clear"] == "own" else "right of way"
        lines.append(f"other {rel['distance_m']:6.0f} m at {rel['bearing_deg']:03.0f}  {pos}  "
                     f"{keep} (rule {rel['rule'].split()[0]})"
                     + ("  COLLISION!" if rel["collision"] else ""))
    extra = []
    if st.get("peer"):
        extra.append(f"peer {st['peer']}")
    if st.get("control_rx") is not None:
        extra.append(f"control {st['control_rx']} rx / {st['control_invalid']} bad")
    extra.append(f"overruns {st.get('overruns', 0)}")
    extra.append("keys: arrows t g b l h a s space q" if st.get("keyboard") else "no keyboard")
    lines.append("  ".join(extra))
    return [line[:80] for line in lines]
