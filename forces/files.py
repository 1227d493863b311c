"""Reading user files and writing outputs safely: the one place for both.

Every package (the CLI included) reads a user's text file through :func:`read_user_text`
(each failure one :class:`~yachtsim.forces.errors.UserError` line) and writes an output
through :func:`write_atomic` (a temporary name in the same folder, then a rename, so a
crash or a signal never leaves half a file under the final name). JSON text goes through
:func:`to_json_text` (NaN -> null, numpy types -> Python), so identical inputs give
identical bytes.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError


def read_user_text(path: str | os.PathLike[str], what: str, suffix: str,
                   encoding: str = "utf-8", content: str = "UTF-8 text") -> str:
    """Read a user's text file; every failure is one :class:`UserError` line.

    ``what`` names the kind of file ("boat file"), ``suffix`` the expected extension
    (".toml"), ``content`` what the file must hold ("UTF-8 TOML"), all used in the messages.
    """
    p = Path(path)
    article = "an" if what[:1].lower() in "aeiou" else "a"
    try:
        return p.read_text(encoding=encoding)
    except FileNotFoundError:
        raise UserError(f"{p}: no such {what}") from None
    except IsADirectoryError:
        raise UserError(f"{p}: is a folder; give {article} {what} ({suffix})") from None
    except UnicodeDecodeError:
        raise UserError(f"{p}: not a text file; {article} {what} is {content}") from None
    except PermissionError as exc:
        raise UserError(f"{p}: cannot read the {what} ({exc.__class__.__name__})") from None


def json_clean(obj: Any) -> Any:
    """Make numpy scalars/arrays and NaN JSON-safe (NaN and inf -> null)."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if np is not None:
        if isinstance(obj, np.ndarray):
            return json_clean(obj.tolist())
        if isinstance(obj, np.generic):
            return json_clean(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): json_clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_clean(v) for v in obj]
    return obj


def to_json_text(obj: Any) -> str:
    """Indented JSON text of ``obj`` (see :func:`json_clean`), ending in a newline."""
    return json.dumps(json_clean(obj), indent=2) + "\n"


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
