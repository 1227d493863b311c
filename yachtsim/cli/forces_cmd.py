"""`yachtsim forces BOAT ...`: the full force breakdown of both models at one state.

Aero (ORC chapter 5, ``forces.aero.aero_orc``) and hydro (ORC chapter 6,
``forces.hydro.resistance_orc``) with the hydro side force equal to the aerodynamic heeling
force (ORC 3.3.2), every drag component by name, every righting-moment component (ORC 4.4) and
the residuals of the two ORC equilibrium equations (3.1 drive - drag, 3.4 heeling - righting
moment). The state-based body model (``hydro_forces_body``) is evaluated at the ORC leeway or
at ``--leeway-deg``.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from yachtsim.cli.common import add_rr_option, add_sea_option
from yachtsim.cli.shipped import boat_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("forces", help="force breakdown of the aero and hydro models at one state",
                       description="Print every aerodynamic and hydrodynamic force component "
                       "(ORC chapters 5-6), the righting moment (ORC 4.4) and the residuals of "
                       "the two ORC equilibrium equations at one state.")
    p.add_argument("boat", metavar="BOAT", type=boat_arg,
                   help="boat TOML file, or a shipped boat by name (`yachtsim boats`)")
    p.add_argument("--tws-kn", type=float, required=True, help="true wind speed at 10 m, kn")
    p.add_argument("--twa-deg", type=float, required=True, help="true wind angle, deg")
    p.add_argument("--speed-kn", type=float, required=True, help="boat speed, kn")
    p.add_argument("--heel-deg", type=float, required=True, help="heel to leeward, deg")
    p.add_argument("--leeway-deg", type=float, default=None,
                   help="leeway for the state-based body model (default: the ORC leeway)")
    p.add_argument("--flat", type=float, default=1.0, help="ORC flat 0..1 (default 1)")
    p.add_argument("--reef", type=float, default=1.0, help="ORC reef 0..1 (default 1)")
    p.add_argument("--crew", type=float, default=1.0,
                   help="crew position -1 (leeward) .. 1 (windward), default 1")
    p.add_argument("--sail", default=None,
                   help="sail set name or a sail name in it (default: main+headsail upwind of "
                   "90 deg TWA, else the first spinnaker set)")
    add_rr_option(p, "--rr")
    add_sea_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _pick_sail(names: tuple[str, ...], kinds: tuple[str, ...], want: str | None,
               twa_deg: float, boat_file: str) -> int:
    from yachtsim.forces.errors import UserError

    if want is not None:
        for i, n in enumerate(names):
            if n == want:
                return i
        for i, n in enumerate(names):
            if want in n.split("+"):
                return i
        raise UserError(f"{boat_file}: --sail = {want!r}: not a sail set; choose from "
                        + ", ".join(names))
    if abs(twa_deg) >= 90.0:
        for i, k in enumerate(kinds):
            if k == "spinnaker":
                return i
    return 0


def evaluate(args: argparse.Namespace) -> dict[str, Any]:
    """Compute the breakdown (a JSON-ready dict)."""
    import math

    import numpy as np

    from yachtsim.forces.boat import load_boat
    from yachtsim.forces.constants import DEG, KNOT
    from yachtsim.forces.errors import UserError
    from yachtsim.forces.hydro import (
        build_hydro,
        hydro_forces_body,
        resistance_orc,
        righting_moment,
    )

    for name, val, lo, hi in (("--speed-kn", args.speed_kn, 0.0, 60.0),
                              ("--heel-deg", args.heel_deg, 0.0, 90.0),
                              ("--tws-kn", args.tws_kn, 0.0, 80.0),
                              ("--twa-deg", abs(args.twa_deg), 0.0, 180.0),
                              ("--flat", args.flat, 0.0, 1.0), ("--reef", args.reef, 0.0, 1.0),
                              ("--crew", args.crew, -1.0, 1.0)):
        if not lo <= val <= hi or not math.isfinite(val):
            raise UserError(f"{name} = {val}: allowed {lo} .. {hi}")
    if args.leeway_deg is not None and not (math.isfinite(args.leeway_deg)
                                            and abs(args.leeway_deg) <= 90.0):
        raise UserError(f"--leeway-deg = {args.leeway_deg}: allowed -90.0 .. 90.0")
    from yachtsim.cli.common import warn_if_radians

    warn_if_radians([args.twa_deg], "--twa-deg")
    boat = load_boat(args.boat)
    hyd = build_hydro(boat, rr_method=args.rr_method, sea=args.sea or "orc")
    vs = args.speed_kn * KNOT
    heel = args.heel_deg * DEG
    tws = args.tws_kn * KNOT
    twa = abs(args.twa_deg) * DEG
    out: dict[str, Any] = {"boat": boat.name, "file": str(args.boat),
                           "state": {"tws_kn": args.tws_kn, "twa_deg": args.twa_deg,
                                     "speed_kn": args.speed_kn, "heel_deg": args.heel_deg,
                                     "flat": args.flat, "reef": args.reef, "crew": args.crew}}
    aero_note = None
    try:
        from yachtsim.forces.aero import aero_orc, build_aero

        aero = build_aero(boat)
        k = _pick_sail(aero.sail_sets, aero.set_kind, args.sail, args.twa_deg, args.boat)
        a = aero_orc(aero, k, tws, twa, vs, heel, args.flat, args.reef)
        drive = float(a.drive_N)
        fha = float(a.heeling_force_N)
        hma = float(a.heeling_moment_Nm)
        out["aero"] = {
            "sail_set": aero.sail_sets[k], "aws_kn": float(a.aws_ms) / KNOT,
            "awa_deg": float(a.awa_rad) / DEG, "lift_N": float(a.lift_N),
            "drag_N": float(a.drag_N), "cl": float(a.cl), "cd": float(a.cd),
            "area_m2": float(a.area_m2), "ceh_m": float(a.ceh_m),
            "windage_drive_N": float(a.windage_drive_N),
            "windage_heeling_force_N": float(a.windage_heeling_force_N),
            "windage_heeling_moment_Nm": float(a.windage_heeling_moment_Nm),
        }
    except ImportError as exc:  # aero not built
        aero_note = f"aero model not available ({exc}); drive and heeling force taken as 0"
        drive = fha = hma = 0.0
    h = resistance_orc(hyd, vs, heel, fha, tws, twa_rad=twa, drive_N=drive)
    drag = float(h.total_N)
    rm = righting_moment(hyd, heel, vs, args.crew)
    hm_total = hma + hyd.rm4_m * fha  # ORC eq. 3.5
    comps = {k: float(v) for k, v in h.components.items()}
    rm_comps = {k: float(v) for k, v in rm.components().items()}
    lee = float(h.leeway_rad) if args.leeway_deg is None else abs(args.leeway_deg) * DEG
    # body model on the tack of --twa-deg (starboard: heel to port, sliding to port), rudder 0
    side = -1.0 if args.twa_deg < 0 else 1.0
    tack = "port" if side < 0 else "starboard"
    nu = np.array([vs * math.cos(lee), -side * vs * math.sin(lee), 0.0, 0.0, 0.0, 0.0])
    F, M, parts = hydro_forces_body(hyd, nu, np.array([-side * heel, 0.0, 0.0]), 0.0)
    out.update({
        "drive_N": drive, "drag_N": drag, "heeling_force_N": fha,
        "heeling_moment_Nm": hm_total, "heeling_moment_aero_Nm": hma,
        "rm4_m": hyd.rm4_m, "righting_moment_Nm": float(rm.total_Nm),
        "drag_components_N": comps, "righting_moment_components_Nm": rm_comps,
        "residuals": {"drive_minus_drag_N": drive - drag,
                      "heeling_minus_righting_Nm": hm_total - float(rm.total_Nm)},
        "hydro": {"rr_method": hyd.rr_method, "leeway_deg": float(h.leeway_rad) / DEG,
                  "fn": float(h.fn), "fn_composite": float(h.fn_composite),
                  "length_composite_m": float(h.length_composite_m),
                  "wetted_area_m2": float(h.wetted_area_m2),
                  "side_force_hull_N": float(h.side_force_hull_N),
                  "side_force_appendages_N": float(h.side_force_appendages_N),
                  "effective_draft_m": float(h.effective_draft_m),
                  "cl_keel": float(h.cl_keel), "cl_rudder": float(h.cl_rudder),
                  "pitch_gyradius": hyd.gyr, "kyy_m": hyd.kyy_m,
                  "notes": list(hyd.notes), "dsyhs_validity": list(hyd.validity)},
        "body_model": {"leeway_deg": lee / DEG, "F_N": F.tolist(), "M_Nm": M.tolist(),
                       "clr_x_m": float(parts["clr_x_m"]),
                       "lift_hull_keel_N": float(parts["lift_hull_keel_N"]),
                       "resistance_N": float(parts["resistance_N"]),
                       "induced_N": float(parts["induced_N"]),
                       "frame": f"body axes about LCB at the waterline, {tack} tack, "
                                "rudder 0"},
    })
    notes = [aero_note] if aero_note else []
    if fha > 0 and vs < 1.0 * KNOT:
        notes.append("speed below 1 kn with a heeling force: the ORC leeway model is singular "
                     "as V -> 0 (induced drag ~ FHA^2 / V^2, ORC eq. 6.33; leeway capped at "
                     "90 deg): the drag and residuals are not meaningful")
    if notes:
        out["notes"] = notes
    return out


def run(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import print_json

    out = evaluate(args)
    if args.json:
        print_json(out)
        return 0
    s = out["state"]
    print(f"{out['boat']}  ({out['file']})")
    print(f"  TWS {s['tws_kn']:.1f} kn  TWA {s['twa_deg']:.1f} deg  speed {s['speed_kn']:.2f} kn"
          f"  heel {s['heel_deg']:.1f} deg  flat {s['flat']:.2f}  reef {s['reef']:.2f}"
          f"  crew {s['crew']:+.2f}")
    a = out.get("aero")
    if a:
        print(f"  aero [{a['sail_set']}]: AWS {a['aws_kn']:.2f} kn AWA {a['awa_deg']:.1f} deg, "
              f"lift {a['lift_N']:.0f} N, drag {a['drag_N']:.0f} N, CEH {a['ceh_m']:.2f} m, "
              f"windage drive {a['windage_drive_N']:.0f} N")
    print(f"  drive {out['drive_N']:10.1f} N     heeling force {out['heeling_force_N']:10.1f} N")
    print("  drag components (N):")
    for k, v in out["drag_components_N"].items():
        print(f"    {k:<22} {v:10.1f}")
    print(f"    {'total':<22} {out['drag_N']:10.1f}")
    hy = out["hydro"]
    print(f"  leeway {hy['leeway_deg']:.2f} deg, Fn {hy['fn']:.3f} (composite "
          f"{hy['fn_composite']:.3f}, L {hy['length_composite_m']:.2f} m), heeled wetted area "
          f"{hy['wetted_area_m2']:.2f} m^2, effective draft {hy['effective_draft_m']:.2f} m")
    print(f"  heeling moment {out['heeling_moment_Nm']:10.0f} N m (aero "
          f"{out['heeling_moment_aero_Nm']:.0f} + RM4 {out['rm4_m']:.2f} m x FHA)")
    print("  righting moment components (N m):")
    for k, v in out["righting_moment_components_Nm"].items():
        print(f"    {k:<22} {v:10.0f}")
    print(f"    {'total':<22} {out['righting_moment_Nm']:10.0f}")
    r = out["residuals"]
    print(f"  residuals: drive - drag {r['drive_minus_drag_N']:+.1f} N, heeling - righting "
          f"{r['heeling_minus_righting_Nm']:+.0f} N m")
    b = out["body_model"]
    print(f"  body model at leeway {b['leeway_deg']:.2f} deg: F = "
          + ", ".join(f"{x:.0f}" for x in b["F_N"]) + " N, M = "
          + ", ".join(f"{x:.0f}" for x in b["M_Nm"]) + " N m, CLR "
          + (f"{b['clr_x_m']:.2f} m aft FP" if math.isfinite(b["clr_x_m"]) else "n/a (no lift)")
          + f" ({b['frame']})")
    for n in out.get("notes", []) + hy["notes"] + hy["dsyhs_validity"]:
        print(f"  note: {n}")
    return 0
