"""User files in, outputs out: the one implementation behind every read and every write.

Why here: this module sits at the package root and imports only the standard library, so both
``yachtsim.forces`` (through :mod:`yachtsim.forces.files`, which raises the
:class:`~yachtsim.forces.errors.UserError` the CLI prints) and ``yachtsim.logs`` (which must not
import ``forces``; its errors are :mod:`yachtsim.logs.errors`) use the same checks. Every
function takes ``error``, the exception class raised with a one-line message naming the file
and what is wrong, so each package keeps its own error type.

Reading (:func:`check_input`, :func:`read_bytes`, :func:`read_text`, :func:`read_toml`,
:func:`open_binary`):

* only regular files are read: a folder, a FIFO, a device (``/dev/zero``, ``/dev/urandom``) or
  a socket is refused before anything is read, and the file is opened non-blocking, so a FIFO
  can never block the command;
* every kind of file has a size cap (:data:`CAPS`) and reading stops at it even when the size
  the system reports is wrong (``/proc`` files report 0);
* every ``OSError`` becomes one line (``/proc/self/mem``: "cannot read ... (input/output
  error)"), TOML that is too deep, has a 5000-digit integer or is not TOML is one line too;
* while an :func:`input_guard` is active (the CLI opens one per command) the identity (device,
  inode) of every file read is noted, and no output may replace one of them, ``--force`` or
  not (also through a hard or symbolic link).

Writing (:func:`write_atomic`): the output goes to a temporary name
``.NAME.PID.RANDOM.part`` in the target folder, is checked (``verify``), and is renamed onto
the final name; on any failure the temporary file is removed and one line says why (a
read-only folder, a parent that is a file, a full disk). ``exclusive=True`` never replaces an
existing file: the next free name ``NAME-1``, ``NAME-2`` ... is taken (default output names:
two runs started in the same second each keep their log). :func:`stale_parts` lists temporary
files left by processes that no longer exist (a SIGKILL, a power cut); writing an output
removes its own stale ones, except MCAP logs, which ``yachtsim recover`` can still read (the
run command names them instead).

Caps (:data:`CAPS`): boat, scenario, mapping and offsets files 4 MiB (the largest shipped boat
file is 4 kB; an ORC offsets file of 180 stations x 180 points is about 1 MB; a scenario with
a one-hour prescribed rudder table at 1 Hz about 80 kB); polars 64 MiB (a dense polar JSON of
every sail set is a few MB); instrument logs and run logs 16 GiB (race-day NMEA logs run to
hundreds of MB, a multi-day offshore log at 10 Hz to several GB; every log reader streams or
maps the file, none holds it twice).
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import stat
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

ErrorType = Callable[[str], BaseException]

MiB = 1 << 20
GiB = 1 << 30
CAPS: dict[str, int] = {
    "boat file": 4 * MiB,
    "scenario file": 4 * MiB,
    "mapping file": 4 * MiB,
    "offsets file": 4 * MiB,
    "polar file": 64 * MiB,
    "log": 16 * GiB,
}
DEFAULT_CAP = 4 * MiB
PART_SUFFIX = ".part"
_PART_RE = re.compile(r"^\.(?P<name>.+?)\.(?P<pid>\d+)(?:\.[0-9a-f]{6})?\.part$")


def cap_for(what: str) -> int:
    """The size cap of a kind of file (:data:`CAPS`; logs of any kind share ``"log"``)."""
    if what in CAPS:
        return CAPS[what]
    if "log" in what:
        return CAPS["log"]
    return DEFAULT_CAP


def _size_text(n: int) -> str:
    for unit, size in (("GiB", GiB), ("MiB", MiB), ("kB", 1024)):
        if n >= size:
            v = n / size
            return f"{v:.0f} {unit}" if v == int(v) else f"{v:.1f} {unit}"
    return f"{n} bytes"


def _article(what: str) -> str:
    return "an" if what[:1].lower() in "aeiou" else "a"


def _reason(exc: OSError) -> str:
    return (exc.strerror or exc.__class__.__name__).lower()


# ------------------------------------------------------------------ input guard
_guard: dict[tuple[int, int], str] | None = None


@contextlib.contextmanager
def input_guard() -> Iterator[None]:
    """Within the block, every file read through this module is an input that no output of
    :func:`write_atomic` or :func:`check_not_input` may replace."""
    global _guard
    old, _guard = _guard, {}
    try:
        yield
    finally:
        _guard = old


def note_input(path: str | os.PathLike[str]) -> None:
    """Record ``path`` as an input of the running command (no-op outside an input guard)."""
    if _guard is None:
        return
    with contextlib.suppress(OSError):
        st = os.stat(path)
        _guard[(st.st_dev, st.st_ino)] = str(path)


def input_named(path: str | os.PathLike[str]) -> str | None:
    """The input (as it was named) that ``path`` is the same file as, or None."""
    if not _guard:
        return None
    try:
        st = os.stat(path)
    except OSError:
        return None
    return _guard.get((st.st_dev, st.st_ino))


def check_not_input(path: str | os.PathLike[str], error: ErrorType,
                    inputs: tuple[str | os.PathLike[str], ...] = ()) -> None:
    """Refuse an output ``path`` that is a file this command reads (``inputs``, or any file
    read so far under the input guard), whatever the name it is reached by."""
    p = Path(path)
    try:
        st = os.stat(p)
    except OSError:
        return
    for i in inputs:
        with contextlib.suppress(OSError):
            si = os.stat(i)
            if (si.st_dev, si.st_ino) == (st.st_dev, st.st_ino):
                raise error(f"{p}: is an input of this command ({i}); an output never "
                            "replaces an input, --force or not: choose another name")
    named = input_named(p)
    if named is not None:
        raise error(f"{p}: is an input of this command ({named}); an output never replaces "
                    "an input, --force or not: choose another name")


# ------------------------------------------------------------------ reading
def check_input(path: str | os.PathLike[str], what: str, suffix: str = "", *,
                error: ErrorType, max_bytes: int | None = None) -> os.stat_result:
    """Check that ``path`` is a readable regular file within the cap of ``what``; returns its
    stat. ``suffix`` is shown in the messages ("give a boat file (.toml)")."""
    p = Path(path)
    art = _article(what)
    hint = f" ({suffix})" if suffix else ""
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error(f"{p}: no such {what}") from None
    except NotADirectoryError:
        raise error(f"{p}: no such {what} (a part of the path is a file, not a folder)") \
            from None
    except OSError as exc:
        raise error(f"{p}: cannot read the {what} ({_reason(exc)})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{p}: is a folder; give {art} {what}{hint}")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else
                "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else
                "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
        raise error(f"{p}: is {kind}, not a file; give {art} {what}{hint}")
    cap = cap_for(what) if max_bytes is None else max_bytes
    if st.st_size > cap:
        raise error(f"{p}: {_size_text(st.st_size)}, larger than the {_size_text(cap)} "
                    f"allowed for {art} {what}")
    return st


def open_binary(path: str | os.PathLike[str], what: str, suffix: str = "", *,
                error: ErrorType, max_bytes: int | None = None) -> IO[bytes]:
    """Open a user's file for reading in binary after :func:`check_input` (never blocks)."""
    p = Path(path)
    check_input(p, what, suffix, error=error, max_bytes=max_bytes)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(p, flags)
    except OSError as exc:
        raise error(f"{p}: cannot read the {what} ({_reason(exc)})") from None
    try:
        st = os.fstat(fd)  # the file opened is the one checked (no swap in between)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{p}: not a regular file; give {_article(what)} {what}")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        fh = os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
    note_input(p)
    return fh


