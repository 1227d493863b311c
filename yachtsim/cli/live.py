"""`yachtsim live SCENARIO.toml`: the real-time training simulator (docs/live.md)."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

DEFAULT_NMEA_PORT = 10110
DEFAULT_FOXGLOVE_PORT = 8765
DEFAULT_PEER_PORT = 10200


def register(sub: Any) -> None:
    from yachtsim.cli.shipped import scenario_arg

    p = sub.add_parser(
        "live", help="sail a scenario in real time: steer it, see it in race software, race a "
        "second boat",
        description="Run a scenario's boat and wind at real time until stopped (q, Ctrl-C) or "
        "--duration. Steer with the keyboard (arrows, t tack, g gybe, a autopilot, q quit), a "
        "UDP control port (JSON or NMEA APB/HTC/HTD), send NMEA 0183 + AIS to race software, "
        "show it in rerun or Foxglove, sail against a second `yachtsim live` or a recorded "
        "track, start from any instant of a recording. The session is logged to MCAP "
        "(default runs/live-<scenario>-<UTC time>.mcap); `yachtsim replay` reads it.")
    p.add_argument("scenario", type=scenario_arg,
                   help="scenario TOML file or the name of a shipped scenario (`yachtsim "
                   "scenarios`; its duration_s is not used: see --duration)")
    p.add_argument("--duration", metavar="S", type=float, default=None,
                   help="stop after S seconds of sim time (default: run until stopped)")
    p.add_argument("--realtime", metavar="FACTOR", type=float, default=1.0,
                   help="pace at FACTOR x real time (default 1)")
    p.add_argument("--dt", metavar="S", type=float, default=None,
                   help="integration step, at most 0.2 s (default: the scenario's)")
    p.add_argument("-o", "--output", metavar="FILE.mcap", help="MCAP log of the session")
    p.add_argument("--no-log", action="store_true", help="write no log file")
    p.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    p.add_argument("--json", action="store_true",
                   help="no status display; print one JSON report at the end")
    p.add_argument("--control", metavar="udp://HOST:PORT",
                   help="control port: JSON commands or NMEA APB/HTC/HTD, one datagram each")
    p.add_argument("--nmea", metavar="udp://HOST:PORT",
                   help=f"send NMEA 0183 and AIS there (port default {DEFAULT_NMEA_PORT})")
    p.add_argument("--variation", metavar="DEG", type=float, default=0.0,
                   help="magnetic variation for the magnetic fields, + = east (default 0)")
    p.add_argument("--no-keyboard", action="store_true", help="do not read the keyboard")
    p.add_argument("--rerun", action="store_true",
                   help="stream to a rerun viewer (one already listening on port 9876, else "
                   "spawned; skipped without a display)")
    p.add_argument("--foxglove", metavar="PORT", type=int, nargs="?",
                   const=DEFAULT_FOXGLOVE_PORT, default=None,
                   help=f"serve the log's channels over the Foxglove WebSocket protocol (port "
                   f"default {DEFAULT_FOXGLOVE_PORT}; 0 = any free port)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address the Foxglove server binds to (default 127.0.0.1)")
    p.add_argument("--peer", metavar="udp://HOST:PORT",
                   help="exchange boat state with another `yachtsim live` there")
    p.add_argument("--peer-listen", metavar="[HOST:]PORT",
                   help="where to receive the peer's datagrams (default 0.0.0.0 and the "
                   "--peer port)")
    p.add_argument("--follow", action="store_true",
                   help="this side follows the peer's time, wind and start (the other is "
                   "master)")
    p.add_argument("--peer-wait", metavar="S", type=float, default=15.0,
                   help="--follow: wait this long for the master before sailing alone "
                   "(default 15)")
    p.add_argument("--opponent", metavar="LOG", help="sail a recorded track as the opponent")
    p.add_argument("--opponent-at", metavar="S", type=float, default=None,
                   help="log time of the opponent at the session's start (default 0, or --at)")
    p.add_argument("--from", dest="from_log", metavar="LOG",
                   help="start from an instant of a recording (with --at)")
    p.add_argument("--at", metavar="TIME",
                   help="the instant: seconds from the log start or ISO-8601 UTC")
    p.add_argument("--mapping", metavar="MAP.toml", help="CSV column mapping of --from / "
                   "--opponent")
    p.add_argument("--name", help="boat name shown to others (AIS, peer)")
    p.add_argument("--mmsi", type=int, default=None,
                   help="MMSI of this boat (default 123456701, 123456702 with --follow)")
    p.set_defaults(func=run)


def _udp(text: str, default_port: int | None, what: str) -> tuple[str, int]:
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.live.inputs import parse_udp_url

    try:
        return parse_udp_url(text, default_port, what)
    except ValueError as exc:
        raise UserError(str(exc)) from None


def _check_args(args: argparse.Namespace) -> None:
    from yachtsim.forces.errors import UserError

    if args.duration is not None and not (0.0 < args.duration < math.inf):
        raise UserError(f"--duration = {args.duration}: must be a number of seconds above 0")
    if not (0.0 < args.realtime <= 100.0):
        raise UserError(f"--realtime = {args.realtime}: must be above 0 and at most 100")
    if args.dt is not None and not (0.0 < args.dt <= 0.2):
        raise UserError(f"--dt = {args.dt}: must be greater than 0 and at most 0.2 s")
    if (args.from_log is None) != (args.at is None):
        raise UserError("--from LOG and --at TIME go together (the instant of the recording "
                        "to start from)")
    if args.follow and not args.peer:
        raise UserError("--follow: needs --peer udp://HOST:PORT (the master to follow)")
    if args.peer_listen and not args.peer:
        raise UserError("--peer-listen: needs --peer udp://HOST:PORT")
    if args.peer and args.opponent:
        raise UserError("--peer and --opponent: choose one other boat")
    if args.opponent_at is not None and not args.opponent:
        raise UserError("--opponent-at: needs --opponent LOG")
    if not (0.0 <= args.peer_wait <= 600.0):
        raise UserError(f"--peer-wait = {args.peer_wait}: must lie in 0..600 s")
    if not (-90.0 <= args.variation <= 90.0):
        raise UserError(f"--variation = {args.variation}: must lie in -90..90 deg")
    if args.foxglove is not None and not (0 <= args.foxglove < 65536):
        raise UserError(f"--foxglove = {args.foxglove}: a port 0..65535")
    if args.foxglove is not None and args.no_log:
        raise UserError("--foxglove serves the MCAP log's channels: drop --no-log")
    if args.mmsi is not None:
        from yachtsim.logs.ais import check_mmsi

        try:
            check_mmsi(args.mmsi)
        except ValueError as exc:
            raise UserError(f"--mmsi = {args.mmsi}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    import signal
    import time

    from yachtsim.cli.common import check_distinct_outputs, check_output_path, print_json
    from yachtsim.forces.errors import UserError
    from yachtsim.logs.ais import DEFAULT_MMSI
    from yachtsim.sim.api import setup_scenario, trim_table_for, wind_from_section
    from yachtsim.sim.live.session import LiveSession, SessionConfig, polar_table
    from yachtsim.sim.logging import DEFAULT_ORIGIN_DEG
    from yachtsim.sim.scenario import load_scenario

    _check_args(args)
    scn = load_scenario(args.scenario)
    inputs = [args.scenario, str(scn.boat_path)] + [x for x in (args.from_log, args.opponent)
                                                     if x]
    out_path = None
    if not args.no_log:
        from yachtsim.cli.run import _default_log_path

        check_distinct_outputs({"-o": args.output}, inputs)
        out_path = check_output_path(args.output, args.force, inputs) if args.output else \
            _default_log_path(f"live-{scn.name}")
        if out_path.suffix.lower() != ".mcap":
            raise UserError(f"{out_path}: -o must name an .mcap file")
    control_addr = _udp(args.control, None, "--control") if args.control else None
    nmea_addr = _udp(args.nmea, DEFAULT_NMEA_PORT, "--nmea") if args.nmea else None
    peer_addr = _udp(args.peer, DEFAULT_PEER_PORT, "--peer") if args.peer else None
    listen = None
    if peer_addr is not None:
        listen = ("0.0.0.0", peer_addr[1])
        if args.peer_listen:
            txt = args.peer_listen if ":" in args.peer_listen else f":{args.peer_listen}"
            h, prt = _udp(txt, None, "--peer-listen")
            listen = (h if txt.split(":")[0] else "0.0.0.0", prt)

    setup = setup_scenario(scn, dt_s=args.dt, n=1, ensemble=False)
    sim = setup.sim
    horizon = args.duration if args.duration else 6 * 3600.0
    sim.env.wind = wind_from_section(scn.section("wind"), scn.seed, horizon)
    out = scn.section("outputs")
    origin = (float(out.get("origin_lat_deg", DEFAULT_ORIGIN_DEG[0])),
              float(out.get("origin_lon_deg", DEFAULT_ORIGIN_DEG[1])))
    epoch_s = time.time()
    notes: list[str] = []
    if args.from_log:
        from yachtsim.logs.imports import ImportSetupError
        from yachtsim.sim.live.resume import apply_resume, resume_point

        try:
            rp = resume_point(args.from_log, args.at, mapping=args.mapping)
            apply_resume(setup, rp)
        except ImportSetupError as exc:
            raise UserError(*exc.problems) from None
        except ValueError as exc:
            raise UserError(f"{args.from_log}: {exc}") from None
        origin, epoch_s = rp.origin_deg, rp.epoch_s
        notes += rp.notes
    from yachtsim.sim.live.start import start_line_from_scenario

    line = start_line_from_scenario(scn, origin)
    role = "follower" if args.follow else "master"
    mmsi = args.mmsi or DEFAULT_MMSI[role]
    name = args.name or (f"{setup.boat.name} {'2' if args.follow else '1'}" if args.peer
                         else setup.boat.name)
    hp = setup.dyn.hp
    loa = float(hp.loa_m or hp.lwl_m or 12.0)
    beam = float(hp.beam_max_m or hp.bwl_m or loa / 3.3)

    interactive = not args.json and sys.stdout.isatty()
    say = (lambda msg: print(msg, file=sys.stderr)) if not args.json else (lambda msg: None)
    peer = opponent = control = keyboard = nmea = log = None
    stop_handlers: dict[int, Any] = {}
    stopped_by: list[int] = []
    polar = polar_table(setup.boat, float(scn.section("wind").get("tws_kn", 12.0)))
    try:
        if peer_addr is not None:
            from yachtsim.sim.live.peer import PeerLink

            try:
                peer = PeerLink(peer_addr, listen, role)
            except OSError as exc:
                raise UserError(f"--peer-listen {listen[0]}:{listen[1]}: cannot bind "
                                f"({exc.strerror})") from None
            if args.follow:
                say(f"waiting up to {args.peer_wait:g} s for the master at "
                    f"{peer_addr[0]}:{peer_addr[1]} ...")
                deadline = time.monotonic() + args.peer_wait
                while peer.session is None and time.monotonic() < deadline:
                    peer.poll(0.0)
                    time.sleep(0.02)
                if peer.session is None:
                    notes.append("no master heard: sailing alone (the master is still shown "
                                 "when it appears)")
                else:
                    s = peer.session
                    if s.get("wind", {}) != scn.section("wind") or \
                            int(s.get("seed", 0)) != scn.seed:
                        sim.env.wind = wind_from_section(s.get("wind", {}),
                                                         int(s.get("seed", 0)), horizon)
                        tws0 = float(sim.env.wind.at(0.0)[0])
                        if sim.trim_table is not None and setup.dyn.aero_model is not None \
                                and tws0 > 0.1:
                            sim.trim_table = trim_table_for(setup.boat, tws0)
                        notes.append("the master's wind differs from this scenario's: the "
                                     "boat starts from its own steady state in it")
                    if s.get("start"):
                        from yachtsim.sim.live.start import StartLine

                        line = StartLine.from_dict(s["start"])
                    origin = (float(s["origin_deg"][0]), float(s["origin_deg"][1]))
                    epoch_s = float(s["epoch_s"])
                    peer.poll(0.0)  # the master's latest time, after the preparations above
                    sim.set_state(sim.state, t_s=float(peer.master_t_s or 0.0))
                    notes.append("following the master's time, wind, start line and origin")
        if args.opponent:
            from yachtsim.logs.imports import ImportSetupError
            from yachtsim.sim.live.peer import opponent_from_log

            off = args.opponent_at if args.opponent_at is not None else (
                rp.t_log_s if args.from_log else 0.0)
            try:
                opponent = opponent_from_log(args.opponent, off, args.mapping,
                                             mmsi=DEFAULT_MMSI["opponent"])
            except ImportSetupError as exc:
                raise UserError(*exc.problems) from None
            except ValueError as exc:
                raise UserError(f"{args.opponent}: {exc}") from None
        if control_addr is not None:
            from yachtsim.sim.live.inputs import UdpControl

            try:
                control = UdpControl(*control_addr, variation_deg=args.variation,
                                     max_rudder_deg=float(sim.autopilot.g.max_rudder_rad)
                                     * 180 / math.pi)
            except OSError as exc:
                raise UserError(f"--control {args.control}: cannot bind ({exc.strerror})"
                                ) from None
        if not args.no_keyboard and not args.json:
            from yachtsim.sim.live.inputs import Keyboard

            keyboard = Keyboard()
            if not keyboard.available:
                notes.append("no terminal on stdin: keyboard control off")
        if nmea_addr is not None:
            from yachtsim.sim.live.instruments import NmeaOutput

            nmea = NmeaOutput(*nmea_addr, t0_s=float(sim.t_s))
        if out_path is not None or args.rerun:
            from yachtsim.sim.live.livelog import LiveLog

            meta = {"live": {"role": role, "mmsi": str(mmsi), "name": name,
                             "epoch_s": repr(epoch_s)}}
            if line is not None:
                meta["live"].update({k: repr(v) for k, v in line.to_dict().items()})
            try:
                log = LiveLog(setup, out_path, rerun=args.rerun,
                              foxglove=(args.host, args.foxglove) if args.foxglove is not None
                              else None, origin_deg=origin,
                              start_epoch_ns=int(round(epoch_s * 1e9)), metadata=meta,
                              exclusive=not args.force,
                              course={"start_line": (line.pin_ne, line.committee_ne)}
                              if line is not None else None)
            except RuntimeError as exc:  # foxglove: port in use
                raise UserError(f"--foxglove {args.foxglove}: cannot start the server ({exc})"
                                ) from None
            if line is not None:
                log.start_line(line.pin_ne, line.committee_ne, origin)
        session_info = {"seed": scn.seed, "wind": scn.section("wind"),
                        "start": line.to_dict() if line is not None else None,
                        "origin_deg": list(origin), "epoch_s": epoch_s}
        printer = _StatusPrinter() if interactive else None
        cfg = SessionConfig(realtime=args.realtime, epoch_s=epoch_s, origin_deg=origin,
                            name=name, mmsi=mmsi, variation_deg=args.variation, loa_m=loa,
                            beam_m=beam, other_name="peer" if peer is not None else "opponent")
        session = LiveSession(setup, cfg, control=control, keyboard=keyboard, peer=peer,
                              opponent=opponent, nmea=nmea, log=log, start_line=line,
                              polar=polar, on_status=printer, session_info=session_info)

        def _stop(signum: int, _frame: Any) -> None:
            if session.stop_requested and signum == signal.SIGINT:
                raise KeyboardInterrupt
            stopped_by.append(signum)
            session.request_stop("SIGTERM" if signum == signal.SIGTERM else "Ctrl-C")

        for sig in (signal.SIGINT, signal.SIGTERM):
            stop_handlers[sig] = signal.signal(sig, _stop)
        if not args.json:
            for n in notes:
                say(f"note: {n}")
            where = [f"log {out_path}" if out_path else "no log"]
            if control is not None:
                where.append(f"control udp://{control.address[0]}:{control.address[1]}")
            if nmea is not None:
                where.append(f"NMEA udp://{nmea_addr[0]}:{nmea_addr[1]}")
            if log is not None and log.foxglove_port is not None:
                where.append(f"Foxglove ws://{args.host}:{log.foxglove_port}")
            if peer is not None:
                where.append(f"peer {role} on :{peer.address[1]}")
            say("yachtsim live: " + ", ".join(where))
        report = session.run(args.duration)
    finally:
        for sig, h in stop_handlers.items():
            signal.signal(sig, h)
        for thing in (keyboard, control, peer, nmea):
            if thing is not None:
                thing.close()
        if log is not None:
            log.close(interrupted=bool(stopped_by))
    report["log"] = str(log.path) if log is not None and log.path else None
    report["notes"] = notes
    report["boat"] = setup.boat.name
    report["mmsi"] = mmsi
    if log is not None and log.foxglove_port is not None:
        report["foxglove_port"] = log.foxglove_port
    # stopped by q or --duration: 0; by Ctrl-C / SIGTERM: 128 + N (as every command), the
    # report printed and the log complete all the same
    rc = 128 + stopped_by[0] if stopped_by else 0
    if args.json:
        print_json(report)
        return rc
    if interactive:
        print()
    _print_report(report)
    return rc


class _StatusPrinter:
    """Redraws the status lines in place (ANSI cursor movement: works in xterm, tmux, ssh)."""

    def __init__(self) -> None:
        self.n = 0

    def __call__(self, st: dict[str, Any]) -> None:
        from yachtsim.sim.live.status import status_lines

        lines = status_lines(st)
        out = (f"\x1b[{self.n}F" if self.n else "") + "".join(f"\x1b[2K{s}\n" for s in lines)
        if len(lines) < self.n:
            out += "\x1b[2K\n" * (self.n - len(lines))
            lines += [""] * (self.n - len(lines))
        self.n = len(lines)
        sys.stdout.write(out)
        sys.stdout.flush()


def _print_report(r: dict[str, Any]) -> None:
    p = r["pacing"]
    print(f"session       {r['duration_s']:.1f} s of sim time ({r['stop']})")
    print(f"pacing        x{p.get('realtime_target', 1):g} target, achieved "
          f"x{(p.get('realtime_factor') or 0):.3f}; {p.get('overruns', 0)} overrun(s), "
          f"max late {p.get('max_late_s', 0) * 1000:.1f} ms, {p.get('resyncs', 0)} resync(s)")
    if p.get("step_median_ms") is not None:
        print(f"step time     median {p['step_median_ms']:.2f} ms, p99 {p['step_p99_ms']:.2f} "
              f"ms, max {p['step_max_ms']:.2f} ms (budget {p['budget_ms']:.1f} ms)")
    print(f"commands      {r['commands']} applied")
    if "control" in r:
        c = r["control"]
        print(f"control       {c['address']}: {c['received']} datagram(s), {c['invalid']} "
              "invalid" + (f" (last: {c['last_error']})" if c["invalid"] else ""))
    if "nmea" in r:
        n = r["nmea"]
        print(f"NMEA          {n['datagrams']} datagram(s), {sum(n['sentences'].values())} "
              "sentence(s)")
    if "peer" in r:
        pe = r["peer"]
        print(f"peer          {pe['role']}: sent {pe['sent']}, received {pe['received']} "
              f"({pe['invalid']} invalid), other boat {pe['other'] or 'never seen'}")
    if "start" in r:
        s = r["start"]
        res = "OCS at the gun" if s["ocs"] else (
            f"started at t = {s['started_s']:.1f} s" if s["started_s"] is not None else
            ("not started" if s["gun_fired"] else "gun not reached"))
        print(f"start         gun at {s['gun_s']:.0f} s: {res}")
    for n in r.get("notes", []):
        print(f"note          {n}")
    if r.get("log"):
        print(f"log           {r['log']}")
