"""`yachtsim certificate BOAT`: solve the ORC grid and print a text certificate (Tables 8.1-8.3)."""

from __future__ import annotations

import argparse
import sys

from yachtsim.cli.common import add_rr_option, add_sea_option
from yachtsim.cli.shipped import boat_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "certificate", help="velocity prediction and handicap certificate of a boat",
        description="Solve the ORC certificate grid (orc mode) and print a text certificate "
        "laid out like ORC Tables 8.1-8.3: velocities, time allowances, selected courses, "
        "single-number options, GPH, triple numbers, CDL.")
    p.add_argument("boat", metavar="BOAT", type=boat_arg,
                   help="boat TOML file, or a shipped boat by name (`yachtsim boats`)")
    p.add_argument("--mode", choices=("orc", "balanced"), default="orc",
                   help="orc (default, as ORC certificates): drive = drag and heeling = righting "
                   "moment (ORC 3.1); balanced: also sway and yaw (solves leeway and rudder)")
    add_sea_option(p)
    add_rr_option(p)
    p.add_argument("-o", "--output", metavar="FILE.txt", help="write the certificate to a file")
    p.add_argument("--json", action="store_true",
                   help="print {polar, handicap} as one JSON object")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument("--timings", action="store_true",
                   help="also report the compute time (on stderr, and as polar.compute_s in "
                   "--json); without it identical runs give identical bytes")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import (
        check_distinct_outputs,
        check_output_path,
        print_json,
        write_text_atomic,
    )
    from yachtsim.forces.boat import load_boat
    from yachtsim.vpp.exports import certificate_text
    from yachtsim.vpp.handicap import compute_handicaps
    from yachtsim.vpp.runs import solve_runs

    check_distinct_outputs({"-o": args.output}, [args.boat])
    if args.output:
        check_output_path(args.output, args.force)
    p = solve_runs(load_boat(args.boat), mode=args.mode, sea=args.sea or "orc",
                   rr_method=args.rr_method)
    h = compute_handicaps(p)
    text = certificate_text(p, h)
    if args.output:
        write_text_atomic(args.output, text)
    if args.timings:
        print(f"yachtsim: compute {p.compute_s:.3f} s", file=sys.stderr)
    if args.json:
        print_json({"polar": p.to_json_dict(timings=args.timings), "handicap": h})
    elif not args.output:
        sys.stdout.write(text)
    return 0 if p.n_not_converged == 0 else 1
