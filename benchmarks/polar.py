"""Benchmark: the default ORC polar grid of the YD-41 (7 TWS x 8 TWA + beat and run, every
sail set, FLAT / REEF / crew optimised) in both modes.

    /tmp/venv/bin/python benchmarks/polar.py [--json] [--boat FILE] [--repeat N]

Prints compute_s (process CPU time of the solve, models already built; one core), the
number of points, model calls and evaluated points, and the wall time of a CLI call.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--boat", default=str(ROOT / "scenarios" / "boats" / "yd41.toml"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-cli", action="store_true", help="skip the CLI wall-time run")
    args = ap.parse_args()

    import numpy as np
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.grids import solve_polar
    from yachtsim.vpp.model import BoatForces

    t0 = time.perf_counter()
    model = BoatForces(load_boat(args.boat))
    build_s = time.perf_counter() - t0
    out: dict = {"boat": Path(args.boat).name, "build_s": build_s}
    for mode in ("orc", "balanced"):
        best = None
        for _ in range(args.repeat):
            p = solve_polar(model, mode=mode)
            if best is None or p.compute_s < best.compute_s:
                best = p
        assert best is not None
        solver = best.meta["solver"]
        res = np.nanmax(best.grid["residual_rel"])
        out[mode] = {
            "compute_s": round(best.compute_s, 4),
            "points": int(best.tws_kn.size * (best.twa_deg.size + 2)),
            "point_sail_sets": int(best.tws_kn.size * (best.twa_deg.size + 2)
                                   * len(best.sail_sets)),
            "not_converged": best.n_not_converged,
            "max_residual_rel": float(res),
            "model_calls": solver["model_calls"], "model_points": solver["model_points"],
            "speed_12kn_kn": [round(float(v), 3) for v in best.speed_kn[3]],
        }
    if not args.no_cli:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "yachtsim", "polar", args.boat, "--json"],
                       check=False, capture_output=True)
        out["cli_wall_s"] = round(time.perf_counter() - t, 3)
    out["compute_s"] = out["orc"]["compute_s"]
    out["points"] = out["orc"]["points"]
    if args.json:
        print(json.dumps(out))
    else:
        print(f"boat {out['boat']}: models built in {build_s:.3f} s")
        for mode in ("orc", "balanced"):
            r = out[mode]
            print(f"{mode:9s} compute_s {r['compute_s']:.3f}  points {r['points']} "
                  f"({r['point_sail_sets']} with sail sets)  model calls {r['model_calls']}  "
                  f"model points {r['model_points']}  not converged {r['not_converged']}  "
                  f"max residual {r['max_residual_rel']:.1e}")
        if "cli_wall_s" in out:
            print(f"CLI `yachtsim polar --json` wall time {out['cli_wall_s']:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
