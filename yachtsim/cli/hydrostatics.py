"""`yachtsim hydrostatics FILE.off`: the ORC lines-processing report of an offsets file.

    yachtsim hydrostatics FILE.off [--boat BOAT.toml]
        [--freeboard-fwd-m X --freeboard-aft-m X | --displacement-kg X | --waterline-z-m X]
        [--lcg-m X] [--vcg-m X] [--json]
    yachtsim hydrostatics --generate BOAT.toml --output OUT.off [--station-density N] [--force]

Flotation: measured freeboards (an ORC measurement: measurement trim, then the ORC sailing
trim), a target displacement (sailing trim, level in the file axes unless --lcg-m), or a
waterline height in the file's z axis (sailing trim); without any, the boat file's flotation
(see forces.lines.to_boat) or z = 0. --vcg-m: height of G above the flotation given (with
freeboards: the inclining-test VCG in measurement trim), needed for the GZ curve.
"""

from __future__ import annotations

import argparse
from typing import Any

from yachtsim.cli.shipped import boat_arg


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("hydrostatics", help="lines processing of an ORC offsets file",
                       description="ORC-style hydrostatic report of an offsets (.OFF) file: "
                       "displacement, LSMs, B, T, BTR, MHSD, areas, GZ table (ORC VPP ch. 4). "
                       "Or --generate a parametric offsets file from a boat's main dimensions.")
    p.add_argument("file", metavar="FILE.off", nargs="?", help="offsets file")
    p.add_argument("--boat", metavar="BOAT.toml", type=boat_arg,
                   help="boat file (or a shipped boat by name): rig and sails (sail weights), "
                   "VCG, flotation from its mass")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--displacement-kg", type=float, help="sailing-trim displacement")
    g.add_argument("--waterline-z-m", type=float, help="sailing waterline height in the file's "
                   "z axis (level)")
    g.add_argument("--freeboard-fwd-m", type=float,
                   help="measured freeboard at the forward freeboard station")
    p.add_argument("--freeboard-aft-m", type=float,
                   help="measured freeboard at the aft freeboard station")
    p.add_argument("--lcg-m", type=float, help="with --displacement-kg: x of G from the stem "
                   "(free trim); default: level in the file axes")
    p.add_argument("--vcg-m", type=float, help="height of G above the flotation waterline")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--generate", metavar="BOAT.toml", type=boat_arg,
                   help="write the parametric hull of this boat's main dimensions (a boat file, "
                   "or a shipped boat by name) as an offsets file (needs --output)")
    p.add_argument("--output", "-o", metavar="OUT.off", help="output file for --generate")
    p.add_argument("--station-density", type=int, default=None, metavar="N",
                   help="--generate: stations per ORC station spacing, 1..8 (1, the default: "
                   "ORC spacing plus appendage stations; 2: twice as many)")
    p.add_argument("--density", type=int, default=None, dest="density_deprecated",
                   metavar="N", help="deprecated: the old name of --station-density")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.set_defaults(func=run)


def _generate(args: argparse.Namespace) -> int:
    from yachtsim.cli.common import check_output_path, write_text_atomic
    from yachtsim.forces.boat import load_boat
    from yachtsim.forces.errors import UserError
    from yachtsim.forces.lines.offsets import format_offsets

    if not args.output:
        raise UserError("--generate: --output OUT.off is required")
    density = args.station_density
    if args.density_deprecated is not None:
        import warnings

        from yachtsim.forces.errors import InputWarning

        warnings.warn(InputWarning("--density is deprecated (it is the station density, not "
                                   "the water density): use --station-density"), stacklevel=2)
        if density is None:
            density = args.density_deprecated
    density = 1 if density is None else density
    if density < 1 or density > 8:
        raise UserError(f"--station-density = {density}: must be 1..8")
    from yachtsim.forces.lines.parametric import parametric_offsets

    boat = load_boat(args.generate)
    if not str(args.output).lower().endswith(".off"):
        raise UserError(f"--output = {args.output}: the offsets file must end in .off")
    out = check_output_path(args.output, args.force)
    off, _hull, notes = parametric_offsets(boat, density)
    write_text_atomic(out, format_offsets(off))
    print(f"wrote {out}: {len(off.stations)} stations from the main dimensions of {boat.name}")
    for n in notes:
        print(f"note: {n}")
    return 0