def read_bytes(path: str | os.PathLike[str], what: str, suffix: str = "", *,
               error: ErrorType, max_bytes: int | None = None) -> bytes:
    """The bytes of a user's file (see :func:`check_input`); at most the cap is read."""
    p = Path(path)
    cap = cap_for(what) if max_bytes is None else max_bytes
    with open_binary(p, what, suffix, error=error, max_bytes=cap) as fh:
        try:
            data = fh.read(cap + 1)
        except OSError as exc:
            raise error(f"{p}: cannot read the {what} ({_reason(exc)})") from None
    if len(data) > cap:
        raise error(f"{p}: larger than the {_size_text(cap)} allowed for "
                    f"{_article(what)} {what}")
    return data


def read_text(path: str | os.PathLike[str], what: str, suffix: str = "", *,
              error: ErrorType, encoding: str = "utf-8", content: str = "UTF-8 text",
              max_bytes: int | None = None) -> str:
    """The text of a user's file; a file that does not decode is one line."""
    p = Path(path)
    data = read_bytes(p, what, suffix, error=error, max_bytes=max_bytes)
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError:
        raise error(f"{p}: not a text file; {_article(what)} {what} is {content}") from None
    if "\x00" in text:
        raise error(f"{p}: not a text file (it holds NUL bytes); {_article(what)} {what} is "
                    f"{content}")
    return text.removeprefix("\ufeff")


