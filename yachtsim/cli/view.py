"""`yachtsim view FILE`: show an MCAP run log (ours or any foxglove MCAP) or a polar JSON in rerun.

Writes an .rrd with ``--rerun OUT.rrd``; opens a viewer when a display is there (always with
``--spawn``, otherwise when no ``--rerun`` is given). When there is no display, or the viewer
cannot start, the recording goes next to the input as ``FILE.rrd``. Never waits on a viewer for
more than a few seconds.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "view", help="show a run log (.mcap) or a polar (.json) in rerun",
        description="Show an MCAP run log (yachtsim's, or any MCAP with foxglove LocationFix / "
        "FrameTransform channels) or a VPP polar JSON in rerun: 3-D boat, wind arrows, track, "
        "plots and map, with a default layout. Without a display the .rrd is written to a file.")
    p.add_argument("file", help="run log (.mcap) or polar (.json with tws_kn, twa_deg, speed_kn)")
    p.add_argument("--rerun", metavar="OUT.rrd", help="write the rerun recording to this file")
    p.add_argument("--spawn", action="store_true", help="open the rerun viewer (needs a display)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


def _load_polar(path: Path) -> dict[str, Any] | None:
    import json

    from yachtsim.forces.errors import UserError
    from yachtsim.forces.files import read_user_text

    try:
        data = json.loads(read_user_text(path, "polar file", ".json"))
    except (json.JSONDecodeError, RecursionError) as exc:
        raise UserError(f"{path}: not a readable polar JSON ({exc.__class__.__name__})") from None
    if isinstance(data, dict) and isinstance(data.get("polar"), dict):
        data = data["polar"]
    if not isinstance(data, dict) or not {"tws_kn", "twa_deg", "speed_kn"} <= set(data):
        raise UserError(f"{path}: polar JSON needs the keys tws_kn, twa_deg, speed_kn")
    return data


def polar_record(p: Any) -> dict[str, Any]:
    """A `vpp.polar.Polar` as the plain record `logs.rerun_polar.log_polar` draws: the grid,
    sails, beat / run optima and the dense curve of the VPP's smoothing rule
    (`vpp.vmc.splined_speeds`, every 2 deg from the beat to the run angle) per TWS."""
    from yachtsim.vpp.vmc import splined_speeds

    d = p.to_json_dict()
    out = {k: d[k] for k in ("tws_kn", "twa_deg", "speed_kn", "sail", "beat_angle_deg",
                             "beat_speed_kn", "run_angle_deg", "run_speed_kn") if k in d}
    dense_a: list[list[float]] = []
    dense_s: list[list[float]] = []
    for t in p.tws_kn:
        try:
            a, v = splined_speeds(p, float(t))
        except ValueError:
            a, v = [], []
        dense_a.append([float(x) for x in a])
        dense_s.append([float(x) for x in v])
    out["dense"] = {"twa_deg": dense_a, "speed_kn": dense_s}
    return out


def _course(metadata: dict[str, dict[str, str]]) -> dict[str, Any] | None:
    """The start line a live session's log carries (metadata ``live``), for the tactical view."""
    from yachtsim.logs.rerun_tactical import start_line_course

    live = metadata.get("live", {})
    try:
        return start_line_course((float(live["pin_north_m"]), float(live["pin_east_m"])),
                                 (float(live["committee_north_m"]),
                                  float(live["committee_east_m"])))
    except (KeyError, ValueError):
        return None


def _polar_for_view(path: Path) -> dict[str, Any]:
    """Our polar JSON with its optima (a full `Polar`): the dense record; a bare table
    (``tws_kn``, ``twa_deg``, ``speed_kn``): as it is."""
    from yachtsim.forces.errors import UserError

    data = _load_polar(path)
    if {"beat_angle_deg", "beat_vmg_kn", "run_angle_deg", "run_vmg_kn"} <= set(data):
        from yachtsim.vpp.polar import Polar

        try:
            return polar_record(Polar.from_json_dict(data, str(path)))
        except UserError:
            pass  # fall back on the bare table; its own check names what is wrong
    return data


