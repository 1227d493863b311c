"""Startup costs of `yachtsim run` and `yachtsim polar`: imports and a scenario's setup, with
the per-boat user cache (yachtsim/cache.py) cold and warm.

Each figure is the median of ``--repeat`` fresh processes (wall and CPU seconds) of the
package in this checkout:

* ``import_run_s``: ``import yachtsim.cli.main, yachtsim.sim.api`` (what `yachtsim run` loads
  before it sets up a scenario); ``import_polar_s``: ``yachtsim.cli.main`` and the VPP;
* ``setup_cold_s`` / ``setup_warm_s``: ``sim.api.setup_scenario(SCENARIO)`` with an empty
  cache folder (the beat angle and trim table solved, then stored) and with the folder the
  cold run filled (read back); ``setup_off_s`` with the cache off (``YACHTSIM_CACHE_DIR=off``);
* ``heavy_imports``: which of scipy.interpolate / .optimize, matplotlib, dask, pandas,
  pyarrow each command imported.

    python benchmarks/startup.py [--repeat 3] [--scenario scenarios/tack.toml] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("scipy.interpolate", "scipy.optimize", "matplotlib", "dask", "pandas", "pyarrow")

_CHILD = r"""
import json, sys, time
w0, c0 = time.perf_counter(), time.process_time()
import yachtsim.cli.main
{imports}
w1, c1 = time.perf_counter(), time.process_time()
out = {{"import_wall_s": w1 - w0, "import_cpu_s": c1 - c0}}
if {setup!r}:
    from yachtsim.sim.api import setup_scenario
    setup_scenario({scenario!r})
    out["setup_wall_s"] = time.perf_counter() - w1
    out["setup_cpu_s"] = time.process_time() - c1
out["heavy"] = sorted(m for m in {heavy!r} if m in sys.modules)
print(json.dumps(out))
"""


def _child(imports: str, scenario: str | None, cache: str) -> dict:
    code = _CHILD.format(imports=imports, setup=scenario is not None, scenario=scenario,
                         heavy=HEAVY)
    # this checkout's package (``python -c`` puts the working folder first on sys.path)
    env = dict(os.environ, YACHTSIM_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _median(rows: list[dict], key: str) -> float:
    return round(statistics.median(r[key] for r in rows), 3)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scenario", default="scenarios/tack.toml")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    res: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        run = [_child("import yachtsim.sim.api", None, "off") for _ in range(a.repeat)]
        pol = [_child("import yachtsim.vpp.grids, yachtsim.vpp.model", None, "off")
               for _ in range(a.repeat)]
        cold, warm, off = [], [], []
        for i in range(a.repeat):
            folder = str(Path(tmp) / f"c{i}")
            cold.append(_child("", a.scenario, folder))
            warm.append(_child("", a.scenario, folder))
            off.append(_child("", a.scenario, "off"))
    res["import_run_s"] = {"wall": _median(run, "import_wall_s"),
                           "cpu": _median(run, "import_cpu_s")}
    res["import_polar_s"] = {"wall": _median(pol, "import_wall_s"),
                             "cpu": _median(pol, "import_cpu_s")}
    for name, rows in (("setup_cold_s", cold), ("setup_warm_s", warm), ("setup_off_s", off)):
        res[name] = {"wall": _median(rows, "setup_wall_s"), "cpu": _median(rows, "setup_cpu_s")}
    res["heavy_imports"] = {"run": run[0]["heavy"], "polar": pol[0]["heavy"],
                            "run_setup": warm[0]["heavy"]}
    res["scenario"] = a.scenario
    res["repeat"] = a.repeat
    if a.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"startup ({a.scenario}, median of {a.repeat} processes; wall / CPU seconds)")
    for k in ("import_run_s", "import_polar_s", "setup_cold_s", "setup_warm_s", "setup_off_s"):
        print(f"  {k:<16} {res[k]['wall']:7.3f} / {res[k]['cpu']:.3f}")
    w, c = res["setup_warm_s"], res["setup_cold_s"]
    print(f"  warm cache setup is {c['cpu'] / max(w['cpu'], 1e-9):.1f}x less CPU than cold")
    for k, v in res["heavy_imports"].items():
        print(f"  heavy imports ({k}): {', '.join(v) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
