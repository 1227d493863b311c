"""`yachtsim boat check FILE [--json]`: validate a boat file and summarise what was derived."""

from __future__ import annotations

import argparse
from typing import Any

from yachtsim.cli.shipped import boat_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("boat", help="boat files: validate and summarise",
                       description="Work with boat files.")
    bsub = p.add_subparsers(dest="boat_command", metavar="ACTION")
    c = bsub.add_parser("check", help="validate a boat file and print what is derived from it",
                        description="Validate a boat file (one line per problem, exit 2) and "
                        "print the derived quantities: rated sail areas, displacement, LSM, BTR, "
                        "crew weight.")
    c.add_argument("file", metavar="FILE", type=boat_arg,
                   help="boat TOML file, or a shipped boat by name (`yachtsim boats`)")
    c.add_argument("--json", action="store_true", help="print one JSON object")
    c.set_defaults(func=run_check)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def summary(path: str) -> dict[str, Any]:
    """The derived summary of a boat file (plain data, SI units with unit suffixes)."""
    from yachtsim.forces.boat import crew_weight_kg, hull_parameters, load_boat
    from yachtsim.forces.boat.validate import warnings_for

    boat = load_boat(path)
    hp = hull_parameters(boat)
    areas, notes = _sail_areas(boat)
    return {
        "name": boat.name,
        "file": str(path),
        "hull_form": hp.source,
        "displacement_kg": hp.displacement_kg,
        "canoe_body_volume_m3": hp.volume_m3,
        "lwl_m": hp.lwl_m,
        "lsm0_m": hp.lsm0_m,
        "lsm1_m": hp.lsm1_m,
        "lsm4_m": hp.lsm4_m,
        "lsm6_m": hp.lsm6_m,
        "b_eff_m": hp.b_eff_m,
        "t_eff_m": hp.t_eff_m,
        "btr": hp.btr,
        "lvr": hp.lvr,
        "mhsd_m": hp.mhsd_m,
        "wetted_area_m2": hp.wetted_area_m2,
        "cp": hp.cp,
        "cm": hp.cm,
        "crew_weight_kg": crew_weight_kg(boat, hp),
        "sail_areas_m2": areas,
        "notes": list(hp.notes) + notes,
        "warnings": warnings_for(boat, str(path)),
        **_movable(boat, hp),
    }


def _movable(boat: Any, hp: Any) -> dict[str, Any]:
    """The VPP runs of ORC 3.4-3.5 (only for boats with more than one) and the take-off
    speed (eq. 3.11) of a foiler."""
    from yachtsim.vpp.runs import run_sequence

    out: dict[str, Any] = {}
    runs = [r.name for r in run_sequence(boat)]
    if runs != ["standard"]:
        out["vpp_runs"] = runs
    if boat.hydrofoil is not None:
        from yachtsim.forces.constants import KNOT, G
        from yachtsim.forces.hydro.foils import takeoff_speed_ms

        f = boat.hydrofoil
        out["takeoff_speed_kn"] = takeoff_speed_ms(hp.displacement_kg * G, f.area_m2,
                                                   f.cl_max) / KNOT
    return out


def _sail_areas(boat: Any) -> tuple[dict[str, float], list[str]]:
    from yachtsim.forces.aero import build_aero

    model = build_aero(boat)
    inv = model.inventory()
    areas = {str(s["name"]): float(s["area_m2"]) for s in inv["sails"]}
    return areas, list(model.warnings)


def run_check(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import print_json

    s = summary(args.file)
    if args.json:
        print_json(s)
        return 0
    print(f"{s['name']}  ({s['file']}): valid, hull from {s['hull_form'].replace('_', ' ')}")
    rows = [
        ("displacement", f"{s['displacement_kg']:.0f} kg"),
        ("canoe-body volume", f"{s['canoe_body_volume_m3']:.3f} m^3"),
        ("LWL", f"{s['lwl_m']:.3f} m"),
        ("LSM0 / LSM1", f"{s['lsm0_m']:.3f} / {s['lsm1_m']:.3f} m"),
        ("LSM4 / LSM6", f"{s['lsm4_m']:.3f} / {s['lsm6_m']:.3f} m"),
        ("B / T / BTR", f"{s['b_eff_m']:.3f} m / {s['t_eff_m']:.3f} m / {s['btr']:.3f}"),
        ("LVR", f"{s['lvr']:.3f}"),
        ("MHSD", f"{s['mhsd_m']:.3f} m"),
        ("wetted area", f"{s['wetted_area_m2']:.2f} m^2"),
        ("crew weight", f"{s['crew_weight_kg']:.0f} kg"),
    ]
    for name, area in s["sail_areas_m2"].items():
        rows.append((f"sail {name}", f"{area:.2f} m^2"))
    if "takeoff_speed_kn" in s:
        rows.append(("take-off speed", f"{s['takeoff_speed_kn']:.2f} kn (ORC eq. 3.11)"))
    for i, r in enumerate(s.get("vpp_runs", [])):
        rows.append(("VPP runs (ORC 3.4-3.5)" if i == 0 else "", r))
    width = max(len(r[0]) for r in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
    for n in s["notes"]:
        print(f"  note: {n}")
    return 0
