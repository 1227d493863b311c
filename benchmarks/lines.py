"""Lines-processing speed: offsets file -> hull parameters, and the GZ curve 0-180 deg.

    python benchmarks/lines.py [--json]

Prints the time to read and process the shipped ORC-40 offsets file (what a boat load costs)
and the time of the 37-angle GZ curve, free to trim and sink.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    from yachtsim.forces.lines.lpp import Flotation, process
    from yachtsim.forces.lines.offsets import read_offsets
    from yachtsim.forces.lines.stability import gz_curve

    path = ROOT / "scenarios" / "hulls" / "orc40.off"
    process(read_offsets(path), Flotation(displacement_kg=8300.0), with_gz=False)  # warm up
    t0 = time.perf_counter()
    off = read_offsets(path)
    t1 = time.perf_counter()
    r = process(off, Flotation(displacement_kg=8300.0), with_gz=False)
    t2 = time.perf_counter()
    gz = gz_curve(r.stripped.full, 8300.0 / 1025.0, r.sailing.lcg_m,
                  float(r.sailing.plane.c(r.sailing.lcg_m)) - 0.18)
    t3 = time.perf_counter()
    out = {
        "stations": len(off.stations),
        "points": int(sum(s.npt for s in off.stations)),
        "read_s": t1 - t0,
        "process_s": t2 - t1,
        "gz_37_angles_s": t3 - t2,
        "gz_converged": bool(np.all(gz.converged)),
    }
    if "--json" in sys.argv:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:16s} {v:.3f}" if isinstance(v, float) else f"{k:16s} {v}")


if __name__ == "__main__":
    main()
