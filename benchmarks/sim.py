"""Simulator speed: one boat's real-time factor, ensemble throughput, first-run compile time.

    python benchmarks/sim.py [--json] [--seconds S] [--members 1,100,1000,10000] [--dt S]
                             [--repeats N] [--no-cli] [--no-compile]

* **One boat, stepping**: the steady beat (full force model: aero, hydro, restoring, damping,
  added mass, autopilot, auto-trim) stepped for ``--seconds`` of sim time at dt = 0.02 s,
  without logging; real-time factor = sim seconds / wall seconds (issue 19 goal >= 1000),
  and the compiled RK4 step alone (the kernel, no controller).
* **End to end**: ``yachtsim run scenarios/tack.toml`` (120 s with its MCAP log) in a fresh
  process, wall time including process start, the kernel loaded from its cache (goal:
  120 s in at most 1.2 s, 100 x).
* **Ensembles**: the same boat as ensembles of ``--members`` boats with varied wind, stepped
  together: boat-seconds per wall second (goal >= 20,000 at 10,000 members).
* **First-run compile time**: a fresh process with an empty numba cache folder sets the
  scenario up and takes one step (compiling the kernel); the same with the cache filled.

Setup (VPP initial state, trim table) is not timed in the stepping figures. Medians of
``--repeats`` runs. The force models before issue 19 (numpy batches and float fast paths)
are gone; their figures on this machine are in the commit that removed them and in
``docs/sim.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def _scn(members: int, dt: float):
    from yachtsim.sim.scenario import scenario_from_dict

    data = {"boat": "boats/yd41.toml", "duration_s": 600.0, "dt_s": dt,
            "wind": {"tws_kn": 12.0},
            "initial": {"mode": "steady", "twa_deg": "beat", "sail_set": "main+jib"}}
    if members > 1:
        data["ensemble"] = {"members": members, "seed": 1, "tws_sd_pct": 5.0,
                            "twd_sd_deg": 3.0}
    return scenario_from_dict(data, ROOT / "scenarios" / "bench.toml")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(
        os.pathsep)
    return env


def one_boat(seconds: float, dt: float, repeats: int) -> dict[str, float]:
    import numpy as np
    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.dynamics import act_rows
    from yachtsim.sim.integrator import step_members

    sim = setup_scenario(_scn(1, dt)).sim
    sim.run(1.0)  # warm-up
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.run(seconds)
        walls.append(time.perf_counter() - t0)
    wall = statistics.median(walls)
    st = sim.state
    x = np.concatenate([st.eta, st.nu], axis=1)
    a = act_rows(st.act, 1)
    wind = sim._wind3()
    cur = sim._cur
    n = 2000
    ks = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            step_members(sim.dyn.kernel, x, dt, a, a, wind, cur)
        ks.append((time.perf_counter() - t0) / n)
    k = statistics.median(ks)
    return {"realtime_factor": seconds / wall, "step_us": wall / (seconds / dt) * 1e6,
            "kernel_step_us": k * 1e6, "kernel_realtime_factor": dt / k}


def ensembles(members: list[int], dt: float, repeats: int) -> dict[str, float]:
    from yachtsim.sim.api import setup_scenario

    out = {}
    for m in members:
        sim = setup_scenario(_scn(m, dt)).sim
        sim.run(dt * 2)
        steps = max(5, min(200, int(20000 / m)))
        walls = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            sim.run(steps * dt)
            walls.append(time.perf_counter() - t0)
        out[str(m)] = m * steps * dt / statistics.median(walls)
    return out


def cli_tack(repeats: int) -> dict[str, float]:
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats + 1):  # the first run may fill the caches
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "yachtsim", "run", "scenarios/tack.toml",
                            "-o", str(Path(tmp) / f"t{i}.mcap")], cwd=ROOT, env=_env(),
                           check=False, capture_output=True)
            if i:
                walls.append(time.perf_counter() - t0)
    wall = statistics.median(walls)
    return {"tack_cli_wall_s": wall, "tack_cli_realtime_factor": 120.0 / wall}


def compile_time(dt: float) -> dict[str, float]:
    code = (f"import time, sys; sys.path.insert(0, {str(ROOT)!r}); t0 = time.perf_counter()\n"
            "from benchmarks.sim import _scn\n"
            "from yachtsim.sim.api import setup_scenario\n"
            f"s = setup_scenario(_scn(1, {dt!r})).sim; s.run({dt!r})\n"
            "print(time.perf_counter() - t0)")
    with tempfile.TemporaryDirectory() as tmp:
        env = _env()
        env["NUMBA_CACHE_DIR"] = tmp
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                    capture_output=True, text=True).stdout.split()[-1])
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                    capture_output=True, text=True).stdout.split()[-1])
    return {"first_run_setup_s": cold, "cached_setup_s": warm, "compile_s": cold - warm}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--members", default="1,100,1000,10000")
    ap.add_argument("--dt", type=float, default=0.02)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-cli", action="store_true", help="skip the yachtsim run timing")
    ap.add_argument("--no-compile", action="store_true", help="skip the compile-time runs")
    args = ap.parse_args(argv)
    res: dict[str, object] = {"date": time.strftime("%Y-%m-%d"), "dt_s": args.dt,
                              "repeats": args.repeats}
    res.update(one_boat(args.seconds, args.dt, args.repeats))
    res["ensemble_boat_seconds_per_s"] = ensembles(
        [int(m) for m in args.members.split(",") if m], args.dt, args.repeats)
    if not args.no_cli:
        res.update(cli_tack(args.repeats))
    if not args.no_compile:
        res.update(compile_time(args.dt))
    res["goals"] = {"realtime_factor": 1000, "tack_cli_realtime_factor": 100,
                    "ensemble_boat_seconds_per_s_10000": 20000}
    if args.json:
        print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v)
                          for k, v in res.items()}))
        return 0
    print(f"one boat, dt = {args.dt} s, stepping (autopilot, auto-trim, full model): "
          f"{res['realtime_factor']:.0f} x real time ({res['step_us']:.0f} us a step)")
    print(f"  the compiled RK4 step alone: {res['kernel_step_us']:.1f} us "
          f"({res['kernel_realtime_factor']:.0f} x real time)")
    if "tack_cli_wall_s" in res:
        print(f"yachtsim run scenarios/tack.toml (120 s, MCAP log, process start): "
              f"{res['tack_cli_wall_s']:.2f} s wall = {res['tack_cli_realtime_factor']:.0f} x")
    for m, v in res["ensemble_boat_seconds_per_s"].items():  # type: ignore[union-attr]
        print(f"ensemble of {m:>5} members: {v:,.0f} boat-seconds per wall second")
    if "compile_s" in res:
        print(f"first run (empty kernel cache): setup + one step {res['first_run_setup_s']:.1f} s"
              f", cached {res['cached_setup_s']:.1f} s: compiling takes {res['compile_s']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
