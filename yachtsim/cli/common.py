"""Small helpers shared by the subcommands: JSON output, list options, safe output paths."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from yachtsim import files
from yachtsim.cli.shipped import boat_arg, scenario_arg  # noqa: F401 - re-exported
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import (  # noqa: F401 - re-exported for the subcommands
    check_output_path,
    json_clean,
    to_json_text,
    write_atomic,
    write_text_atomic,
)


def float_list(text: str) -> list[float]:
    """Parse ``"6,8,10"`` or ``"6 8 10"`` into finite floats (argparse ``type=``)."""
    import argparse
    import math

    parts = text.replace(",", " ").split()
    try:
        values = [float(x) for x in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError("expected at least one number (comma-separated)")
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    if text.count(",") >= len(values):
        raise argparse.ArgumentTypeError(f"an empty item in {text!r}; give numbers separated "
                                         "by commas (6,8,10)")
    return values


def check_list_range(values: list[float], option: str, lo: float, hi: float, unit: str,
                     low_open: bool = False) -> None:
    """Every value of a list option within [lo, hi] (or (lo, hi] with ``low_open``)."""
    bad = [v for v in values if not ((lo < v if low_open else lo <= v) and v <= hi)]
    if bad:
        rel = "greater than" if low_open else "from"
        raise UserError(f"{option} = {','.join(f'{v:g}' for v in values)}: {bad[0]:g} is out "
                        f"of range; allowed {rel} {lo:g} to {hi:g} {unit}")


def warn_if_radians(values: list[float], option: str) -> None:
    """A true wind angle list whose values are all below 3.2 (and not all 0) looks like
    radians: say so (the option is in degrees)."""
    import warnings

    from yachtsim.forces.errors import InputWarning

    if values and all(abs(v) < 3.2 for v in values) and any(v != 0 for v in values):
        warnings.warn(InputWarning(
            f"{option} = {','.join(f'{v:g}' for v in values)}: every angle is below 3.2, which "
            f"looks like radians; {option} is in degrees (e.g. 45 for 0.785 rad)"), stacklevel=2)


def add_sea_option(p: Any) -> None:
    """``--sea flat|orc``: the sea state of every command that solves the force model (it
    reaches the model through ``build_hydro(sea=...)`` only)."""
    p.add_argument("--sea", choices=("flat", "orc"), default=None,
                   help="sea state: orc (the ORC VPP's added resistance in waves, default) or "
                   "flat (flat water: that component off)")


def add_rr_option(p: Any, *aliases: str) -> None:
    """``--rr-method orc|dsyhs2008|dsyhs1998`` (default: the boat file's hull.rr_method)."""
    p.add_argument("--rr-method", *aliases, dest="rr_method", default=None,
                   choices=("orc", "dsyhs2008", "dsyhs1998"),
                   help="canoe-body residuary resistance: orc (ORC RR surfaces), dsyhs2008, "
                   "dsyhs1998 (default: the boat file's hull.rr_method, else orc)")


def print_json(obj: Any) -> None:
    """``obj`` as JSON text on stdout (:func:`yachtsim.forces.files.to_json_text`)."""
    sys.stdout.write(to_json_text(obj))



def check_distinct_outputs(outputs: dict[str, str | None], inputs: list[str],
                           suffixes: dict[str, str] | None = None) -> None:
    """Refuse an output that is one of the inputs, two options naming the same file, or (with
    ``suffixes``: option -> required extension) a file of the wrong type. ``outputs`` maps the
    option name (``--rerun``) to its path (None when not given)."""
    seen: dict[Path, str] = {}
    ins = {Path(i).resolve() for i in inputs}
    for opt, path in outputs.items():
        if not path:
            continue
        want = (suffixes or {}).get(opt)
        if want and not str(path).lower().endswith(want):
            raise UserError(f"{path}: {opt} writes a {want} file (name it {want})")
        r = Path(path).resolve()
        if r in ins:
            raise UserError(f"{path}: {opt} would overwrite the input file; choose another name")
        files.check_not_input(path, UserError, tuple(inputs))  # also a hard link of an input
        if r in seen:
            raise UserError(f"{path}: named by both {seen[r]} and {opt}; give each output its "
                            "own file")
        seen[r] = opt
