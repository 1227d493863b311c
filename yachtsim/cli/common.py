"""Small helpers shared by the subcommands: JSON output, list options, safe output paths."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError
from yachtsim.forces.files import (  # noqa: F401 - re-exported for the subcommands
    check_output_path,
    json_clean,
    to_json_text,
    write_atomic,
    write_text_atomic,
)


def float_list(text: str) -> list[float]:
    """Parse ``"6,8,10"`` or ``"6 8 10"`` into floats (argparse ``type=``)."""
    import argparse

    try:
        values = [float(x) for x in text.replace(",", " ").split()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas, got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError("expected at least one number")
    return values




def print_json(obj: Any) -> None:
    json.dump(json_clean(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")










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
        if r in seen:
            raise UserError(f"{path}: named by both {seen[r]} and {opt}; give each output its "
                            "own file")
        seen[r] = opt
