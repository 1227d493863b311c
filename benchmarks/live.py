"""Wall-clock figures of `yachtsim live` (not asserted by tests; the machine is shared).

    python benchmarks/live.py [--seconds 20] [--scenario scenarios/steady-beat.toml]

1. Pacing at 1x real time with every output on (MCAP log, NMEA to a local UDP socket, the
   control port polled): overruns, resyncs, worst lateness, step time median / p99 / max
   against the 20 ms budget, achieved real-time factor.
2. Headroom: the same loop at 10x and 25x (budget 2 ms and 0.8 ms): overruns and step times.
3. Sentence rates measured at the receiving socket (wall clock): per sentence, the rate and
   the spread (standard deviation) of the intervals.
4. Control latency: {"rudder_deg": +-8} datagrams sent every 2 s; the time from the send to
   the first RSA sentence whose rudder angle moved towards the command (end to end through
   the loop, the actuator's first step and the 10 Hz instrument output).
"""

from __future__ import annotations

import argparse
import json
import socket
import sys
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def _session(scenario: Path, realtime: float, log_path: Path | None, nmea_port: int,
             control: bool):
    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.live.clock import WallClock
    from yachtsim.sim.live.inputs import UdpControl
    from yachtsim.sim.live.instruments import NmeaOutput
    from yachtsim.sim.live.livelog import LiveLog
    from yachtsim.sim.live.session import LiveSession, SessionConfig

    setup = setup_scenario(scenario, n=1, ensemble=False)
    epoch = time.time()
    log = LiveLog(setup, log_path, origin_deg=(59.47, 24.80),
                  start_epoch_ns=int(epoch * 1e9)) if log_path else None
    ctl = UdpControl("127.0.0.1", 0) if control else None
    nmea = NmeaOutput("127.0.0.1", nmea_port)
    s = LiveSession(setup, SessionConfig(realtime=realtime, epoch_s=epoch), clock=WallClock(),
                    control=ctl, nmea=nmea, log=log)
    return s, log, ctl, nmea


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="length of the 1x run")
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "steady-beat.toml"))
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(0.2)
    got: list[tuple[float, str]] = []
    stop = threading.Event()

    def receive() -> None:
        while not stop.is_set():
            try:
                data = rx.recv(65535)
            except TimeoutError:
                continue
            now = time.perf_counter()
            got.extend((now, x) for x in data.decode("ascii").split("\r\n") if x)

    th = threading.Thread(target=receive, daemon=True)
    th.start()
    out: dict = {"date": datetime.now(UTC).strftime("%Y-%m-%d"), "scenario": args.scenario}
    with tempfile.TemporaryDirectory() as d:
        s, log, ctl, nmea = _session(Path(args.scenario), 1.0, Path(d) / "b.mcap",
                                     rx.getsockname()[1], True)
        sends: list[tuple[float, float]] = []

        def commander() -> None:
            tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            k = 0
            time.sleep(1.0)
            while not stop.is_set() and k < int(args.seconds / 2) - 1:
                val = 8.0 if k % 2 == 0 else -8.0
                sends.append((time.perf_counter(), val))
                tx.sendto(json.dumps({"rudder_deg": val}).encode(), ctl.address)
                k += 1
                time.sleep(2.0)
            tx.close()

        cm = threading.Thread(target=commander, daemon=True)
        cm.start()
        rep = s.run(args.seconds)
        log.close()
        ctl.close()
        nmea.close()
        out["realtime_1x"] = rep["pacing"]
        time.sleep(0.3)
        lines = list(got)
        # rates per sentence at the receiver
        per: dict[str, list[float]] = {}
        for t, line in lines:
            key = line[3:6] if line.startswith("$") else "AIS"
            if key == "MWV":
                key += "_" + line.split(",")[2]
            per.setdefault(key, []).append(t)
        rates = {}
        for k, ts in sorted(per.items()):
            ts = np.asarray(ts)
            if ts.size > 2:
                dt = np.diff(ts)
                rates[k] = {"n": int(ts.size), "hz": round((ts.size - 1) / (ts[-1] - ts[0]), 3),
                            "interval_sd_ms": round(float(np.std(dt)) * 1e3, 2)}
        out["sentence_rates"] = rates
        # control latency: send -> first RSA moved towards the command
        rsa = [(t, float(line.split(",")[1])) for t, line in lines if line[3:6] == "RSA"]
        lat = []
        for t0, val in sends:
            prev = [r for t, r in rsa if t <= t0]
            if not prev:
                continue
            r0 = prev[-1]
            for t, r in rsa:
                if t > t0 and (r - r0) * np.sign(val - r0) > 0.05:
                    lat.append(t - t0)
                    break
        out["control_latency_ms"] = {
            "n": len(lat), "median": round(float(np.median(lat)) * 1e3, 1) if lat else None,
            "max": round(float(np.max(lat)) * 1e3, 1) if lat else None,
            "note": "send -> first RSA moved towards the command (loop + actuator + 10 Hz "
                    "output period)"}
        for factor in (10.0, 25.0):
            s, log, ctl, nmea = _session(Path(args.scenario), factor, Path(d) / f"f{factor}.mcap",
                                         rx.getsockname()[1], False)
            rep = s.run(min(args.seconds, 10.0) * factor / 2)
            log.close()
            nmea.close()
            out[f"realtime_{factor:g}x"] = rep["pacing"]
    stop.set()
    th.join(1.0)
    rx.close()
    if args.json:
        json.dump(out, sys.stdout, indent=2)
        print()
        return 0
    print(f"yachtsim live benchmark, {out['date']}, {Path(args.scenario).name}")
    for key in ("realtime_1x", "realtime_10x", "realtime_25x"):
        p = out[key]
        print(f"{key:13s} steps {p['steps']:5d}  budget {p['budget_ms']:6.2f} ms  step median "
              f"{p['step_median_ms']:.2f} p99 {p['step_p99_ms']:.2f} max {p['step_max_ms']:.2f}"
              f" ms  overruns {p['overruns']} ({100 * p['overruns'] / p['steps']:.1f} %) "
              f"resyncs {p['resyncs']} max late {p['max_late_s'] * 1e3:.1f} ms  achieved "
              f"x{p['realtime_factor']:.3f}")
    print("sentence rates at the receiver (wall clock):")
    for k, r in out["sentence_rates"].items():
        print(f"  {k:6s} {r['hz']:6.2f} Hz  n {r['n']:4d}  interval sd {r['interval_sd_ms']} ms")
    c = out["control_latency_ms"]
    print(f"control latency: median {c['median']} ms, max {c['max']} ms over {c['n']} "
          f"commands ({c['note']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
