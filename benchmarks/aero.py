"""Timing of the aero model: `python benchmarks/aero.py [--json] [--boat FILE]`.

Prints the cost of one call of aero_forces_body and aero_orc for batches of 1 and 1000
(budget in docs/HELPERS.md: <= ~100 us for 1, <= ~3 ms for 1000).
"""

from __future__ import annotations

import argparse
import json
import timeit
from pathlib import Path

import numpy as np
from yachtsim.forces.aero import aero_forces_body, aero_orc, build_aero
from yachtsim.forces.boat import load_boat

ROOT = Path(__file__).resolve().parent.parent


def _best(fn, number: int, repeat: int = 5) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--boat", default=str(ROOT / "scenarios" / "boats" / "yd41.toml"))
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    t0 = timeit.default_timer()
    m = build_aero(load_boat(a.boat))
    t_build = timeit.default_timer() - t0
    rng = np.random.default_rng(0)
    out: dict[str, float] = {"build_aero_ms": t_build * 1e3}
    for n in (1, 1000):
        e = np.column_stack([rng.uniform(-0.4, 0.4, n), rng.uniform(-0.05, 0.05, n),
                             rng.uniform(0, 6.28, n)])
        nu = np.column_stack([rng.uniform(0, 4, n), rng.uniform(-0.3, 0.3, n), np.zeros(n),
                              rng.uniform(-0.1, 0.1, n), np.zeros(n), rng.uniform(-0.1, 0.1, n)])
        k = np.arange(n) % len(m.sail_sets)
        twd = rng.uniform(0, 6.28, n)
        if n == 1:
            args = (m, int(k[0]), 0.9, 1.0, 6.0, float(twd[0]), e[0], nu[0], 5.5, 0.5)
        else:
            args = (m, k, 0.9, 1.0, 6.0, twd, e, nu, 5.5, 0.5)
        num = 2000 if n == 1 else 50
        out[f"aero_forces_body_batch{n}_us"] = _best(lambda a=args: aero_forces_body(*a),
                                                     num) * 1e6
        kk = 0 if n == 1 else k
        twa = rng.uniform(0.3, 3.1, n) if n > 1 else 0.8
        out[f"aero_orc_batch{n}_us"] = _best(
            lambda kk=kk, twa=twa: aero_orc(m, kk, 6.0, twa, 3.0, 0.2, 0.9, 1.0), num) * 1e6
    if a.json:
        print(json.dumps(out))
    else:
        for key, val in out.items():
            print(f"{key:32s} {val:10.1f}")


if __name__ == "__main__":
    main()
