"""`yachtsim handicap POLAR`: ORC chapter-8 handicaps from any polar file read_polar reads."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "handicap", help="time allowances and scoring numbers from a polar file",
        description="Compute ORC chapter-8 handicaps from a polar file: our JSON, CSV, .pol or "
        "Expedition files (yachtsim polar -o), or a third-party .pol table or speed guide: "
        "time allowances 3600/v, windward/leeward and all-purpose courses, GPH, time on "
        "distance / time on time, triple numbers, CDL, and the dynamic allowance and "
        "non-manual-power factor when the polar's handicap_inputs declare them.")
    p.add_argument("polar", metavar="POLAR",
                   help="polar file: .json, .csv, .pol, .exp.txt, .targets.txt (yachtsim polar "
                   "-o) or a third-party .pol / speed guide")
    p.add_argument("--no-corrections", action="store_true",
                   help="ignore declared dynamic allowance / non-manual power")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _n(v: Any, nd: int) -> str:
    return f"{v:.{nd}f}" if isinstance(v, float | int) and math.isfinite(v) else "nc"


def run(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import print_json
    from yachtsim.vpp.handicap import compute_handicaps
    from yachtsim.vpp.polar_io import read_polar

    p = read_polar(args.polar)
    h = compute_handicaps(p, apply_corrections=not args.no_corrections)
    if args.json:
        print_json(h)
        return 0
    out = sys.stdout
    out.write(f"handicaps of {p.boat or args.polar}\n")
    out.write("TWS kn              " + "".join(f"{t:>8g}" for t in h["tws_kn"]) + "\n")
    for key, name in (("windward_leeward_s_per_nm", "W/L s/NM"),
                      ("all_purpose_s_per_nm", "All purpose s/NM")):
        out.write(f"{name:<20}" + "".join(f"{_n(v, 1):>8}" for v in h[key]) + "\n")
    out.write(f"GPH {_n(h['gph_s_per_nm'], 1)} s/NM; CDL {_n(h['cdl_m'], 3)} m\n")
    for k in ("windward_leeward", "all_purpose"):
        out.write(f"{k:<18} ToD {_n(h['tod_s_per_nm'][k], 1)} s/NM  ToT {_n(h['tot'][k], 4)}\n")
    for k, d in h["triple_number"].items():
        out.write(f"triple {k:<9} " + "  ".join(f"{r} {_n(v, 4)}" for r, v in d.items()) + "\n")
    for n in h["notes"]:
        out.write(n + "\n")
    return 0
