"""Benchmark: sweep throughput per task kind, in this process and on a LocalCluster of 1 and 2
workers, and the 2-worker / 1-worker speed-up.

    python benchmarks/sweep.py [--tasks polar,certificate,run,manoeuvres] [--variants N]
                               [--repeat R] [--json]

Task kinds (YD-41 variants of the rig height, so no two variants share a model):
  polar        one TWS (12 kn), orc mode, the default TWAs, every sail set (the issue's
               "thousands of variants per minute" case, once the kernel is compiled)
  certificate  the full ORC grid and every handicap figure
  run          the Monte Carlo start of scenarios/sweeps/start.toml (66 s at dt 0.1)
  manoeuvres   the manoeuvre table at 12 kn, a tack and a gybe (65 s each at dt 0.05)
Each figure is the median of R timed runs, the 1- and 2-worker runs interleaved (both
clusters open at once) so that a change in the machine's load hits both; a cluster's
start-up and its workers' first imports are not timed (one warm-up chunk per worker first).
"serial" is the same variants run in this process without Dask; "CPU s each" is its process
CPU time per variant, and "2 cores, CPU-bound" what two free cores could do at that cost
(the ceiling the engine is measured against). The machine's load average is printed
alongside: on a shared machine the ratio of one run beats absolute times.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"


def _spec(task: str, n: int):
    from yachtsim.sim.sweep.spec import sweep_from_dict

    heights = {"from": 15.0, "to": 15.0 + 0.01 * (n - 1), "n": n} if n > 1 else [16.2]
    if task == "run":
        data = {"task": "run", "base": str(ROOT / "scenarios" / "start-approach.toml"),
                "design": "random", "samples": n, "seed": 1,
                "parameters": {"manoeuvres[0].t_s": {"uniform": [14.0, 22.0]},
                               "manoeuvres[1].t_s": {"uniform": [32.0, 40.0]}}}
    else:
        data = {"task": task, "base": str(YD41), "parameters": {"rig.p_m": heights}}
        if task == "polar":
            data["polar"] = {"tws_kn": [12.0], "mode": "orc"}
        if task == "manoeuvres":
            data["manoeuvres"] = {"tws_kn": [12.0]}
    return sweep_from_dict(data, ROOT / "benchmarks" / f"{task}.toml")


def _time(engine, spec, variants, chunk: int | None) -> float:
    from yachtsim.sim.sweep.engine import run_sweep

    t = time.perf_counter()
    out = run_sweep(engine, spec.task, spec.options, variants, {}, chunk=chunk)
    wall = time.perf_counter() - t
    bad = [o for o in out.values() if o["status"] != "ok"]
    assert not bad, bad[0]["error"]
    return wall


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default="polar,certificate,run,manoeuvres")
    ap.add_argument("--variants", type=int, default=None,
                    help="variants per task (default: polar 16, certificate 8, run 8, "
                    "manoeuvres 4)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    from yachtsim.sim.sweep.engine import Engine, open_engine
    from yachtsim.sim.sweep.variants import build_variants

    defaults = {"polar": 16, "certificate": 8, "run": 8, "manoeuvres": 4}
    results: dict = {"date": time.strftime("%Y-%m-%d"), "cores": os.cpu_count(),
                     "load_before": os.getloadavg()[0], "tasks": {}}
    for task in args.tasks.split(","):
        n = args.variants or defaults[task]
        spec = _spec(task, n)
        variants = build_variants(spec)
        warm = build_variants(_spec(task, 2))
        row: dict = {"variants": n}
        serial = Engine("serial", 1)
        _time(serial, spec, warm[:1], None)
        walls, cpus = [], []
        for _ in range(args.repeat):
            c = time.process_time()
            walls.append(_time(serial, spec, variants, None))
            cpus.append(time.process_time() - c)
        row["serial_s"] = statistics.median(walls)
        row["cpu_s_per_variant"] = statistics.median(cpus) / n
        with open_engine(workers=1) as one, open_engine(workers=2) as two:
            engines = {1: one, 2: two}
            for w, eng in engines.items():
                _time(eng, spec, warm[:w], 1)  # imports and caches on every worker
            walls: dict[int, list[float]] = {1: [], 2: []}
            for _ in range(args.repeat):  # interleaved, so a change of load hits both
                for w, eng in engines.items():
                    walls[w].append(_time(eng, spec, variants, None))
        for w in (1, 2):
            row[f"workers{w}_s"] = statistics.median(walls[w])
            row[f"workers{w}_all_s"] = [round(x, 3) for x in walls[w]]
        for k in ("serial", "workers1", "workers2"):
            row[f"{k}_per_min"] = 60.0 * n / row[f"{k}_s"]
        row["cpu_bound_2_cores_per_min"] = 2 * 60.0 / row["cpu_s_per_variant"]
        row["speedup_2_vs_1"] = row["workers1_s"] / row["workers2_s"]
        row["engine_overhead_s_per_variant"] = (row["workers1_s"] - row["serial_s"]) / n
        results["tasks"][task] = row
    results["load_after"] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    print(f"sweep benchmark {results['date']}, {results['cores']} cores, load average "
          f"{results['load_before']:.1f} -> {results['load_after']:.1f}; medians of "
          f"{args.repeat} runs")
    print(f"{'task':<12}{'variants':>9}{'CPU s each':>11}{'2 cores, CPU-bound/min':>24}"
          f"{'serial/min':>11}{'1 worker/min':>13}{'2 workers/min':>14}{'2 vs 1':>7}"
          f"{'overhead s':>11}")
    for task, r in results["tasks"].items():
        print(f"{task:<12}{r['variants']:>9}{r['cpu_s_per_variant']:>11.3f}"
              f"{r['cpu_bound_2_cores_per_min']:>24.1f}{r['serial_per_min']:>11.1f}"
              f"{r['workers1_per_min']:>13.1f}{r['workers2_per_min']:>14.1f}"
              f"{r['speedup_2_vs_1']:>7.2f}{r['engine_overhead_s_per_variant']:>11.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
