"""Cost of MCAP logging per 50 Hz simulation step, one boat.

Each step logs what the simulator logs: state (13 fields), controls, forces (12 fields), wind,
pose (-> /tf, PoseInFrame, LocationFix) and two part angles. The figure includes the writer's
deferred encoding (flushes) and the close. Prints µs per step and % of a nominal 1 ms step;
``--json`` prints one JSON object.

    python benchmarks/logging_cost.py [--steps 15000] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time

STATE_KEYS = ["speed_kn", "heel_deg", "heading_deg", "twa_deg", "tws_kn", "awa_deg", "aws_kn",
              "leeway_deg", "rudder_deg", "north_m", "east_m", "pitch_deg", "yaw_rate_deg_s"]
FORCE_KEYS = [f"{part}_{c}" for part in ("sail", "hull", "keel", "rudder") for c in ("X_N", "Y_N",
                                                                                  "K_Nm")]


def run(steps: int, step_s: float = 1e-3) -> dict[str, float]:
    from yachtsim.logs.mcap_writer import RunWriter
    from yachtsim.logs.meshes import demo_boat_meshes

    dt = 0.02
    states = []
    for i in range(steps):  # inputs prepared outside the timed loop (the sim has them already)
        t = i * dt
        s = {k: math.sin(0.01 * i + j) for j, k in enumerate(STATE_KEYS)}
        f = {k: 100.0 * math.cos(0.01 * i + j) for j, k in enumerate(FORCE_KEYS)}
        states.append((t, s, f, (0.1 * i, 0.05 * i, 0.0, 0.2, 0.01, 1.0 + 1e-3 * i)))
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bench.mcap")
        # warm-up: imports and first-call costs, not part of a step
        with RunWriter(os.path.join(d, "warm.mcap")) as w:
            w.write_pose("boat", 0.0, 0, 0, 0, 0, 0, 0)
            w.write_state("boat", 0.0, states[0][1])
        t0 = time.perf_counter()
        with RunWriter(path, origin_lat_deg=50.8, origin_lon_deg=-1.3) as w:
            w.write_scene("boat", 0.0, demo_boat_meshes())
            for t, s, f, pose in states:
                w.write_state("boat", t, s)
                w.write_controls("boat", t, {"rudder_deg": s["rudder_deg"], "main_sheet": 0.5})
                w.write_forces("boat", t, f)
                w.write_wind("boat", t, {"tws_kn": 12.0, "twd_deg": 45.0})
                w.write_pose("boat", t, *pose)
                w.write_parts("boat", t, {"main": 0.3, "rudder": -0.05})
        total = time.perf_counter() - t0
        size = os.path.getsize(path)
        from yachtsim.logs.mcap_reader import read_track
        from yachtsim.logs.mcap_writer import write_run

        t1 = time.perf_counter()
        tracks = read_track(path)
        read_s = time.perf_counter() - t1
        t2 = time.perf_counter()
        write_run(os.path.join(d, "batch.mcap"), tracks, origin_lat_deg=50.8, origin_lon_deg=-1.3)
        batch_s = time.perf_counter() - t2
        # rerun live view (file sink only, as without a viewer), every 2nd step, sent by a
        # background thread: the call cost is what the simulation thread pays
        from yachtsim.logs.rerun_view import LiveView

        t3 = time.perf_counter()
        in_call = 0.0
        with LiveView(("boat",), meshes={"boat": demo_boat_meshes()},
                      path=os.path.join(d, "live.rrd"), spawn=False, every_n=2) as lv:
            for t, s, f, pose in states:
                a = time.perf_counter()
                lv.log_step("boat", t, s, pose=pose, forces=f, parts={"main": 0.3})
                in_call += time.perf_counter() - a
        live_s = time.perf_counter() - t3
    per_step_us = total / steps * 1e6
    return {
        "steps": steps,
        "sim_seconds": steps * dt,
        "per_step_us": round(per_step_us, 2),
        "percent_of_1ms_step": round(per_step_us / (step_s * 1e6) * 100.0, 2),
        "file_bytes": size,
        "bytes_per_step": round(size / steps, 1),
        "messages_per_step": 9,
        "read_back_us_per_step": round(read_s / steps * 1e6, 2),
        "write_run_batch_us_per_step": round(batch_s / steps * 1e6, 2),
        "rerun_live_call_us_per_step": round(in_call / steps * 1e6, 2),
        "rerun_live_total_us_per_step": round(live_s / steps * 1e6, 2),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=15000, help="50 Hz steps (default 15000 = 5 min)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    a = ap.parse_args(argv)
    res = run(a.steps)
    if a.json:
        print(json.dumps(res))
    else:
        print(f"MCAP logging, one boat, 50 Hz, {res['steps']} steps "
              f"({res['sim_seconds']:.0f} s sim)")
        print(f"  {res['per_step_us']:.1f} µs per step = {res['percent_of_1ms_step']:.1f} % of a "
              f"1 ms step (budget 10 %)")
        print(f"  file {res['file_bytes'] / 1e6:.2f} MB, {res['bytes_per_step']:.0f} B per step")
        print(f"  read back {res['read_back_us_per_step']:.1f} µs per step; whole-run write_run "
              f"{res['write_run_batch_us_per_step']:.1f} µs per step")
        print("  rerun LiveView (every 2nd step, file sink): "
              f"{res['rerun_live_call_us_per_step']:.1f} µs per step in the call, "
              f"{res['rerun_live_total_us_per_step']:.1f} µs per step "
              "of wall time with its background thread in a loop that never sleeps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
