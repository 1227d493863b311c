"""`yachtsim replay LOG`: import a recorded log, estimate its state, write it as a run log,
and optionally branch a "what if" simulation from any instant (docs/replay.md)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from yachtsim.cli.shipped import boat_arg

WHAT_HELP = ("keep-heading | keep-rudder | tack | gybe | twa:DEG (|DEG| on the current tack; "
             "twa:+DEG / twa:-DEG name the side) | SCENARIO.toml")


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "replay", help="replay a recorded log (NMEA, CSV, GPX, MCAP) and branch what-ifs",
        description="Import a recorded log (NMEA 0183, CSV with a column mapping, GPX, MCAP), "
        "estimate the state (Kalman filter + RTS smoother), write it as a run log our viewer "
        "shows like a simulation, and optionally start a simulation from any instant with a "
        "different manoeuvre, reporting the distance gained or lost.")
    p.add_argument("log", help="recorded log: .nmea/.log/.txt, .csv, .gpx or .mcap")
    p.add_argument("--format", choices=("nmea", "csv", "gpx", "mcap"),
                   help="log format (default: from the extension / content)")
    p.add_argument("--mapping", metavar="MAP.toml",
                   help="CSV column mapping (default: a built-in one matching the header; "
                   "see logs/imports/formats/tallinn.toml)")
    p.add_argument("--boat", metavar="BOAT.toml", type=boat_arg,
                   help="boat file for the simulation, or a shipped boat by name (default "
                   "yd41)")
    p.add_argument("-o", "--output", metavar="FILE.mcap", help="write the run log (MCAP)")
    p.add_argument("--rerun", metavar="FILE.rrd", help="write a rerun recording")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument("--branch-at", metavar="TIME",
                   help="branch a simulation at TIME: seconds from the log start or ISO-8601 UTC")
    p.add_argument("--whatif", metavar="WHAT", default="keep-heading", help=WHAT_HELP)
    p.add_argument("--duration", type=float, default=60.0, metavar="S",
                   help="length of the branch, s (default 60; at most to the end of the log)")
    p.add_argument("--dt", type=float, default=0.05, metavar="S", help="simulation step, s")
    p.add_argument("--course", type=float, metavar="DEG",
                   help="also report the distance gained along this course (deg true)")
    p.add_argument("--start-line", metavar="LAT1,LON1,LAT2,LON2",
                   help="start line ends (deg); with --gun reports distances to the line")
    p.add_argument("--gun", metavar="TIME", help="start gun: seconds from log start or ISO-8601")
    p.add_argument("--opponent", metavar="LOG", help="a second boat's recorded log (same timeline)")
    p.add_argument("--opponent-mapping", metavar="MAP.toml", help="CSV mapping of --opponent")
    p.add_argument("--opponent-whatif", metavar="WHAT",
                   help="also branch the opponent at --branch-at with this WHAT (simulated "
                   "opponent)")
    p.add_argument("--wind", metavar="TWS_KN,TWD_DEG",
                   help="constant true wind for a log without wind instruments (GPX), or to "
                   "override the logged one")
    p.add_argument("--gps-error-m", type=float, default=3.0, help="GPS sigma, m (default 3)")
    p.add_argument("--awa-error-deg", type=float, default=2.0, help="AWA sigma (default 2)")
    p.add_argument("--aws-error-kn", type=float, default=0.2, help="AWS sigma (default 0.2)")
    p.add_argument("--stw-error-kn", type=float, default=0.05, help="boat speed sigma (0.05)")
    p.add_argument("--heading-error-deg", type=float, default=1.0, help="heading sigma (1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _default_boat() -> Path:
    from yachtsim import scenarios
    return Path(scenarios.__file__).parent / "boats" / "yd41.toml"


def _import(path: str, fmt: str | None, mapping: str | None):
    from yachtsim.forces.errors import UserError
    from yachtsim.logs.imports import ImportSetupError, import_log

    try:
        return import_log(path, fmt=fmt, mapping=mapping)
    except ImportSetupError as exc:
        raise UserError(*exc.problems) from None


def _floats(text: str, n: int, opt: str) -> list[float]:
    from yachtsim.forces.errors import UserError

    try:
        v = [float(x) for x in text.replace(" ", "").split(",")]
    except ValueError:
        v = []
    if len(v) != n or not all(math.isfinite(x) for x in v):
        raise UserError(f"{opt} = {text}: expected {n} numbers separated by commas")
    return v


def _summary(est, report, manoeuvres, legs) -> dict[str, Any]:
    import numpy as np

    return {
        "heading_source": est.heading_source,
        "wind_source": est.wind_source,
        "warnings": list(report.warnings) + list(est.warnings),
        "duration_s": float(est.t_s[-1] - est.t_s[0]) if len(est) else 0.0,
        "origin_lat_deg": est.origin_lat_deg,
        "origin_lon_deg": est.origin_lon_deg,
        "median_pos_sigma_m": float(np.nanmedian(est.pos_sigma_m)),
        "median_tws_sigma_kn": float(np.nanmedian(est.tws_sigma_mps) / (1852 / 3600))
        if np.isfinite(est.tws_sigma_mps).any() else None,
        "median_twa_sigma_deg": float(np.degrees(np.nanmedian(est.twa_sigma_rad)))
        if np.isfinite(est.twa_sigma_rad).any() else None,
        "manoeuvres": [m.to_dict() for m in manoeuvres],
        "legs": [lg.to_dict() for lg in legs],
    }


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from yachtsim.cli.common import check_output_path, print_json, write_atomic
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.estimation import (
        EstimatorConfig,
        SensorErrors,
        detect_legs,
        detect_manoeuvres,
        estimate_state,
        with_constant_wind,
    )
    from yachtsim.sim.replay import ReplayError, branch, parse_time, recorded_run_track

    outs = [o for o in (args.output, args.rerun) if o]
    logs_in = [p for p in (args.log, getattr(args, "opponent", None)) if p]
    for o in outs:
        if any(Path(o).resolve() == Path(p).resolve() for p in logs_in):
            raise UserError(f"{o}: the same file as an input log; give another output name")
        check_output_path(o, args.force)
    if args.output and args.rerun and Path(args.output).resolve() == Path(args.rerun).resolve():
        raise UserError(f"{args.output}: -o and --rerun name the same file")
    if args.output and not args.output.endswith(".mcap"):
        raise UserError(f"-o {args.output}: the run log must end in .mcap")
    if args.rerun and not args.rerun.endswith(".rrd"):
        raise UserError(f"--rerun {args.rerun}: the recording must end in .rrd")
    if args.duration <= 0 or not math.isfinite(args.duration):
        raise UserError(f"--duration = {args.duration}: must be > 0")
    if args.course is not None and not (math.isfinite(args.course)
                                        and -360.0 <= args.course <= 360.0):
        raise UserError(f"--course = {args.course}: allowed -360 .. 360 deg (true)")
    if not 0.001 <= args.dt <= 0.5:
        raise UserError(f"--dt = {args.dt}: allowed 0.001 to 0.5 s")
    errs = SensorErrors(awa_deg=args.awa_error_deg, aws_kn=args.aws_error_kn,
                        stw_kn=args.stw_error_kn, heading_deg=args.heading_error_deg,
                        gps_m=args.gps_error_m)
    for name, v in (("--gps-error-m", errs.gps_m), ("--awa-error-deg", errs.awa_deg),
                    ("--aws-error-kn", errs.aws_kn), ("--stw-error-kn", errs.stw_kn),
                    ("--heading-error-deg", errs.heading_deg)):
        if not (v > 0 and math.isfinite(v)):
            raise UserError(f"{name} = {v}: must be > 0")
    cfg = EstimatorConfig(errors=errs)

    track, report = _import(args.log, args.format, args.mapping)
    if len(track) < 2:
        raise UserError(f"{args.log}: {len(track)} usable samples; nothing to replay "
                        f"(skipped: {dict(report.skipped)})")
    if not track.has("lat_deg"):
        raise UserError(f"{args.log}: no positions in the log; nothing to replay")
    est = estimate_state(track, cfg)
    wind_given = None
    if args.wind:
        tws_kn, twd_deg = _floats(args.wind, 2, "--wind")
        if not (0 <= tws_kn < 100):
            raise UserError(f"--wind = {args.wind}: TWS {tws_kn} kn: allowed 0 to 100")
        wind_given = (tws_kn * 1852 / 3600, math.radians(twd_deg))
        est = with_constant_wind(est, *wind_given)
    mans = detect_manoeuvres(est)
    legs = detect_legs(est, mans)
    result: dict[str, Any] = {
        "log": str(args.log),
        "samples": report.samples,
        "skipped": dict(report.skipped),
        "import": report.to_dict(),
        "estimation": _summary(est, report, mans, legs),
    }
    tracks: dict[str, dict[str, np.ndarray]] = {"recorded": recorded_run_track(track, est)}

    opp = opp_est = None
    if args.opponent:
        opp, opp_rep = _import(args.opponent, None, args.opponent_mapping)
        if len(opp) < 2 or not opp.has("lat_deg"):
            raise UserError(f"{args.opponent}: no usable positions in the opponent log")
        opp_est = estimate_state(opp, cfg, origin=(est.origin_lat_deg, est.origin_lon_deg))
        if wind_given is not None:
            opp_est = with_constant_wind(opp_est, *wind_given)
        od = recorded_run_track(opp, opp_est)
        shift = opp.epoch_s - track.epoch_s  # same UTC timeline as the main log
        opp_warning = None
        if opp.t_s[-1] + shift < track.t_s[0] or opp.t_s[0] + shift > track.t_s[-1]:
            from datetime import UTC, datetime

            def _span(tr) -> str:
                a = datetime.fromtimestamp(tr.epoch_s + tr.t_s[0], UTC)
                b = datetime.fromtimestamp(tr.epoch_s + tr.t_s[-1], UTC)
                return f"{a:%Y-%m-%dT%H:%M:%SZ} to {b:%Y-%m-%dT%H:%M:%SZ}"

            opp_warning = (f"--opponent {args.opponent}: {_span(opp)} does not overlap the "
                           f"log ({_span(track)}): the two boats are never on the water "
                           "together (the logs share one UTC timeline)")
        od["t_s"] = od["t_s"] + shift
        tracks["opponent"] = od
        result["opponent"] = {"log": args.opponent, "samples": opp_rep.samples,
                              "skipped": dict(opp_rep.skipped), "time_offset_s": shift}
        if opp_warning:
            result["opponent"]["warning"] = opp_warning

    boat_path = Path(args.boat) if args.boat else _default_boat()
    if args.branch_at is not None:
        from yachtsim.forces.boat import load_boat

        if boat_path.is_dir():
            raise UserError(f"--boat {boat_path}: is a folder; give a boat file (.toml)")
        if not boat_path.is_file():
            raise UserError(f"--boat {boat_path}: no such file")
        boat = load_boat(boat_path)
        try:
            t0 = parse_time(args.branch_at, track)
            gun = parse_time(args.gun, track) if args.gun else None
            line = None
            if args.start_line:
                line = tuple(_floats(args.start_line, 4, "--start-line"))
                if any(abs(la) > 90 for la in line[0::2]) or any(abs(lo) > 180
                                                                  for lo in line[1::2]):
                    raise UserError(f"--start-line = {args.start_line}: latitudes -90 .. 90 and "
                                    "longitudes -180 .. 180 deg (LAT1,LON1,LAT2,LON2)")
            if (line is None) != (gun is None):
                raise UserError("--start-line and --gun go together")
            res = branch(track, est, boat, t0, args.whatif, duration_s=args.duration,
                         dt_s=args.dt, course_deg=args.course, start_line_latlon=line,
                         gun_s=gun)
        except ReplayError as exc:
            raise UserError(str(exc)) from None
        tracks["simulated"] = res.track
        ts = np.asarray(track.t_s, float)
        dur = float(res.comparison.get("duration_s", args.duration))
        k0 = max(int(np.searchsorted(ts, res.t0_s, side="right")) - 1, 0)
        k1 = min(int(np.searchsorted(ts, res.t0_s + dur, side="left")) + 1, ts.size)
        if k1 - k0 >= 2:
            worst = float(np.diff(ts[k0:k1]).max())
            thr = max(10.0, 5.0 * float(np.median(np.diff(ts)))) if ts.size > 2 else 10.0
            if worst > thr:
                res.notes.append(f"the log has a {worst:.0f} s gap inside the branch window: "
                                 "the recorded boat is interpolated across it")
        result["branch"] = {
            "t_s": res.t0_s, "whatif": res.whatif, "boat": str(boat_path),
            "initial": _edge_units(res.initial), "notes": res.notes, **res.comparison,
        }
        result["distance_gained_m"] = res.comparison["distance_gained_m"]
        if args.opponent_whatif:
            if opp is None or opp_est is None:
                raise UserError("--opponent-whatif needs --opponent LOG")
            t0o = t0 - (opp.epoch_s - track.epoch_s)
            try:
                if not (opp.t_s[0] <= t0o < opp.t_s[-1]):
                    raise ReplayError("--branch-at is outside the opponent's log")
                ores = branch(opp, opp_est, boat, t0o, args.opponent_whatif,
                              duration_s=args.duration, dt_s=args.dt)
            except ReplayError as exc:
                raise UserError(str(exc)) from None
            od = dict(ores.track)
            od["t_s"] = od["t_s"] + (opp.epoch_s - track.epoch_s)
            tracks["opponent_sim"] = od
            result["opponent_branch"] = {"whatif": args.opponent_whatif,
                                         "distance_gained_m": ores.comparison["distance_gained_m"]}

    start_ns = int(round(track.epoch_s * 1e9))
    origin = (est.origin_lat_deg, est.origin_lon_deg)
    meshes = _meshes(boat_path, list(tracks))
    if args.output:
        from yachtsim.logs.mcap_writer import write_run

        meta = {"replay": {"log": str(args.log), "boat_file": str(boat_path),
                           "whatif": str(args.whatif if args.branch_at else "")}}

        def _w(tmp: Path) -> None:
            write_run(tmp, tracks, meshes=meshes, start_epoch_ns=start_ns,
                      origin_lat_deg=origin[0], origin_lon_deg=origin[1], metadata=meta,
                      overwrite=True)

        from yachtsim.logs.outputs import check_mcap, oserror_writes

        write_atomic(args.output, oserror_writes(_w), verify=check_mcap)
        result["output"] = args.output
    if args.rerun:
        from yachtsim.logs.rerun_tactical import start_line_course
        from yachtsim.logs.rerun_view import save_run_rrd

        course = None
        if args.start_line:  # the tactical view draws the line
            la = _floats(args.start_line, 4, "--start-line")
            course = start_line_course(la[0:2], la[2:4], latlon_origin=origin)

        def _r(tmp: Path) -> None:
            save_run_rrd(tmp, tracks, meshes=meshes, origin_lat_deg=origin[0],
                         origin_lon_deg=origin[1], start_epoch_ns=start_ns,
                         recording_id="yachtsim-replay", course=course)

        from yachtsim.logs.outputs import check_rrd, oserror_writes

        write_atomic(args.rerun, oserror_writes(_r), verify=check_rrd)
        result["rerun"] = args.rerun
    if args.json:
        print_json(result)
    else:
        _print_text(result)
    return 0


def _edge_units(nav: dict[str, float]) -> dict[str, float]:
    """SI/radian navigation values -> knots/degrees with the unit in the name (JSON edge)."""
    out: dict[str, float] = {}
    for k, v in nav.items():
        if k.endswith("_rad"):
            out[k[:-4] + "_deg"] = math.degrees(v)
        elif k.endswith("_rad_s"):
            out[k[:-6] + "_deg_s"] = math.degrees(v)
        elif k.endswith("_mps") or k.endswith("_ms"):
            out[k.rsplit("_", 1)[0] + "_kn"] = v / (1852 / 3600)
        else:
            out[k] = v
    return out


def _meshes(boat_path: Path, names: list[str]) -> dict[str, Any] | None:
    """Simple parametric meshes sized from the boat file (best effort: None on failure)."""
    try:
        from yachtsim.forces.boat import load_boat
        from yachtsim.logs.meshes import demo_boat_meshes

        hull = load_boat(boat_path).hull
        lwl = float(hull.lwl_m or 10.0)
        beam = float(hull.beam_max_m or hull.bwl_m or lwl / 3.3)
        draft = float(hull.draft_max_m or 0.2 * lwl)
        ms = demo_boat_meshes(lwl, beam, draft)
        return {n: ms for n in names}
    except Exception:  # meshes are decoration; a replay must not fail for them
        return None


def _print_text(r: dict[str, Any]) -> None:
    e = r["estimation"]
    why = ", ".join(f"{k}: {v}" for k, v in r["skipped"].items()) or "none"
    print(f"{r['log']}: {r['samples']} samples, {e['duration_s']:.0f} s; "
          f"skipped {sum(r['skipped'].values())} ({why})")
    print(f"heading from {e['heading_source']}, wind from {e['wind_source']}; "
          f"{sum(m['kind'] == 'tack' for m in e['manoeuvres'])} tacks, "
          f"{sum(m['kind'] == 'gybe' for m in e['manoeuvres'])} gybes, {len(e['legs'])} legs")
    for w in e["warnings"]:
        print(f"warning: {w}")
    o = r.get("opponent")
    if o:
        print(f"opponent {o['log']}: {o['samples']} samples, {o['time_offset_s']:+.0f} s "
              "from the log's start")
        if o.get("warning"):
            print(f"warning: {o['warning']}")
    b = r.get("branch")
    if b:
        print(f"branch at {b['t_s']:.1f} s, {b['whatif']}: {b['distance_gained_m']:+.1f} m "
              f"({b['distance_gained_boat_lengths']:+.2f} boat lengths) {b['along']} after "
              f"{b['duration_s']:.0f} s")
        for n in b.get("notes", []):
            print(f"  note: {n}")
        if "course_gained_m" in b:
            print(f"  along {b['course_deg']:.0f} deg: {b['course_gained_m']:+.1f} m")
        if "start" in b:
            s = b["start"]
            def _m(v: Any) -> str:
                return "n/a" if v is None else f"{v:.1f}"

            print(f"  at the gun: recorded {_m(s['recorded_to_line_m'])} m, simulated "
                  f"{_m(s['simulated_to_line_m'])} m behind the line")
    for k in ("output", "rerun"):
        if k in r:
            print(f"wrote {r[k]}")
