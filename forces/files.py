"""Reading user files and writing outputs safely: the one place for both, with `UserError`.

Every package (the CLI included) reads a user's file through :func:`read_user_text` /
:func:`read_user_bytes` / :func:`read_user_toml` and writes an output through
:func:`write_atomic` (a temporary name in the same folder, checked, then renamed, so a crash,
a full disk or a signal never leaves half a file under the final name). These are the
:class:`~yachtsim.forces.errors.UserError` forms of :mod:`yachtsim.files`, which holds the one
implementation (regular files only, size caps, non-blocking opens, inputs never replaced,
exclusive default names; its docstring states the caps and why) and which ``yachtsim.logs``
uses with its own error types. JSON text goes through :func:`to_json_text` (NaN -> null, numpy
types -> Python), so identical inputs give identical bytes.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError

from yachtsim import files as _files

CAPS = _files.CAPS


def read_user_bytes(path: str | os.PathLike[str], what: str, suffix: str = "",
                    max_bytes: int | None = None) -> bytes:
    """The bytes of a user's file (a regular file within the cap of ``what``)."""
    return _files.read_bytes(path, what, suffix, error=UserError, max_bytes=max_bytes)


def read_user_text(path: str | os.PathLike[str], what: str, suffix: str,
                   encoding: str = "utf-8", content: str = "UTF-8 text",
                   max_bytes: int | None = None) -> str:
    """Read a user's text file; every failure is one :class:`UserError` line.

    ``what`` names the kind of file ("boat file"; it also selects the size cap), ``suffix``
    the expected extension (".toml"), ``content`` what the file must hold ("UTF-8 TOML"), all
    used in the messages.
    """
    return _files.read_text(path, what, suffix, error=UserError, encoding=encoding,
                            content=content, max_bytes=max_bytes)


def read_user_toml(path: str | os.PathLike[str], what: str) -> dict[str, Any]:
    """Read and parse a user's TOML file (deep nesting, huge integers: one line each)."""
    return _files.read_toml(path, what, error=UserError)


def parse_user_toml(text: str, name: str) -> dict[str, Any]:
    return _files.parse_toml(text, name, error=UserError)


def check_user_input(path: str | os.PathLike[str], what: str, suffix: str = "") -> Path:
    """Check a user's input file without reading it (regular, readable, within its cap)."""
    _files.check_input(path, what, suffix, error=UserError)
    return Path(path)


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
    return json.dumps(json_clean(obj), indent=2, allow_nan=False) + "\n"


def write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], None], *,
                 verify: Callable[[Path], None] | None = None,
                 exclusive: bool = False) -> Path:
    """Call ``writer(tmp_path)``, ``verify(tmp_path)``, then rename onto ``path``; returns the
    final path (with ``exclusive``, the next free name when ``path`` exists)."""
    return _files.write_atomic(path, writer, error=UserError, verify=verify,
                               exclusive=exclusive)


def create_temp_output(path: str | os.PathLike[str]) -> Path:
    """An exclusive temporary file beside output ``path`` (``.NAME.PID.RANDOM.part``), for a
    writer that streams for a long time (a run log); finish with :func:`place_output`."""
    _files.check_not_input(path, UserError)
    return _files.create_temp(path, UserError)


def place_output(tmp: str | os.PathLike[str], path: str | os.PathLike[str], *,
                 verify: Callable[[Path], None] | None = None,
                 exclusive: bool = False) -> Path:
    """Check the finished temporary file (``verify`` raises ``OSError`` when it is incomplete)
    and rename it onto ``path``; returns the final name. On failure it is removed."""
    tmp = Path(tmp)
    try:
        if verify is not None:
            verify(tmp)
        return _files.place(tmp, path, error=UserError, exclusive=exclusive)
    except OSError as exc:
        raise UserError(_files._why_not_written(Path(path), exc)) from None
    finally:
        if tmp.exists():
            tmp.unlink()


def make_output_folder(path: str | os.PathLike[str]) -> Path:
    """Create a folder of outputs (``runs/``, a sweep's journal); one line if it cannot be."""
    return _files.make_folder(path, error=UserError)


def output_error(path: str | os.PathLike[str], exc: OSError) -> UserError:
    """The one-line error of a failed write of ``path``."""
    return UserError(_files._why_not_written(Path(path), exc))


def write_text_atomic(path: str | os.PathLike[str], text: str, *,
                      exclusive: bool = False) -> Path:
    """Write UTF-8 text with ``\\n`` line ends (the same bytes on every platform)."""
    return _files.write_bytes_atomic(path, text.encode("utf-8"), error=UserError,
                                     exclusive=exclusive)


def check_output_path(path: str | os.PathLike[str], force: bool,
                      inputs: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """Check an output name before any work: not a folder, its folder exists, not an
    existing file unless ``force``, and never one of ``inputs`` or a file already read (even
    with ``force``, even through a link)."""
    p = Path(path)
    if p.is_dir():
        raise UserError(f"{p}: is a folder; give a file name for the output")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.exists():
        first = _files._first_file(parent)
        if first != parent and first.exists():
            raise UserError(f"{p}: {first} is a file, not a folder")
        raise UserError(f"{p}: folder {parent} does not exist")
    if not parent.is_dir():
        raise UserError(f"{p}: {parent} is a file, not a folder")
    _files.check_not_input(p, UserError, tuple(inputs))
    if p.exists() and not force:
        raise UserError(f"{p}: already exists; pass --force to overwrite it")
    if p.exists() and not p.is_file():
        raise UserError(f"{p}: is not a regular file; an output replaces only a file")
    return p
