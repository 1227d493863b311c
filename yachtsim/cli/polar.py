"""`yachtsim polar BOAT`: steady-state VPP polar (ORC grid by default) and its exports."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from yachtsim.cli.common import add_rr_option, add_sea_option, float_list
from yachtsim.cli.shipped import boat_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "polar", help="solve the steady-state VPP polar of a boat",
        description="Solve speed and heel at every (TWS, TWA) of the grid (default: the ORC "
        "certificate grid plus the optimum beat and run) for every sail set, optimising FLAT, "
        "REEF and the crew position; print a table, or write JSON / CSV / .pol / a text "
        "certificate. Points that do not converge are flagged in every output (null / nc / "
        "empty cell) and make the exit status 1.")
    p.add_argument("boat", metavar="BOAT", type=boat_arg,
                   help="boat TOML file, or a shipped boat by name (`yachtsim boats`)")
    p.add_argument("--tws-kn", type=float_list, default=None, metavar="LIST",
                   help="true wind speeds in knots, comma-separated (default "
                   "6,8,10,12,14,16,20)")
    p.add_argument("--twa-deg", type=float_list, default=None, metavar="LIST",
                   help="true wind angles in degrees, comma-separated (default "
                   "52,60,75,90,110,120,135,150)")
    p.add_argument("--mode", choices=("orc", "balanced"), default="orc",
                   help="orc: drive=drag and heeling=righting moment (ORC 3.1); balanced: also "
                   "sway and yaw (solves leeway and rudder angle)")
    add_sea_option(p)
    add_rr_option(p)
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write the polar: .json (ours), .csv, .pol (router table: OpenCPN, "
                   "qtVlm, Expedition import), .exp.txt (Expedition's TWS rows of TWA/speed "
                   "pairs), .targets.txt (Expedition targets), .txt (certificate)")
    p.add_argument("--orc-data", metavar="FILE.json", help="write the orc-data 'vpp' block")
    p.add_argument("--plot", metavar="FILE.png", help="write a picture (--plot-kind)")
    p.add_argument("--plot-kind", choices=("polar", "speed-vs-tws", "heel", "trim"),
                   default="polar",
                   help="what --plot draws: polar (speed vs TWA per TWS, default), "
                   "speed-vs-tws, heel (beat/reach/run vs TWS), trim (FLAT, REEF, crew vs TWS)")
    p.add_argument("--crossover", metavar="FILE.png", help="write the sail-crossover chart")
    p.add_argument("--rerun", metavar="FILE.rrd", help="write a rerun recording of the polar")
    p.add_argument("--vmc", type=float_list, default=None, metavar="LIST",
                   help="also compute the VMC (ORC 7.2.1) to marks at these course angles off "
                   "the true wind (deg, comma-separated), per TWS, from the splined polar")
    p.add_argument("--check-optimality", action="store_true",
                   help="also perturb FLAT/REEF/crew at every optimum and report the gain")
    p.add_argument("--json", action="store_true", help="print the polar as one JSON object")
    p.add_argument("--timings", action="store_true",
                   help="also report the compute time (on stderr, and as compute_s in --json); "
                   "without it identical runs give identical bytes")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=run)


def _progress(done: int, total: int) -> None:
    bar = "#" * int(30 * done / total)
    print(f"\rsolving [{bar:<30}] {done}/{total} TWS", end="" if done < total else "\n",
          file=sys.stderr, flush=True)


def table_text(p: Any) -> str:
    from yachtsim.vpp.exports import certificate_text
    from yachtsim.vpp.handicap import compute_handicaps

    text = certificate_text(p, compute_handicaps(p))
    return text.split("Time Allowances")[0].rstrip() + "\n" + \
        f"{p.n_not_converged} point(s) not converged\n"


OUTPUT_KINDS = ((".json", "polar JSON"), (".csv", "CSV table"), (".pol", "router polar"),
                (".exp.txt", "Expedition polar"), (".targets.txt", "Expedition targets"),
                (".txt", "certificate"), (".png", "picture"), (".rrd", "rerun recording"))


def _kind(path: str) -> str:
    low = path.lower()
    return next((k for ext, k in OUTPUT_KINDS if low.endswith(ext)), "file")


def summary_line(p: Any) -> str:
    """One line: points, non-converged, beat / run VMG at each TWS, how it was solved."""
    def vals(d: Any, conv: Any) -> str:
        return " ".join(f"{v:.2f}" if c else "nc" for v, c in zip(d["vmg_kn"], conv,
                                                                   strict=True))

    n = p.converged.size + p.tws_kn.size * 2
    tws = "/".join(f"{t:g}" for t in p.tws_kn)
    setting = f"mode {p.mode}, sea {p.meta.get('sea', 'orc')}, rr {p.meta.get('rr_method', 'orc')}"
    return (f"{p.boat}: {n} points ({p.tws_kn.size} TWS x {p.twa_deg.size} TWA + beat and run), "
            f"{p.n_not_converged} not converged; TWS {tws} kn: beat VMG "
            f"{vals(p.beat, p.beat_converged)} kn, run VMG {vals(p.run, p.run_converged)} kn "
            f"({setting})")


def not_converged_lines(p: Any) -> list[str]:
    """Every point that did not converge, with the solver's reason."""
    from yachtsim.vpp.equilibrium import STATUS_REASONS

    out = []
    margin = p.meta.get("drive_margin")
    for i, t in enumerate(p.tws_kn):
        for j, a in enumerate(p.twa_deg):
            if not p.converged[i, j]:
                st = p.status[i][j]
                why = STATUS_REASONS.get(st, "no sail set reached equilibrium")
                mg = margin[i][j] if margin is not None else None
                if st == "no_equilibrium" and mg is not None and math.isfinite(mg):
                    why += f"; at the best trim and speed drive {-100.0 * mg:.1f} % short of drag"
                out.append(f"not converged: TWS {t:g} kn, TWA {a:g} deg: {st} ({why})")
        for name, conv in (("beat", p.beat_converged), ("run", p.run_converged)):
            if not conv[i]:
                out.append(f"not converged: TWS {t:g} kn, {name} optimum: no sail set reached "
                           "equilibrium")
    return out


