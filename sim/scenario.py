"""Scenario files (TOML): boat, initial state, wind, controller, manoeuvres, duration, gates.

Validated like the boat files: every problem is reported on its own line naming the file, the
key (dotted path), the value and what is allowed; unknown keys are errors (with the closest
allowed key suggested). The full key list is :data:`SCHEMA` and ``docs/sim.md``. Every number
has a physical range (:data:`RANGES`; any other number must be finite and within
:data:`MAX_ABS`), so no value can overflow a later computation. The file is read through
``yachtsim.files`` (a regular file of at most 4 MiB; deep nesting or a number of thousands of
digits is one line).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError
from yachtsim.sim.manoeuvres import EVENT_FIELDS

NUM = "number"
POS = "positive number"
NONNEG = "non-negative number"
BOOL = "boolean"
STR = "string"
INT = "integer"
PAIRS = "list of [number, number] pairs"
PAIR = "list of two numbers"
NUM_OR_STR = "number or string"
TABLE_LIST = "list of tables"

SCHEMA: dict[str, Any] = {
    "name": STR,
    "description": STR,
    "boat": STR,
    "duration_s": POS,
    "dt_s": POS,
    "seed": INT,
    "controller": ("autopilot", "prescribed", "none"),
    "sea": ("orc", "flat"),  # sea state of the VPP steady states (docs/vpp.md); --sea wins
    "wind": {
        "tws_kn": NONNEG, "twd_deg": NUM, "gust_sigma_kn": NONNEG, "gust_dir_sigma_deg": NONNEG,
        "gust_tau_s": POS, "osc_amplitude_deg": NONNEG, "osc_period_s": NONNEG,
        "osc_phase_deg": NUM, "ramp_kn_per_s": NUM, "ramp_deg_per_s": NUM,
        "ramp_start_s": NONNEG, "ramp_end_s": NONNEG, "shifts": TABLE_LIST,
    },
    "current": {"speed_kn": NONNEG, "toward_deg": NUM},
    "initial": {
        "mode": ("steady", "explicit", "rest"),
        "twa_deg": NUM_OR_STR, "heading_deg": NUM, "sail_set": NUM_OR_STR, "refine": BOOL,
        "speed_kn": NONNEG, "heel_deg": NUM, "drift_deg": NUM, "yaw_rate_deg_s": NUM,
        "rudder_deg": NUM, "flat": NUM, "reef": NUM, "crew": NUM, "sheet": NUM, "tab_deg": NUM,
        "north_m": NUM, "east_m": NUM,
    },
    "autopilot": {"mode": ("twa", "heading"), "kp": NONNEG, "ki": NONNEG, "kd": NONNEG,
                  "turn_rate_deg_s": POS, "turn_accel_deg_s2": POS, "twa_deg": NUM,
                  "heading_deg": NUM},
    "trim": {"auto": BOOL, "flat": NUM, "reef": NUM, "crew": NUM, "tab_deg": NUM},
    "actuators": {
        f"{a}_{k}": POS for a in ("rudder", "tab", "flat", "reef", "crew", "sheet")
        for k in ("rate", "lag_s")
    },
    "manoeuvres": TABLE_LIST,
    "prescribed": {"rudder_deg": PAIRS, "log": STR, "start_s": NONNEG},
    "gates": {
        "tack_within_s": POS, "head_to_wind": BOOL, "peak_heel_max_deg": POS,
        "speed_recovered_pct": POS, "speed_recovered_within_s": POS, "speed_hold_pct": POS,
        "heel_hold_deg": POS, "turn_min_deg": POS, "turn_max_deg": POS,
        "min_speed_below_kn": NONNEG, "final_speed_below_kn": NONNEG,
        "twa_range_deg": PAIR, "distance_lost_max_m": NONNEG, "mean_speed_min_kn": NONNEG,
        "sternway_max_kn": NONNEG, "final_twa_max_deg": POS, "zigzag_overshoot_max_deg": NONNEG,
        "overshoot_max_deg": NONNEG, "settle_within_s": NONNEG,
    },
    "start": {"pin_m": PAIR, "committee_m": PAIR, "pin_deg": PAIR, "committee_deg": PAIR,
              "gun_s": NONNEG},
    "outputs": {"rate_hz": POS, "forces": BOOL, "origin_lat_deg": NUM, "origin_lon_deg": NUM},
    "dynamics": {"munk": BOOL, "heave_pitch": BOOL, "flog_cd": NONNEG},
    "ensemble": {"members": INT, "seed": INT, "time_spread_s": PAIR, "turn_rate_deg_s": PAIR,
                 "tws_sd_pct": NONNEG, "twd_sd_deg": NONNEG, "twa_sd_deg": NONNEG,
                 "rudder_rate_deg_s": PAIR, "kp": PAIR, "ki": PAIR, "kd": PAIR},
}
SHIFT_KEYS = {"t_s": NUM, "dtwd_deg": NUM, "dtws_kn": NUM, "rise_s": POS}

MAX_DURATION_S = 7 * 86400.0
MAX_MEMBERS = 100_000
MAX_ABS = 1e6
"""Bound on any number without a range of its own in :data:`RANGES`."""

RANGES: dict[str, tuple[float, float]] = {
    # (lowest, highest) allowed, inclusive; "manoeuvres.*" applies to every manoeuvre
    "duration_s": (0.0, MAX_DURATION_S), "dt_s": (1e-4, 0.2), "seed": (0, 2**63 - 1),
    "wind.tws_kn": (0.0, 80.0), "wind.twd_deg": (-360.0, 360.0),
    "wind.gust_sigma_kn": (0.0, 20.0), "wind.gust_dir_sigma_deg": (0.0, 90.0),
    "wind.gust_tau_s": (0.0, 3600.0), "wind.osc_amplitude_deg": (0.0, 90.0),
    "wind.osc_period_s": (0.0, 86400.0), "wind.osc_phase_deg": (-360.0, 360.0),
    "wind.ramp_kn_per_s": (-10.0, 10.0), "wind.ramp_deg_per_s": (-30.0, 30.0),
    "wind.ramp_start_s": (0.0, MAX_DURATION_S), "wind.ramp_end_s": (0.0, MAX_DURATION_S),
    "wind.shifts.t_s": (0.0, MAX_DURATION_S), "wind.shifts.dtwd_deg": (-180.0, 180.0),
    "wind.shifts.dtws_kn": (-80.0, 80.0), "wind.shifts.rise_s": (0.0, 3600.0),
    "current.speed_kn": (0.0, 10.0), "current.toward_deg": (-360.0, 360.0),
    "initial.twa_deg": (-180.0, 180.0), "initial.heading_deg": (-360.0, 360.0),
    "initial.speed_kn": (-10.0, 40.0), "initial.heel_deg": (-90.0, 90.0),
    "initial.drift_deg": (-90.0, 90.0), "initial.yaw_rate_deg_s": (-60.0, 60.0),
    "initial.rudder_deg": (-90.0, 90.0), "initial.flat": (0.0, 1.0), "initial.reef": (0.0, 1.0),
    "initial.crew": (-1.0, 1.0), "initial.sheet": (0.0, 1.0), "initial.tab_deg": (-45.0, 45.0),
    "initial.north_m": (-MAX_ABS, MAX_ABS), "initial.east_m": (-MAX_ABS, MAX_ABS),
    "autopilot.kp": (0.0, 100.0), "autopilot.ki": (0.0, 100.0), "autopilot.kd": (0.0, 100.0),
    "autopilot.turn_rate_deg_s": (0.0, 60.0), "autopilot.turn_accel_deg_s2": (0.0, 100.0),
    "autopilot.twa_deg": (-180.0, 180.0), "autopilot.heading_deg": (-360.0, 360.0),
    "trim.flat": (0.0, 1.0), "trim.reef": (0.0, 1.0), "trim.crew": (-1.0, 1.0),
    "trim.tab_deg": (-45.0, 45.0), "prescribed.start_s": (0.0, MAX_DURATION_S),
    "outputs.rate_hz": (0.0, 1000.0), "outputs.origin_lat_deg": (-90.0, 90.0),
    "outputs.origin_lon_deg": (-180.0, 180.0), "dynamics.flog_cd": (0.0, 5.0),
    "ensemble.members": (1, MAX_MEMBERS), "ensemble.seed": (0, 2**63 - 1),
    "ensemble.tws_sd_pct": (0.0, 25.0), "ensemble.twd_sd_deg": (0.0, 90.0),
    "ensemble.twa_sd_deg": (0.0, 45.0),
    "gates.speed_recovered_pct": (0.0, 100.0), "gates.peak_heel_max_deg": (0.0, 180.0),
    "gates.speed_hold_pct": (0.0, 100.0), "gates.heel_hold_deg": (0.0, 180.0),
    "gates.turn_min_deg": (0.0, 360.0), "gates.turn_max_deg": (0.0, 360.0),
    "manoeuvres.t_s": (0.0, MAX_DURATION_S), "manoeuvres.twa_deg": (-180.0, 180.0),
    "manoeuvres.turn_rate_deg_s": (0.0, 60.0), "manoeuvres.heading_deg": (-360.0, 360.0),
    "manoeuvres.release_awa_deg": (0.0, 180.0), "manoeuvres.rudder_deg": (-90.0, 90.0),
    "manoeuvres.twa_low_deg": (0.0, 180.0), "manoeuvres.twa_high_deg": (0.0, 180.0),
    "manoeuvres.cycles": (1, 1000), "manoeuvres.tab_deg": (-45.0, 45.0),
    "manoeuvres.cant_deg": (-60.0, 60.0), "manoeuvres.flat": (0.0, 1.0),
    "manoeuvres.reef": (0.0, 1.0), "manoeuvres.crew": (-1.0, 1.0),
}
"""Allowed range of every number with a physical meaning (units in the key's suffix)."""


def _range_key(path: str) -> str:
    """``manoeuvres[2].t_s`` -> ``manoeuvres.t_s``; ``wind.shifts[0].rise_s`` likewise."""
    import re

    return re.sub(r"\[\d+\]", "", path)


_UNITS = (("_kn_per_s", " kn/s"), ("_deg_per_s", " deg/s"), ("_deg_s2", " deg/s^2"),
          ("_deg_s", " deg/s"), ("_kn", " kn"), ("_deg", " deg"), ("_pct", " %"),
          ("_hz", " Hz"), ("_s", " s"), ("_m", " m"))


def _unit(path: str) -> str:
    key = path.rsplit(".", 1)[-1]
    return next((u for suffix, u in _UNITS if key.endswith(suffix)), "")


def _finite(v: Any) -> bool:
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an integer beyond 1e308
        return False
MANOEUVRE_COMMON = {"type", "t_s"}


@dataclass
class Scenario:
    path: Path
    data: dict[str, Any]
    name: str
    boat_path: Path
    duration_s: float
    dt_s: float
    seed: int
    controller: str
    manoeuvres: list[dict[str, Any]] = field(default_factory=list)
    sea: str = "orc"  # "orc" | "flat": reaches the force model via build_hydro(sea=...)

    def section(self, name: str) -> dict[str, Any]:
        return dict(self.data.get(name, {}))


def _check(path: str, value: Any, kind: Any, problems: list[str], file: str) -> None:
    def err(what: str) -> None:
        shown = repr(value)
        if len(shown) > 60:
            shown = shown[:57] + "..."
        problems.append(f"{file}: {path} = {shown}: {what}")

    isnum = isinstance(value, int | float) and not isinstance(value, bool)
    rng = RANGES.get(_range_key(path))
    if isinstance(kind, tuple):
        if value not in kind:
            err("allowed: " + ", ".join(repr(k) for k in kind))
    elif kind == STR:
        if not isinstance(value, str):
            err("must be a string")
    elif kind == BOOL:
        if not isinstance(value, bool):
            err("must be true or false")
    elif kind == INT:
        if isinstance(value, bool) or not isinstance(value, int):
            err("must be an integer")
        elif value < 0:
            err("must be at least 0")
        elif rng is not None and not rng[0] <= value <= rng[1]:
            err(f"must be an integer between {rng[0]:g} and {rng[1]:g}")
    elif kind in (NUM, POS, NONNEG):
        lo, hi = rng if rng is not None else (-MAX_ABS, MAX_ABS)
        if kind == NONNEG:
            lo = max(lo, 0.0)
        u = _unit(path)
        if not isnum:
            err("must be a number")
        elif not _finite(value):
            err("must be a finite number" + (f" between {lo:g} and {hi:g}{u}" if rng else ""))
        elif kind == POS and value <= 0:
            err("must be greater than 0" + (f" and at most {hi:g}{u}" if rng else ""))
        elif kind == NONNEG and value < 0:
            err("must be at least 0" + (f" and at most {hi:g}{u}" if rng else ""))
        elif not lo <= value <= hi:
            err(f"must be greater than 0 and at most {hi:g}{u}" if kind == POS and lo <= 0
                else f"must be between {lo:g} and {hi:g}{u}")
    elif kind == NUM_OR_STR:
        if not (isnum or isinstance(value, str)):
            err("must be a number or a string")
    elif kind == PAIR:
        if not (isinstance(value, list) and len(value) == 2
                and all(isinstance(v, int | float) and not isinstance(v, bool) and _finite(v)
                        and abs(v) <= MAX_ABS for v in value)):
            err("must be a list of two finite numbers")
    elif kind == PAIRS:
        ok = isinstance(value, list) and len(value) >= 1 and all(
            isinstance(p, list) and len(p) == 2
            and all(isinstance(v, int | float) and not isinstance(v, bool) and _finite(v)
                    and abs(v) <= MAX_ABS for v in p)
            for p in value)
        if ok:
            ts = [p[0] for p in value]
            if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
                err("times (first numbers) must increase")
        else:
            err("must be a list of [time_s, value] pairs of finite numbers")


def _unknown(path: str, key: str, allowed: Any, problems: list[str], file: str,
             value: Any) -> None:
    close = difflib.get_close_matches(key, list(allowed), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    where = f"[{path}]" if path else "the top level"
    shown = "{...}" if isinstance(value, dict) else repr(value)
    problems.append(f"{file}: {path + '.' if path else ''}{key} = {shown[:40]}: unknown key{hint};"
                    f" allowed in {where}: " + ", ".join(sorted(allowed)))


def validate(data: dict[str, Any], file: str) -> list[str]:
    problems: list[str] = []
    for key, value in data.items():
        if key not in SCHEMA:
            _unknown("", key, SCHEMA, problems, file, value)
            continue
        kind = SCHEMA[key]
        if isinstance(kind, dict):
            if not isinstance(value, dict):
                problems.append(f"{file}: {key} = {value!r}: must be a table [{key}]")
                continue
            for k2, v2 in value.items():
                if k2 not in kind:
                    _unknown(key, k2, kind, problems, file, v2)
                    continue
                if kind[k2] == TABLE_LIST:
                    if key == "wind" and k2 == "shifts":
                        _check_tables("wind.shifts", v2, SHIFT_KEYS, problems, file)
                    continue
                _check(f"{key}.{k2}", v2, kind[k2], problems, file)
        elif kind == TABLE_LIST:
            if key == "manoeuvres":
                _check_manoeuvres(value, problems, file)
        else:
            _check(key, value, kind, problems, file)
    if "boat" not in data:
        problems.append(f"{file}: boat is missing: required (path of the boat file, relative "
                        "to the scenario file)")
    if "duration_s" not in data:
        problems.append(f"{file}: duration_s is missing: required (run length in seconds)")
    ini = data.get("initial", {})
    if isinstance(ini, dict):
        mode = ini.get("mode", "steady")
        if mode == "steady" and "twa_deg" in ini:
            v = ini["twa_deg"]
            if isinstance(v, str) and v not in ("beat", "run", "-beat", "-run"):
                problems.append(f"{file}: initial.twa_deg = {v!r}: a number (deg) or 'beat', "
                                "'run', '-beat', '-run' (the VPP's optimum VMG angles)")
        if mode == "explicit" and "speed_kn" not in ini:
            problems.append(f"{file}: initial.speed_kn is missing: required with mode = "
                            "'explicit'")
    if data.get("controller") == "prescribed":
        pr = data.get("prescribed", {})
        if not isinstance(pr, dict) or ("rudder_deg" not in pr and "log" not in pr):
            problems.append(f"{file}: prescribed is missing: controller = 'prescribed' needs "
                            "[prescribed] rudder_deg = [[t_s, deg], ...] or log = FILE")
    if not problems:
        _check_ranges(data, problems, file)
    g = data.get("gates", {})
    if isinstance(g, dict) and ("speed_recovered_pct" in g) != ("speed_recovered_within_s" in g):
        problems.append(f"{file}: gates.speed_recovered_pct: needs gates.speed_recovered_within_s"
                        " too (and the reverse)")
    return problems


MAX_DT_S = 0.2  # as `yachtsim run --dt`: RK4 on the fastest modes (roll ~2 s) needs small steps


def _check_ranges(data: dict[str, Any], problems: list[str], file: str) -> None:
    """Checks across keys and physical ranges (run only once every value has its type)."""
    dur = data.get("duration_s")
    dt = data.get("dt_s")
    if dt is not None and dt > MAX_DT_S:
        problems.append(f"{file}: dt_s = {dt!r}: must be at most {MAX_DT_S} s (0.02 is the "
                        "default)")
    elif dt is not None and dur is not None and dt > dur:
        problems.append(f"{file}: dt_s = {dt!r}: must not exceed duration_s = {dur!r}")
    man = data.get("manoeuvres", [])
    last = -math.inf
    for i, item in enumerate(man if isinstance(man, list) else []):
        t = item.get("t_s") if isinstance(item, dict) else None
        if not isinstance(t, int | float) or isinstance(t, bool):
            continue
        if t < last:
            problems.append(f"{file}: manoeuvres[{i}].t_s = {t!r}: manoeuvres must be listed in "
                            f"time order (the one before is at {last!r} s)")
        if dur is not None and t > dur:
            problems.append(f"{file}: manoeuvres[{i}].t_s = {t!r}: after the end of the run "
                            f"(duration_s = {dur!r})")
        last = max(last, t)
    ranges = {"initial": {"flat": (0.0, 1.0), "reef": (0.0, 1.0), "crew": (-1.0, 1.0),
                          "sheet": (0.0, 1.0), "twa_deg": (-180.0, 180.0)},
              "trim": {"flat": (0.0, 1.0), "reef": (0.0, 1.0), "crew": (-1.0, 1.0)},
              "gates": {"speed_recovered_pct": (0.0, 100.0), "peak_heel_max_deg": (0.0, 180.0)}}
    for sec, keys in ranges.items():
        d = data.get(sec, {})
        for k, (lo, hi) in keys.items():
            v = d.get(k) if isinstance(d, dict) else None
            if isinstance(v, int | float) and not isinstance(v, bool) and not lo <= v <= hi:
                problems.append(f"{file}: {sec}.{k} = {v!r}: must be between {lo:g} and {hi:g}")
    members = data.get("ensemble", {}).get("members")
    if members is not None and members < 1:
        problems.append(f"{file}: ensemble.members = {members!r}: must be at least 1")
    for sec, key in (("ensemble", "time_spread_s"), ("ensemble", "rudder_rate_deg_s"),
                     ("ensemble", "kp"), ("ensemble", "ki"), ("ensemble", "kd")):
        pr = data.get(sec, {}).get(key)
        if pr is None:
            continue  # (turn_rate_deg_s has its own range check below)
        if pr[0] > pr[1]:
            problems.append(f"{file}: {sec}.{key} = {pr!r}: must be [lo, hi] with lo <= hi")
        elif key == "rudder_rate_deg_s" and pr[0] <= 0:
            problems.append(f"{file}: {sec}.{key} = {pr!r}: rates must be greater than 0")
        elif key != "time_spread_s" and pr[0] < 0:
            problems.append(f"{file}: {sec}.{key} = {pr!r}: must not be negative")
    st = data.get("start", {})
    for end in ("pin", "committee") if st else ():
        given = [k for k in (f"{end}_m", f"{end}_deg") if k in st]
        if len(given) != 1:
            problems.append(f"{file}: start.{end}_m / start.{end}_deg: give exactly one of them "
                            f"(the {end} end as [north_m, east_m] from the origin or [lat, lon])")
    tr_ = data.get("ensemble", {}).get("turn_rate_deg_s")
    if tr_ is not None and not 0 < tr_[0] <= tr_[1] <= 60.0:
        problems.append(f"{file}: ensemble.turn_rate_deg_s = {tr_!r}: turn rates must lie in "
                        "0 < lo <= hi <= 60 deg/s (the autopilot turns the way the manoeuvre "
                        "says; a negative rate would turn the other way)")
    ts_ = data.get("ensemble", {}).get("time_spread_s")
    if ts_ is not None and dur is not None and not -dur <= ts_[0] <= ts_[1] <= dur:
        problems.append(f"{file}: ensemble.time_spread_s = {ts_!r}: must lie within "
                        f"-duration_s .. duration_s = {dur!r} s")
    w = data.get("wind", {})
    if "ramp_start_s" in w and "ramp_end_s" in w and w["ramp_end_s"] < w["ramp_start_s"]:
        problems.append(f"{file}: wind.ramp_end_s = {w['ramp_end_s']!r}: must not be before "
                        f"wind.ramp_start_s = {w['ramp_start_s']!r}")
    if dur is not None and w.get("ramp_kn_per_s"):
        start = w.get("ramp_start_s", 0.0)
        end = min(w.get("ramp_end_s", dur), dur)
        low = w.get("tws_kn", 12.0) + w["ramp_kn_per_s"] * max(end - start, 0.0)
        if low < 0:
            t0 = start - w.get("tws_kn", 12.0) / w["ramp_kn_per_s"]
            problems.append(f"{file}: wind.ramp_kn_per_s = {w['ramp_kn_per_s']!r}: the wind "
                            f"would fall to 0 kn at t = {t0:.1f} s and below it after "
                            "(limit the ramp with wind.ramp_end_s)")
    shifts = [x for x in w.get("shifts", []) or [] if isinstance(x, dict)]
    level = w.get("tws_kn", 12.0)
    for i, sh in sorted(enumerate(shifts), key=lambda x: x[1].get("t_s", 0.0)):
        level += sh.get("dtws_kn", 0.0)
        if level < 0:
            problems.append(f"{file}: wind.shifts[{i}].dtws_kn = {sh.get('dtws_kn')!r}: the "
                            f"wind would fall below 0 kn ({level:g} kn after this shift)")
            break
    if dur is not None:
        for k in ("prescribed",):
            ps = data.get(k, {}).get("start_s") if isinstance(data.get(k), dict) else None
            if ps is not None and ps > dur:
                problems.append(f"{file}: {k}.start_s = {ps!r}: after the end of the run "
                                f"(duration_s = {dur!r})")
    for ti, row in enumerate(data.get("prescribed", {}).get("rudder_deg", []) or []):
        if row[0] < 0 or abs(row[1]) > 90.0:
            problems.append(f"{file}: prescribed.rudder_deg[{ti}] = {row!r}: times must be at "
                            "least 0 s and angles within -90..90 deg")
            break
    sail = data.get("initial", {}).get("sail_set")
    if isinstance(sail, float) and not sail.is_integer() or isinstance(sail, int | float) \
            and not isinstance(sail, bool) and sail < 0:
        problems.append(f"{file}: initial.sail_set = {sail!r}: a sail-set index 0, 1, 2 ... or "
                        "a sail-set name ('main+jib'), or 'none'")
    tr = data.get("gates", {}).get("twa_range_deg")
    if tr is not None and not (0 <= tr[0] < tr[1] <= 180):
        problems.append(f"{file}: gates.twa_range_deg = {tr!r}: must be [lo, hi] with "
                        "0 <= lo < hi <= 180")
    ini = data.get("initial", {})
    if ini.get("mode", "steady") == "steady" and data.get("wind", {}).get("tws_kn", 1.0) == 0:
        problems.append(f"{file}: initial.mode = 'steady' with wind.tws_kn = 0: there is no "
                        "steady sailing state without wind; use mode = 'explicit' or 'rest'")


def _check_tables(path: str, value: Any, keys: dict[str, Any], problems: list[str],
                  file: str) -> None:
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        problems.append(f"{file}: {path} = {value!r:.40}: must be a list of tables")
        return
    for i, item in enumerate(value):
        for k, v in item.items():
            if k not in keys:
                _unknown(f"{path}[{i}]", k, keys, problems, file, v)
            else:
                _check(f"{path}[{i}].{k}", v, keys[k], problems, file)


def _check_manoeuvres(value: Any, problems: list[str], file: str) -> None:
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        problems.append(f"{file}: manoeuvres: must be an array of tables [[manoeuvres]]")
        return
    for i, item in enumerate(value):
        path = f"manoeuvres[{i}]"
        typ = item.get("type")
        if typ not in EVENT_FIELDS:
            problems.append(f"{file}: {path}.type = {typ!r}: allowed: "
                            + ", ".join(repr(t) for t in EVENT_FIELDS))
            continue
        if "t_s" not in item:
            problems.append(f"{file}: {path}.t_s is missing: required (event time, s)")
        allowed = EVENT_FIELDS[typ] | MANOEUVRE_COMMON
        for k, v in item.items():
            if k not in allowed:
                _unknown(path, k, allowed, problems, file, v)
            elif k == "table":
                _check(f"{path}.table", v, PAIRS, problems, file)
            elif k in ("sail_set",):
                _check(f"{path}.{k}", v, NUM_OR_STR, problems, file)
            elif k == "auto":
                _check(f"{path}.{k}", v, BOOL, problems, file)
            elif k == "cycles":
                _check(f"{path}.{k}", v, INT, problems, file)
            elif k != "type":
                _check(f"{path}.{k}", v, NONNEG if k == "t_s" else NUM, problems, file)
        if typ == "rudder" and "rudder_deg" not in item:
            problems.append(f"{file}: {path}.rudder_deg is missing: required for type 'rudder'")
        if typ == "heading" and "heading_deg" not in item:
            problems.append(f"{file}: {path}.heading_deg is missing: required for 'heading'")
        if typ == "rudder_table" and "table" not in item:
            problems.append(f"{file}: {path}.table is missing: required for 'rudder_table'")


def resolve_boat_path(text: str, scenario_path: Path) -> Path:
    """Boat path relative to the scenario file, else to the current folder, else to the
    package's ``scenarios/`` folder (so ``boats/yd41.toml`` always works)."""
    p = Path(text)
    if p.is_absolute():
        return p
    for base in (scenario_path.parent, Path.cwd(), Path(__file__).resolve().parent.parent
                 / "scenarios"):
        cand = base / p
        if cand.exists():
            return cand
    return scenario_path.parent / p


def load_scenario(path: str | Path) -> Scenario:
    from yachtsim.forces.files import read_user_toml

    p = Path(path)
    return scenario_from_dict(read_user_toml(p, "scenario file"), p)


def scenario_from_dict(data: dict[str, Any], path: Path) -> Scenario:
    problems = validate(data, str(path))
    if problems:
        raise UserError(*problems)
    boat_path = resolve_boat_path(data["boat"], path)
    if not boat_path.exists():
        raise UserError(f"{path}: boat = {data['boat']!r}: no such boat file (looked next to "
                        "the scenario, in the current folder and in the package's scenarios/)")
    scn = Scenario(path=path, data=data, name=str(data.get("name", path.stem)),
                   boat_path=boat_path, duration_s=float(data["duration_s"]),
                   dt_s=float(data.get("dt_s", 0.02)), seed=int(data.get("seed", 0)),
                   controller=str(data.get("controller", "autopilot")),
                   manoeuvres=list(data.get("manoeuvres", [])),
                   sea=str(data.get("sea", "orc")))
    if data.get("start"):
        from yachtsim.sim.live.start import start_line_from_scenario

        start_line_from_scenario(scn)  # the line's geometry, the same check for every command
    return scn
