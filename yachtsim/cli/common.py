"""Small helpers shared by the subcommands: JSON output, list options, safe output paths."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError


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


def _clean(obj: Any) -> Any:
    """Make numpy scalars/arrays and NaN JSON-safe (NaN -> null)."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if np is not None:
        if isinstance(obj, np.ndarray):
            return _clean(obj.tolist())
        if isinstance(obj, np.generic):
            return _clean(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


def print_json(obj: Any) -> None:
    json.dump(_clean(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


def to_json_text(obj: Any) -> str:
    return json.dumps(_clean(obj), indent=2) + "\n"


def check_output_path(path: str | os.PathLike[str], force: bool) -> Path:
    """Refuse to overwrite an existing file unless ``force``; the parent must exist."""
    p = Path(path)
    if p.is_dir():
        raise UserError(f"{p}: is a folder; give a file name for the output")
    if p.exists() and not force:
        raise UserError(f"{p}: already exists; pass --force to overwrite it")
    if not p.parent.exists():
        raise UserError(f"{p}: folder {p.parent} does not exist")
    return p


def write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` then rename onto ``path`` so a crash never leaves half a file."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=p.parent or ".")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        writer(tmp_path)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; give the usual file mode
        os.replace(tmp_path, p)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
    return p


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    return write_atomic(path, lambda tmp: tmp.write_text(text))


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