def parse_toml(text: str, name: str, *, error: ErrorType) -> dict[str, Any]:
    """Parse TOML text; every failure (syntax, nesting too deep, a number too long) is one
    line naming ``name``."""
    import tomllib

    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{name}: not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{name}: not valid TOML: arrays or tables nested too deeply") from None
    except ValueError as exc:  # an integer of more than 4300 digits
        why = "a number with more than 4300 digits" if "digits" in str(exc) else str(exc)
        raise error(f"{name}: not valid TOML: {why}") from None


def read_toml(path: str | os.PathLike[str], what: str, *, error: ErrorType) -> dict[str, Any]:
    """Read and parse a user's TOML file (``what``: "boat file", "scenario file" ...)."""
    text = read_text(path, what, ".toml", error=error, content="UTF-8 TOML")
    return parse_toml(text, str(path), error=error)


# ------------------------------------------------------------------ writing
def _why_not_written(p: Path, exc: OSError) -> str:
    folder = p.parent if str(p.parent) else Path(".")
    code = exc.errno
    if code in (errno.ENOSPC, getattr(errno, "EDQUOT", -1)):
        return f"{p}: not written: no space left on the device of {folder}"
    if code == errno.EROFS:
        return f"{p}: not written: {folder} is on a read-only file system"
    if code in (errno.EACCES, errno.EPERM):
        return f"{p}: not written: no permission to write in the folder {folder}"
    if code == errno.ENOTDIR:
        return f"{p}: not written: {_first_file(folder)} is a file, not a folder"
    if code == errno.ENOENT:
        return f"{p}: not written: the folder {folder} does not exist"
    if code == errno.EISDIR:
        return f"{p}: not written: it is a folder; give a file name for the output"
    if code == errno.ENAMETOOLONG:
        return f"{p}: not written: the file name is too long"
    return f"{p}: not written: {_reason(exc)}"


