"""The user cache folder: results that are slow to compute and only depend on their inputs
(the beat angle and auto-trim table of a boat in a wind: 1.1 s of a tack's setup), kept
between processes.

Where (the first that applies):

* ``$YACHTSIM_CACHE_DIR``: that folder; ``off`` (or ``0``, ``no``, ``none``) turns the cache
  off (nothing is read or written);
* ``$XDG_CACHE_HOME/yachtsim`` when ``XDG_CACHE_HOME`` is set (an absolute path);
* ``~/Library/Caches/yachtsim`` on macOS, ``%LOCALAPPDATA%\\yachtsim\\Cache`` on Windows,
  ``~/.cache/yachtsim`` elsewhere (the platformdirs conventions).

Never inside the installed package (it may be read-only, and is shared between users): a
folder inside it is refused (no cache). An entry is one JSON file
``<folder>/<kind>/<key>.json``; the key is the SHA-256 of everything the result depends on
(:func:`entry_key`: the caller's inputs, the package version, a fingerprint of the package's
code and data, and :data:`FORMAT`), so a changed boat, wind, sea, sail set, version or source
file is a different entry. Entries are written atomically (:mod:`yachtsim.files`); an entry
that does not parse or fails the caller's check is a miss and is rewritten. A folder that
cannot be written (read-only, full disk) just means no cache: it is never an error.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yachtsim

ENV = "YACHTSIM_CACHE_DIR"
OFF = ("off", "0", "no", "none", "false")
FORMAT = 1
"""Bumped when the layout of an entry changes."""
MAX_ENTRY_BYTES = 16 << 20

_fingerprint: str | None = None


class CacheError(Exception):
    """A cache entry could not be written (the cache is then skipped, never an error)."""


def _package_roots() -> list[Path]:
    """The folders of the installed package (``yachtsim`` and each ``yachtsim.<name>``)."""
    roots = [Path(yachtsim.__file__).resolve().parent]
    for p in getattr(yachtsim, "__path__", []):
        for name in yachtsim.SUBPACKAGES:
            if (Path(p) / name / "__init__.py").is_file():
                roots.append((Path(p) / name).resolve())
    return sorted(set(roots))


#: the parts of the package whose code and data a cached answer depends on
FINGERPRINTED = ("forces", "vpp", "sim")


def default_dir() -> Path:
    """The platform's user cache folder for yachtsim (without :data:`ENV`)."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if xdg and Path(xdg).is_absolute():
        return Path(xdg) / "yachtsim"
    if sys.platform == "darwin":  # pragma: no cover - platform
        return Path.home() / "Library" / "Caches" / "yachtsim"
    if sys.platform == "win32":  # pragma: no cover - platform
        base = os.environ.get("LOCALAPPDATA") or str(Path.home() / "AppData" / "Local")
        return Path(base) / "yachtsim" / "Cache"
    return Path.home() / ".cache" / "yachtsim"


def cache_dir() -> Path | None:
    """The cache folder (see the module doc), or None when the cache is off or the folder
    would be inside the installed package."""
    env = os.environ.get(ENV, "").strip()
    if env.lower() in OFF:
        return None
    try:
        folder = (Path(env).expanduser() if env else default_dir()).resolve()
    except (OSError, RuntimeError):
        return None
    if any(folder == r or r in folder.parents for r in _package_roots()):
        return None
    return folder


def code_fingerprint() -> str:
    """A digest of the size and modification time of every file of ``yachtsim.forces``,
    ``.vpp`` and ``.sim`` (code and data), computed once per process (a few ms): a changed
    source file in a checkout whose version number did not move is another cache key."""
    global _fingerprint
    if _fingerprint is None:
        h = hashlib.sha256()
        for root in _package_roots():
            if root.name not in FINGERPRINTED:
                continue
            for dirpath, dirnames, filenames in os.walk(root):
                dirnames[:] = sorted(d for d in dirnames
                                     if d != "__pycache__" and not d.startswith("."))
                for name in sorted(filenames):
                    if name.endswith((".pyc", ".pyo")):
                        continue
                    with contextlib.suppress(OSError):
                        st = os.stat(os.path.join(dirpath, name))
                        rel = os.path.relpath(os.path.join(dirpath, name), root)
                        h.update(f"{root.name}/{rel}\0{st.st_size}\0{st.st_mtime_ns}\n"
                                 .encode())
        _fingerprint = h.hexdigest()
    return _fingerprint


def file_digest(path: str | os.PathLike[str] | None) -> str | None:
    """SHA-256 of a file's bytes; None when it cannot be read (the caller then skips the
    cache)."""
    if not path:
        return None
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def entry_key(inputs: Any) -> str:
    """The key of a result of ``inputs`` (plain JSON data: dicts, lists, str, numbers,
    bool, None), with the package version, :func:`code_fingerprint` and :data:`FORMAT`."""
    text = json.dumps({"inputs": inputs, "version": yachtsim.__version__,
                       "code": code_fingerprint(), "format": FORMAT},
                      sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def entry_path(kind: str, key: str) -> Path | None:
    folder = cache_dir()
    return None if folder is None else folder / kind / f"{key}.json"


def load(kind: str, key: str, check: Callable[[Any], bool] | None = None) -> Any | None:
    """The stored value of ``kind``/``key``, or None (a miss: no cache, no entry, an entry
    that is not a regular file, does not parse, or fails ``check``)."""
    p = entry_path(kind, key)
    if p is None:
        return None
    try:
        st = os.stat(p)
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_ENTRY_BYTES:
            return None
        obj = json.loads(p.read_bytes().decode("utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(obj, dict) or obj.get("key") != key or "value" not in obj:
        return None
    value = obj["value"]
    try:
        if check is not None and not check(value):
            return None
    except (TypeError, ValueError, KeyError, IndexError):
        return None
    return value


def store(kind: str, key: str, value: Any) -> Path | None:
    """Write ``value`` (plain JSON data; NaN allowed) as ``kind``/``key`` atomically; returns
    the file, or None when there is no cache or it cannot be written."""
    p = entry_path(kind, key)
    if p is None:
        return None
    from yachtsim import files

    data = json.dumps({"key": key, "kind": kind, "version": yachtsim.__version__,
                       "value": value}, sort_keys=True, allow_nan=True).encode()
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        return files.write_bytes_atomic(p, data, error=CacheError)
    except (OSError, CacheError):
        return None


__all__ = ["ENV", "cache_dir", "code_fingerprint", "default_dir", "entry_key", "file_digest",
           "load", "store"]
