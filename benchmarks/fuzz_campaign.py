"""Fuzz campaign: mutated boat, scenario, offsets and log files, bad options, output paths,
special files, a full disk and signals, each run through the CLI and judged by the contract.

    python benchmarks/fuzz_campaign.py [--seed 1] [--per-kind N] [--kinds a,b] [--json]
                                       [--failures FILE]

The contract (README, "A tour of the CLI"; docs/conventions.md): exit status 0, 1 or 2; no
traceback; one line per user mistake; no NaN or inf in any output; no input file changed; no
partial file under a final name and no temporary file left behind; identical runs give
identical bytes. A case whose input is impossible (a units mistake, 1e308, a degenerate hull)
must also be refused (exit 2): accepting it is "silent nonsense".

Cases run in a worker process (address space limited to 6 GB, so a read of /dev/zero cannot
take the machine down) that calls ``yachtsim.cli.main.main`` in-process; a case that does not
finish in its time limit is a hang (the worker is killed and restarted). Signal cases start a
real ``yachtsim run`` process. The full-disk cases need root (a 256 kB tmpfs); without it they
are skipped. Prints, per mutation kind, the number of runs and how many ended as promised.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
BOATS = ROOT / "scenarios" / "boats"
DATA = ROOT / "tests" / "data"
HULL = ROOT / "scenarios" / "hulls" / "orc40.off"
NAN_RE = re.compile(r"(?<![A-Za-z_])(nan|-?inf|-?infinity)(?![A-Za-z_])", re.I)
TIME_LIMIT_S = 40.0


# ------------------------------------------------------------------ TOML writing
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def dumps(data: dict[str, Any]) -> str:
    lines: list[str] = []

    def table(prefix: str, d: dict[str, Any]) -> None:
        for k, v in d.items():
            if not (isinstance(v, dict) or (isinstance(v, list) and v
                                            and all(isinstance(x, dict) for x in v))):
                lines.append(f"{k} = {_toml_value(v)}")
        for k, v in d.items():
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                lines.append(f"\n[{name}]")
                table(name, v)
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                for item in v:
                    lines.append(f"\n[[{name}]]")
                    table(name, item)

    table("", data)
    return "\n".join(lines) + "\n"


def _paths(d: Any, prefix: tuple = ()) -> list[tuple]:
    out = []
    if isinstance(d, dict):
        for k, v in d.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(d, list) and d and all(isinstance(x, dict) for x in d):
        for i, v in enumerate(d):
            out += _paths(v, prefix + (i,))
    else:
        out.append(prefix)
    return out


def _get(d: Any, path: tuple) -> Any:
    for k in path:
        d = d[k]
    return d


def _set(d: Any, path: tuple, value: Any) -> None:
    for k in path[:-1]:
        d = d[k]
    if value is _DELETE:
        del d[path[-1]]
    else:
        d[path[-1]] = value


_DELETE = object()

# ------------------------------------------------------------------ case generation
SIGNED = ("lcb_m", "lcf_m", "z_m", "vcg_m", "x_root_le_m", "z_root_m", "sweep_deg", "x_mast_m",
          "lcg_m", "measured_freeboard")
MAIN_DIMS = ("loa_m", "lwl_m", "bwl_m", "tc_m", "volume_m3", "beam_max_m", "draft_max_m",
             "mass_kg", "p_m", "e_m", "i_m", "j_m", "amax_m2", "wetted_area_m2", "span_m",
             "root_chord_m", "hlu_m", "weight_kg")


def boat_value_mutations(value: Any, key: str) -> list[tuple[str, Any, bool]]:
    """(mutation kind, new value, must be refused)."""
    if isinstance(value, bool):
        return [("type", "yes", True), ("type", 1, True)]
    if isinstance(value, str):
        return [("type", 3.5, True), ("string", "x" * 300, key != "name" and key != "description"
                                      and key != "offsets_file"), ("string", "", False)]
    if isinstance(value, list):
        return [("type", "list", True), ("nested", [[[[1.0]]]], True), ("list", [], False)]
    signed = any(key.startswith(s) for s in SIGNED)
    out = [("huge", 1e308, True), ("huge", -1e308, True), ("bigint", 10**400, True),
           ("type", "12.5", True), ("type", [value], True)]
    if isinstance(value, int | float):
        if value:
            out.append(("x1000", value * 1000.0, True))
            out.append(("/1000", value / 1000.0, any(key.startswith(m) for m in MAIN_DIMS)))
        if not signed:
            out.append(("negative", -abs(value) - 1.0, True))
        out.append(("tiny", 1e-300, any(key.startswith(m) for m in MAIN_DIMS)))
    return out


def gen_boat(rng: random.Random, n: int) -> list[dict]:
    cases = []
    for src in ("yd41.toml", "orc40.toml", "sportboat.toml"):
        base = tomllib.loads((BOATS / src).read_text())
        for path in _paths(base):
            v = _get(base, path)
            key = str(path[-1])
            for kind, nv, refuse in boat_value_mutations(v, key):
                cases.append({"kind": "boat:" + kind, "src": src, "path": list(path),
                              "value": repr(nv)[:60], "refuse": refuse, "_v": nv})
            cases.append({"kind": "boat:delete", "src": src, "path": list(path),
                          "value": "(deleted)", "refuse": None, "_v": _DELETE})
    rng.shuffle(cases)
    cases = cases[:n]
    commands = ["boat", "sails", "forces", "polar", "certificate"]
    out = []
    for i, c in enumerate(cases):
        data = tomllib.loads((BOATS / c["src"]).read_text())
        try:
            _set(data, tuple(c["path"]), c.pop("_v"))
        except (KeyError, IndexError):
            continue
        text = dumps(data)
        cmd = commands[i % len(commands)]
        argv = {"boat": ["boat", "check", "{d}/boat.toml"], "sails": ["sails", "{d}/boat.toml"],
                "forces": ["forces", "{d}/boat.toml", "--tws-kn", "12", "--twa-deg", "45",
                           "--speed-kn", "6.5", "--heel-deg", "20", "--json"],
                "polar": ["polar", "{d}/boat.toml", "--tws-kn", "8,16", "--twa-deg", "60,150",
                          "-o", "{d}/polar.json"],
                "certificate": ["certificate", "{d}/boat.toml", "-o", "{d}/cert.txt"]}[cmd]
        c.update(argv=argv, files={"boat.toml": text}, cmd=cmd)
        if c["src"] == "orc40.toml":  # keep relative references working
            pass
        out.append(c)
    return out


def gen_boat_structure(rng: random.Random) -> list[dict]:
    yd = (BOATS / "yd41.toml").read_text()
    raw = yd.encode()
    cases = []

    def add(kind: str, content: str | bytes, refuse: bool = True) -> None:
        cases.append({"kind": "boat-structure:" + kind, "argv": ["boat", "check", "{d}/boat.toml"],
                      "files": {"boat.toml": content}, "refuse": refuse})

    add("deep-array", yd + "x = " + "[" * 5000 + "]" * 5000 + "\n")
    add("deep-inline", yd + "x = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n")
    add("deep-array-in-field", yd.replace("loa_m = 12.5", "loa_m = " + "[" * 200 + "1"
                                          + "]" * 200))
    add("5001-digit-int", yd.replace("loa_m = 12.5", "loa_m = " + "9" * 5001))
    add("4000-digit-int", yd.replace("loa_m = 12.5", "loa_m = " + "9" * 4000))
    add("empty", "")
    add("binary", bytes(range(256)) * 20)
    add("utf16", yd.encode("utf-16"))
    add("nul-bytes", yd.replace("[keel]", "[keel]\x00"))
    add("long-key", yd + "a" * 100000 + " = 1\n")
    add("long-string", yd.replace('name = "YD-41"', 'name = "' + "y" * 1_000_000 + '"'),
        refuse=True)
    add("big-file", yd + "# " + "c" * 6_000_000 + "\n")
    for _ in range(12):
        cut = rng.randrange(1, len(raw))
        add("truncated", raw[:cut], refuse=None)
    for _ in range(12):
        b = bytearray(raw)
        for _k in range(rng.randrange(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        add("byte-flip", bytes(b), refuse=None)
    return cases


SCN_MUTATIONS: list[tuple[str, tuple, Any, bool]] = [
    ("huge", ("duration_s",), 1e308, True),
    ("bigint", ("duration_s",), 10**400, True),
    ("long-run", ("duration_s",), 1e9, True),
    ("tiny-dt", ("dt_s",), 1e-9, True),
    ("huge", ("dt_s",), 1e308, True),
    ("members", ("ensemble", "members"), 10**12, True),
    ("members", ("ensemble", "members"), 10**400, True),
    ("sail-set", ("initial", "sail_set"), 99, True),
    ("sail-set", ("initial", "sail_set"), 1.5, True),
    ("sail-set", ("initial", "sail_set"), -5, True),
    ("sail-set", ("initial", "sail_set"), "spinnaker9", True),
    ("origin", ("outputs", "origin_lon_deg"), 200.0, True),
    ("origin", ("outputs", "origin_lat_deg"), 95.0, True),
    ("origin", ("outputs", "origin_lon_deg"), 1e308, True),
    ("spread", ("ensemble", "turn_rate_deg_s"), [float("inf"), float("inf")], True),
    ("spread", ("ensemble", "time_spread_s"), [float("nan"), float("nan")], True),
    ("spread", ("ensemble", "turn_rate_deg_s"), [-10.0, -5.0], True),
    ("spread", ("ensemble", "time_spread_s"), [0.0, 1e308], True),
    ("spread", ("ensemble", "tws_sd_pct"), 1e6, True),
    ("spread", ("ensemble", "twd_sd_deg"), 1e6, True),
    ("ramp", ("wind", "ramp_start_s"), 50.0, True),
    ("wind", ("wind", "tws_kn"), 1e308, True),
    ("wind", ("wind", "tws_kn"), 500.0, True),
    ("wind", ("wind", "ramp_kn_per_s"), -5.0, None),
    ("wind", ("wind", "gust_sigma_kn"), 1e6, True),
    ("rate", ("outputs", "rate_hz"), 1e-9, None),
    ("rate", ("outputs", "rate_hz"), 1e9, None),
    ("current", ("current", "speed_kn"), 1e6, True),
    ("current", ("current", "speed_kn"), float("nan"), True),
    ("autopilot", ("autopilot", "turn_rate_deg_s"), 1e308, True),
    ("autopilot", ("autopilot", "kp"), 1e308, True),
    ("initial", ("initial", "twa_deg"), 1e308, True),
    ("initial", ("initial", "heading_deg"), 1e308, None),
    ("initial", ("initial", "speed_kn"), 1e6, True),
    ("manoeuvre", ("manoeuvres", 0, "t_s"), 1e308, True),
    ("manoeuvre", ("manoeuvres", 0, "t_s"), -5.0, True),
    ("gates", ("gates", "tack_within_s"), 1e308, None),
    ("seed", ("seed",), 10**400, True),
    ("seed", ("seed",), -1, True),
    ("prescribed", ("prescribed", "rudder_deg"), [[0.0, float("nan")], [1.0, 2.0]], True),
    ("prescribed", ("prescribed", "rudder_deg"), [[0.0, 1e308], [1.0, 2.0]], True),
    ("type", ("wind",), "strong", True),
    ("type", ("duration_s",), "long", True),
]


def _scenario_base() -> dict:
    d = tomllib.loads((ROOT / "scenarios" / "tack.toml").read_text())
    d["boat"] = str(BOATS / "yd41.toml")
    d["duration_s"] = 8.0
    d["manoeuvres"][0]["t_s"] = 2.0
    d["gates"] = {"peak_heel_max_deg": 60.0}
    return d


def gen_scenario(rng: random.Random) -> list[dict]:
    cases = []
    for kind, path, value, refuse in SCN_MUTATIONS:
        for out in ("mcap", "json"):
            d = _scenario_base()
            if path[0] == "ensemble" and path[-1] != "members":
                d.setdefault("ensemble", {})["members"] = 3
            if path[0] == "wind" and path[-1] == "ramp_start_s":
                d["wind"].update(ramp_kn_per_s=0.1, ramp_start_s=50.0, ramp_end_s=10.0)
                d["duration_s"] = 60.0 if out == "json" else 8.0
            if path[0] == "prescribed":
                d["controller"] = "prescribed"
                d["prescribed"] = {}
            if path[0] == "current":
                d["current"] = {"toward_deg": 0.0}
            d2 = d
            for k in path[:-1]:
                d2 = d2.setdefault(k, {}) if isinstance(k, str) else d2[k]
            d2[path[-1]] = value
            argv = ["run", "{d}/scn.toml", "-o", "{d}/out.mcap"] if out == "mcap" else \
                ["run", "{d}/scn.toml", "--no-log", "--json"]
            cases.append({"kind": "scenario:" + kind, "argv": argv,
                          "files": {"scn.toml": dumps(d)}, "refuse": refuse,
                          "path": list(path), "value": repr(value)[:60]})
    # prescribed logs that are not logs
    for name, content in (("text.mcap", "hello\n"), ("empty.mcap", b""),
                          ("random.mcap", bytes(rng.randrange(256) for _ in range(5000))),
                          ("magic.mcap", b"\x89MCAP0\r\n" + bytes(rng.randrange(256)
                                                                   for _ in range(3000))),
                          ("rudder.csv", "t_s,rudder_deg\n0,nan\n1,2\n"),
                          ("rudder2.csv", "a,b\n1,2\n"), ("folder", None)):
        d = _scenario_base()
        d["controller"] = "prescribed"
        d["prescribed"] = {"log": name}
        files = {"scn.toml": dumps(d)}
        if content is not None:
            files[name] = content
        cases.append({"kind": "scenario:prescribed-log", "argv": ["run", "{d}/scn.toml",
                                                                  "--no-log"],
                      "files": files, "mkdir": [name] if content is None else [],
                      "refuse": True, "value": name})
    return cases


def _offsets_lines() -> list[str]:
    return HULL.read_text(encoding="latin-1").splitlines()


def _map_points(lines: list[str], f) -> list[str]:
    """Apply f(z, y) -> (z, y) to every point line of the offsets file."""
    out = lines[:4]
    i = 4
    nst = int(lines[3].split(",")[0])
    for _ in range(nst):
        hdr = lines[i]
        out.append(hdr)
        npt = int(hdr.split(",")[1])
        pts = []
        for j in range(npt):
            z, y, c = (float(x) for x in lines[i + 1 + j].split(","))
            pts.append(f(z, y, c))
        out += [f"{z:10.0f},{y:10.0f},{int(c):3d}" for z, y, c in pts]
        i += 1 + npt
    return out + lines[i:]


def gen_offsets(rng: random.Random) -> list[dict]:
    lines = _offsets_lines()
    header = lines[0].split(",")
    cases = []

    def add(kind: str, text: str | bytes, refuse: bool | None = True) -> None:
        for argv in (["hydrostatics", "{d}/hull.off", "--json"],
                     ["hydrostatics", "{d}/hull.off", "--displacement-kg", "7840"]):
            cases.append({"kind": "offsets:" + kind, "argv": argv, "files": {"hull.off": text},
                          "refuse": refuse})

    for mach in ("inf", "1e400", "nan", "-1e400"):
        h = header.copy()
        h[3] = mach
        add("mach", "\n".join([",".join(h)] + lines[1:]) + "\n")
    l4 = lines[3].split(",")
    for loa in ("0", "-12190", "1e11", "1e400"):
        add("loa", "\n".join(lines[:3] + [",".join([l4[0], loa, *l4[2:]])] + lines[4:]) + "\n")
    add("all-y-zero", "\n".join(_map_points(lines, lambda z, y, c: (z, 0.0, c))) + "\n")
    add("all-y-negative", "\n".join(_map_points(lines, lambda z, y, c: (z, -abs(y) - 1, c)))
        + "\n")
    add("half-negative", "\n".join(_map_points(
        lines, lambda z, y, c: (z, -y if rng.random() < 0.5 else y, c))) + "\n")
    add("scaled-1/1000", "\n".join(_map_points(lines, lambda z, y, c: (round(z / 1000),
                                                                         round(y / 1000), c)))
        + "\n")
    add("z-flat", "\n".join(_map_points(lines, lambda z, y, c: (0.0, y, c))) + "\n")
    # one station / two stations at one x / top-down points
    nst = int(l4[0])
    blocks = []
    i = 4
    for _ in range(nst):
        npt = int(lines[i].split(",")[1])
        blocks.append(lines[i:i + 1 + npt])
        i += 1 + npt
    tail = lines[i:]

    def rebuild(bl: list[list[str]]) -> str:
        h4 = ",".join([f"{len(bl):8d}", *l4[1:]])
        return "\n".join(lines[:3] + [h4] + [ln for b in bl for ln in b] + tail) + "\n"

    add("one-station", rebuild([blocks[len(blocks) // 2]]))
    mid = blocks[len(blocks) // 2]
    add("same-x", rebuild([mid, mid]))
    add("two-stations", rebuild([blocks[3], blocks[-4]]))
    add("top-down", rebuild([[b[0]] + b[1:][::-1] for b in blocks]))
    add("empty", "")
    add("binary", bytes(rng.randrange(256) for _ in range(4000)))
    for _ in range(6):
        text = "\n".join(lines)
        add("truncated", text[:rng.randrange(10, len(text))], refuse=None)
    return cases


def _nmea() -> str:
    return (DATA / "merrimac-excerpt.nmea").read_text(encoding="latin-1")


def gen_logs(rng: random.Random) -> list[dict]:
    cases = []
    csv = (DATA / "tallinn-2024-05-15-excerpt.csv").read_text()
    gpx = (DATA / "tallinn-2023-09-27-excerpt.gpx").read_text()
    nmea = _nmea()

    def add(kind: str, name: str, content: str | bytes, refuse: bool | None) -> None:
        cases.append({"kind": "log:" + kind, "argv": ["replay", "{d}/" + name, "--json"],
                      "files": {name: content}, "refuse": refuse})

    for base, name in ((csv, "log.csv"), (gpx, "log.gpx"), (nmea, "log.nmea")):
        for _ in range(4):
            add("truncated", name, base[:rng.randrange(1, len(base))], None)
        b = bytearray(base.encode())
        for _ in range(30):
            b[rng.randrange(len(b))] = rng.randrange(256)
        add("byte-flip", name, bytes(b), None)
        add("empty", name, "", True)
        add("binary", name, bytes(rng.randrange(256) for _ in range(4000)), True)
    add("csv-5MB-field", "log.csv", csv.splitlines()[0] + "\n" + "x" * 5_000_000 + "\n", True)
    add("gpx-year-1", "log.gpx", gpx.replace("2023-09-27", "0001-01-01"), None)
    add("gpx-year-9999", "log.gpx", gpx.replace("2023-09-27", "9999-12-31"), None)
    add("csv-year-1", "log.csv", csv.replace("2024-05-15", "0001-01-01"), None)
    add("random-mcap", "log.mcap", bytes(rng.randrange(256) for _ in range(4000)), True)
    add("magic-mcap", "log.mcap", b"\x89MCAP0\r\n" + bytes(rng.randrange(256)
                                                           for _ in range(4000)), True)
    for kind, name, content in (("random-mcap", "log.mcap", bytes(rng.randrange(256)
                                                                  for _ in range(4000))),
                                ("text-mcap", "log.mcap", "not an mcap\n"),
                                ("empty-mcap", "log.mcap", b"")):
        cases.append({"kind": "log:view-" + kind, "argv": ["view", "{d}/" + name, "--rerun",
                                                           "{d}/out.rrd"],
                      "files": {name: content}, "refuse": True})
    return cases


def gen_options() -> list[dict]:
    yd = str(BOATS / "yd41.toml")
    tack = str(ROOT / "scenarios" / "tack.toml")
    cases = []

    def add(kind: str, argv: list[str], refuse: bool | None = True) -> None:
        cases.append({"kind": "option:" + kind, "argv": argv, "files": {}, "refuse": refuse})

    for v in ("nan", "inf", "1e400", "-5", "", "1,,2", "abc", "0"):
        add("polar-tws", ["polar", yd, "--tws-kn", v, "--twa-deg", "60"], refuse=v != "0")
        add("polar-twa", ["polar", yd, "--tws-kn", "10", "--twa-deg", v],
            refuse=v not in ("0", "-5"))
    for v in ("nan", "inf", "1e-9", "1e308", "-1"):  # 1e-9 kn: allowed, with a note
        add("forces-speed", ["forces", yd, "--tws-kn", "12", "--twa-deg", "45", "--speed-kn", v,
                             "--heel-deg", "20"], refuse=None if v == "1e-9" else True)
    for opt, v in (("--dt", "1e-9"), ("--dt", "nan"), ("--realtime", "1e-9"),
                   ("--realtime", "nan"), ("--members", str(10**12)), ("--members", "0"),
                   ("--dt", "1e-5")):
        add("run", ["run", tack, "--no-log", opt, v])
    add("unknown-option", ["polar", yd, "--tws", "10", "--twa-deg", "60"], refuse=None)  # abbrev
    add("unknown-option", ["polar", yd, "--tws-knots", "10"])
    add("unknown-option", ["run", tack, "--realtme", "1"])
    add("radian-twa", ["polar", yd, "--tws-kn", "10", "--twa-deg", "0.8,1.2,2.5"], refuse=None)
    for d in ("0", "-1", "100", "1e400"):
        add("density", ["hydrostatics", "--generate", yd, "-o", "{d}/x.off", "--density", d])
    for v in ("nan", "-1", "1e400", "0"):
        add("hydro-displacement", ["hydrostatics", str(HULL), "--displacement-kg", v])
    add("hydro-waterline", ["hydrostatics", str(HULL), "--waterline-z-m", "1e308"])
    add("hydro-waterline", ["hydrostatics", str(HULL), "--waterline-z-m", "nan"])
    add("hydro-vcg", ["hydrostatics", str(HULL), "--vcg-m", "1e308"])
    add("replay-duration", ["replay", str(DATA / "tallinn-2024-05-15-excerpt.csv"),
                            "--duration", "1e308", "--branch-at", "60"], refuse=None)
    cases[-1]["limit"] = 200.0  # clamped to the end of the log: a long, legitimate branch
    add("replay-wind", ["replay", str(DATA / "tallinn-2023-09-27-excerpt.gpx"), "--wind",
                        "nan,0"])
    return cases


def gen_special() -> list[dict]:
    specials = ["/dev/zero", "/dev/urandom", "/proc/self/mem", "/dev/null", "{d}/fifo",
                "{d}/sock-dir"]
    cases = []
    for sp in specials:
        for argv in (["boat", "check", sp], ["hydrostatics", sp], ["run", sp, "--no-log"],
                     ["replay", sp], ["handicap", sp], ["view", sp, "--rerun", "{d}/x.rrd"],
                     ["polar", str(BOATS / "yd41.toml"), "--tws-kn", "10", "--twa-deg", "60",
                      "-o", sp, "--force"]):
            cases.append({"kind": "special:" + sp.split("/")[-1], "argv": argv, "files": {},
                          "fifo": sp.endswith("fifo"), "mkdir": ["sock-dir"] if "sock" in sp
                          else [], "refuse": True})
    return cases


def gen_outputs() -> list[dict]:
    yd = str(BOATS / "yd41.toml")
    csv = str(DATA / "tallinn-2024-05-15-excerpt.csv")
    cmds = {
        "polar": ["polar", yd, "--tws-kn", "10", "--twa-deg", "60", "-o", "{o}/p.json"],
        "plot": ["polar", yd, "--tws-kn", "10", "--twa-deg", "60,120", "--plot", "{o}/p.png"],
        "certificate": ["certificate", yd, "-o", "{o}/c.txt"],
        "generate": ["hydrostatics", "--generate", yd, "-o", "{o}/h.off"],
        "run": ["run", "{d}/scn.toml", "-o", "{o}/r.mcap"],
        "run-rerun": ["run", "{d}/scn.toml", "--no-log", "--rerun", "{o}/r.rrd"],
        "replay": ["replay", csv, "-o", "{o}/r.mcap"],
        "view": ["view", "{d}/in.mcap", "--rerun", "{o}/v.rrd"],
    }
    scn = dumps(_scenario_base())
    cases = []
    for place in ("read-only", "parent-is-file", "missing-folder", "full-disk"):
        for name, argv in cmds.items():
            cases.append({"kind": f"output:{place}", "cmd": name, "argv": argv, "place": place,
                          "files": {"scn.toml": scn}, "need_mcap": name == "view",
                          "refuse": True})
    # an output naming an input, with --force
    ins = [("boat-as-output", ["polar", "{d}/boat.toml", "--tws-kn", "10", "--twa-deg", "60",
                               "-o", "{d}/boat.toml", "--force"]),
           ("generate-onto-boat", ["hydrostatics", "--generate", "{d}/boat.toml", "-o",
                                   "{d}/boat.toml", "--force"]),
           ("generate-onto-boat-off", ["hydrostatics", "--generate", "{d}/boat.off", "-o",
                                       "{d}/boat.off", "--force"]),
           ("scenario-as-output", ["run", "{d}/scn.toml", "-o", "{d}/scn.toml", "--force"]),
           ("prescribed-log-as-output", ["run", "{d}/presc.toml", "-o", "{d}/rudder.mcap",
                                         "--force"]),
           ("hardlink-input", ["certificate", "{d}/boat.toml", "-o", "{d}/link.txt", "--force"]),
           ("symlink-input", ["certificate", "{d}/boat.toml", "-o", "{d}/sym.txt", "--force"]),
           ("replay-log-as-rerun", ["replay", "{d}/log.csv", "--rerun", "{d}/log.csv",
                                    "--force"]),
           ("view-input", ["view", "{d}/in.mcap", "--rerun", "{d}/in.mcap", "--force"])]
    for kind, argv in ins:
        cases.append({"kind": "output:input-" + kind, "argv": argv, "place": "inputs",
                      "files": {"scn.toml": scn, "boat.toml": (BOATS / "yd41.toml").read_text(),
                                "boat.off": (BOATS / "yd41.toml").read_text(),
                                "log.csv": Path(csv).read_text()},
                      "need_mcap": True, "refuse": True})
    return cases


def gen_determinism() -> list[dict]:
    yd = str(BOATS / "yd41.toml")
    scn = dumps(_scenario_base())
    runs = [("polar-json", ["polar", yd, "--tws-kn", "8,14", "--twa-deg", "60,150", "-o",
                            "{d}/out.json"], "out.json"),
            ("polar-stdout", ["polar", yd, "--tws-kn", "8,14", "--twa-deg", "60,150"], None),
            ("polar-csv", ["polar", yd, "--tws-kn", "8,14", "--twa-deg", "60,150", "-o",
                           "{d}/out.csv"], "out.csv"),
            ("certificate", ["certificate", yd, "-o", "{d}/out.txt"], "out.txt"),
            ("certificate-json", ["certificate", yd, "--json"], None),
            ("run-mcap", ["run", "{d}/scn.toml", "-o", "{d}/out.mcap"], "out.mcap"),
            ("run-json", ["run", "{d}/scn.toml", "--no-log", "--json"], None),
            ("run-rrd", ["run", "{d}/scn.toml", "--no-log", "--rerun", "{d}/out.rrd"],
             "out.rrd"),
            ("generate", ["hydrostatics", "--generate", yd, "-o", "{d}/out.off"], "out.off"),
            ("replay-mcap", ["replay", str(DATA / "tallinn-2024-05-15-excerpt.csv"), "-o",
                             "{d}/out.mcap"], "out.mcap"),
            ("polar-png", ["polar", yd, "--tws-kn", "8,14", "--twa-deg", "60,150", "--plot",
                           "{d}/out.png"], "out.png")]
    return [{"kind": "determinism:" + k, "argv": a, "files": {"scn.toml": scn}, "out": o,
             "refuse": False, "twice": True} for k, a, o in runs]


def gen_signals() -> list[dict]:
    scn = _scenario_base()
    scn["duration_s"] = 300.0
    text = dumps(scn)
    cases = []
    for sig in ("SIGTERM", "SIGINT", "SIGKILL", "SIGHUP"):
        for delay in (4.0, 7.0):
            cases.append({"kind": "signal:" + sig, "signal": sig, "delay": delay - 2.0,
                          "files": {"scn.toml": text}, "refuse": None,
                          "argv": ["run", "{d}/scn.toml", "-o", "{d}/out.mcap"]})
    cases.append({"kind": "names:same-second", "files": {"scn.toml": dumps(_scenario_base())},
                  "parallel": 2, "refuse": False, "argv": ["run", "{d}/scn.toml"]})
    cases.append({"kind": "names:same-second", "files": {"scn.toml": dumps(_scenario_base())},
                  "parallel": 3, "refuse": False, "argv": ["run", "{d}/scn.toml"]})
    return cases


# ------------------------------------------------------------------ judging
def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "-"


def _snapshot(d: Path) -> dict[str, str]:
    out = {}
    for p in sorted(d.rglob("*")):
        if p.is_file() and not p.is_symlink():
            out[str(p.relative_to(d))] = _sha(p)
    return out


def _valid_output(p: Path) -> str | None:
    """None if ``p`` is a complete output, else what is wrong."""
    name = p.name
    if name.endswith(".part") or name.startswith("."):
        return f"temporary file left: {name}"
    data = p.read_bytes()
    suf = p.suffix.lower()
    if suf == ".json":
        try:
            json.loads(data, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
        except ValueError as exc:
            return f"{name}: not valid JSON ({exc})"[:120]
    elif suf == ".mcap":
        if not data.endswith(b"\x89MCAP0\r\n") or len(data) < 16:
            return f"{name}: MCAP without its footer"
        try:
            from mcap.reader import make_reader

            with open(p, "rb") as fh:
                for _ in make_reader(fh).iter_messages():
                    pass
        except Exception as exc:  # noqa: BLE001
            return f"{name}: MCAP unreadable by the mcap library ({type(exc).__name__})"
    elif suf == ".png":
        if not data.startswith(b"\x89PNG") or b"IEND" not in data[-16:]:
            return f"{name}: truncated PNG"
    elif suf == ".rrd":
        rr = shutil.which("rerun")
        if rr:
            r = subprocess.run([rr, "rrd", "verify", str(p)], capture_output=True, timeout=60)
            if r.returncode != 0:
                return f"{name}: rerun rrd verify fails"
    elif suf in (".csv", ".pol", ".txt", ".off"):
        if NAN_RE.search(data.decode("utf-8", "replace")):
            return f"{name}: NaN/inf in the output"
    return None


def judge(case: dict, rc: Any, out: str, err: str, before: dict[str, str], d: Path,
          extra_inputs: dict[str, str]) -> list[str]:
    problems = []
    if rc == "hang":
        return ["hang (time limit)"]
    if rc == "exception" or "Traceback (most recent call last)" in err:
        problems.append("traceback: " + (err.strip().splitlines() or ["?"])[-1][:150])
    elif "yachtsim: internal error" in err:  # a traceback turned into one line: still a bug
        problems.append("internal error: " + err.split("internal error:")[1][:150])
    elif rc not in (0, 1, 2):
        problems.append(f"exit status {rc}")
    if case.get("refuse") is True and rc in (0, 1):
        problems.append(f"impossible input accepted (exit {rc})")
    if rc == 2 and not problems:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        bad = [ln for ln in lines if not (ln.startswith("yachtsim: error:")
                                          or ln.startswith("yachtsim: warning:")
                                          or ln.startswith("yachtsim: note:")
                                          or ln.startswith("usage:") or ln.startswith("  ")
                                          or ln.startswith("yachtsim ") or "error:" in ln)]
        if not lines:
            problems.append("exit 2 without a message")
        elif bad:
            problems.append("unclear error output: " + bad[0][:100])
    if rc in (0, 1) and NAN_RE.search(out):
        problems.append("NaN/inf printed: " + NAN_RE.search(out).group(0))
    after = _snapshot(d)
    for name, h in before.items():
        if after.get(name) != h:
            problems.append(f"input {name} changed or removed")
    for name, h in extra_inputs.items():
        if _sha(Path(name)) != h:
            problems.append(f"input {name} changed")
    for name in after:
        if name in before:
            continue
        bad = _valid_output(d / name)
        if bad:
            problems.append(bad)
    return problems


# ------------------------------------------------------------------ running
def _materialise(case: dict, d: Path) -> tuple[list[str], dict[str, str]]:
    for name, content in case.get("files", {}).items():
        p = d / name
        if isinstance(content, str):
            p.write_text(content, encoding="utf-8", errors="surrogateescape")
        else:
            p.write_bytes(content)
    for name in case.get("mkdir", []):
        (d / name).mkdir(exist_ok=True)
    if case.get("fifo"):
        os.mkfifo(d / "fifo")
    extra: dict[str, str] = {}
    place = case.get("place")
    o = d
    if case.get("need_mcap"):
        import numpy as np
        from yachtsim.logs.mcap_writer import write_run

        t = np.arange(0, 10, 0.5)
        write_run(d / "in.mcap", {"boat": {"t_s": t, "north_m": t, "east_m": 0 * t,
                                           "heading_deg": 0 * t + 10}})
        write_run(d / "rudder.mcap", {"boat": {"t_s": t, "rudder_deg": 0 * t + 1.0,
                                               "north_m": t, "east_m": 0 * t}})
        presc = _scenario_base()
        presc["controller"] = "prescribed"
        presc["prescribed"] = {"log": "rudder.mcap"}
        (d / "presc.toml").write_text(dumps(presc))
        if (d / "boat.toml").exists():
            os.link(d / "boat.toml", d / "link.txt")
            os.symlink(d / "boat.toml", d / "sym.txt")
    if place == "read-only":
        o = d / "ro"
        o.mkdir()
        os.chmod(o, 0o555)
        if os.geteuid() == 0:  # root ignores permission bits: a read-only bind mount
            r1 = subprocess.run(["mount", "--bind", str(o), str(o)], capture_output=True)
            r2 = subprocess.run(["mount", "-o", "remount,bind,ro", str(o)], capture_output=True)
            if r1.returncode or r2.returncode:
                return [], {"skip": "no read-only mount"}
    elif place == "parent-is-file":
        (d / "afile").write_text("x")
        o = d / "afile"
    elif place == "missing-folder":
        o = d / "nope" / "deeper"
    elif place == "full-disk":
        o = d / "full"
        o.mkdir()
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(o)],
                           capture_output=True)
        if r.returncode != 0:
            return [], {"skip": "no tmpfs"}
        with contextlib.suppress(OSError), open(o / "filler", "wb") as fh:
            while True:  # fill the device to the last byte
                fh.write(b"\0" * 4096)
                fh.flush()
    argv = [a.replace("{d}", str(d)).replace("{o}", str(o)) for a in case["argv"]]
    return argv, extra


def _call_main(argv: list[str], cwd: Path) -> tuple[Any, str, str]:
    from yachtsim.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    import traceback

    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main(argv)
            except SystemExit as exc:
                rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
            except BaseException:  # noqa: BLE001 - the contract forbids any escape
                traceback.print_exc()
                rc = "exception"
    finally:
        os.chdir(old)
    return rc, out.getvalue(), err.getvalue()


def _yachtsim_cmd() -> list[str]:
    return [sys.executable, "-c", "import sys; from yachtsim.cli.main import main; "
            "sys.exit(main())"]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT)
    return env


def run_case(case: dict) -> dict:
    d = Path(tempfile.mkdtemp(prefix="fuzz-"))
    try:
        argv, extra = _materialise(case, d)
        if extra.get("skip"):
            return {"kind": case["kind"], "skipped": extra["skip"]}
        extra = {}
        before = _snapshot(d)
        if "signal" in case:
            return _run_signal(case, argv, d, before)
        if case.get("parallel"):
            return _run_parallel(case, argv, d, before)
        rc, out, err = _call_main(argv, d)
        problems = judge(case, rc, out, err, before, d, extra)
        if case.get("twice") and not problems:
            first = (d / case["out"]).read_bytes() if case["out"] else out.encode()
            if case["out"]:
                (d / case["out"]).rename(d / ("first-" + case["out"]))
            time.sleep(1.1)  # a different wall-clock second
            rc2, out2, err2 = _call_main(argv, d)
            second = (d / case["out"]).read_bytes() if case["out"] else out2.encode()
            if first != second:
                if case["out"] and case["out"].endswith(".rrd") and _rrd_same(
                        d / ("first-" + case["out"]), d / case["out"]):
                    pass
                else:
                    problems.append("identical runs differ")
        return {"kind": case["kind"], "argv": case["argv"], "rc": rc, "problems": problems,
                "stderr": err.strip().splitlines()[-1][:200] if err.strip() else "",
                "value": case.get("value"), "path": case.get("path"), "src": case.get("src")}
    finally:
        if case.get("place") == "full-disk":
            subprocess.run(["umount", str(d / "full")], capture_output=True)
        if case.get("place") == "read-only":
            subprocess.run(["umount", str(d / "ro")], capture_output=True)
        for p in d.rglob("*"):
            with contextlib.suppress(OSError):
                if p.is_dir() and not p.is_symlink():
                    os.chmod(p, 0o755)
        shutil.rmtree(d, ignore_errors=True)


def _rrd_same(a: Path, b: Path) -> bool:
    rr = shutil.which("rerun")
    if not rr:
        return False
    r = subprocess.run([rr, "rrd", "compare", "--unordered", str(a), str(b)],
                       capture_output=True, timeout=120)
    return r.returncode == 0


def _run_signal(case: dict, argv: list[str], d: Path, before: dict) -> dict:
    p = subprocess.Popen(_yachtsim_cmd() + argv, cwd=d, env=_env(), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120  # the run's log exists (setup done), then the delay
    while time.time() < deadline and p.poll() is None and not any(
            x.name.endswith(".part") or x.suffix == ".mcap" for x in d.iterdir()):
        time.sleep(0.2)
    time.sleep(case["delay"])
    p.send_signal(getattr(signal, case["signal"]))
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        return {"kind": case["kind"], "rc": "hang", "problems": ["hang after the signal"]}
    problems = []
    if "Traceback" in err:
        problems.append("traceback: " + err.strip().splitlines()[-1][:150])
    final = d / "out.mcap"
    parts = [x for x in d.iterdir() if x.name.endswith(".part")]
    if case["signal"] == "SIGKILL":
        if final.exists() and _valid_output(final):
            problems.append("partial MCAP under the final name")
        if not parts and not final.exists():
            problems.append("nothing left of the run")
        for part in parts:  # the tool must say how to recover it, and recover must work
            rc, out2, err2 = _call_main(["recover", str(part), "-o", str(d / "rec.mcap")], d)
            if rc != 0 or not (d / "rec.mcap").exists() or _valid_output(d / "rec.mcap"):
                problems.append(f"no working 'yachtsim recover' ({err2.strip()[-80:]})")
        rc = p.returncode
    else:
        rc = p.returncode
        if not final.exists():
            problems.append(f"no MCAP after {case['signal']} (left: "
                            f"{[x.name for x in d.iterdir()]})")
        elif _valid_output(final):
            problems.append(_valid_output(final))
        if parts:
            problems.append("temporary file left: " + parts[0].name)
    return {"kind": case["kind"], "rc": rc, "problems": problems,
            "stderr": err.strip()[-200:]}


def _run_parallel(case: dict, argv: list[str], d: Path, before: dict) -> dict:
    procs = [subprocess.Popen(_yachtsim_cmd() + argv, cwd=d, env=_env(), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
             for _ in range(case["parallel"])]
    res = [p.communicate(timeout=300) for p in procs]
    problems = []
    logs = sorted((d / "runs").glob("*.mcap")) if (d / "runs").exists() else []
    if len(logs) != case["parallel"]:
        problems.append(f"{case['parallel']} runs left {len(logs)} log(s): "
                        f"{[x.name for x in logs]}")
    for _out, err in res:
        if "Traceback" in err:
            problems.append("traceback")
    return {"kind": case["kind"], "rc": [p.returncode for p in procs], "problems": problems}


# ------------------------------------------------------------------ worker protocol
def worker() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))
    os.environ["MPLBACKEND"] = "Agg"
    for line in sys.stdin:
        case = json.loads(line, object_hook=_decode)
        try:
            res = run_case(case)
        except BaseException as exc:  # noqa: BLE001
            res = {"kind": case["kind"], "rc": "harness", "problems": [f"harness: {exc!r}"]}
        sys.__stdout__.write(json.dumps(res, default=str) + "\n")
        sys.__stdout__.flush()


def _encode(obj: Any) -> Any:
    if isinstance(obj, bytes):
        return {"__bytes__": obj.hex()}
    if isinstance(obj, float) and obj != obj:
        return {"__float__": "nan"}
    if isinstance(obj, float) and obj in (float("inf"), float("-inf")):
        return {"__float__": repr(obj)}
    if isinstance(obj, int) and abs(obj) > 2**62:
        return {"__int__": str(obj)}
    if isinstance(obj, dict):
        return {k: _encode(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_encode(v) for v in obj]
    return obj


def _decode(d: dict) -> Any:
    if "__bytes__" in d:
        return bytes.fromhex(d["__bytes__"])
    if "__float__" in d:
        return float(d["__float__"])
    if "__int__" in d:
        return int(d["__int__"])
    return d


class Worker:
    def __init__(self) -> None:
        self.p: subprocess.Popen | None = None

    def start(self) -> None:
        sys.set_int_max_str_digits(0)
        self.p = subprocess.Popen([sys.executable, __file__, "--worker"], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True, env=_env(), bufsize=1)

    def run(self, case: dict, limit: float) -> dict:
        if self.p is None or self.p.poll() is not None:
            self.start()
        assert self.p and self.p.stdin and self.p.stdout
        self.p.stdin.write(json.dumps(_encode(case)) + "\n")
        self.p.stdin.flush()
        import selectors

        sel = selectors.DefaultSelector()
        sel.register(self.p.stdout, selectors.EVENT_READ)
        if not sel.select(timeout=limit):
            self.p.kill()
            self.p.wait()
            self.p = None
            return {"kind": case["kind"], "rc": "hang", "problems": ["hang (time limit)"],
                    "argv": case.get("argv"), "value": case.get("value")}
        line = self.p.stdout.readline()
        if not line:
            rc = self.p.wait()
            self.p = None
            return {"kind": case["kind"], "rc": "crash", "problems": [f"worker died ({rc}): "
                                                                      "memory or a crash"],
                    "argv": case.get("argv"), "value": case.get("value")}
        return json.loads(line)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--boat-cases", type=int, default=520, help="boat field mutations")
    ap.add_argument("--kinds", default="", help="comma-separated prefixes (default: all)")
    ap.add_argument("--failures", metavar="FILE", help="write every failing case as JSON")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker()
        return 0
    sys.set_int_max_str_digits(0)
    rng = random.Random(args.seed)
    groups = {"boat": lambda: gen_boat(rng, args.boat_cases),
              "boat-structure": lambda: gen_boat_structure(rng),
              "scenario": lambda: gen_scenario(rng), "offsets": lambda: gen_offsets(rng),
              "log": lambda: gen_logs(rng), "option": gen_options, "special": gen_special,
              "output": gen_outputs, "determinism": gen_determinism, "signal": gen_signals}
    want = [k for k in args.kinds.split(",") if k]
    cases = []
    for name, gen in groups.items():
        if not want or name in want:
            cases += gen()
    w = Worker()
    results = []
    t0 = time.time()
    for i, case in enumerate(cases):
        limit = case.get("limit") or 200.0 if ("signal" in case or case.get("parallel")
                                                or case.get("twice") or case.get("limit")) \
            else TIME_LIMIT_S
        res = w.run(case, limit)
        res.setdefault("argv", case.get("argv"))
        results.append(res)
        if not args.json and (i + 1) % 50 == 0:
            print(f"  {i + 1}/{len(cases)} cases, {time.time() - t0:.0f} s", file=sys.stderr)
    if w.p is not None:
        w.p.stdin.close()  # type: ignore[union-attr]
        w.p.wait()
    summary: dict[str, dict[str, int]] = {}
    for r in results:
        top = r["kind"].split(":")[0]
        for key in (top, r["kind"]):
            s = summary.setdefault(key, {"runs": 0, "ok": 0, "skipped": 0})
            if r.get("skipped"):
                s["skipped"] += 1
                continue
            s["runs"] += 1
            s["ok"] += not r["problems"]
    runs = sum(1 for r in results if not r.get("skipped"))
    ok = sum(1 for r in results if not r.get("skipped") and not r["problems"])
    fails = [r for r in results if not r.get("skipped") and r["problems"]]
    if args.failures:
        Path(args.failures).write_text(json.dumps(fails, indent=1, default=str))
    if args.json:
        print(json.dumps({"runs": runs, "ok": ok, "by_kind": summary}, indent=1))
        return 0
    print(f"fuzz campaign (seed {args.seed}, {time.strftime('%Y-%m-%d')}): {runs} runs, "
          f"{ok} ended as promised ({100.0 * ok / max(runs, 1):.1f} %), "
          f"{time.time() - t0:.0f} s")
    for k in sorted(summary):
        if ":" in k:
            continue
        s = summary[k]
        print(f"  {k:<16} {s['ok']:5d} / {s['runs']:<5d}" + (f" ({s['skipped']} skipped)"
                                                             if s["skipped"] else ""))
        for k2 in sorted(summary):
            if k2.startswith(k + ":") and summary[k2]["ok"] < summary[k2]["runs"]:
                s2 = summary[k2]
                print(f"      {k2:<34} {s2['ok']:4d} / {s2['runs']}")
    kinds: dict[str, int] = {}
    for r in fails:
        for p in r["problems"]:
            key = re.sub(r"[0-9]+", "N", p.split(":")[0])[:40]
            kinds[key] = kinds.get(key, 0) + 1
    print("  problems: " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items(),
                                                                      key=lambda x: -x[1])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