def make_folder(path: str | os.PathLike[str], *, error: ErrorType) -> Path:
    """Create an output folder (one level; an existing folder is fine); a failure (read-only,
    full, no permission, a file in the way) is ``error`` with one line."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise error(f"{p}: is a file; a folder of outputs goes there")
    try:
        p.mkdir(exist_ok=True)
    except OSError as exc:
        raise error(_why_not_written(p, exc)) from None
    return p


def _first_file(folder: Path) -> Path:
    for parent in (folder, *folder.parents):
        if parent.exists() and not parent.is_dir():
            return parent
    return folder


def temp_name(path: str | os.PathLike[str]) -> Path:
    """The temporary name of an output being written: ``.NAME.PID.RANDOM.part`` beside it."""
    p = Path(path)
    return p.with_name(f".{p.name}.{os.getpid()}.{secrets.token_hex(3)}{PART_SUFFIX}")


def create_temp(path: str | os.PathLike[str], error: ErrorType) -> Path:
    """Create (exclusively, with the usual file mode) the temporary file of output ``path``."""
    p = Path(path)
    for _ in range(5):
        tmp = temp_name(p)
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0),
                         0o666)
        except FileExistsError:
            continue
        except OSError as exc:
            raise error(_why_not_written(p, exc)) from None
        os.close(fd)
        return tmp
    raise error(f"{p}: not written: no free temporary name")  # pragma: no cover


def next_free_name(path: Path, i: int) -> Path:
    """``NAME-i.SUFFIX`` (``run.mcap`` -> ``run-1.mcap``)."""
    return path.with_name(f"{path.stem}-{i}{path.suffix}")


def place(tmp: str | os.PathLike[str], path: str | os.PathLike[str], *, error: ErrorType,
          exclusive: bool = False) -> Path:
    """Rename the finished temporary file ``tmp`` onto ``path``; returns the final name.

    ``exclusive``: never replace an existing file; take ``NAME-1``, ``NAME-2`` ... instead
    (a hard link is created atomically; where links are not supported, a checked rename)."""
    tmp, p = Path(tmp), Path(path)
    if not exclusive:
        check_not_input(p, error)
        try:
            os.replace(tmp, p)
        except OSError as exc:
            raise error(_why_not_written(p, exc)) from None
        return p
    cand = p
    for i in range(1, 10_000):
        try:
            os.link(tmp, cand)
        except FileExistsError:
            cand = next_free_name(p, i)
            continue
        except OSError as exc:
            if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV,
                                 errno.EMLINK) and not isinstance(exc, NotImplementedError):
                raise error(_why_not_written(cand, exc)) from None
            if cand.exists():
                cand = next_free_name(p, i)
                continue
            try:
                os.replace(tmp, cand)
            except OSError as exc2:
                raise error(_why_not_written(cand, exc2)) from None
            return cand
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        return cand
    raise error(f"{p}: not written: no free name")  # pragma: no cover


def write_atomic(path: str | os.PathLike[str], writer: Callable[[Path], None], *,
                 error: ErrorType, verify: Callable[[Path], None] | None = None,
                 exclusive: bool = False) -> Path:
    """Call ``writer(tmp)`` for a temporary file beside ``path``, ``verify(tmp)`` (raises when
    the result is incomplete), then rename it onto ``path``; returns the final path.

    Any ``OSError`` on the way (read-only folder, parent is a file, full disk) is one line;
    the temporary file never outlives a failure, an exception or Ctrl-C."""
    p = Path(path)
    check_not_input(p, error)
    remove_stale_parts(p)
    tmp = create_temp(p, error)
    try:
        try:
            writer(tmp)
            if verify is not None:
                verify(tmp)
        except OSError as exc:
            raise error(_why_not_written(p, exc)) from None
        return place(tmp, p, error=error, exclusive=exclusive)
    finally:
        with contextlib.suppress(OSError):
            if tmp.exists():
                tmp.unlink()


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes, *, error: ErrorType,
                       exclusive: bool = False) -> Path:
    def w(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())  # a full disk is found here, not after the rename

    return write_atomic(path, w, error=error, exclusive=exclusive)


# ------------------------------------------------------------------ leftovers
def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    if sys.platform == "win32":  # pragma: no cover - no cheap check; assume alive
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def part_target(part: str | os.PathLike[str]) -> tuple[Path, int] | None:
    """(final name, writer PID) of a temporary file named by :func:`temp_name`, else None."""
    p = Path(part)
    m = _PART_RE.match(p.name)
    if m is None:
        return None
    return p.with_name(m.group("name")), int(m.group("pid"))


def remove_stale_parts(path: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files of ``path`` that killed processes left (they can never be
    finished), except MCAP logs, which ``yachtsim recover`` can still read; returns them."""
    p = Path(path)
    if p.suffix.lower() == ".mcap":
        return []
    gone = []
    for part in stale_parts(p.parent if str(p.parent) else Path(".")):
        t = part_target(part)
        if t is not None and t[0].name == p.name:
            with contextlib.suppress(OSError):
                part.unlink()
                gone.append(part)
    return gone


def stale_parts(folder: str | os.PathLike[str], suffix: str = "") -> list[Path]:
    """Temporary files in ``folder`` left by processes that no longer run (oldest first)."""
    out = []
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return []
    for e in entries:
        t = part_target(e)
        if t is None or (suffix and not t[0].name.endswith(suffix)):
            continue
        if not _pid_alive(t[1]):
            out.append(e)
    with contextlib.suppress(OSError):
        out.sort(key=lambda e: e.stat().st_mtime)
    return out
