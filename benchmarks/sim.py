"""Simulator speed: real-time factor of one boat and throughput of a 1000-boat ensemble.

    python benchmarks/sim.py [--json] [--seconds S] [--members N] [--dt S]

One boat: the steady beat (full force model: aero, hydro, restoring, damping, added mass,
autopilot, auto-trim) stepped for ``--seconds`` of sim time at dt = 0.02 s, without logging;
real-time factor = sim seconds / wall seconds (goal >= 50). Ensemble: the same boat as an
ensemble of ``--members`` (1000) boats with varied wind, stepped together (goal >= 1000
boat-seconds per wall second). Setup (VPP initial state, trim table) is not timed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--ensemble-seconds", type=float, default=4.0)
    ap.add_argument("--members", type=int, default=1000)
    ap.add_argument("--dt", type=float, default=0.02)
    args = ap.parse_args(argv)

    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.scenario import scenario_from_dict

    def scn(members: int):
        data = {"boat": "boats/yd41.toml", "duration_s": 600.0, "dt_s": args.dt,
                "wind": {"tws_kn": 12.0},
                "initial": {"mode": "steady", "twa_deg": "beat", "sail_set": "main+jib"}}
        if members > 1:
            data["ensemble"] = {"members": members, "seed": 1, "tws_sd_pct": 5.0,
                                "twd_sd_deg": 3.0}
        return scenario_from_dict(data, ROOT / "scenarios" / "bench.toml")

    one = setup_scenario(scn(1)).sim
    one.run(1.0)  # warm-up
    t0 = time.perf_counter()
    one.run(args.seconds)
    wall1 = time.perf_counter() - t0
    rtf = args.seconds / wall1

    ens = setup_scenario(scn(args.members)).sim
    ens.run(args.dt * 5)
    t0 = time.perf_counter()
    ens.run(args.ensemble_seconds)
    wall2 = time.perf_counter() - t0
    bsps = args.members * args.ensemble_seconds / wall2

    res = {"realtime_factor": round(rtf, 2), "ensemble_boat_seconds_per_s": round(bsps, 1),
           "dt_s": args.dt, "one_boat_step_us": round(wall1 / (args.seconds / args.dt) * 1e6, 1),
           "ensemble_members": args.members,
           "ensemble_step_ms": round(wall2 / (args.ensemble_seconds / args.dt) * 1e3, 2),
           "goals": {"realtime_factor": 50, "ensemble_boat_seconds_per_s": 1000}}
    if args.json:
        print(json.dumps(res))
    else:
        print(f"one boat, dt = {args.dt} s: {rtf:.1f} x real time "
              f"({res['one_boat_step_us']} us per step; goal 50 x)")
        print(f"{args.members}-boat ensemble: {bsps:.0f} boat-seconds per wall second "
              f"({res['ensemble_step_ms']} ms per step; goal 1000)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