def run(args: argparse.Namespace) -> int:
    from yachtsim.forces.errors import UserError

    if args.generate:
        if args.file:
            raise UserError(f"{args.file}: give an offsets file or --generate BOAT.toml, "
                            "not both")
        return _generate(args)
    if not args.file:
        raise UserError("hydrostatics: give an offsets file FILE.off (or --generate BOAT.toml)")
    if (args.freeboard_fwd_m is None) != (args.freeboard_aft_m is None):
        raise UserError("--freeboard-fwd-m and --freeboard-aft-m: give both measured freeboards")
    if args.lcg_m is not None and args.displacement_kg is None:
        raise UserError("--lcg-m: only with --displacement-kg")
    for name in ("displacement_kg",):
        v = getattr(args, name)
        if v is not None and v <= 0:
            raise UserError(f"--{name.replace('_', '-')} = {v:g}: must be greater than 0")
    if args.vcg_m is not None and abs(args.vcg_m) > 20.0:  # NaN: checked with the flotation
        raise UserError(f"--vcg-m = {args.vcg_m:g}: must be between -20 and 20 m (height of G "
                        "above the flotation waterline)")
    import numpy as np

    from yachtsim.forces.lines.lpp import Flotation, process
    from yachtsim.forces.lines.offsets import read_offsets
    from yachtsim.forces.lines.to_boat import sails_input

    off = read_offsets(args.file)
    boat = None
    sails = None
    vcg, vcg_in = args.vcg_m, "sailing"
    if args.boat:
        from yachtsim.forces.boat import load_boat

        boat = load_boat(args.boat)
        sails = sails_input(boat)
        if vcg is None and boat.stability.vcg_m is not None:
            vcg = boat.stability.vcg_m
    if args.freeboard_fwd_m is not None:
        fl = Flotation(freeboard_fwd_m=args.freeboard_fwd_m, freeboard_aft_m=args.freeboard_aft_m)
        if args.vcg_m is not None:
            vcg_in = "measurement"
    elif args.displacement_kg is not None:
        fl = Flotation(displacement_kg=args.displacement_kg, lcg_m=args.lcg_m)
    elif args.waterline_z_m is not None:
        fl = Flotation(waterline_z_m=args.waterline_z_m)
    elif boat is not None and boat.hull.measured_freeboard_fwd_m is not None \
            and boat.hull.measured_freeboard_aft_m is not None:
        fl = Flotation(freeboard_fwd_m=boat.hull.measured_freeboard_fwd_m,
                       freeboard_aft_m=boat.hull.measured_freeboard_aft_m)
    elif boat is not None and boat.mass.mass_kg is not None:
        fl = Flotation(displacement_kg=boat.mass.mass_kg)
    else:
        fl = Flotation(waterline_z_m=0.0)
    res = process(off, fl, vcg_m=vcg, vcg_in=vcg_in, sails=sails, with_gz=vcg is not None,
                  heel_deg=np.arange(0.0, 180.01, 5.0))
    data = res.to_dict()
    if args.json:
        from yachtsim.cli.common import print_json

        print_json(data)
        return 0
    print(report_text(data))
    return 0


def _f(v: Any, fmt: str = ".3f") -> str:
    if v is None:
        return "-"
    return format(v, fmt)


