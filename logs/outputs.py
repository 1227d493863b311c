"""Is an output log complete? Cheap checks of the end of an MCAP or rerun file, used to verify a
recording before it is renamed onto its final name (``yachtsim.files.write_atomic(verify=)``).

* MCAP: the file ends with the footer record (opcode 0x02, 29 bytes) and the closing magic
  ``\\x89MCAP0\\r\\n`` (MCAP specification, "Footer" and "Magic").
* rerun ``.rrd`` (rerun 0.41): the file starts with ``RRF2`` and ends with the footer marker
  ``RRF2FOOT`` and its 4-byte version; a recording cut short (a full disk, a killed writer)
  has no footer (``rerun rrd verify``: "Missing RRD footer").

Both raise ``OSError`` (``EIO``) with a one-line message, so a failed check takes the same path
as a failed write.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

MCAP_MAGIC = b"\x89MCAP0\r\n"
_MCAP_FOOTER_LEN = 1 + 8 + 20  # opcode, record length, Footer body
RRD_MAGIC = b"RRF2"
RRD_FOOTER = b"RRF2FOOT"


def _tail(path: Path, n: int) -> tuple[bytes, bytes, int]:
    with open(path, "rb") as fh:
        head = fh.read(8)
        size = os.fstat(fh.fileno()).st_size
        fh.seek(max(size - n, 0))
        return head, fh.read(n), size


def mcap_complete(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` is an MCAP file with its footer (its writer finished)."""
    try:
        head, tail, size = _tail(Path(path), len(MCAP_MAGIC) + _MCAP_FOOTER_LEN)
    except OSError:
        return False
    return (size >= 2 * len(MCAP_MAGIC) + _MCAP_FOOTER_LEN and head == MCAP_MAGIC
            and tail.endswith(MCAP_MAGIC) and tail[0] == 0x02)


def rrd_complete(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` is a rerun recording with its footer."""
    try:
        head, tail, size = _tail(Path(path), 12)
    except OSError:
        return False
    return size >= 16 and head.startswith(RRD_MAGIC) and tail[:8] == RRD_FOOTER


def check_mcap(path: str | os.PathLike[str]) -> None:
    if not mcap_complete(path):
        raise OSError(errno.EIO, "the MCAP log was not completed (no footer)", str(path))


def check_rrd(path: str | os.PathLike[str]) -> None:
    if not rrd_complete(path):
        raise OSError(errno.EIO, "the rerun recording was not completed (no footer)",
                      str(path))


_WRITE_ERRORS = ("no space", "failed to write", "i/o error", "os error", "disk quota",
                 "read-only file system", "permission denied")


MIN_FREE_BYTES = 1 << 20


def oserror_writes(writer):
    """Wrap ``writer(path)`` (a rerun or MCAP save) so that the write errors those libraries
    raise as ``RuntimeError`` (a full disk: "Failed to write: No space left on device") are
    ``OSError``; any other exception passes unchanged. Less than :data:`MIN_FREE_BYTES` free
    on the device is ``ENOSPC`` before anything is written (the libraries would otherwise
    log an error per message)."""
    def run(path):
        import shutil

        folder = Path(path).parent if str(Path(path).parent) else Path(".")
        try:
            free = shutil.disk_usage(folder).free
        except OSError:
            free = MIN_FREE_BYTES
        if free < MIN_FREE_BYTES:
            raise OSError(errno.ENOSPC, "no space left on the device", str(path))
        try:
            writer(path)
        except RuntimeError as exc:
            text = str(exc)
            low = text.lower()
            if not any(w in low for w in _WRITE_ERRORS):
                raise
            code = errno.ENOSPC if "space" in low or "quota" in low else errno.EIO
            raise OSError(code, text.splitlines()[0][:200], str(path)) from None

    return run
