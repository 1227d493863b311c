"""Fuzzing the contract: every bad input a clean error, no output lost or replaced.

Two parts. (1) Every case the fuzz campaign of issue 21 found (``benchmarks/fuzz_campaign.py``)
as an explicit test: it must now end as promised (exit 2 with one line naming the file, the
field, the value and what is allowed; or a correct result). (2) Property-based tests
(hypothesis) over the boat, scenario and offsets loaders, the log readers and the CLI entry
points, asserting the contract for every mutation of the same kinds: exit status in {0, 1, 2},
no traceback (and no "internal error" line), no NaN or inf in any output, no input changed, no
partial or temporary file left under any name. Bounded (``max_examples``, no deadline) so the
file stays within the CI budget of the issue.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from yachtsim.forces.boat import boat_from_dict, hull_parameters
from yachtsim.forces.boat.load import dumps_toml
from yachtsim.forces.errors import UserError
from yachtsim.forces.lines.offsets import check_hull, parse_offsets
from yachtsim.logs.errors import LogFormatError
from yachtsim.sim.scenario import scenario_from_dict, validate

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
BOATS = ROOT / "scenarios" / "boats"
YD41 = BOATS / "yd41.toml"
ORC40 = BOATS / "orc40.toml"
HULL = ROOT / "scenarios" / "hulls" / "orc40.off"
TACK = ROOT / "scenarios" / "tack.toml"
NAN_RE = re.compile(r"(?<![A-Za-z_])(nan|-?inf|-?infinity)(?![A-Za-z_])", re.I)
FUZZ = settings(max_examples=40, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


# ------------------------------------------------------------------ helpers
def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse usage errors
        rc = exc.code if isinstance(exc.code, int) else 2
    out, err = capsys.readouterr()
    return rc, out, err


def _contract(rc: int, out: str, err: str, folder: Path | None = None,
              inputs: dict[Path, str] | None = None) -> None:
    """The promise of every command (README, "A tour of the CLI")."""
    assert rc in (0, 1, 2), (rc, err)
    assert "Traceback" not in err and "internal error" not in err, err
    if rc == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines, "exit 2 without a message"
        assert all(ln.startswith(("yachtsim: error:", "yachtsim: warning:", "usage:", "  ",
                                  "yachtsim ")) for ln in lines), err
    else:
        assert not NAN_RE.search(out), out[:500]
    for p, h in (inputs or {}).items():
        assert _sha(p) == h, f"input {p} changed"
    if folder is not None:
        left = [p.name for p in folder.rglob("*") if p.name.endswith(".part")]
        assert not left, f"temporary files left: {left}"


def _one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip() and "warning" not in ln]
    assert len(lines) == 1, err
    return lines[0]


def _boat_data(src: Path = YD41) -> dict:
    return tomllib.loads(src.read_text())


def _set(d: dict, path: tuple, value) -> dict:
    d = copy.deepcopy(d)
    t = d
    for k in path[:-1]:
        t = t[k]
    t[path[-1]] = value
    return d


# ------------------------------------------------------------------ 1. the campaign's cases
ISSUE_BOATS = [  # issue 21 items 1-3: (path, value, fragment of the one line)
    (("hull", "lwl_m"), 10**400, "hull.lwl_m = an integer of 401 digits: must be a finite number"),
    (("rig", "e_m"), 1e308, "rig.e_m = 1e+308: must be between 0.3 and 25 m"),
    (("crew", "weight_kg"), 1e308, "crew.weight_kg = 1e+308: must be between 30 and 4000 kg"),
    (("rudders", 0, "span_m"), 1e308, "rudders[0].span_m = 1e+308: must be between 0.05 and 8 m"),
    (("rudders", 0, "span_m"), 1e-300, "rudders[0].span_m = 1e-300: must be between 0.05 and 8 m"),
    (("rudders", 0, "span_m"), 115.0, "rudders[0].span_m = 115.0: must be between 0.05 and 8 m"),
    (("mass", "mass_kg"), 6.5, "mass.mass_kg = 6.5: must be between 20 and 250000 kg"),
    (("mass", "mass_kg"), 65000.0, "mass.mass_kg = 65000.0: does not float on the hull"),
    (("hull", "lwl_m"), 11900.0, "hull.lwl_m = 11900.0: must be between 2 and 40 m"),
    (("crew", "z_m"), 1e12, "crew.z_m = 1000000000000.0: must be between -1 and 8 m"),
    (("crew", "weight_kg"), 750000.0, "crew.weight_kg = 750000.0: must be between 30 and 4000 kg"),
    (("spinnakers", 0, "area_m2"), 1e7, "spinnakers[0].area_m2 = 10000000.0: must be between"),
    (("crew", "n_trapeze"), 10**30, "crew.n_trapeze = an integer of 31 digits: must be between"),
]


@pytest.mark.parametrize("path,value,fragment", ISSUE_BOATS,
                         ids=[f"{'.'.join(map(str, c[0]))}={c[1]!r:.12}" for c in ISSUE_BOATS])
def test_issue_boat_mutations_are_one_line(tmp_path, capsys, path, value, fragment):
    f = tmp_path / "boat.toml"
    f.write_text(dumps_toml(_set(_boat_data(), path, value)).replace(
        "n_trapeze = 1000000000000000000000000000000",
        "n_trapeze = " + str(10**30)))
    rc, out, err = _run(["boat", "check", f], capsys)
    assert rc == 2
    assert fragment in _one_line(err)


def test_issue_ballast_and_propeller(tmp_path, capsys):
    d = tomllib.loads(ORC40.read_text())
    f = tmp_path / "boat.toml"
    f.write_text(dumps_toml(_set(d, ("keel", "ballast_kg"), 3_000_000.0)))
    rc, _, err = _run(["boat", "check", f], capsys)
    assert rc == 2 and "keel.ballast_kg = 3000000.0: must be between 0 and 100000 kg" in err
    f.write_text(dumps_toml(_set(d, ("keel", "ballast_kg"), 30000.0)))
    rc, _, err = _run(["boat", "check", f], capsys)
    assert rc == 2 and "must weigh less than the whole boat (7840 kg" in err
    f.write_text(dumps_toml(_set(d, ("propeller", "st1_m"), 1e308)))
    rc, _, err = _run(["boat", "check", f], capsys)
    assert rc == 2 and "propeller.st1_m = 1e+308: must be between 0 and 3 m" in err
    f.write_text(dumps_toml(_set(d, ("flying_headsails", 0, "hhw_m"), 1e308)))
    rc, _, err = _run(["boat", "check", f], capsys)
    assert rc == 2 and "flying_headsails[0].hhw_m = 1e+308" in err


def test_mass_near_the_displacement_warns(tmp_path, capsys):
    f = tmp_path / "boat.toml"
    f.write_text(dumps_toml(_set(_boat_data(), ("mass", "mass_kg"), 8000.0)))
    rc, out, err = _run(["boat", "check", f], capsys)
    assert rc == 0 and "valid" in out
    assert "yachtsim: warning: " in err and "mass.mass_kg = 8000: +26 % from the" in err


@pytest.mark.parametrize("text,fragment", [
    ("x = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
    ("x = " + "{a = " * 3000 + "1" + "}" * 3000, "nested too deeply"),
    ("loa_m = " + "9" * 5001, "a number with more than 4300 digits"),
])
def test_issue_toml_structures(tmp_path, capsys, text, fragment):
    for kind, argv in (("boat", ["boat", "check"]), ("scenario", ["run"])):
        f = tmp_path / f"{kind}.toml"
        f.write_text(text + "\n")
        rc, _, err = _run(argv + [f], capsys)
        assert rc == 2 and fragment in _one_line(err)


SPECIAL = ["/dev/zero", "/dev/urandom", "/proc/self/mem", "FIFO"]


@pytest.mark.parametrize("special", SPECIAL)
@pytest.mark.parametrize("command", ["boat check", "hydrostatics", "run", "replay", "handicap",
                                     "view", "recover"])
def test_issue_special_files(tmp_path, capsys, special, command):
    import os

    if special == "FIFO":
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs here")
        special = str(tmp_path / "pipe")
        os.mkfifo(special)
    elif not os.path.exists(special):
        pytest.skip(f"no {special} here")
    rc, out, err = _run(command.split() + [special], capsys)
    assert rc == 2, err
    line = _one_line(err)
    assert line.startswith(f"yachtsim: error: {special}"), line


def _offsets(f=None, header4=None, line1=None) -> str:
    lines = HULL.read_text(encoding="latin-1").splitlines()
    if line1 is not None:
        lines[0] = line1
    if header4 is not None:
        lines[3] = header4
    if f is None:
        return "\n".join(lines) + "\n"
    out, i = lines[:4], 4
    for _ in range(int(lines[3].split(",")[0])):
        npt = int(lines[i].split(",")[1])
        out.append(lines[i])
        for j in range(npt):
            z, y, c = (float(x) for x in lines[i + 1 + j].split(","))
            z, y = f(z, y)
            out.append(f"{z:10.0f},{y:10.0f},{int(c):3d}")
        i += 1 + npt
    return "\n".join(out + lines[i:]) + "\n"


def _stations(pick) -> str:
    lines = HULL.read_text(encoding="latin-1").splitlines()
    blocks, i = [], 4
    for _ in range(int(lines[3].split(",")[0])):
        npt = int(lines[i].split(",")[1])
        blocks.append(lines[i:i + 1 + npt])
        i += 1 + npt
    chosen = pick(blocks)
    h4 = lines[3].split(",")
    head = lines[:3] + [",".join([f"{len(chosen):8d}", *h4[1:]])]
    return "\n".join(head + [ln for b in chosen for ln in b] + lines[i:]) + "\n"


_L0 = HULL.read_text(encoding="latin-1").splitlines()[0].split(",")
_L4 = HULL.read_text(encoding="latin-1").splitlines()[3].split(",")
ISSUE_OFFSETS = [  # issue 21 item 5
    ("MACH inf", _offsets(line1=",".join(_L0[:3] + ["inf"] + _L0[4:])), "a number for MACH"),
    ("MACH 1e400", _offsets(line1=",".join(_L0[:3] + ["1e400"] + _L0[4:])), "a number for MACH"),
    ("all Y = 0", _offsets(lambda z, y: (z, 0.0)), "every half-breadth Y is 0 or negative"),
    ("all Y < 0", _offsets(lambda z, y: (z, -abs(y) - 100)), "half-breadths are at least 0"),
    ("half negative", _offsets(lambda z, y: (z, -y if int(z) % 2 else y)),
     "half-breadths are at least 0"),
    ("one station", _stations(lambda b: [b[len(b) // 2]]), "at least 5 stations"),
    ("two at one X", _stations(lambda b: [b[20], b[20]]), "at least 5 stations"),
    ("top down", _stations(lambda b: [[s[0]] + s[1:][::-1] for s in b]), "from the top down"),
    ("1/1000", _offsets(lambda z, y: (round(z / 1000), round(y / 1000))), "check the units"),
    ("LOA 0", _offsets(header4=",".join([_L4[0], "0", *_L4[2:]])), "LOA = 0 m"),
    ("LOA < 0", _offsets(header4=",".join([_L4[0], "-12190", *_L4[2:]])), "LOA = -12.19 m"),
    ("LOA 1e11", _offsets(header4=",".join([_L4[0], "1e11", *_L4[2:]])), "LOA = 1e+08 m"),
]


@pytest.mark.parametrize("name,text,fragment", ISSUE_OFFSETS, ids=[c[0] for c in ISSUE_OFFSETS])
def test_issue_offsets_files(tmp_path, capsys, name, text, fragment):
    f = tmp_path / "hull.off"
    f.write_text(text, encoding="latin-1")
    rc, _, err = _run(["hydrostatics", f, "--json"], capsys)
    assert rc == 2, err
    assert fragment in _one_line(err)


def _scenario(**changes) -> dict:
    d = tomllib.loads(TACK.read_text())
    d["boat"] = str(YD41)
    d["duration_s"] = 6.0
    d["manoeuvres"][0]["t_s"] = 2.0
    d["gates"] = {}
    for key, value in changes.items():
        t = d
        parts = key.split(".")
        for k in parts[:-1]:
            t = t.setdefault(k, {}) if not k.isdigit() else t[int(k)]
        t[parts[-1]] = value
    return d


ISSUE_SCENARIOS = [  # issue 21 items 6-8: (changes, fragment)
    ({"duration_s": 1e308}, "duration_s = 1e+308: must be greater than 0 and at most 604800 s"),
    ({"duration_s": 1e9}, "duration_s = 1000000000.0: must be greater than 0 and at most"),
    ({"dt_s": 1e-9}, "dt_s = 1e-09: must be between 0.0001 and 0.2 s"),
    ({"ensemble.members": 10**12, "ensemble.seed": 1},
     "ensemble.members = 1000000000000: must be an integer between 1 and 100000"),
    ({"ensemble.members": 3, "ensemble.turn_rate_deg_s": [math.inf, math.inf]},
     "ensemble.turn_rate_deg_s = [inf, inf]: must be a list of two finite numbers"),
    ({"ensemble.members": 3, "ensemble.time_spread_s": [math.nan, math.nan]},
     "ensemble.time_spread_s = [nan, nan]: must be a list of two finite numbers"),
    ({"ensemble.members": 3, "ensemble.tws_sd_pct": 1e6},
     "ensemble.tws_sd_pct = 1000000.0: must be between 0 and 25 %"),
    ({"ensemble.members": 3, "ensemble.turn_rate_deg_s": [-10.0, -5.0]},
     "turn rates must lie in 0 < lo <= hi <= 60 deg/s"),
    ({"initial.sail_set": 99}, "initial.sail_set = 99: allowed: 0 (main+jib)"),
    ({"initial.sail_set": 1.5}, "initial.sail_set = 1.5: a sail-set index"),
    ({"initial.sail_set": -5}, "initial.sail_set = -5: a sail-set index"),
    ({"outputs.origin_lon_deg": 200.0},
     "outputs.origin_lon_deg = 200.0: must be between -180 and 180 deg"),
    ({"start.pin_deg": [59.47, 200.0], "start.committee_deg": [59.471, 200.002]},
     "start.pin_deg = [59.47, 200.0]: [lat, lon] in degrees, latitude between -90 and 90, "
     "longitude between -180 and 180"),  # as yachtsim live and sweep refuse it
    ({"start.pin_m": [0.0, 0.0], "start.committee_m": [1.0, 1.0]},
     "start: the line is 1.4 m long; allowed 5 to 5000 m"),
    ({"wind.ramp_kn_per_s": 0.1, "wind.ramp_start_s": 50.0, "wind.ramp_end_s": 10.0},
     "wind.ramp_end_s = 10.0: must not be before wind.ramp_start_s = 50.0"),
    ({"wind.ramp_kn_per_s": -1.0, "duration_s": 20.0},
     "the wind would fall to 0 kn at t = 12.0 s"),
    ({"current.speed_kn": 1e6}, "current.speed_kn = 1000000.0: must be between 0 and 10 kn"),
    ({"controller": "prescribed", "prescribed.rudder_deg": [[0.0, math.nan], [1.0, 2.0]]},
     "prescribed.rudder_deg = [[0.0, nan], [1.0, 2.0]]: must be a list of [time_s, value]"),
]


@pytest.mark.parametrize("changes,fragment", ISSUE_SCENARIOS,
                         ids=[",".join(c[0]) for c in ISSUE_SCENARIOS])
def test_issue_scenarios_are_one_line(tmp_path, capsys, changes, fragment):
    f = tmp_path / "scn.toml"
    f.write_text(_toml(_scenario(**changes)))
    rc, _, err = _run(["run", f, "-o", tmp_path / "out.mcap"], capsys)
    assert rc == 2, err
    assert fragment in _one_line(err), err
    assert not (tmp_path / "out.mcap").exists()
    _contract(rc, "", err, tmp_path)


def _toml(d: dict) -> str:
    """TOML text of a scenario dict (inf and nan literals allowed)."""
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from fuzz_campaign import dumps

    return dumps(d)


@pytest.mark.parametrize("name,content", [
    ("text.mcap", "hello\n"), ("empty.mcap", b""), ("random.mcap", bytes(range(256)) * 20),
    ("magic.mcap", b"\x89MCAP0\r\n" + bytes(range(256)) * 10), ("folder", None),
    ("rudder.csv", "t_s,rudder_deg\n0,nan\n1,2\n"), ("wrong.csv", "a,b\n1,2\n"),
])
def test_issue_prescribed_logs(tmp_path, capsys, name, content):
    d = _scenario(controller="prescribed")
    d["prescribed"] = {"log": name}
    if content is None:
        (tmp_path / name).mkdir()
    elif isinstance(content, bytes):
        (tmp_path / name).write_bytes(content)
    else:
        (tmp_path / name).write_text(content)
    f = tmp_path / "scn.toml"
    f.write_text(_toml(d))
    rc, _, err = _run(["run", f, "--no-log"], capsys)
    assert rc == 2, err
    assert f"prescribed.log = '{name}'" in _one_line(err)


@pytest.mark.parametrize("argv,fragment", [
    (["--dt", "1e-9"], "--dt = 1e-09: must be between 0.0001 and 0.2 s"),
    (["--realtime", "1e-9"], "--realtime = 1e-09: must be a number of at least 0.01"),
    (["--members", str(10**12)], "--members = 1000000000000: must be between 1 and 100,000"),
    (["--max-steps", "100"], "exceed --max-steps 100 (estimated"),
])
def test_issue_runs_that_never_end(capsys, argv, fragment):
    rc, _, err = _run(["run", "tack", "--no-log", *argv], capsys)
    assert rc == 2 and fragment in _one_line(err)


def test_long_run_prints_its_wall_time(tmp_path, capsys, monkeypatch):
    from yachtsim.cli import run as run_cmd

    monkeypatch.setattr(run_cmd, "NOTE_WALL_S", 0.0)
    f = tmp_path / "scn.toml"
    f.write_text(_toml(_scenario(**{"duration_s": 3.0})))
    rc, _, err = _run(["run", f, "--no-log"], capsys)
    assert rc in (0, 1) and "yachtsim: note: estimated wall time" in err


@pytest.mark.slow
def test_rate_does_not_change_the_summary(tmp_path, capsys):
    """The summary comes from the simulation, not from the log (rate_hz = 1e-9 logged two
    samples and gave a summary of two samples)."""
    res = {}
    for rate in (10.0, 1e-9):
        f = tmp_path / f"scn{rate:g}.toml"
        f.write_text(_toml(_scenario(**{"outputs.rate_hz": rate})))
        rc, out, err = _run(["run", f, "--json", "-o", tmp_path / f"r{rate:g}.mcap"], capsys)
        assert rc in (0, 1), err
        res[rate] = json.loads(out)
    for key in ("distance_m", "mean_speed_kn", "peak_heel_deg", "min_speed_kn"):
        assert res[10.0][key] == res[1e-9][key], key


# ------------------------------------------------------------------ 2. properties
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.sampled_from([0, -1, 1e-300, 1e308, -1e308, 10**19, 0.5, 2.0, 1000.0]),
)
VALUES = st.one_of(NUMBERS, st.text(max_size=30), st.booleans(),
                   st.lists(NUMBERS, max_size=3), st.just({"a": 1}))
_YD = _boat_data()
_PATHS = []


def _leaves(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaves(v, prefix + (k,))
    elif isinstance(d, list) and d and all(isinstance(x, dict) for x in d):
        for i, v in enumerate(d):
            yield from _leaves(v, prefix + (i,))
    else:
        yield prefix


_PATHS = list(_leaves(_YD)) + list(_leaves(tomllib.loads(ORC40.read_text())))


def _finite_tree(obj) -> bool:
    if isinstance(obj, float):
        return math.isfinite(obj)
    if isinstance(obj, dict):
        return all(_finite_tree(v) for v in obj.values())
    if isinstance(obj, list | tuple):
        return all(_finite_tree(v) for v in obj)
    return True


@pytest.mark.slow
@FUZZ
@given(src=st.sampled_from([YD41, ORC40]), picks=st.lists(
    st.tuples(st.integers(0, 10**6), VALUES), min_size=1, max_size=3))
def test_boat_loader_property(src, picks):
    """Any mutation of a shipped boat: a Boat with finite derived hull parameters, or a
    UserError of one line per problem, each naming the file."""
    d = _boat_data(src)
    paths = list(_leaves(d))
    for idx, value in picks:
        path = paths[idx % len(paths)]
        d = _set(d, path, value)
    try:
        boat = boat_from_dict(d, "fuzz.toml")
    except UserError as e:
        assert e.problems and all(p.startswith("fuzz.toml: ") and "\n" not in p
                                  for p in e.problems)
        return
    hp = hull_parameters(boat)
    vals = [v for v in vars(hp).values() if isinstance(v, float)]
    assert all(math.isfinite(v) for v in vals), hp


_SCN_KEYS = ["duration_s", "dt_s", "seed", "wind.tws_kn", "wind.twd_deg", "wind.ramp_kn_per_s",
             "wind.ramp_start_s", "wind.ramp_end_s", "wind.gust_sigma_kn", "current.speed_kn",
             "initial.twa_deg", "initial.sail_set", "initial.speed_kn", "autopilot.kp",
             "autopilot.turn_rate_deg_s", "outputs.rate_hz", "outputs.origin_lat_deg",
             "outputs.origin_lon_deg", "ensemble.members", "ensemble.tws_sd_pct",
             "ensemble.turn_rate_deg_s", "ensemble.time_spread_s", "manoeuvres.0.t_s",
             "manoeuvres.0.turn_rate_deg_s", "gates.tack_within_s", "dynamics.flog_cd"]


@FUZZ
@given(changes=st.dictionaries(st.sampled_from(_SCN_KEYS), VALUES, min_size=1, max_size=3))
def test_scenario_validation_property(changes):
    """Any mutation of the tack scenario: either every number is finite and within its range
    (a Scenario with a bounded step count), or one line per problem naming the file."""
    d = _scenario(**changes)
    try:
        scn = scenario_from_dict(d, Path("fuzz.toml"))
    except UserError as e:
        assert e.problems and all(p.startswith("fuzz.toml: ") for p in e.problems)
        return
    assert math.isfinite(scn.duration_s) and 0 < scn.duration_s <= 7 * 86400
    assert 1e-4 <= scn.dt_s <= 0.2
    assert _finite_tree(scn.data)
    assert not validate(d, "fuzz.toml")


_OFF = HULL.read_text(encoding="latin-1")


@pytest.mark.slow
@settings(max_examples=25, deadline=None, derandomize=True)
@given(edits=st.lists(st.tuples(st.integers(0, 10**6), st.sampled_from(
    ["0", "-1", "1e400", "inf", "nan", "99999999", "-99999", "x", "", "1,2", "3.5"])),
    min_size=1, max_size=4))
def test_offsets_reader_property(edits):
    """Any edit of the number fields of an offsets file: an accepted hull whose lines
    processing gives finite values, or one UserError line naming the file and line."""
    lines = _OFF.splitlines()
    for idx, new in edits:
        i = idx % len(lines)
        parts = lines[i].split(",")
        parts[(idx // len(lines)) % len(parts)] = new
        lines[i] = ",".join(parts)
    text = "\n".join(lines) + "\n"
    try:
        off = parse_offsets(text, "fuzz.off")
        check_hull(off)
    except UserError as e:
        assert str(e).startswith("fuzz.off") and "\n" not in str(e)
        return
    from yachtsim.forces.lines.lpp import Flotation, process

    try:
        res = process(off, Flotation(displacement_kg=7840.0))
    except UserError as e:
        assert "\n" not in str(e)
        return
    d = res.to_dict()
    for key in ("displacement_kg", "lsm1_m", "btr", "mhsd_m"):
        assert d[key] is None or math.isfinite(d[key]), (key, d[key])


def _valid_mcap(tmp_path: Path) -> bytes:
    from yachtsim.logs.mcap_writer import write_run

    t = np.arange(0.0, 30.0, 0.1)
    p = write_run(tmp_path / "src.mcap", {"boat": {"t_s": t, "north_m": t, "east_m": 0 * t,
                                                   "heading_deg": 0 * t + 5}},
                  chunk_size=4096)
    return p.read_bytes()


@pytest.mark.slow
@FUZZ
@given(cut=st.floats(0.0, 1.0), flips=st.lists(st.tuples(st.floats(0.0, 1.0),
                                                          st.integers(0, 255)), max_size=6))
def test_mcap_reader_and_recover_property(tmp_path, cut, flips):
    """A cut or damaged MCAP: read_run gives tracks or one LogFormatError line; recover either
    writes a complete MCAP that the mcap library's indexed reader opens, or refuses."""
    import tempfile

    from mcap.reader import make_reader
    from yachtsim.logs.mcap_reader import read_run, recover
    from yachtsim.logs.outputs import mcap_complete

    tmp_path = Path(tempfile.mkdtemp(dir=tmp_path))
    data = bytearray(_valid_mcap(tmp_path))
    data = data[:max(1, int(len(data) * cut))]
    for where, byte in flips:
        data[min(int(where * len(data)), len(data) - 1)] = byte
    p = tmp_path / "x.mcap"
    p.write_bytes(bytes(data))
    try:
        run = read_run(p)
    except LogFormatError as e:
        assert "\n" not in str(e)
        return
    for tr in run.tracks.values():
        assert all(isinstance(v, np.ndarray) for v in tr.values())
    out = tmp_path / "rec.mcap"
    try:
        recover(p, out)
    except LogFormatError:
        return
    assert mcap_complete(out)
    with open(out, "rb") as fh:
        for _ in make_reader(fh).iter_messages():
            pass