def report_text(d: dict[str, Any]) -> str:
    """Plain-text report in the spirit of ORC figure 4.6."""
    lines = [f"Lines processing of {d['source']}", ""]
    me, sa = d["measurement_trim"], d["sailing_trim"]
    rows = [
        ("Displacement (kg)", "displacement_kg", ".0f"),
        ("Volume total (m3)", "volume_total_m3", ".4f"),
        ("Volume canoe body (m3)", "volume_canoe_m3", ".4f"),
        ("LCB from stem (m)", "lcb_m", ".3f"),
        ("LCF from stem (m)", "lcf_m", ".3f"),
        ("Waterplane area (m2)", "awp_m2", ".3f"),
        ("LWL (m)", "lwl_m", ".3f"),
        ("Waterline from / to (m)", None, ""),
        ("BWL (m)", "bwl_m", ".3f"),
        ("Canoe draft Tc (m)", "tc_m", ".3f"),
        ("Max draft (m)", "tmax_m", ".3f"),
        ("AMS1 (m2)", "ams1_m2", ".4f"),
        ("Cp", "cp", ".4f"),
        ("Cm", "cm", ".4f"),
        ("Cwp", "cwp", ".4f"),
        ("Wetted area canoe (m2)", "wetted_area_canoe_m2", ".3f"),
        ("Waterline z at stem (m)", "waterline_z_at_stem_m", ".4f"),
        ("Trim slope", "trim_slope", ".5f"),
    ]
    lines.append(f"{'':28s}{'measurement':>14s}{'sailing':>14s}")
    for label, key, fmt in rows:
        if key is None:
            a = f"{me['x_fwd_m']:.2f}/{me['x_aft_m']:.2f}"
            b = f"{sa['x_fwd_m']:.2f}/{sa['x_aft_m']:.2f}"
            lines.append(f"{label:28s}{a:>14s}{b:>14s}")
            continue
        lines.append(f"{label:28s}{_f(me[key], fmt):>14s}{_f(sa[key], fmt):>14s}")
    lines.append("")
    lines.append("Weights added for the sailing trim (ORC 4.2.2):")
    for w in d["weights"]:
        lines.append(f"  {w['name']:12s} {w['kg']:8.1f} kg at x {w['x_m']:.2f} m, "
                     f"z {w['z_m']:+.2f} m")
    lines.append("")
    lines.append("Hull parameters (sailing trim unless stated):")
    for label, key in (("LOA", "loa_m"), ("BMAX", "bmax_m"), ("LSM0 (measurement)", "lsm0_m"),
                       ("LSM1", "lsm1_m"), ("RRLSM4", "lsm4_m"), ("RRLSM6", "lsm6_m"),
                       ("LSM5 (transom)", "lsm5_m"), ("LVR", "lvr"), ("B", "b_eff_m"),
                       ("T", "t_eff_m"), ("BTR", "btr"), ("AMS1", "ams1_m2"),
                       ("AMS2", "ams2_m2"), ("MHSD", "mhsd_m"),
                       ("MHSD before DeltaD", "mhsd_no_bulb_correction_m")):
        lines.append(f"  {label:22s}{_f(d[key], '.4f'):>12s}")
    for k, v in d["lsm_ratios"].items():
        lines.append(f"  {k:22s}{v:12.4f}")
    t = d["transom"]
    lines.append(f"  transom: lowest point {t['z_low_m']:+.3f} m, immersed beam "
                 f"{t['beam_wl_m']:.3f} m, depth {t['depth_m']:.3f} m, area "
                 f"{t['area_m2']:.4f} m2")
    b = d["bulb"]
    if b is not None:
        kind = "bulb" if b["flag_bulb"] else ("winglets" if b["flag_wing"] else "plain fin")
        lines.append(f"  keel tip: {kind}, MAXW {b['maxw_m']:.3f} m at depth "
                     f"{b['tmaxw_m']:.3f} m, DHK0 {b['dhk0_m']:.3f} m, DeltaD "
                     f"{b['delta_d_m']:+.4f} m")
    lines.append("")
    for name, strips in d["strips"].items():
        wet = d["sailing_trim"]["wetted_area_appendages_m2"].get(name, 0.0)
        vol = d["sailing_trim"]["volume_appendages_m3"].get(name, 0.0)
        lines.append(f"{name}: wetted area {wet:.3f} m2, volume {vol:.4f} m3; strips "
                     "(bottom first): depth, chord, thickness, t/c, area, volume")
        for i, s in enumerate(strips):
            lines.append(f"  {i + 1}{'*' if s['bulb'] else ' '} {s['depth_m']:7.3f} "
                         f"{s['chord_m']:7.3f} {s['thickness_m']:7.3f} {s['tc']:7.3f} "
                         f"{s['wetted_area_m2']:7.3f} {s['volume_m3']:8.4f}")
    if "gz_m" in d:
        lines.append("")
        lines.append("Righting arm (free to trim and sink), heel deg: GZ m")
        gz = d["gz_m"]
        for i in range(0, len(gz), 6):
            lines.append("  " + "  ".join(f"{h:5.0f}:{g:+.3f}" for h, g in gz[i:i + 6]))
        lines.append(f"  LPS: {_f(d.get('lps_deg'), '.1f')} deg")
    else:
        lines.append("")
        lines.append("No GZ curve: give --vcg-m (or a boat file with stability.vcg_m).")
    for n in d["notes"]:
        lines.append(f"note: {n}")
    return "\n".join(lines)