def run(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import check_output_path, print_json, write_atomic
    from yachtsim.forces.errors import UserError
    from yachtsim.forces.files import check_user_input
    from yachtsim.logs.outputs import check_rrd, oserror_writes

    src = Path(args.file)
    if src.is_dir():
        raise UserError(f"{src}: is a folder; give a run log (.mcap) or a polar (.json)")
    check_user_input(src, "log file" if src.suffix.lower() != ".json" else "polar file",
                     ".mcap or .json")
    from yachtsim.logs import rerun_view as rv

    is_polar = src.suffix.lower() == ".json"
    out: Path | None = None
    display = rv.has_display()
    if args.rerun:
        if not str(args.rerun).lower().endswith(".rrd"):
            raise UserError(f"--rerun = {args.rerun}: the recording must end in .rrd")
        if Path(args.rerun).resolve() == src.resolve():
            raise UserError(f"--rerun = {args.rerun}: the same file as the input; "
                            "give another name")
        out = check_output_path(args.rerun, args.force)
    elif not display:  # nowhere to show it: the .rrd goes next to the input
        if src.with_suffix(".rrd").resolve() == src.resolve():
            raise UserError(f"{src}: the recording would replace the input; give --rerun OUT.rrd")
        beside = src.with_suffix(".rrd")
        if beside.is_file() and not args.force:  # e.g. written by `yachtsim run --rerun`
            if args.json:
                print_json({"file": str(src), "rrd": str(beside), "existing": True,
                            "viewer": False})
            else:
                print(f"{src}: a rerun recording is already there: {beside} (open it with "
                      f"`rerun {beside}`; --force writes it again, --rerun OUT.rrd elsewhere)")
            return 0
        out = check_output_path(beside, args.force)
    spawn = bool(display and (args.spawn or out is None))

    if is_polar:
        polar = _polar_for_view(src)
        try:
            rv.polar_arrays(polar)
        except (ValueError, TypeError) as exc:
            raise UserError(f"{src}: {exc}") from None
        summary: dict[str, Any] = {"file": str(src), "kind": "polar",
                                   "tws_kn": list(polar["tws_kn"])}

        def emit(rec: Any) -> None:
            rv.log_polar(rec, polar)

        blueprint = rv.polar_blueprint(polar)
    else:
        from yachtsim.logs.mcap_reader import LogFormatError, read_run

        try:
            data = read_run(src)
        except LogFormatError as exc:
            raise UserError(str(exc)) from None
        if not data.tracks:
            raise UserError(f"{src}: no boat track (no yachtsim state, FrameTransform or "
                            "LocationFix channel)")
        summary = {"file": str(src), "kind": "run", "ours": data.ours, "complete": data.complete,
                   "boats": {b: int(len(tr.get("t_s", ()))) for b, tr in data.tracks.items()}}

        sets = [x for x in data.metadata.get("run", {}).get("sail_sets", "").split(",") if x]
        course = _course(data.metadata)

        def emit(rec: Any) -> None:
            rv.log_run(rec, data.tracks, meshes=data.meshes, origin_lat_deg=data.origin_lat_deg,
                       origin_lon_deg=data.origin_lon_deg, origin_alt_m=data.origin_alt_m,
                       start_epoch_ns=data.start_epoch_ns or None, sail_sets=sets,
                       course=course)

        blueprint = rv.run_blueprint_for(data.tracks, origin=(
            data.origin_lat_deg, data.origin_lon_deg, data.origin_alt_m), course=course)

    def write(tmp: Path) -> None:
        rec = rv.open_recording(tmp, blueprint=blueprint, recording_id=src.stem)
        try:
            emit(rec)
        finally:
            rv.close_recording(rec)

    if out is not None:
        write_atomic(out, oserror_writes(write), verify=check_rrd)
        summary["rrd"] = str(out)
    spawned = False
    if spawn:
        rec = rv.open_recording(None, spawn=True, blueprint=blueprint, recording_id=src.stem)
        spawned = rv.viewer_attached(rec)
        if spawned:
            try:
                emit(rec)
            finally:
                rv.close_recording(rec, timeout_s=5.0)
        else:
            rv.close_recording(rec)
            if out is None and src.with_suffix(".rrd").resolve() != src.resolve():
                # the viewer did not start: keep the result in a file
                out = check_output_path(src.with_suffix(".rrd"), args.force)
                write_atomic(out, oserror_writes(write), verify=check_rrd)
                summary["rrd"] = str(out)
    summary["viewer"] = spawned
    if args.json:
        print_json(summary)
    else:
        where = f"wrote {out}" if out is not None else ""
        if spawned:
            where = (where + "; " if where else "") + "sent to the rerun viewer"
        if spawn and not spawned:
            where = (where + "; " if where else "") + "no viewer could be started"
        if args.spawn and not display:
            where = (where + "; " if where else "") + "no display for --spawn: no viewer started"
        print(f"{src} ({summary.get('kind')}): {where or 'nothing written'}")
    return 0