def run(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import (
        check_distinct_outputs,
        check_output_path,
        print_json,
        write_atomic,
        write_text_atomic,
    )
    from yachtsim.forces.boat import load_boat
    from yachtsim.forces.errors import UserError
    from yachtsim.vpp.grids import DEFAULT_TWA_DEG, DEFAULT_TWS_KN
    from yachtsim.vpp.runs import solve_runs

    if args.plot and not args.plot.lower().endswith(".png"):
        raise UserError(f"{args.plot}: --plot writes a PNG file (name it .png)")
    if args.crossover and not args.crossover.lower().endswith(".png"):
        raise UserError(f"{args.crossover}: --crossover writes a PNG file (name it .png)")
    check_distinct_outputs(
        {"-o": args.output, "--orc-data": args.orc_data, "--plot": args.plot,
         "--crossover": args.crossover, "--rerun": args.rerun}, [args.boat],
        {"--orc-data": ".json", "--rerun": ".rrd"})
    outs = [x for x in (args.output, args.orc_data, args.plot, args.crossover, args.rerun) if x]
    for o in outs:  # fail before solving
        check_output_path(o, args.force)
    from yachtsim.cli.common import check_list_range, warn_if_radians

    if args.twa_deg:  # the ranges of --tws-kn / --twa-deg are checked by solve_polar
        warn_if_radians(args.twa_deg, "--twa-deg")
    if args.vmc:
        check_list_range(args.vmc, "--vmc", 0.0, 180.0, "deg")
        warn_if_radians(args.vmc, "--vmc")
    boat = load_boat(args.boat)
    tws = args.tws_kn or DEFAULT_TWS_KN
    twa = args.twa_deg or DEFAULT_TWA_DEG
    big = len(tws) * (len(twa) + 2) > 250
    progress = _progress if (big and sys.stderr.isatty()) else None
    p = solve_runs(boat, tws, twa, mode=args.mode, check_optimality=args.check_optimality,
                   progress=progress, chunk_points=200 if progress else 400,
                   sea=args.sea or "orc", rr_method=args.rr_method)
    if args.vmc:
        from yachtsim.vpp.vmc import vmc

        p.meta["vmc"] = {f"{t:g}": vmc(p, float(t), args.vmc) for t in p.tws_kn}
    if args.output:
        from yachtsim.vpp.exports import write_polar_file

        write_polar_file(p, args.output, force=args.force)
    if args.orc_data:
        from yachtsim.cli.common import to_json_text
        from yachtsim.vpp.exports import orc_data_vpp

        write_text_atomic(args.orc_data, to_json_text({"name": p.boat, "vpp": orc_data_vpp(p)}))
    if args.plot:
        from yachtsim.vpp.plots import polar_png, tws_png

        if args.plot_kind == "polar":
            polar_png(p, args.plot)
        else:
            tws_png(p, args.plot, args.plot_kind)
    if args.crossover:
        from yachtsim.vpp.plots import crossover_png

        crossover_png(p, args.crossover)
    if args.rerun:
        from yachtsim.cli.view import polar_record
        from yachtsim.logs.outputs import check_rrd, oserror_writes
        from yachtsim.logs.rerun_view import save_polar_rrd

        rows = polar_record(p)
        write_atomic(args.rerun, oserror_writes(lambda tmp: save_polar_rrd(tmp, rows)),
                     verify=check_rrd)
    for line in not_converged_lines(p):
        print(line, file=sys.stderr)
    if args.timings:
        print(f"yachtsim: compute {p.compute_s:.3f} s", file=sys.stderr)
    if args.json:
        print_json(p.to_json_dict(timings=args.timings))
    elif outs:
        for o in outs:
            print(f"wrote {o} ({_kind(o)})")
        print(summary_line(p))
    if not args.json and not args.output:
        sys.stdout.write(table_text(p))
        if args.vmc:
            sys.stdout.write("VMC (kn) to a mark at course angle (deg off the true wind)\n")
            sys.stdout.write("course".ljust(10) + "".join(f"{t:>8g}" for t in p.tws_kn)
                             + "  (TWS kn)\n")
            for k, a in enumerate(args.vmc):
                vals = [p.meta["vmc"][f"{t:g}"]["vmc_kn"][k] for t in p.tws_kn]
                sys.stdout.write(f"{a:<10g}" + "".join(
                    f"{v:8.2f}" if v == v else "      nc" for v in vals) + "\n")
    return 0 if p.n_not_converged == 0 else 1
