"""The importers' input checks: `yachtsim.files` (the one file layer), raising
`ImportSetupError`.

Only regular files are read (a FIFO would block for ever, ``/dev/zero`` never ends, a device
or ``/proc`` file gives OS errors) and every kind has a size cap (`yachtsim.files.CAPS`:
instrument logs 16 GiB, since race-day NMEA logs run to hundreds of MB; mappings 4 MiB). Each
file checked is noted as an input of the command, so no output may replace it.
"""

from __future__ import annotations

import os
from pathlib import Path

from yachtsim.logs.imports.errors import ImportSetupError

from yachtsim import files


def check_input_file(path: str | os.PathLike[str], what: str = "log",
                     suffix: str = "") -> Path:
    """The path if it is a readable regular file within the cap of ``what``, else one
    `ImportSetupError` line; noted as an input of the command."""
    p = Path(path)
    files.check_input(p, what, suffix, error=ImportSetupError)
    if not os.access(p, os.R_OK):
        raise ImportSetupError(f"{p}: cannot read the {what} (permission denied)")
    files.note_input(p)
    return p
