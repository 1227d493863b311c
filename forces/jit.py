"""The compiler of the force-and-motion kernel: numba's ``njit`` with an on-disk cache.

The physics functions of ``forces/`` and ``sim/`` that run per state (aero and hydro body
forces, restoring, damping, the rigid-body and added-mass terms, the RK4 step) are written
once, as plain float code, and compiled with :func:`njit` (``cache=True``): the first run on a
machine compiles them (see ``benchmarks/sim.py`` for how long that takes) and stores the
machine code; later processes load it.

Where the cache goes: numba writes it next to the sources (``__pycache__``). When the
package folder is read-only (a system-wide install) and ``NUMBA_CACHE_DIR`` is not set,
:func:`cache_dir_fallback` points numba at a user cache folder instead
(``$XDG_CACHE_HOME/yachtsim/numba`` or ``~/.cache/yachtsim/numba``). This must happen before
numba is imported, so this module is the only place that imports numba.
"""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def user_cache_dir(environ: dict[str, str] | None = None) -> Path:
    """The user's cache folder for yachtsim's compiled kernel."""
    env = os.environ if environ is None else environ
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "yachtsim" / "numba"


def cache_dir_fallback(package_dir: Path = PACKAGE_DIR,
                       environ: dict[str, str] | None = None) -> str | None:
    """The ``NUMBA_CACHE_DIR`` to set, or None: numba's own choice (next to the sources) is
    used when ``package_dir`` is writable or the user has set ``NUMBA_CACHE_DIR``."""
    env = os.environ if environ is None else environ
    if env.get("NUMBA_CACHE_DIR"):
        return None
    probe = package_dir / "__pycache__"
    target = probe if probe.is_dir() else package_dir
    if os.access(target, os.W_OK):
        return None
    return str(user_cache_dir(env))


_fallback = cache_dir_fallback()
if _fallback is not None:
    os.environ["NUMBA_CACHE_DIR"] = _fallback

import numba  # noqa: E402 - after the cache folder is chosen

prange = numba.prange


def njit(*args, **kw):
    """``numba.njit`` with the kernel's defaults: cached on disk, no fastmath (the compiled
    functions give the numbers of the plain float formulas), errors on Python objects."""
    kw.setdefault("cache", True)
    kw.setdefault("fastmath", False)
    kw.setdefault("nogil", True)
    if args and callable(args[0]) and len(args) == 1:
        return numba.njit(**kw)(args[0])
    return numba.njit(*args, **kw)


def set_threads(n: int | None) -> int:
    """Threads of the kernel's parallel loops (ensembles): ``n`` or all cores; returns the
    number set."""
    m = numba.config.NUMBA_NUM_THREADS
    k = m if n is None else max(1, min(int(n), m))
    numba.set_num_threads(k)
    return k


__all__ = ["cache_dir_fallback", "njit", "prange", "set_threads", "user_cache_dir"]
