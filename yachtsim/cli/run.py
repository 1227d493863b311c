"""`yachtsim run SCENARIO.toml`: run a 6-DOF simulation scenario, log it, check its gates."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from yachtsim.cli.common import add_sea_option
from yachtsim.cli.shipped import scenario_arg

DEFAULT_MAX_STEPS = 10_000_000
"""Default limit on integration steps x members: about an hour of computing for one boat
(:data:`STEP_S` per step; 55 h of sailing at dt 0.02 s); `--max-steps` raises it."""
STEP_S = 4e-4
"""Computing time of one step of one boat (YD-41, full force model; benchmarks/sim.py)."""
MEMBER_STEP_S = 3.5e-5
"""Extra computing time per ensemble member and step (1000 members: ~1450 boat-s per s)."""
NOTE_WALL_S = 30.0
MIN_REALTIME = 0.01


def register(sub: Any) -> None:
    p = sub.add_parser(
        "run", help="run a simulation scenario (6-DOF, RK4) and check its quality gates",
        description="Run a scenario file (scenarios/*.toml): boat, initial state, wind, "
        "controller and manoeuvres. Prints a summary (distance, speeds, peak heel, distance "
        "and time lost against sailing on at polar speed) and the quality gates; exit status "
        "1 when a gate fails. The log goes to -o FILE.mcap (default "
        "runs/<scenario>-<UTC time>.mcap).")
    p.add_argument("scenario", type=scenario_arg,
                   help="scenario TOML file, or the name of a shipped scenario (`yachtsim "
                   "scenarios` lists them; a path that exists wins)")
    p.add_argument("-o", "--output", metavar="FILE.mcap", help="MCAP log file")
    p.add_argument("--rerun", metavar="FILE.rrd", help="also write a rerun recording")
    p.add_argument("--spawn", action="store_true",
                   help="show the run live in a rerun viewer (never blocks the simulation; "
                   "without a display the viewer is skipped)")
    p.add_argument("--realtime", metavar="FACTOR", type=float, default=None,
                   help=f"pace the run at FACTOR x real time, at least {MIN_REALTIME:g} "
                   "(default: as fast as possible)")
    p.add_argument("--dt", metavar="S", type=float, default=None,
                   help="integration step in seconds, 0.0001 to 0.2 (default: the scenario's, "
                   "0.02)")
    p.add_argument("--max-steps", metavar="N", type=int, default=DEFAULT_MAX_STEPS,
                   help="refuse a run of more than N integration steps x members (default "
                   f"{DEFAULT_MAX_STEPS:,}, about an hour of computing); long runs print "
                   "their estimated wall time first")
    p.add_argument("--controller", choices=("autopilot", "prescribed", "none"), default=None,
                   help="override the scenario's controller")
    p.add_argument("--members", metavar="N", type=int, default=None,
                   help="ensemble size (default: the scenario's [ensemble] members, or 1)")
    p.add_argument("--no-log", action="store_true", help="write no log file")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    add_sea_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _default_log_path(name: str) -> Path:
    """``runs/<name>-<UTC time>.mcap``. The log is placed exclusively at the end of the run
    (``yachtsim.files.place``): two runs started in the same second keep both logs (the
    second gets ``-1``), whatever the order they finish in."""
    import datetime as _dt
    import re

    from yachtsim.forces.errors import UserError
    from yachtsim.forces.files import make_output_folder

    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")
    d = Path("runs")
    if d.exists() and not d.is_dir():
        raise UserError(f"{d}: is a file; the default log folder runs/ must be a folder "
                        "(or give -o FILE.mcap)")
    make_output_folder(d)
    safe = re.sub(r"[^A-Za-z0-9._+-]+", "_", name).strip("._") or "run"
    p = d / f"{safe[:80]}-{stamp}.mcap"
    i = 1
    while p.exists():
        p = d / f"{safe[:80]}-{stamp}-{i}.mcap"
        i += 1
    return p


def _wall_estimate_s(steps: int, members: int, realtime: float | None,
                     duration_s: float) -> float:
    """Computing (or paced) wall time of a run: about STEP_S + members x MEMBER_STEP_S per
    step, or duration / realtime when paced (whichever is longer)."""
    compute = steps * (STEP_S + max(members - 1, 0) * MEMBER_STEP_S)
    return max(compute, duration_s / realtime) if realtime else compute


def _duration_text(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    if s < 2 * 86400:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.0f} days"


def _check_size(scn, args) -> None:
    """Refuse runs beyond --max-steps; print the estimated wall time of long ones."""
    from yachtsim.forces.errors import UserError

    dt = args.dt if args.dt is not None else scn.dt_s
    members = args.members if args.members is not None else \
        int(scn.section("ensemble").get("members", 1) or 1)
    steps = int(min(scn.duration_s / dt, 1e18))
    total = steps * members
    wall = _wall_estimate_s(steps, members, args.realtime, scn.duration_s)
    if total > args.max_steps:
        raise UserError(f"{scn.path}: {total:.3g} integration steps (duration_s "
                        f"{scn.duration_s:g} s / dt {dt:g} s x {members} member(s)) exceed "
                        f"--max-steps {args.max_steps:,} (estimated {_duration_text(wall)} of "
                        "computing); shorten the run, take a larger dt, or raise --max-steps")
    if wall > NOTE_WALL_S and not args.json:
        print(f"yachtsim: note: estimated wall time {_duration_text(wall)} ({steps:,} steps "
              f"x {members} member(s){f', paced at x{args.realtime:g}' if args.realtime else ''}"
              "; an idle machine's speed, longer on a busy one)", file=sys.stderr)


def _note_stale_parts(folder: Path) -> None:
    """Say where partial logs of killed runs are, and how to recover them."""
    from yachtsim import files

    for part in files.stale_parts(folder, ".mcap"):
        target = files.part_target(part)
        final = target[0] if target else part.with_suffix(".mcap")
        print(f"yachtsim: note: {part}: a partial log left by a run that was killed "
              f"(process {target[1] if target else '?'}); make a log of it with `yachtsim "
              f"recover {part} -o {final.with_name(final.stem + '-recovered.mcap')}`",
              file=sys.stderr)


def _progress_printer(enabled: bool, dt_s: float = 0.0):
    """Progress on stderr (after 2 s): bar, simulated time of total, wall time and ETA."""
    import time

    if not enabled:
        return None
    start = time.perf_counter()
    state = {"shown": False}

    def show(i: int, total: int) -> None:
        el = time.perf_counter() - start
        if el < 2.0 and not state["shown"]:
            return
        state["shown"] = True
        frac = i / max(total, 1)
        bar = "#" * int(30 * frac)
        eta = el * (total - i) / i if i > 0 else float("nan")
        sim_t = f"  sim {i * dt_s:6.1f} / {total * dt_s:.1f} s" if dt_s > 0 else ""
        sys.stderr.write(f"\r[{bar:<30}] {100 * frac:5.1f} %{sim_t}  wall {el:6.1f} s  "
                         f"ETA {eta:5.1f} s")
        sys.stderr.flush()

    def done() -> None:
        if state["shown"]:
            sys.stderr.write("\r" + " " * 90 + "\r")
            sys.stderr.flush()

    show.done = done  # type: ignore[attr-defined]
    return show


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from yachtsim.cli.common import check_distinct_outputs, check_output_path, print_json
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.api import setup_scenario
    from yachtsim.sim.gates import gate_values_json
    from yachtsim.sim.logging import RunLog
    from yachtsim.sim.scenario import MAX_MEMBERS, load_scenario

    if args.dt is not None and not (1e-4 <= args.dt <= 0.2):
        # RK4 on the roll / sway modes: the YD-41 tack diverges at 0.5 s, runs at 0.3 s
        raise UserError(f"--dt = {args.dt}: must be between 0.0001 and 0.2 s")
    if args.realtime is not None and not (MIN_REALTIME <= args.realtime < float("inf")):
        raise UserError(f"--realtime = {args.realtime}: must be a number of at least "
                        f"{MIN_REALTIME:g} (x real time)")
    if args.members is not None and not 1 <= args.members <= MAX_MEMBERS:
        raise UserError(f"--members = {args.members}: must be between 1 and {MAX_MEMBERS:,}")
    if args.max_steps < 1:
        raise UserError(f"--max-steps = {args.max_steps}: must be at least 1")
    scn = load_scenario(args.scenario)
    _check_size(scn, args)
    inputs = [args.scenario, str(scn.boat_path)]
    presc = scn.section("prescribed").get("log")
    if isinstance(presc, str):
        inputs.append(str(presc if Path(presc).is_absolute() else scn.path.parent / presc))
    check_distinct_outputs({"-o": None if args.no_log else args.output, "--rerun": args.rerun},
                           inputs, {"--rerun": ".rrd"})
    out_path = None
    if not args.no_log:
        out_path = check_output_path(args.output, args.force, inputs) if args.output else \
            _default_log_path(scn.name)
        if out_path.suffix.lower() != ".mcap":
            raise UserError(f"{out_path}: -o must name an .mcap file")
        _note_stale_parts(out_path.parent if str(out_path.parent) else Path("."))
    rrd_path = check_output_path(args.rerun, args.force, inputs) if args.rerun else None
    setup = setup_scenario(scn, dt_s=args.dt, controller=args.controller, n=args.members,
                           sea=args.sea)
    progress = _progress_printer(not args.json and sys.stderr.isatty(), setup.sim.dt_s)
    if args.spawn:
        from yachtsim.logs.rerun_view import has_display

        if not has_display():
            print("yachtsim: note: --spawn: no display (DISPLAY and WAYLAND_DISPLAY are not "
                  "set), the live viewer was skipped", file=sys.stderr)
            args.spawn = False
    log = RunLog(setup, out_path, rrd_path, spawn=args.spawn,
                 exclusive=not args.force) if (out_path or rrd_path or args.spawn) else None
    try:
        from yachtsim.sim.api import execute

        result = execute(setup, realtime=args.realtime, progress=progress,
                         on_sample=log.sample if log else None)
    except KeyboardInterrupt:  # Ctrl-C, SIGTERM, SIGHUP: keep what was simulated
        if progress is not None:
            progress.done()
        if log is not None:
            log.close(interrupted=True)
            for what, path in (("log", log.mcap_path), ("rerun", log.rrd_path)):
                if path is not None and (what == "log" or args.rerun):
                    print(f"yachtsim: {what} {path} holds the run up to t = "
                          f"{log.last_t_s or 0.0:.1f} s (interrupted)", file=sys.stderr)
        raise
    except BaseException:
        if progress is not None:
            progress.done()
        if log is not None:
            log.discard()
        raise
    if progress is not None:
        progress.done()
    if log is not None:
        log.close()
        out_path, rrd_path = log.mcap_path, log.rrd_path
    summ = result.summary
    gates = result.gates
    n = setup.sim.n

    def scal(v: Any) -> Any:
        a = np.asarray(v)
        if a.dtype.kind in "fc":
            return float(a.reshape(-1)[0]) if a.size == 1 else [float(x) for x in a.reshape(-1)]
        if a.dtype.kind == "b":
            return bool(a.reshape(-1)[0]) if a.size == 1 else [bool(x) for x in a.reshape(-1)]
        return v

    gate_ok = {k: bool(np.all(v)) for k, v in gates.items()}
    ok = all(gate_ok.values())
    if args.json:
        obj: dict[str, Any] = {
            "scenario": str(scn.path), "name": scn.name, "boat": str(setup.boat.name),
            "members": n, "dt_s": setup.sim.dt_s,
            "sea": str(getattr(setup.sim.dyn.hydro_model, "sea", "orc")),
            "gates": gate_ok, "gate_values": gate_values_json(result.gate_values),
            "passed": ok,
            "log": str(out_path) if out_path else None,
            "rerun": str(rrd_path) if rrd_path else None,
            "pacing": result.pacing,
        }
        for k, v in summ.items():
            if n == 1 or not isinstance(v, np.ndarray):
                obj[k] = scal(v)
            elif np.all(np.isnan(np.asarray(v, float))):
                obj[k] = None
            else:
                obj[k] = {"mean": float(np.nanmean(v)), "min": float(np.nanmin(v)),
                          "max": float(np.nanmax(v))}
        if n > 1:
            obj["gates_pass_fraction"] = {k: float(np.mean(v)) for k, v in gates.items()}
            obj["per_member"] = {k: np.asarray(v).tolist() for k, v in summ.items()
                                 if isinstance(v, np.ndarray)}
            obj["per_member"]["gates"] = {k: np.asarray(v).tolist() for k, v in gates.items()}
            obj["per_member"]["gate_values"] = {
                k: {"value": np.asarray(v["value"], float).tolist(), "limit": v["limit"],
                    "passed": np.asarray(v["passed"], bool).tolist()}
                for k, v in result.gate_values.items()}
        obj["notes"] = list(setup.dyn.notes) + (setup.info.notes if setup.info else [])
        print_json(obj)
        return 0 if ok else 1
    _print_summary(setup, summ, result.gate_values, result.pacing, out_path, rrd_path)
    return 0 if ok else 1


_UNITS = (("_pct", "%"), ("_deg", "deg"), ("_kn", "kn"), ("_s", "s"), ("_m", "m"))


def _num(v: Any, unit: str) -> str:
    import math

    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "never" if unit == "s" else "n/a"
    return f"{v:.1f} {unit}".rstrip()


def gate_line(name: str, rec: dict[str, Any]) -> str:
    """One gate as printed by `yachtsim run`: measured value against its limit."""
    v, lim = rec["value"], rec["limit"]
    unit = next((u for suf, u in _UNITS if name.endswith(suf)), "")
    if name == "speed_recovered":
        return (f"{_num(v[0], '%')} of polar on the target TWA, {lim[0]:g} % reached "
                f"after {_num(v[1], 's')} (limit {lim[0]:g} % within {lim[1]:g} s)")
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, list):
        return f"[{_num(v[0], '')}, {_num(v[1], '')}] {unit} within [{lim[0]:g}, {lim[1]:g}]"
    op = ">=" if rec.get("kind") == "min" else "<="
    return f"{_num(v, unit)} {op} {lim:g} {unit}".rstrip()


def _print_summary(setup, summ, gate_values, pacing, out_path, rrd_path) -> None:
    import numpy as np

    from yachtsim.sim.gates import gate_values_json

    n = setup.sim.n

    def f(v: Any, fmt: str = "{:.2f}") -> str:
        a = np.asarray(v, float).reshape(-1)
        if a.size == 1:
            return fmt.format(a[0])
        return (fmt + " .. " + fmt + " (mean " + fmt + ")").format(np.nanmin(a), np.nanmax(a),
                                                                   np.nanmean(a))

    scn = setup.scenario
    print(f"scenario      {scn.name}  ({scn.path})")
    print(f"boat          {setup.boat.name}   members {n}   dt {setup.sim.dt_s:g} s")
    if setup.info is not None:
        print(f"initial state {setup.info.source}: TWA {f(summ['initial_twa_deg'], '{:.1f}')} deg"
              f" from the heading ({f(summ['initial_track_twa_deg'], '{:.1f}')} deg from the "
              f"water track), speed {f(summ['polar_speed_kn'])} kn "
              f"(VPP {f(summ['vpp_speed_kn'])} kn)")
    print(f"duration      {summ['duration_s']:.1f} s")
    print(f"distance      {f(summ['distance_m'], '{:.1f}')} m")
    print(f"speed         mean {f(summ['mean_speed_kn'])} kn, min {f(summ['min_speed_kn'])} kn,"
          f" final {f(summ['final_speed_kn'])} kn")
    print(f"peak heel     {f(summ['peak_heel_deg'], '{:.1f}')} deg   peak rudder "
          f"{f(summ['peak_rudder_deg'], '{:.1f}')} deg")
    print(f"lost vs polar {f(summ['distance_lost_m'], '{:.1f}')} m = "
          f"{f(summ['distance_lost_boat_lengths'])} boat lengths, "
          f"{f(summ['time_lost_s'], '{:.1f}')} s")
    if pacing.get("realtime_target"):
        print(f"real time     x{pacing['realtime_target']:g} target, achieved "
              f"x{pacing['realtime_factor']:.2f}, {pacing['overruns']} overrun(s), max late "
              f"{pacing['max_late_s'] * 1000:.1f} ms")
    if gate_values:
        print("gates         measured value against its limit" + (
            " (the deciding member of the ensemble)" if n > 1 else ""))
        recs = gate_values_json(gate_values)
        width = max(len(k) for k in recs)
        for k, rec in recs.items():
            a = np.asarray(gate_values[k]["passed"])
            status = "PASS" if rec["passed"] else "FAIL"
            extra = f"  ({int(a.sum())}/{a.size} members pass; member {rec['member']})" \
                if a.size > 1 else ""
            print(f"  {status}  {k:<{width}}  {gate_line(k, rec)}{extra}")
    if out_path:
        print(f"log           {out_path}")
    if rrd_path:
        print(f"rerun         {rrd_path}")
