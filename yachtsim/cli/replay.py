"""`yachtsim replay LOG`: import a recorded log, find its clock offsets, calibrate, estimate its
state, find its legs and manoeuvres, write it as a run log and a coach's report, and branch
"what if" simulations from any instant (docs/replay.md)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from yachtsim.cli.common import add_sea_option
from yachtsim.cli.shipped import boat_arg

WHAT_HELP = ("keep-heading | keep-rudder | tack | gybe | twa:DEG (|DEG| on the current tack; "
             "twa:+DEG / twa:-DEG name the side) | SCENARIO.toml")
KN = 1852.0 / 3600.0


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "replay", help="replay a recorded log (NMEA, N2K, CSV, Expedition, GPX, MCAP): race "
        "analysis and what-ifs",
        description="Import a recorded log (NMEA 0183, NMEA 2000 candump/Actisense, CSV with a "
        "column mapping, Expedition, GPX, MCAP), find per-channel clock offsets, calibrate the "
        "instruments from tack pairs, estimate the state (Kalman filter + RTS smoother), find "
        "the legs and manoeuvres with their losses, write a run log our viewer shows like a "
        "simulation and a coach's HTML report, and optionally start a simulation from any "
        "instant with a different manoeuvre, against the recording and a baseline.")
    p.add_argument("log", help="recorded log: .nmea/.log/.txt, candump, .csv, Expedition .csv, "
                   ".gpx or .mcap")
    p.add_argument("--format", choices=("nmea", "n2k", "csv", "expedition", "gpx", "mcap"),
                   help="log format (default: from the extension / content)")
    p.add_argument("--mapping", metavar="MAP.toml",
                   help="CSV column mapping (default: a built-in one matching the header; "
                   "see logs/imports/formats/tallinn.toml)")
    p.add_argument("--date", metavar="YYYY-MM-DD",
                   help="UTC date of a log that has none (NMEA without RMC/ZDA dates, relative "
                   "candump times), or to replace a wrong one")
    p.add_argument("--time-offset", metavar="CHANNEL=S", action="append", default=[],
                   help="seconds added to a channel's time stamps (its clock runs early by S); "
                   "CHANNEL: wind, heading, speed, heel, rudder, gps, engine or a single "
                   "channel (awa, aws, hdg, stw, ...). Repeatable")
    p.add_argument("--auto-offset", action="store_true",
                   help="apply the significant clock offsets the replay detects (cross-"
                   "correlation across manoeuvres)")
    p.add_argument("--calibrate", action="store_true",
                   help="apply the AWA offset, upwash and boat-speed factors found from tack "
                   "pairs")
    p.add_argument("--awa-offset", type=float, default=0.0, metavar="DEG",
                   help="AWA vane offset to take off the logged AWA (+ = it reads to starboard)")
    p.add_argument("--upwash", metavar="UP[,DOWN]",
                   help="deg taken off |TWA| upwind (and downwind): the masthead upwash")
    p.add_argument("--stw-factor", type=float, default=1.0, metavar="K",
                   help="boat-speed calibration factor (the logged speed times K)")
    p.add_argument("--boat", metavar="BOAT.toml", type=boat_arg,
                   help="the recorded boat (a boat file, or a shipped boat by name): the "
                   "branch sails it and the estimator uses its leeway model (default yd41, "
                   "with a warning)")
    p.add_argument("--polar", metavar="FILE",
                   help="the recorded boat's polar (JSON/CSV/.pol, or a speed guide with TWS, "
                   "TWA, BTV, ...): %% of target in the tables; without --boat the default "
                   "boat is scaled to it for the branch")
    p.add_argument("--report", metavar="FILE.html", help="write the coach's report (HTML)")
    p.add_argument("-o", "--output", metavar="FILE.mcap", help="write the run log (MCAP)")
    p.add_argument("--rerun", metavar="FILE.rrd", help="write a rerun recording")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument("--branch-at", metavar="TIME",
                   help="branch a simulation at TIME: seconds from the log start or ISO-8601 UTC")
    p.add_argument("--whatif", metavar="WHAT", default="keep-heading", help=WHAT_HELP)
    p.add_argument("--baseline", choices=("keep-heading", "keep-twa"), default="keep-heading",
                   help="the branch is also compared with this run of the same boat from the "
                   "same instant (default keep-heading: the recorded heading, turns and all)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S",
                   help="length of the branch, s (default 60; at most to the end of the log)")
    p.add_argument("--dt", type=float, default=0.05, metavar="S", help="simulation step, s")
    p.add_argument("--course", type=float, metavar="DEG",
                   help="also report the distance gained along this course (deg true)")
    p.add_argument("--mark", metavar="LAT,LON",
                   help="also report the distance gained towards this mark")
    p.add_argument("--start-line", metavar="LAT1,LON1,LAT2,LON2",
                   help="start line ends (deg): the start (with --gun, distances to the line)")
    p.add_argument("--gun", metavar="TIME", help="start gun: seconds from log start or ISO-8601")
    p.add_argument("--finish", metavar="TIME", help="finish time: seconds or ISO-8601")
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
    add_sea_option(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _floats(text: str, n: int, opt: str) -> list[float]:
    from yachtsim.forces.errors import UserError

    try:
        v = [float(x) for x in text.replace(" ", "").split(",")]
    except ValueError:
        v = []
    if len(v) != n or not all(math.isfinite(x) for x in v):
        raise UserError(f"{opt} = {text}: expected {n} numbers separated by commas")
    return v


def _latlon(text: str, n_points: int, opt: str) -> list[float]:
    from yachtsim.forces.errors import UserError

    v = _floats(text, 2 * n_points, opt)
    if any(abs(la) > 90 for la in v[0::2]) or any(abs(lo) > 180 for lo in v[1::2]):
        names = ",".join(f"LAT{i + 1},LON{i + 1}" for i in range(n_points)) if n_points > 1 \
            else "LAT,LON"
        raise UserError(f"{opt} = {text}: latitudes -90 .. 90 and longitudes -180 .. 180 deg "
                        f"({names})")
    return v


def _offsets(items: list[str]) -> dict[str, float]:
    from yachtsim.forces.errors import UserError
    from yachtsim.logs.imports import offset_channels, offset_names

    out: dict[str, float] = {}
    for it in items:
        name, sep, val = it.partition("=")
        try:
            offset_channels(name)
        except KeyError:
            raise UserError(f"--time-offset {it}: unknown channel {name!r}; allowed "
                            f"{', '.join(offset_names())}") from None
        try:
            s = float(val) if sep else math.nan
        except ValueError:
            s = math.nan
        if not math.isfinite(s) or abs(s) > 3600.0:
            raise UserError(f"--time-offset {it}: expected CHANNEL=SECONDS with |SECONDS| "
                            "at most 3600, such as wind=37")
        out[name.strip().lower()] = s
    return out


def _import(path: str, fmt: str | None, mapping: str | None, date, offsets):
    from yachtsim.forces.errors import UserError
    from yachtsim.logs.imports import ImportSetupError, import_log

    try:
        return import_log(path, fmt=fmt, mapping=mapping, date=date, time_offsets=offsets)
    except ImportSetupError as exc:
        raise UserError(*exc.problems) from None


def _check_args(args: argparse.Namespace) -> None:
    from yachtsim.cli.common import check_output_path
    from yachtsim.forces.errors import UserError

    outs = {"-o": args.output, "--rerun": args.rerun, "--report": args.report}
    logs_in = [p for p in (args.log, args.opponent) if p]
    other_in = [p for p in (args.boat, args.polar, args.mapping, args.opponent_mapping) if p]
    seen: dict[Path, str] = {}
    for opt, o in outs.items():
        if not o:
            continue
        if any(Path(o).resolve() == Path(p).resolve() for p in logs_in):
            raise UserError(f"{o}: the same file as an input log; give another output name")
        if any(Path(o).resolve() == Path(p).resolve() for p in other_in):
            raise UserError(f"{o}: the same file as an input (boat, polar or mapping); give "
                            "another output name")
        if Path(o).resolve() in seen:
            raise UserError(f"{o}: {seen[Path(o).resolve()]} and {opt} name the same file")
        seen[Path(o).resolve()] = opt
        check_output_path(o, args.force)
    for opt, o, ext, what in (("-o", args.output, ".mcap", "the run log"),
                              ("--rerun", args.rerun, ".rrd", "the recording"),
                              ("--report", args.report, ".html", "the report")):
        if o and not o.lower().endswith(ext):
            raise UserError(f"{opt} {o}: {what} must end in {ext}")
    if args.duration <= 0 or not math.isfinite(args.duration):
        raise UserError(f"--duration = {args.duration}: must be > 0")
    if args.course is not None and not (math.isfinite(args.course)
                                        and -360.0 <= args.course <= 360.0):
        raise UserError(f"--course = {args.course}: allowed -360 .. 360 deg (true)")
    if not 0.001 <= args.dt <= 0.5:
        raise UserError(f"--dt = {args.dt}: allowed 0.001 to 0.5 s")
    if not (math.isfinite(args.awa_offset) and abs(args.awa_offset) <= 45.0):
        raise UserError(f"--awa-offset = {args.awa_offset}: allowed -45 .. 45 deg")
    if not (math.isfinite(args.stw_factor) and 0.5 <= args.stw_factor <= 2.0):
        raise UserError(f"--stw-factor = {args.stw_factor}: allowed 0.5 .. 2")
    for name in ("--gps-error-m", "--awa-error-deg", "--aws-error-kn", "--stw-error-kn",
                 "--heading-error-deg"):
        v = getattr(args, name[2:].replace("-", "_"))
        if not (v > 0 and math.isfinite(v) and v < 1e3):
            raise UserError(f"{name} = {v}: must be > 0 (and below 1000)")
    for opt, path, what in (("--boat", args.boat, "a boat file (.toml)"),
                            ("--polar", args.polar, "a polar file (.json, .csv, .pol)")):
        if path and Path(path).is_dir():
            raise UserError(f"{opt} {path}: is a folder; give {what}")
        if path and not Path(path).exists():
            raise UserError(f"{opt} {path}: no such file")


def _config(args: argparse.Namespace, leeway_model=None):
    from yachtsim.sim.estimation import EstimatorConfig, SensorErrors

    errs = SensorErrors(awa_deg=args.awa_error_deg, aws_kn=args.aws_error_kn,
                        stw_kn=args.stw_error_kn, heading_deg=args.heading_error_deg,
                        gps_m=args.gps_error_m)
    up = (0.0, 0.0)
    if args.upwash:
        v = [float(x) for x in _floats(args.upwash, args.upwash.count(",") + 1, "--upwash")]
        if len(v) > 2 or any(abs(x) > 20 for x in v):
            from yachtsim.forces.errors import UserError

            raise UserError(f"--upwash = {args.upwash}: UP or UP,DOWN, each -20 .. 20 deg")
        up = (v[0], v[1] if len(v) > 1 else 0.0)
    return EstimatorConfig(errors=errs, leeway_model=leeway_model, awa_offset_deg=args.awa_offset,
                           upwash_deg=up, stw_factor=args.stw_factor)


def _time(text: str | None, track, opt: str) -> float | None:
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.replay import ReplayError, parse_time

    if text is None:
        return None
    try:
        return parse_time(text, track, opt)
    except ReplayError as exc:
        raise UserError(str(exc)) from None


def _analyse(track, est, args, targets, loa_m, gun, finish, line_ne):
    """Labels, race window, manoeuvres and legs of an estimate."""
    from yachtsim.sim.estimation import (
        LEG_KINDS,
        detect_legs,
        detect_manoeuvres,
        sample_labels,
    )

    labels, window, notes = sample_labels(est, targets=targets, gun_s=gun, finish_s=finish,
                                          start_line=line_ne)
    motoring = labels == LEG_KINDS.index("motoring")
    outside = (labels == LEG_KINDS.index("prestart")) | (labels == LEG_KINDS.index("postfinish"))
    mans = detect_manoeuvres(est, loa_m=loa_m, exclude=motoring, outside_race=outside)
    legs = detect_legs(est, mans, targets=targets, labels=labels)
    return labels, window, notes, mans, legs


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from yachtsim.cli.common import print_json, write_atomic, write_text_atomic
    from yachtsim.forces.errors import UserError
    from yachtsim.logs.imports import apply_time_offsets
    from yachtsim.sim.estimation import (
        count_kinds,
        detect_time_offsets,
        estimate_state,
        twd_scatter_deg,
        with_constant_wind,
    )
    from yachtsim.sim.estimation.calibration import calibrate, calibrated_config
    from yachtsim.sim.replay import recorded_run_track

    _check_args(args)
    date = None
    if args.date:
        from yachtsim.logs.imports.nmea import parse_date

        try:
            date = parse_date(args.date)
        except ValueError as exc:
            raise UserError(str(exc)) from None
    offsets = _offsets(args.time_offset)
    wind_given = None
    if args.wind:
        tws_kn, twd_deg = _floats(args.wind, 2, "--wind")
        if not (0 <= tws_kn < 100) or not (-360 <= twd_deg <= 360):
            raise UserError(f"--wind = {args.wind}: TWS 0 to 100 kn, TWD -360 to 360 deg")
        wind_given = (tws_kn * KN, math.radians(twd_deg))
    targets = None
    if args.polar:
        from yachtsim.sim.estimation import Targets
        from yachtsim.vpp.polar_io import read_polar

        targets = Targets.from_polar(read_polar(args.polar), source=str(args.polar))

    track, report = _import(args.log, args.format, args.mapping, date, offsets)
    if len(track) < 2:
        raise UserError(f"{args.log}: {len(track)} usable samples; nothing to replay "
                        f"(skipped: {dict(report.skipped)})")
    if not track.has("lat_deg"):
        raise UserError(f"{args.log}: no positions in the log; nothing to replay")

    # ---- clock offsets ----------------------------------------------------------------
    detected = detect_time_offsets(track)
    track_as_imported = track
    applied_auto = {}
    if args.auto_offset:
        applied_auto = {o.channel: float(o.offset_s) for o in detected
                        if o.significant and o.channel not in offsets}
        if applied_auto:
            track = apply_time_offsets(track, applied_auto)
    off_notes = [f"{o.channel} clock {o.offset_s:+.1f} +- {o.sigma_s:.1f} s from the GPS "
                 f"({o.turns} turns): pass --auto-offset or --time-offset "
                 f"{o.channel}={o.offset_s:.0f}" for o in detected
                 if o.significant and not args.auto_offset]

    # ---- the boat, its leeway model ---------------------------------------------------
    est_notes: list[str] = []
    boat_obj = None
    cfg = _config(args)
    if args.boat:
        from yachtsim.forces.boat import load_boat
        from yachtsim.sim.estimation.leeway import leeway_model_for

        boat_obj = load_boat(args.boat)
        first = estimate_state(track, cfg)  # for the log's wind speed
        tws = float(np.nanmedian(first.tws_mps)) / KN if np.isfinite(first.tws_mps).any() \
            else None
        leeway_model = leeway_model_for(boat_obj, tws)
        if leeway_model is not None:
            cfg = _config(args, leeway_model)
            est_notes.append(f"leeway model of {boat_obj.name}: {leeway_model.source}")

    # ---- estimate, calibrate ---------------------------------------------------------
    from yachtsim.sim.branch_boat import boat_length

    loa = boat_length(boat_obj) if boat_obj is not None else None
    line_ll = _latlon(args.start_line, 2, "--start-line") if args.start_line else None
    est = estimate_state(track, cfg)
    if wind_given is not None:
        est = with_constant_wind(est, *wind_given)
    gun = _time(args.gun, track, "--gun")
    finish = _time(args.finish, track, "--finish")
    line_ne = None
    if line_ll is not None:
        from yachtsim.sim.estimation.kalman import to_local_ned

        n_, e_, _ = to_local_ned(np.array(line_ll[0::2]), np.array(line_ll[1::2]),
                                 (est.origin_lat_deg, est.origin_lon_deg))
        line_ne = ((float(n_[0]), float(e_[0])), (float(n_[1]), float(e_[1])))

    def mans_of(e):
        return _analyse(track, e, args, targets, loa, gun, finish, line_ne)[3]

    scatter_before = twd_scatter_deg(est.t_s, est.twd_rad)
    if applied_auto and wind_given is None:
        raw = estimate_state(track_as_imported, cfg)
        scatter_before = twd_scatter_deg(raw.t_s, raw.twd_rad)
    if args.calibrate and wind_given is None:
        cfg, cal = calibrated_config(track, cfg, mans_of)
        est = estimate_state(track, cfg)
    else:
        cal = calibrate(track, est, mans_of(est), cfg)
    labels, window, leg_notes, mans, legs = _analyse(track, est, args, targets, loa, gun,
                                                     finish, line_ne)
    scatter_after = twd_scatter_deg(est.t_s, est.twd_rad)
    if wind_given is None and not np.isfinite(est.twd_rad).any():
        est_notes.append("no wind in the log: tacks, gybes, marks and legs need it; pass "
                         "--wind TWS_KN,TWD_DEG (only turns are found)")

    result: dict[str, Any] = {
        "log": str(args.log),
        "samples": report.samples,
        "skipped": dict(report.skipped),
        "import": report.to_dict(),
        "estimation": _summary(est, report, mans, legs),
    }
    e = result["estimation"]
    e["warnings"] += off_notes
    e["notes"] = est_notes + list(dict.fromkeys(leg_notes))
    e["counts"] = count_kinds(mans)
    e["race"] = {"start_s": window.start_s if math.isfinite(window.start_s) else None,
                 "finish_s": window.finish_s if math.isfinite(window.finish_s) else None,
                 "how": window.how}
    e["time_offsets"] = {
        "given": offsets, "applied": applied_auto,
        "detected": [o.to_dict() for o in detected],
        "twd_scatter_deg": {"median_before": scatter_before[0], "p90_before": scatter_before[1],
                            "median_after": scatter_after[0], "p90_after": scatter_after[1],
                            "note": "before = as imported (after any given offsets), after = "
                            "with the offsets and calibration applied"},
    }
    e["calibration"] = cal.to_dict()
    e["calibration"]["applied"] = bool(args.calibrate)
    e["calibration"]["config"] = {"awa_offset_deg": cfg.awa_offset_deg,
                                  "upwash_deg": list(cfg.upwash_deg),
                                  "stw_factor": cfg.stw_factor,
                                  "stw_factors": [list(f) for f in cfg.stw_factors]}
    if loa is not None:
        e["boat_length_m"] = loa
    tracks: dict[str, dict[str, np.ndarray]] = {"recorded": recorded_run_track(track, est)}
    events = [("recorded", m.t_s, _event_text(i, m)) for i, m in enumerate(mans, 1)]

    # ---- opponent ------------------------------------------------------------------
    opp = opp_est = None
    opp_table = None
    if args.opponent:
        opp, opp_rep = _import(args.opponent, None, args.opponent_mapping, date, None)
        if len(opp) < 2 or not opp.has("lat_deg"):
            raise UserError(f"{args.opponent}: no usable positions in the opponent log")
        opp_applied = {}
        if args.auto_offset:
            opp_applied = {o.channel: float(o.offset_s) for o in detect_time_offsets(opp)
                           if o.significant}
            if opp_applied:
                opp = apply_time_offsets(opp, opp_applied)
        opp_est = estimate_state(opp, _config(args), origin=(est.origin_lat_deg,
                                                             est.origin_lon_deg))
        if wind_given is not None:
            opp_est = with_constant_wind(opp_est, *wind_given)
        od = recorded_run_track(opp, opp_est)
        shift = opp.epoch_s - track.epoch_s  # same UTC timeline as the main log
        opp_warning = None
        if opp.t_s[-1] + shift < track.t_s[0] or opp.t_s[0] + shift > track.t_s[-1]:
            opp_warning = (f"--opponent {args.opponent}: {_span(opp)} does not overlap the "
                           f"log ({_span(track)}): the two boats are never on the water "
                           "together (the logs share one UTC timeline)")
        od["t_s"] = od["t_s"] + shift
        tracks["opponent"] = od
        from yachtsim.sim.estimation.opponent import boat_against_boat

        opp_table = boat_against_boat(est, opp_est, legs, shift)
        result["opponent"] = {"log": args.opponent, "samples": opp_rep.samples,
                              "skipped": dict(opp_rep.skipped), "time_offset_s": shift,
                              "clock_offsets_applied": opp_applied,
                              "overlap_s": opp_table["overlap_s"],
                              "table": opp_table["table"],
                              "series": [{"t_s": float(t), "distance_apart_m": float(d),
                                          "lead_m": float(ld)} for t, d, ld in zip(
                                  *(opp_table["series"][k] for k in
                                    ("t_s", "distance_apart_m", "lead_m")), strict=True)][::3]}
        if opp_warning:
            result["opponent"]["warning"] = opp_warning

    # ---- branch ---------------------------------------------------------------------
    bb = None
    branch_text = None
    if args.branch_at is not None:
        bb, res = _branch(args, track, est, targets, line_ll, gun)
        tracks["simulated"] = res.track
        if res.baseline is not None:
            tracks["baseline"] = res.baseline.track
        result["branch"] = _branch_json(res, bb, track, args)
        result["distance_gained_m"] = res.comparison["distance_gained_m"]
        if args.opponent_whatif:
            result["opponent_branch"], tracks["opponent_sim"] = _opponent_branch(
                args, bb, track, opp, opp_est)
        branch_text = "\n".join(_branch_lines(result["branch"]))
    elif args.opponent_whatif:
        raise UserError("--opponent-whatif needs --branch-at TIME (and --opponent LOG)")

    # ---- outputs ------------------------------------------------------------------------
    start_ns = int(round(track.epoch_s * 1e9))
    origin = (est.origin_lat_deg, est.origin_lon_deg)
    meshes = _meshes(bb.boat if bb is not None else boat_obj, list(tracks))
    if args.output:
        from yachtsim.logs.mcap_writer import write_run

        meta = {"replay": {"log": str(args.log), "sea": args.sea or "orc",
                           "boat_file": bb.path if bb is not None else str(args.boat or ""),
                           "boat": bb.describe() if bb is not None else "",
                           "whatif": str(args.whatif if args.branch_at else "")}}

        def _w(tmp: Path) -> None:
            write_run(tmp, tracks, meshes=meshes, start_epoch_ns=start_ns,
                      origin_lat_deg=origin[0], origin_lon_deg=origin[1], metadata=meta,
                      overwrite=True, events=events)

        from yachtsim.logs.outputs import check_mcap, oserror_writes

        write_atomic(args.output, oserror_writes(_w), verify=check_mcap)
        result["output"] = args.output
    if args.rerun:
        from yachtsim.logs.rerun_tactical import start_line_course
        from yachtsim.logs.rerun_view import save_run_rrd

        course = None
        if line_ll is not None:  # the tactical view draws the line
            course = start_line_course(line_ll[0:2], line_ll[2:4], latlon_origin=origin)

        def _r(tmp: Path) -> None:
            save_run_rrd(tmp, tracks, meshes=meshes, origin_lat_deg=origin[0],
                         origin_lon_deg=origin[1], start_epoch_ns=start_ns,
                         recording_id="yachtsim-replay", course=course, events=events)

        from yachtsim.logs.outputs import check_rrd, oserror_writes

        write_atomic(args.rerun, oserror_writes(_r), verify=check_rrd)
        result["rerun"] = args.rerun
    if args.report:
        from yachtsim.logs.report import race_report_html

        text = race_report_html(*_report_parts(result, est, targets, opp_table, opp_est,
                                               legs), branch_text=branch_text)
        write_text_atomic(args.report, text)
        result["report"] = args.report
    if args.json:
        print_json(result)
    else:
        _print_text(result)
    return 0


# ------------------------------------------------------------------------- the branch
def _branch(args, track, est, targets, line_ll, gun):
    import numpy as np

    from yachtsim.forces.errors import UserError
    from yachtsim.sim.branch_boat import branch_boat
    from yachtsim.sim.replay import ReplayError, branch_with_baseline, parse_time

    try:
        t0 = parse_time(args.branch_at, track)
    except ReplayError as exc:
        raise UserError(str(exc)) from None
    st = est.at(t0)
    bb = branch_boat(args.boat, targets, st["tws_mps"] / KN, math.degrees(st["twa_rad"]),
                     args.polar)
    if (line_ll is None) != (gun is None) and line_ll is not None:
        raise UserError("--start-line with a branch needs --gun (the distances at the gun)")
    mark = tuple(_latlon(args.mark, 1, "--mark")) if args.mark else None
    try:
        res = branch_with_baseline(
            track, est, bb.boat, t0, args.whatif, baseline=args.baseline,
            duration_s=args.duration, dt_s=args.dt, course_deg=args.course,
            start_line_latlon=tuple(line_ll) if (line_ll and gun is not None) else None,
            gun_s=gun, mark_latlon=mark, boat_length_m=bb.loa_m, sea=args.sea or "orc")
    except ReplayError as exc:
        raise UserError(str(exc)) from None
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
    return bb, res


def _branch_json(res, bb, track, args) -> dict[str, Any]:
    out = {"t_s": res.t0_s, "whatif": res.whatif, "sea": args.sea or "orc", "boat": bb.to_dict(),
           "boat_file": bb.path, "initial": _edge_units(res.initial),
           "notes": bb.notes + res.notes, **res.comparison}
    if res.vs_baseline is not None:
        vb = dict(res.vs_baseline)
        out["baseline"] = {"whatif": vb.pop("baseline"),
                           "distance_gained_m": res.baseline.comparison["distance_gained_m"],
                           "separation_m": res.baseline.comparison["separation_m"],
                           "series": res.baseline.comparison["series"]}
        out["vs_baseline"] = vb
    return out


def _opponent_branch(args, bb, track, opp, opp_est):
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.replay import ReplayError, branch, parse_time

    if opp is None or opp_est is None:
        raise UserError("--opponent-whatif needs --opponent LOG")
    t0 = parse_time(args.branch_at, track)
    t0o = t0 - (opp.epoch_s - track.epoch_s)
    try:
        if not (opp.t_s[0] <= t0o < opp.t_s[-1]):
            raise ReplayError("--branch-at is outside the opponent's log")
        ores = branch(opp, opp_est, bb.boat, t0o, args.opponent_whatif,
                      duration_s=args.duration, dt_s=args.dt, boat_length_m=bb.loa_m,
                      sea=args.sea or "orc")
    except ReplayError as exc:
        raise UserError(str(exc)) from None
    od = dict(ores.track)
    od["t_s"] = od["t_s"] + (opp.epoch_s - track.epoch_s)
    return {"whatif": args.opponent_whatif, "boat": bb.to_dict(),
            "distance_gained_m": ores.comparison["distance_gained_m"]}, od


# ------------------------------------------------------------------------------ pieces
def _span(tr) -> str:
    from datetime import UTC, datetime

    a = datetime.fromtimestamp(tr.epoch_s + tr.t_s[0], UTC)
    b = datetime.fromtimestamp(tr.epoch_s + tr.t_s[-1], UTC)
    return f"{a:%Y-%m-%dT%H:%M:%SZ} to {b:%Y-%m-%dT%H:%M:%SZ}"


def _event_text(i: int, m) -> str:
    lost = (f", {m.distance_lost_m:.0f} m lost" if math.isfinite(m.distance_lost_m) else "")
    return (f"#{i} {m.kind.replace('_', ' ')}: TWA {m.twa_before_deg:.0f} -> "
            f"{m.twa_after_deg:.0f} deg, {m.entry_speed_kn:.1f} -> min "
            f"{m.min_speed_kn:.1f} kn{lost}")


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
        "median_tws_sigma_kn": float(np.nanmedian(est.tws_sigma_mps) / KN)
        if np.isfinite(est.tws_sigma_mps).any() else None,
        "median_twa_sigma_deg": float(np.degrees(np.nanmedian(est.twa_sigma_rad)))
        if np.isfinite(est.twa_sigma_rad).any() else None,
        "median_twd_sigma_deg": float(np.degrees(np.nanmedian(est.twd_sigma_rad)))
        if np.isfinite(est.twd_sigma_rad).any() else None,
        "manoeuvres": [m.to_dict() for m in manoeuvres],
        "legs": [lg.to_dict() for lg in legs],
    }


def _edge_units(nav: dict[str, float]) -> dict[str, float]:
    """SI/radian navigation values -> knots/degrees with the unit in the name (JSON edge)."""
    out: dict[str, float] = {}
    for k, v in nav.items():
        if k.endswith("_rad"):
            out[k[:-4] + "_deg"] = math.degrees(v)
        elif k.endswith("_rad_s"):
            out[k[:-6] + "_deg_s"] = math.degrees(v)
        elif k.endswith("_mps") or k.endswith("_ms"):
            out[k.rsplit("_", 1)[0] + "_kn"] = v / KN
        else:
            out[k] = v
    return out


def _meshes(boat: Any, names: list[str]) -> dict[str, Any] | None:
    """Simple parametric meshes sized from the boat (best effort: None on failure)."""
    try:
        from yachtsim.logs.meshes import demo_boat_meshes

        if boat is None:
            from yachtsim.forces.boat import load_boat
            from yachtsim.sim.branch_boat import default_boat_path

            boat = load_boat(default_boat_path())
        hull = boat.hull
        lwl = float(hull.lwl_m or 10.0)
        beam = float(hull.beam_max_m or hull.bwl_m or lwl / 3.3)
        draft = float(hull.draft_max_m or 0.2 * lwl)
        ms = demo_boat_meshes(lwl, beam, draft)
        return {n: ms for n in names}
    except Exception:  # noqa: BLE001 - meshes are decoration; a replay must not fail for them
        return None


def _report_parts(result, est, targets, opp_table, opp_est, legs):
    import numpy as np

    from yachtsim.sim.estimation import detection_twa, smoothed_twd
    from yachtsim.sim.estimation.manoeuvres import running_mean

    e = result["estimation"]
    t = est.t_s
    series = {"t_s": t, "north_m": est.north_m, "east_m": est.east_m,
              "twd_slow_deg": np.degrees(smoothed_twd(t, est.twd_rad, 120.0)),
              "twa_deg": np.degrees(detection_twa(est))}
    if targets is not None:
        tws = est.tws_mps / KN
        a = np.abs(series["twa_deg"])
        spd = running_mean(t, est.speed_mps(), 60.0) / KN
        tgt = targets.speed(tws, a)
        series["speed_pct"] = np.where(tgt > 0, 100.0 * spd / tgt, np.nan)
        up = a < 90
        twd = np.radians(series["twd_slow_deg"])
        ax = np.where(up, twd, twd + np.pi)
        vmg = running_mean(t, est.vn_mps * np.cos(ax) + est.ve_mps * np.sin(ax), 60.0) / KN
        tv = targets.vmg(tws, up)
        series["vmg_pct"] = np.where((tv > 0) & ((a < 70) | (a > 125)), 100.0 * vmg / tv,
                                     np.nan)
    cal = e["calibration"]
    offs = e["time_offsets"]
    facts = {"heading from": e["heading_source"], "wind from": e["wind_source"],
             "race": e["race"]["how"],
             "manoeuvres": ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in
                                     e["counts"].items() if v) or "none",
             "clock offsets detected": ", ".join(
                 f"{o['channel']} {o['offset_s']:+.1f} +- {o['sigma_s']:.1f} s"
                 for o in offs["detected"] if o["significant"]) or "none significant",
             "clock offsets applied": ", ".join(
                 f"{k} {v:+.1f} s" for k, v in {**offs["given"], **offs["applied"]}.items())
             or "none",
             "TWD scatter (median / p90)": _pair(offs["twd_scatter_deg"]),
             "AWA offset": _fig(cal["awa_offset_deg"]),
             "upwash up / down": f"{_fig(cal['upwash_upwind_deg'])} / "
                                 f"{_fig(cal['upwash_downwind_deg'])}",
             "calibration applied": "yes" if cal["applied"] else "no (--calibrate)"}
    if targets is not None:
        facts["polar"] = targets.source
    if "branch" in result:
        facts["branch boat"] = result["branch"]["boat"]["name"] + " (" + result["branch"][
            "boat"]["source"] + ")"
    summary = {"title": f"Race report: {Path(result['log']).name}", "log": result["log"],
               "epoch_s": est.epoch_s, "duration_s": e["duration_s"], "facts": facts,
               "notes": e["warnings"] + e["notes"] + list(cal["notes"])}
    opp = None
    if opp_table is not None and opp_est is not None:
        sh = result["opponent"]["time_offset_s"]
        opp = {"table": opp_table["table"], "series": opp_table["series"],
               "track": {"north_m": opp_est.north_m, "east_m": opp_est.east_m,
                         "t_s": opp_est.t_s + sh}}
    return summary, e["legs"], e["manoeuvres"], series, opp


def _fig(f: dict) -> str:
    v, s, n = f.get("value"), f.get("sigma"), f.get("n", 0)
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:+.1f} +- {s:.1f} deg ({n} pairs)" if s is not None and math.isfinite(s) else \
        f"{v:+.1f} deg ({n} pair)"


def _pair(d: dict) -> str:
    def g(k):
        v = d.get(k)
        return "-" if v is None or not math.isfinite(v) else f"{v:.1f}"
    return (f"before {g('median_before')} / {g('p90_before')} deg, after "
            f"{g('median_after')} / {g('p90_after')} deg")


def _branch_lines(b: dict) -> list[str]:
    lines = [f"branch at {b['t_s']:.1f} s, {b['whatif']}, boat {b['boat']['name']} "
             f"({b['boat']['source']}): {b['distance_gained_m']:+.1f} m "
             f"({b['distance_gained_boat_lengths']:+.2f} boat lengths) {b['along']} after "
             f"{b['duration_s']:.0f} s against the recording"]
    if "vs_baseline" in b:
        v = b["vs_baseline"]
        lines.append(f"  against the {b['baseline']['whatif']} baseline (same boat, same "
                     f"instant): {v['distance_gained_m']:+.1f} m "
                     f"({v['distance_gained_boat_lengths']:+.2f} boat lengths)"
                     + (f", towards the mark {v['mark_gained_m']:+.1f} m"
                        if "mark_gained_m" in v else "")
                     + (f", along {v['course_deg']:.0f} deg {v['course_gained_m']:+.1f} m"
                        if "course_gained_m" in v else ""))
        lines.append(f"  the baseline itself against the recording: "
                     f"{b['baseline']['distance_gained_m']:+.1f} m (the boat model's error)")
    if "course_gained_m" in b:
        lines.append(f"  along {b['course_deg']:.0f} deg: {b['course_gained_m']:+.1f} m")
    if "mark_gained_m" in b:
        lines.append(f"  towards the mark: {b['mark_gained_m']:+.1f} m")
    if "start" in b:
        s = b["start"]

        def _m(v: Any) -> str:
            return "n/a" if v is None else f"{v:.1f}"

        lines.append(f"  at the gun: recorded {_m(s['recorded_to_line_m'])} m, simulated "
                     f"{_m(s['simulated_to_line_m'])} m behind the line")
    for n in b.get("notes", []):
        lines.append(f"  note: {n}")
    return lines


def _print_text(r: dict[str, Any]) -> None:
    from yachtsim.logs.report import LEG_COLUMNS, MANOEUVRE_COLUMNS, OPPONENT_COLUMNS, text_table

    e = r["estimation"]
    why = ", ".join(f"{k}: {v}" for k, v in r["skipped"].items()) or "none"
    print(f"{r['log']}: {r['samples']} samples, {e['duration_s']:.0f} s; "
          f"skipped {sum(r['skipped'].values())} ({why})")
    c = e["counts"]
    print(f"heading from {e['heading_source']}, wind from {e['wind_source']}; "
          + ", ".join(f"{v} {k.replace('_', ' ')}{'s' if v != 1 else ''}" for k, v in c.items())
          + f"; {len(e['legs'])} legs ({e['race']['how']})")
    for w in e["warnings"]:
        print(f"warning: {w}")
    for n in e.get("notes", []):
        print(f"note: {n}")
    offs = e["time_offsets"]
    applied = {**offs["given"], **offs["applied"]}
    if applied:
        print("clock offsets applied: " + ", ".join(f"{k} {v:+.1f} s" for k, v in
                                                   applied.items()))
    print(f"TWD scatter (median / p90): {_pair(offs['twd_scatter_deg'])}")
    cal = e["calibration"]
    print(f"calibration{' (applied)' if cal['applied'] else ''}: AWA offset "
          f"{_fig(cal['awa_offset_deg'])}, upwash up {_fig(cal['upwash_upwind_deg'])}, down "
          f"{_fig(cal['upwash_downwind_deg'])}"
          + "".join(f"; stw x{f['factor']:.3f} +- {f['sigma']:.3f} {f['side']} heel "
                    f"{f['heel_lo_deg']:.0f}-{f['heel_hi_deg']:.0f}" for f in cal["stw_factors"]))
    if e["legs"]:
        print("\nlegs")
        print(text_table(e["legs"], LEG_COLUMNS))
    if e["manoeuvres"]:
        print("\nmanoeuvres")
        print(text_table([dict(m, n=i) for i, m in enumerate(e["manoeuvres"], 1)],
                         MANOEUVRE_COLUMNS))
    o = r.get("opponent")
    if o:
        print(f"\nopponent {o['log']}: {o['samples']} samples, {o['time_offset_s']:+.0f} s "
              "from the log's start")
        if o.get("warning"):
            print(f"warning: {o['warning']}")
        if o["table"]:
            print(text_table(o["table"], OPPONENT_COLUMNS))
    b = r.get("branch")
    if b:
        print()
        for ln in _branch_lines(b):
            print(ln)
        if b["boat"]["source"] == "default":
            print(f"warning: the branch sails the default boat {b['boat']['name']}, not the "
                  "recorded one (--boat FILE or --polar FILE)")
    for k in ("output", "rerun", "report"):
        if k in r:
            print(f"wrote {r[k]}")
