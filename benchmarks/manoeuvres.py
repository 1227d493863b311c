"""Manoeuvre table: tacks and gybes of every shipped boat over the wind range.

    python benchmarks/manoeuvres.py [--json] [--boats yd41,orc40,sportboat]
                                    [--tws 4,8,12,16,20,25] [--kinds tack,gybe] [--dt 0.05]
    python benchmarks/manoeuvres.py --helm [--json] [--boats ...] [--tws 6,8,10,12,16,20]

For each boat, kind and TWS :func:`yachtsim.sim.manoeuvre_table.manoeuvre_table` starts the
boat steady at the beat (tack) or run (gybe) angle of the model the simulator integrates and
runs the manoeuvre with the autopilot; printed per run: entry TWA and speed, heading change
time (10-90 %), minimum speed in % of entry, distance and time lost (m, boat lengths),
peak heel above steady, peak rudder, overshoot and settle time (definitions in
``docs/sim.md``). Cells outside the published experience for a 12 m keelboat are marked
``*`` (tack: heading change 6-15 s, speed drop 15-45 %, 0.5-2 boat lengths lost; gybe:
0.2-1 boat lengths; the autopilot's goals: overshoot under 3 deg, settled within 10 s).

``--helm`` prints instead the steady helm on the beat (:func:`yachtsim.sim.balance.helm_table`):
rudder angle (+ = lee helm), heel, leeway, the rudder's zero-load angle and its load, the yaw
moments by source (kN m, + luffs) and the sail-plan leads (``docs/sim.md``, "Helm").
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

RANGES = {  # (kind, key) -> (lo, hi): published experience for a 12 m keelboat, and goals
    ("tack", "heading_change_s"): (6.0, 15.0),
    ("tack", "min_speed_pct"): (55.0, 85.0),
    ("tack", "distance_lost_boat_lengths"): (0.5, 2.0),
    ("gybe", "distance_lost_boat_lengths"): (0.2, 1.0),
    ("tack", "overshoot_deg"): (0.0, 3.0),
    ("gybe", "overshoot_deg"): (0.0, 3.0),
    ("tack", "settle_s"): (0.0, 10.0),
    ("gybe", "settle_s"): (0.0, 10.0),
}
COLUMNS = (("tws_kn", "TWS", "{:4.0f}"), ("entry_twa_deg", "TWA0", "{:5.1f}"),
           ("entry_speed_kn", "V0 kn", "{:5.2f}"), ("heading_change_s", "turn s", "{:5.1f}"),
           ("min_speed_pct", "Vmin %", "{:5.0f}"), ("distance_lost_m", "lost m", "{:6.1f}"),
           ("distance_lost_boat_lengths", "lost L", "{:5.2f}"),
           ("time_lost_s", "lost s", "{:5.1f}"),
           ("peak_heel_above_steady_deg", "heel+", "{:5.1f}"),
           ("peak_rudder_deg", "rud", "{:4.0f}"), ("overshoot_deg", "over", "{:4.1f}"),
           ("settle_s", "settle", "{:5.1f}"))


def outside(rec: dict) -> list[str]:
    """Keys of ``rec`` outside :data:`RANGES` for its kind."""
    out = []
    for (kind, key), (lo, hi) in RANGES.items():
        v = rec.get(key)
        if kind == rec.get("kind") and isinstance(v, float) and math.isfinite(v) \
                and not lo <= v <= hi:
            out.append(key)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--boats", default="yd41,orc40,sportboat")
    ap.add_argument("--tws", default="4,8,12,16,20,25")
    ap.add_argument("--kinds", default="tack,gybe")
    ap.add_argument("--dt", type=float, default=0.05)
    ap.add_argument("--helm", action="store_true", help="steady helm on the beat instead")
    args = ap.parse_args(argv)
    if args.helm:
        return helm(args)

    from yachtsim.sim.manoeuvre_table import manoeuvre_table

    tws = tuple(float(x) for x in args.tws.split(","))
    kinds = tuple(args.kinds.split(","))
    rows: list[dict] = []
    t0 = time.perf_counter()
    for name in args.boats.split(","):
        path = ROOT / "scenarios" / "boats" / f"{name}.toml"
        recs = manoeuvre_table(path, tws, kinds, dt_s=args.dt)
        for r in recs:
            r["outside"] = outside(r)
        rows += recs
        if not args.json:
            print_table(recs)
    wall = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"rows": rows, "wall_s": round(wall, 1),
                          "date": time.strftime("%Y-%m-%d")},
                         default=lambda o: None if isinstance(o, float) else str(o)))
    else:
        print(f"{len(rows)} runs in {wall:.0f} s wall")
    return 0


HELM_COLUMNS = (("tws_kn", "TWS", "{:4.0f}"), ("twa_deg", "TWA", "{:5.1f}"),
                ("speed_kn", "V kn", "{:5.2f}"), ("heel_deg", "heel", "{:5.1f}"),
                ("leeway_deg", "leeway", "{:5.1f}"), ("rudder_deg", "helm", "{:+5.1f}"),
                ("rudder_zero_load_deg", "0-load", "{:+5.1f}"),
                ("rudder_load_deg", "load", "{:+5.1f}"))
HELM_MOMENTS = ("sails_side", "sails_heel", "hull_lift", "keel", "rudder", "munk")


def helm(args: argparse.Namespace) -> int:
    from yachtsim.sim.balance import helm_table

    tws = tuple(float(x) for x in (args.tws if args.tws != "4,8,12,16,20,25"
                                   else "6,8,10,12,16,20").split(","))
    rows: list[dict] = []
    t0 = time.perf_counter()
    for name in args.boats.split(","):
        recs = helm_table(ROOT / "scenarios" / "boats" / f"{name}.toml", tws)
        rows += recs
        if args.json:
            continue
        r0 = recs[0]
        print(f"\n{r0['boat']}: sail CE {r0['ce_x_m']:.2f} m aft of FP, CLR (keel + rudders) "
              f"{r0['clr_x_m']:.2f} m, keel CP {r0['keel_cp_x_m']:.2f} m; lead "
              f"{r0['lead_pct_lwl']:.1f} % LWL ({r0['lead_keel_cp_pct_lwl']:.1f} % ahead of "
              "the keel CP)")
        print("    " + " ".join(f"{h:>7}" for _, h, _ in HELM_COLUMNS)
              + " | yaw moments kN m (+ luffs): " + " ".join(f"{h:>10}" for h in HELM_MOMENTS))
        for r in recs:
            cells = [f"{fmt.format(r[k]):>7}" for k, _, fmt in HELM_COLUMNS]
            mom = [f"{r[k] / 1e3:10.2f}" for k in HELM_MOMENTS]
            print("    " + " ".join(cells) + " | " + " " * 27 + " ".join(mom))
    wall = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"rows": rows, "wall_s": round(wall, 1),
                          "date": time.strftime("%Y-%m-%d")}))
    else:
        print(f"{len(rows)} steady states in {wall:.0f} s wall")
    return 0


def print_table(recs: list[dict]) -> None:
    if not recs:
        return
    print(f"\n{recs[0]['boat']} (LOA {recs[0]['loa_m']:.1f} m)")
    for kind in dict.fromkeys(r["kind"] for r in recs):
        sub = [r for r in recs if r["kind"] == kind]
        print(f"  {kind} ({sub[0]['sail_set']})")
        print("    " + " ".join(f"{h:>7}" for _, h, _ in COLUMNS))
        for r in sub:
            if "error" in r:
                print(f"    {r['tws_kn']:7.0f} error: {r['error']}")
                continue
            bad = set(r["outside"])
            cells = []
            for key, _, fmt in COLUMNS:
                v = r.get(key)
                txt = fmt.format(v) if isinstance(v, float) and math.isfinite(v) else "-"
                cells.append(f"{txt + ('*' if key in bad else ' '):>7}")
            print("    " + " ".join(cells))


if __name__ == "__main__":
    raise SystemExit(main())
