"""Timing of the hydro model: build_hydro, hydro_forces_body and resistance_orc.

Usage: python benchmarks/hydro.py [BOAT] [--json]. Prints microseconds per call (median of
repeats) for batches of 1 and 1000. Budget (docs/HELPERS.md): body forces <= ~100 us for a
batch of 1 and <= ~3 ms for a batch of 1000.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

_HERE = Path(__file__).resolve().parent


def _time(fn, n: int) -> float:
    runs = []
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        runs.append((time.perf_counter() - t) / n * 1e6)
    return statistics.median(runs)


def main() -> None:
    from yachtsim.forces.boat import load_boat
    from yachtsim.forces.hydro import build_hydro, hydro_forces_body, resistance_orc

    ap = argparse.ArgumentParser()
    ap.add_argument("boat", nargs="?", default=str(_HERE.parent / "scenarios/boats/yd41.toml"))
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    boat = load_boat(a.boat)
    t = time.perf_counter()
    m = build_hydro(boat)
    out = {"boat": boat.name, "build_ms": (time.perf_counter() - t) * 1e3}
    rng = np.random.default_rng(0)
    for n in (1, 1000):
        nu = np.column_stack([rng.uniform(1, 4, n), rng.uniform(-0.3, 0.3, n),
                              np.zeros(n), rng.uniform(-0.1, 0.1, n), np.zeros(n),
                              rng.uniform(-0.1, 0.1, n)])
        eu = np.column_stack([rng.uniform(-0.4, 0.4, n), np.zeros(n), np.zeros(n)])
        d = rng.uniform(-0.1, 0.1, n)
        reps = 2000 if n == 1 else 50
        out[f"body_batch{n}_us"] = _time(lambda nu=nu, eu=eu, d=d: hydro_forces_body(
            m, nu, eu, d, 0.0, 6.0, 0.3), reps)
        v, h = nu[:, 0], np.abs(eu[:, 0])
        out[f"orc_batch{n}_us"] = _time(lambda v=v, h=h: resistance_orc(
            m, v, h, 4000.0, 6.0, twa_rad=0.7), reps // 4)
    if a.json:
        print(json.dumps(out))
    else:
        for k, val in out.items():
            print(f"{k:20s} {val if isinstance(val, str) else f'{val:10.1f}'}")


if __name__ == "__main__":
    main()
