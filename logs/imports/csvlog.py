"""CSV instrument logs read through a column mapping (a small TOML file).

The mapping says which column holds which channel, in which unit, and how time is written;
``logs/imports/formats/tallinn.toml`` is the built-in example and documents every key.
Bad rows (wrong number of fields, unreadable time) are skipped and counted; unreadable or
empty values become NaN and are counted per column. Only a broken *mapping* raises
`ImportSetupError` (that is the user's file, not recorded data).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from importlib import resources
from pathlib import Path

import numpy as np
from yachtsim.logs.imports.errors import ImportSetupError
from yachtsim.logs.imports.track import KN, ImportReport, Track, build_track

_CHANNEL_KEYS = {
    "lat": ("lat_deg", "latlon"),
    "lon": ("lon_deg", "latlon"),
    "sog": ("sog_mps", "speed"),
    "cog": ("cog_rad", "angle"),
    "hdg": ("hdg_rad", "angle"),
    "stw": ("stw_mps", "speed"),
    "awa": ("awa_rad", "angle"),
    "aws": ("aws_mps", "speed"),
    "twa": ("twa_rad", "angle"),
    "tws": ("tws_mps", "speed"),
    "twd": ("twd_rad", "angle"),
    "heel": ("heel_rad", "angle"),
    "pitch": ("pitch_rad", "angle"),
    "rudder": ("rudder_rad", "angle"),
    "rpm": ("engine_rpm", "rpm"),
}
_UNITS = {
    "latlon": {"deg": 1.0},
    "angle": {"deg": math.pi / 180.0, "rad": 1.0},
    "speed": {"kn": KN, "mps": 1.0, "m/s": 1.0, "kmh": 1000.0 / 3600.0, "km/h": 1000.0 / 3600.0},
    "rpm": {"rpm": 1.0, "1/min": 1.0},
}
#: a per-channel clock offset larger than this is a typing mistake, not a clock
MAX_TIME_OFFSET_S = 3600.0


@dataclass(frozen=True)
class ChannelMap:
    channel: str  # Track field name
    column: str
    factor: float  # unit -> SI
    scale: float = 1.0
    offset: float = 0.0
    sign_column: str | None = None
    time_offset_s: float = 0.0  # added to this channel's times (its clock runs early)
    optional: bool = False  # no warning when the column is not in the file


@dataclass(frozen=True)
class CsvMapping:
    name: str
    source: str
    delimiter: str = ","
    time_column: str = "time"
    time_format: str = "iso"
    utc_offset_s: float = 0.0
    detect: tuple[str, ...] = ()
    channels: tuple[ChannelMap, ...] = field(default_factory=tuple)


def _parse_offset(text: str, where: str) -> float:
    t = text.strip()
    if t.upper() in ("UTC", "Z", ""):
        return 0.0
    try:
        sign = -1.0 if t[0] == "-" else 1.0
        hh, mm = t.lstrip("+-").split(":")
        return sign * (int(hh) * 3600 + int(mm) * 60)
    except (ValueError, IndexError):
        raise ImportSetupError(
            f"{where}: time.utc_offset = {text!r}: expected like +03:00") from None


def parse_mapping(text: str, source: str) -> CsvMapping:
    """Parse a mapping TOML text; problems raise ImportSetupError, one line each."""
    from yachtsim import files

    doc = files.parse_toml(text, source, error=ImportSetupError)  # deep nesting: one line
    problems: list[str] = []
    tm = doc.get("time", {})
    if not isinstance(tm, dict) or "column" not in tm:
        problems.append(f"{source}: time.column: missing (the CSV column with the time)")
        tm = {"column": ""}
    fmt = str(tm.get("format", "iso"))
    chans: list[ChannelMap] = []
    ch_doc = doc.get("channels", {})
    if not isinstance(ch_doc, dict) or not ch_doc:
        problems.append(f"{source}: channels: missing; need at least one [channels.<name>]")
        ch_doc = {}
    for key, spec in ch_doc.items():
        if key not in _CHANNEL_KEYS:
            problems.append(
                f"{source}: channels.{key}: unknown channel; allowed: {', '.join(_CHANNEL_KEYS)}"
            )
            continue
        if not isinstance(spec, dict) or "column" not in spec:
            problems.append(f"{source}: channels.{key}.column: missing")
            continue
        chan, kind = _CHANNEL_KEYS[key]
        unit = str(spec.get("unit", "deg" if kind in ("angle", "latlon") else "kn"))
        if unit not in _UNITS[kind]:
            problems.append(
                f"{source}: channels.{key}.unit = {unit!r}: allowed {', '.join(_UNITS[kind])}"
            )
            continue
        nums = {}
        for nk, default in (("scale", 1.0), ("offset", 0.0), ("time_offset_s", 0.0)):
            raw = spec.get(nk, default)
            try:
                if isinstance(raw, bool):
                    raise TypeError
                nums[nk] = float(raw)
                if not math.isfinite(nums[nk]):
                    raise ValueError
            except (TypeError, ValueError, OverflowError):
                problems.append(f"{source}: channels.{key}.{nk} = {raw!r}: must be a number")
        if len(nums) < 3:
            continue
        if abs(nums["time_offset_s"]) > MAX_TIME_OFFSET_S:
            problems.append(f"{source}: channels.{key}.time_offset_s = {nums['time_offset_s']:g}"
                            f": allowed -{MAX_TIME_OFFSET_S:g} to {MAX_TIME_OFFSET_S:g} s")
            continue
        opt = spec.get("optional", False)
        if not isinstance(opt, bool):
            problems.append(f"{source}: channels.{key}.optional = {opt!r}: true or false")
            continue
        sc = spec.get("sign_column")
        chans.append(
            ChannelMap(chan, str(spec["column"]), _UNITS[kind][unit], nums["scale"],
                       nums["offset"], str(sc) if sc else None, nums["time_offset_s"], opt)
        )
    delim = str(doc.get("delimiter", ","))
    if len(delim) != 1:
        problems.append(f"{source}: delimiter = {delim!r}: must be one character")
    offset_s = 0.0
    try:
        offset_s = _parse_offset(str(tm.get("utc_offset", "+00:00")), source)
    except ImportSetupError as e:
        problems.extend(e.problems)
    if problems:
        raise ImportSetupError(*problems)
    return CsvMapping(
        name=str(doc.get("name", Path(source).stem)),
        source=source,
        delimiter=delim,
        time_column=str(tm["column"]),
        time_format=fmt,
        utc_offset_s=offset_s,
        detect=tuple(str(x) for x in doc.get("detect", [])),
        channels=tuple(chans),
    )


def load_mapping(path: str | Path) -> CsvMapping:
    from yachtsim.logs.imports.files import check_input_file

    p = check_input_file(path, "mapping file", ".toml")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ImportSetupError(f"{p}: cannot read the mapping file: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ImportSetupError(f"{p}: not a text file; a CSV mapping is UTF-8 TOML") from None
    return parse_mapping(text, str(p))


def builtin_mappings() -> dict[str, CsvMapping]:
    """The mappings shipped in ``logs/imports/formats/`` by name."""
    out: dict[str, CsvMapping] = {}
    for res in resources.files("yachtsim.logs.imports.formats").iterdir():
        if res.name.endswith(".toml"):
            m = parse_mapping(res.read_text(), f"logs/imports/formats/{res.name}")
            out[m.name] = m
    return out


def _time_parser(m: CsvMapping):
    fmt = m.time_format
    tz = timezone(timedelta(seconds=m.utc_offset_s))

    def finish(dt: datetime) -> float:
        if dt.tzinfo is None:
            dt = dt.replace(tzinfo=tz)
        return dt.timestamp()

    if fmt == "iso":
        def p(s: str) -> float:
            s = s.strip()
            if s.endswith("Z"):
                s = s[:-1] + "+00:00"
            return finish(datetime.fromisoformat(s))
    elif fmt == "epoch_s":
        def p(s: str) -> float:
            return float(s)
    elif fmt == "epoch_ms":
        def p(s: str) -> float:
            return float(s) / 1000.0
    else:
        def p(s: str) -> float:
            return finish(datetime.strptime(s.strip(), fmt))
    return p


def read_csv(
    path: str | Path, mapping: CsvMapping | None = None, name: str = ""
) -> tuple[Track, ImportReport]:
    """Import a CSV instrument log. Without ``mapping``, pick a built-in one by its header."""
    path = Path(path)
    rep = ImportReport(source=str(path), format="csv")
    return _read_csv(path, mapping, name, rep)


def _read_csv(path: Path, mapping: CsvMapping | None, name: str,
              rep: ImportReport) -> tuple[Track, ImportReport]:
    # utf-8-sig: a byte-order mark (Excel's "CSV UTF-8") is not part of the first column name
    with open(path, newline="", encoding="utf-8-sig", errors="replace") as fh:
        sample = fh.read(4096)
        fh.seek(0)
        if mapping is None:
            first = sample.splitlines()[0] if sample else ""
            for m in builtin_mappings().values():
                header = [h.strip() for h in first.split(m.delimiter)]
                if m.detect and all(c in header for c in m.detect):
                    mapping = m
                    break
            if mapping is None:
                raise ImportSetupError(
                    f"{path}: header matches no built-in CSV mapping "
                    f"({', '.join(builtin_mappings())}); pass --mapping FILE.toml "
                    "(see logs/imports/formats/tallinn.toml)"
                )
        rep.format = f"csv:{mapping.name}"
        reader = csv.reader(fh, delimiter=mapping.delimiter)
        try:
            return _read_rows(path, mapping, name, rep, reader)
        except csv.Error as exc:
            raise ImportSetupError(f"{path}: line {reader.line_num}: {exc} (not an instrument "
                                   "log CSV?)") from None


def _read_rows(path: Path, mapping: CsvMapping, name: str, rep: ImportReport,
               reader) -> tuple[Track, ImportReport]:
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        rep.warnings.append("empty file")
        return build_track([], {}, rep, name=name or path.stem), rep
    missing = [c.column for c in mapping.channels if c.column not in header
               and not c.optional]
    missing += [c.sign_column for c in mapping.channels
                if c.sign_column and c.sign_column not in header and not c.optional]
    if mapping.time_column not in header:
        raise ImportSetupError(f"{path}: no time column {mapping.time_column!r} "
                        f"(mapping {mapping.source})")
    for c in sorted(set(missing)):
        rep.warnings.append(f"column {c!r} of mapping {mapping.name} is not in the file")
    idx = {h: i for i, h in enumerate(header)}
    chans = [c for c in mapping.channels if c.column in idx
             and (c.sign_column is None or c.sign_column in idx)]
    tparse = _time_parser(mapping)
    ti = idx[mapping.time_column]
    times: list[float] = []
    cols: dict[str, list[float]] = {c.channel: [] for c in chans}
    for row in reader:
        rep.lines += 1
        if not row or all(not x.strip() for x in row):
            rep.skipped["empty row"] += 1
            continue
        if len(row) != len(header):
            rep.skipped["wrong number of fields"] += 1
            continue
        try:
            t = tparse(row[ti])
            if not math.isfinite(t):
                raise ValueError
        except (ValueError, OverflowError, OSError):
            rep.skipped["unreadable time"] += 1
            continue
        times.append(t)
        for c in chans:
            raw = row[idx[c.column]].strip()
            v = math.nan
            if not raw:
                rep.empty_fields[c.column] += 1
            else:
                try:
                    v = (float(raw) * c.scale + c.offset) * c.factor
                    if c.sign_column is not None:
                        s = float(row[idx[c.sign_column]])
                        if s == 0 or not math.isfinite(s):
                            raise ValueError
                        v = v * math.copysign(1.0, s)
                except ValueError:
                    rep.invalid_fields[f"{c.column}: not a number"] += 1
                    v = math.nan
                if not math.isfinite(v):
                    v = math.nan
            cols[c.channel].append(v)
    arrays = {k: np.asarray(v, dtype=float) for k, v in cols.items()}
    track = build_track(np.asarray(times, dtype=float), arrays, rep, name=name or path.stem)
    offsets = {c.channel: c.time_offset_s for c in chans if c.time_offset_s}
    if offsets and len(track):
        from yachtsim.logs.imports.track import apply_time_offsets

        track = apply_time_offsets(track, offsets)
        rep.warnings.append("mapping time offsets applied: " + ", ".join(
            f"{k} {v:+g} s" for k, v in offsets.items()))
    return track, rep
