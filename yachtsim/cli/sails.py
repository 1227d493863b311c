"""`yachtsim sails BOAT [--json]`: the sail inventory as the aero model rates it.

Rated areas, CE heights, roach, fractionality, overlap, the coefficient set chosen for each
sail (ORC Tables 5.1-5.9 with the rig-configuration selection of Tables 5.2/5.5), the sail
sets the VPP and simulator can use, and any rig-configuration warning.
"""

from __future__ import annotations

import argparse
from typing import Any

from yachtsim.cli.shipped import boat_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sails", help="sail inventory: rated areas, CEs, coefficient sets",
                       description="Print the sail inventory of a boat as the ORC chapter-5 "
                       "aero model rates it: rated areas, centre-of-effort heights, roach, "
                       "fractionality, overlap, the coefficient set of each sail, the sail "
                       "sets, and rig-configuration warnings.")
    p.add_argument("boat", metavar="BOAT", type=boat_arg,
                   help="boat TOML file, or a shipped boat by name (`yachtsim boats`)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def inventory(path: str) -> dict[str, Any]:
    from yachtsim.forces.aero import build_aero
    from yachtsim.forces.boat import load_boat

    model = build_aero(load_boat(path))
    return {"file": str(path), **model.inventory()}


def run(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import print_json

    inv = inventory(args.boat)
    if args.json:
        print_json(inv)
        return 0
    print(f"{inv['boat']}  ({inv['file']})")
    print(f"  fractionality I/(P+BAS) {inv['fractionality']:.3f}   overlap LPG/J "
          f"{inv['overlap']:.3f}   roach {inv['roach']:.3f}")
    print(f"  {'sail':<18} {'type':<22} {'area m^2':>9} {'CEH m':>7} {'CE above WL m':>13}  "
          "coefficients")
    for s in inv["sails"]:
        rated = "" if s.get("rated", True) else "  (not rated: a larger sail of its type)"
        print(f"  {s['name']:<18} {s['type']:<22} {s['area_m2']:9.2f} {s['ceh_m']:7.2f} "
              f"{s['ce_height_above_water_m']:13.2f}  {s.get('coefficients', '')}{rated}")
    main = inv["sails"][0]
    print(f"  mainsail: CEH/P {main['ceh_over_p']:.3f}, mast shadow "
          f"{main['mast_shadow_m2']:.2f} m^2, boom penalty {main['boom_penalty_m2']:.2f} m^2"
          f"{', default girths' if main['default_girths'] else ''}")
    print("  sail sets: " + ", ".join(
        f"{i}: {s['name']} ({s['kind']}, reef >= {s['reef_min']:.2f})"
        for i, s in enumerate(inv["sail_sets"])))
    for w in inv["warnings"]:
        print(f"  warning: {w}")
    return 0
