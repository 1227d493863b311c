"""The screenshots of docs/live.md: a two-boat start session in the rerun views, headless.

    python benchmarks/live_screenshots.py [--out docs/img]

Runs two `yachtsim live` processes on loopback (start-yd41 as master, start-yd41-b with
--follow, 10x real time), turns the master's MCAP into a recording (`yachtsim view --rerun`),
and saves the whole layout and the tactical view at the moment the two boats pass (t = 34 s)
with benchmarks/screenshots.py's headless viewer (needs a Vulkan driver; Mesa's lavapipe
works without a GPU).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _shots_module():
    spec = importlib.util.spec_from_file_location("yachtsim_screenshots",
                                                  ROOT / "benchmarks" / "screenshots.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses need the module registered
    spec.loader.exec_module(mod)
    return mod


def _port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    args = ap.parse_args()
    shots = _shots_module()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    with tempfile.TemporaryDirectory() as d:
        work = Path(d)
        pa, pb = _port(), _port()
        cmd = [sys.executable, "-m", "yachtsim", "live", "--realtime", "10", "--json"]
        b = subprocess.Popen(cmd + [str(ROOT / "scenarios" / "start-yd41-b.toml"), "--follow",
                                    "--duration", "60", "--peer", f"udp://127.0.0.1:{pa}",
                                    "--peer-listen", str(pb), "--no-log"],
                             env=env, stdout=subprocess.DEVNULL)
        subprocess.run(cmd + [str(ROOT / "scenarios" / "start-yd41.toml"), "--duration", "70",
                              "--peer", f"udp://127.0.0.1:{pb}", "--peer-listen", str(pa), "-o",
                              str(work / "a.mcap")], env=env, check=True,
                       stdout=subprocess.DEVNULL)
        b.wait(60)
        rrd = work / "a.rrd"
        subprocess.run([sys.executable, "-m", "yachtsim", "view", str(work / "a.mcap"),
                        "--rerun", str(rrd)], env=env, check=True, stdout=subprocess.DEVNULL)
        wanted = (shots.Shot("live-start-34s.png", 34.0),
                  shots.Shot("live-start-tactical-34s.png", 34.0, "Tactical", maximize=True))
        with shots.headless_viewer() as client:
            for p in shots.shoot(client, rrd, wanted, out):
                print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