_CLI_BOAT_OPTS = st.sampled_from([
    ["boat", "check", "{b}"], ["boat", "check", "{b}", "--json"], ["sails", "{b}"],
    ["forces", "{b}", "--tws-kn", "{x}", "--twa-deg", "{x}", "--speed-kn", "{x}",
     "--heel-deg", "{x}", "--json"],
    ["hydrostatics", "{o}", "--displacement-kg", "{x}"],
    ["hydrostatics", "{o}", "--waterline-z-m", "{x}", "--json"],
    ["hydrostatics", "--generate", "{b}", "-o", "{d}/g.off", "--station-density", "{x}"],
    ["polar", "{b}", "--tws-kn", "{x}", "--twa-deg", "{x},120", "-o", "{d}/p.json"],
    ["handicap", "{d}/p.json"], ["view", "{d}/p.json", "--rerun", "{d}/v.rrd"],
    ["recover", "{d}/p.json", "-o", "{d}/r.mcap"],
])
_CLI_X = st.one_of(st.sampled_from(["nan", "inf", "-1", "0", "1e308", "1e-300", "12", "45",
                                    "", "abc", "3.1", "1e400"]),
                   st.floats(-1e3, 1e3).map(lambda v: f"{v:g}"))


@pytest.mark.slow
@settings(max_examples=30, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(template=_CLI_BOAT_OPTS, x=_CLI_X, mutate=st.one_of(
    st.none(), st.tuples(st.integers(0, 10**6), VALUES)))
def test_cli_contract_property(tmp_path_factory, capsys, template, x, mutate):
    """The CLI entry points on a mutated boat and random option values keep the contract."""
    d = tmp_path_factory.mktemp("cli")
    boat = _boat_data()
    if mutate is not None:
        paths = list(_leaves(boat))
        boat = _set(boat, paths[mutate[0] % len(paths)], mutate[1])
    b = d / "boat.toml"
    try:
        b.write_text(dumps_toml(boat))
    except (TypeError, ValueError, OverflowError):
        b.write_text(YD41.read_text())
    o = d / "hull.off"
    o.write_text(_OFF, encoding="latin-1")
    (d / "p.json").write_text(json.dumps({"tws_kn": [8, 12], "twa_deg": [60, 150],
                                          "speed_kn": [[6.0, 6.5], [7.0, 7.5]]}))
    inputs = {p: _sha(p) for p in (b, o, d / "p.json")}
    argv = [a.replace("{b}", str(b)).replace("{o}", str(o)).replace("{d}", str(d))
            .replace("{x}", x) for a in template]
    rc, out, err = _run(argv, capsys)
    _contract(rc, out, err, d, inputs)
    for p in d.iterdir():
        if p.suffix == ".json" and p.name != "p.json":
            assert not re.search(r"\b(NaN|Infinity)\b", p.read_text()), p
