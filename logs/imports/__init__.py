"""Import recorded logs into plain arrays: NMEA 0183, CSV with a column mapping, GPX, MCAP.

    from yachtsim.logs.imports import import_log
    track, report = import_log("race.csv")            # format from the extension / content
    track, report = import_log("x.csv", mapping="my_mapping.toml")

`import_log` never raises on bad *data* (it counts it in the `ImportReport`); it raises
`ImportSetupError` only for what the user gave: a missing file, an unknown format, a broken
mapping. See docs/replay.md.
"""

from __future__ import annotations

from pathlib import Path

from yachtsim.logs.imports.errors import ImportSetupError
from yachtsim.logs.imports.track import CHANNELS, KN, ImportReport, Track, build_track, empty_track

__all__ = [
    "CHANNELS",
    "KN",
    "ImportReport",
    "ImportSetupError",
    "Track",
    "build_track",
    "detect_format",
    "empty_track",
    "import_log",
]

FORMATS = ("nmea", "csv", "gpx", "mcap")


def detect_format(path: str | Path) -> str:
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".mcap":
        return "mcap"
    if ext == ".gpx":
        return "gpx"
    if ext in (".csv", ".tsv"):
        return "csv"
    if ext == ".nmea":
        return "nmea"
    try:
        with open(p, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise ImportSetupError(f"{p}: cannot read: {exc.strerror}") from None
    if head.startswith(b"\x89MCAP"):
        return "mcap"
    text = head.decode("ascii", errors="replace")
    if "<gpx" in text:
        return "gpx"
    if "$GP" in text or "$II" in text or "$WI" in text or "$SD" in text or "$HC" in text \
            or "$GN" in text or "!AI" in text:
        return "nmea"
    if "," in text.splitlines()[0] if text else False:
        return "csv"
    raise ImportSetupError(f"{p}: unknown log format; use --format {{{','.join(FORMATS)}}}")


def import_log(
    path: str | Path,
    fmt: str | None = None,
    mapping: str | Path | None = None,
    boat: str | None = None,
) -> tuple[Track, ImportReport]:
    """Import one boat's log. ``fmt`` one of FORMATS or None (detect)."""
    p = Path(path)
    if p.is_dir():
        raise ImportSetupError(f"{p}: is a folder; give a log file (.nmea, .csv, .gpx, .mcap)")
    if not p.is_file():
        raise ImportSetupError(f"{p}: no such file")
    fmt = fmt or detect_format(p)
    if fmt == "nmea":
        from yachtsim.logs.imports.nmea import read_nmea

        return read_nmea(p)
    if fmt == "csv":
        from yachtsim.logs.imports.csvlog import load_mapping, read_csv

        return read_csv(p, load_mapping(mapping) if mapping else None)
    if fmt == "gpx":
        from yachtsim.logs.imports.gpx import read_gpx

        return read_gpx(p)
    if fmt == "mcap":
        from yachtsim.logs.imports.mcap_import import read_mcap

        return read_mcap(p, boat)
    raise ImportSetupError(f"--format = {fmt}: allowed {', '.join(FORMATS)}")
