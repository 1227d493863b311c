"""`yachtsim recover FILE.part -o FILE.mcap`: a complete MCAP log from a killed run's partial file.

A run killed with SIGKILL (or a power cut) leaves its log as a hidden temporary file
``.NAME.PID.RANDOM.part`` beside the log it was writing (``yachtsim run`` says where at the
next run in that folder). Its complete chunks hold every message up to about the last quarter
megabyte written; this command copies them, with every schema, channel and metadata record,
into a new indexed MCAP that every reader opens. The partial file is only read, never changed.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "recover", help="make a complete MCAP log of a killed run's partial .part file",
        description="Copy every complete message, channel, schema and metadata record of a "
        "partial MCAP (the .part file a killed `yachtsim run` leaves, or any MCAP cut short) "
        "into a new, complete and indexed MCAP. The partial file is not changed.")
    p.add_argument("part", metavar="FILE.part", help="the partial log (or any truncated MCAP)")
    p.add_argument("-o", "--output", metavar="FILE.mcap",
                   help="the new log (default: the name the run was writing, or the next free "
                   "name beside it)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from yachtsim import files
    from yachtsim.cli.common import check_output_path, print_json, write_atomic
    from yachtsim.forces.errors import UserError
    from yachtsim.logs.mcap_reader import LogFormatError, Recovered, recover
    from yachtsim.logs.outputs import check_mcap

    src = Path(args.part)
    files.check_input(src, "log file", ".part or .mcap", error=UserError)
    exclusive = False
    if args.output:
        out = check_output_path(args.output, args.force, [src])
        if out.suffix.lower() != ".mcap":
            raise UserError(f"{out}: -o must name an .mcap file")
    else:
        target = files.part_target(src)
        out = target[0] if target else src.with_name(src.stem.lstrip(".") + "-recovered.mcap")
        if out.suffix.lower() != ".mcap":
            out = out.with_suffix(".mcap")
        exclusive = True
    got: dict[str, Recovered] = {}

    def write(tmp: Path) -> None:
        try:
            got["r"] = recover(src, tmp)
        except LogFormatError as exc:
            raise UserError(str(exc)) from None

    final = write_atomic(out, write, verify=check_mcap, exclusive=exclusive)
    r = got["r"]
    span = r.last_s - r.first_s
    if args.json:
        print_json({"part": str(src), "output": str(final), "messages": r.messages,
                    "channels": r.channels, "metadata": r.metadata, "span_s": span,
                    "source_complete": r.complete})
        return 0
    lost = "the source was complete" if r.complete else \
        "what the writer had not yet finished (its last, open chunk) is lost"
    print(f"wrote {final}: {r.messages} messages on {r.channels} channels, {span:.1f} s of log "
          f"time; {lost}. {src} is unchanged (delete it when you no longer need it).")
    return 0
