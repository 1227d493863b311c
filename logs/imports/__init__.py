"""Import recorded logs into plain arrays: NMEA 0183, NMEA 2000 (candump, Actisense), CSV with
a column mapping, Expedition logs, GPX, MCAP.

    from yachtsim.logs.imports import import_log
    track, report = import_log("race.csv")            # format from the extension / content
    track, report = import_log("x.csv", mapping="my_mapping.toml")
    track, report = import_log("x.nmea", date=(2024, 5, 8), time_offsets={"wind": 37.0})

`import_log` never raises on bad *data* (it counts it in the `ImportReport`); it raises
`ImportSetupError` only for what the user gave: a missing or non-regular file, an unknown
format, a broken mapping, a log with no date (one line per problem). See docs/replay.md.
"""

from __future__ import annotations

from pathlib import Path

from yachtsim.logs.imports.errors import ImportSetupError
from yachtsim.logs.imports.track import (
    CHANNELS,
    KN,
    ImportReport,
    Track,
    apply_time_offsets,
    build_track,
    empty_track,
    offset_channels,
    offset_names,
)

__all__ = [
    "CHANNELS",
    "KN",
    "ImportReport",
    "ImportSetupError",
    "Track",
    "apply_time_offsets",
    "build_track",
    "detect_format",
    "empty_track",
    "import_log",
    "offset_channels",
    "offset_names",
]

FORMATS = ("nmea", "n2k", "csv", "expedition", "gpx", "mcap")


def detect_format(path: str | Path) -> str:
    from yachtsim.logs.imports.expedition import is_expedition_header
    from yachtsim.logs.imports.n2k import looks_like_n2k

    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".mcap":
        return "mcap"
    if ext == ".gpx":
        return "gpx"
    try:
        with open(p, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise ImportSetupError(f"{p}: cannot read: {exc.strerror}") from None
    text = head.decode("ascii", errors="replace")
    if ext in (".csv", ".tsv", ".txt", ".log", ""):
        first = text.lstrip("\ufeff\xef\xbb\xbf").splitlines()[0] if text.strip() else ""
        if is_expedition_header(first):
            return "expedition"
    if ext in (".csv", ".tsv"):
        return "csv"
    if ext == ".nmea":
        return "nmea"
    if ext in (".candump", ".n2k"):
        return "n2k"
    if head.startswith(b"\x89MCAP"):
        return "mcap"
    if "<gpx" in text:
        return "gpx"
    if looks_like_n2k(text):
        return "n2k"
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
    date: tuple[int, int, int] | None = None,
    time_offsets: dict[str, float] | None = None,
) -> tuple[Track, ImportReport]:
    """Import one boat's log. ``fmt`` one of FORMATS or None (detect); ``date`` (year, month,
    day) for logs that carry none (NMEA 0183 without RMC/ZDA dates, relative N2K captures);
    ``time_offsets`` as `apply_time_offsets` (after any of the mapping's own)."""
    from yachtsim.logs.imports.files import check_input_file

    p = check_input_file(path, "log", ".nmea, .csv, .gpx, .mcap, candump")
    if fmt is not None and fmt not in FORMATS:
        raise ImportSetupError(f"--format = {fmt}: allowed {', '.join(FORMATS)}")
    fmt = fmt or detect_format(p)
    if mapping is not None and fmt != "csv":
        raise ImportSetupError(f"--mapping {mapping}: only for CSV logs ({p} is read as {fmt})")
    if fmt == "nmea":
        from yachtsim.logs.imports.nmea import read_nmea

        track, rep = read_nmea(p, date=date)
    elif fmt == "n2k":
        from yachtsim.logs.imports.n2k import read_n2k

        track, rep = read_n2k(p, date=date)
    elif fmt == "csv":
        from yachtsim.logs.imports.csvlog import load_mapping, read_csv

        track, rep = read_csv(p, load_mapping(mapping) if mapping else None)
    elif fmt == "expedition":
        from yachtsim.logs.imports.expedition import read_expedition

        track, rep = read_expedition(p)
    elif fmt == "gpx":
        from yachtsim.logs.imports.gpx import read_gpx

        track, rep = read_gpx(p)
    else:
        from yachtsim.logs.imports.mcap_import import read_mcap

        track, rep = read_mcap(p, boat)
    if time_offsets:
        bad = [k for k in time_offsets if not _known_offset(k)]
        if bad:
            raise ImportSetupError(f"--time-offset {bad[0]}: unknown channel; allowed "
                                   f"{', '.join(offset_names())}")
        if len(track):
            track = apply_time_offsets(track, time_offsets)
            rep.warnings.append("time offsets applied: " + ", ".join(
                f"{k} {v:+g} s" for k, v in time_offsets.items()))
    return track, rep


def _known_offset(name: str) -> bool:
    try:
        offset_channels(name)
    except KeyError:
        return False
    return True
