"""ORC offsets files (.OFF, pre-2021 format of ORC VPP doc Appendix A.2): reader and writer.

Layout (ORC Appendix A.2):

* line 1: ``HH:MM:SS, DD/MM/YY, MEAS#, MACH, FILE, CLASS, 1MMYY`` (MACH <= 0: imperial);
* lines 2-3 (metric): ``SFFPs, SFFPp, FFPVs, FFPVp`` and ``SAFPs, SAFPp, FAPVs, FAPVp``
  (stem to the forward / aft freeboard station, and the vertical distance from the top point
  of that station to the sheer where no sheer point could be taken); US variant: line 2 starts
  with ``-99`` (imperial units), ``-99, FFLAP, FALAP, FGOLAP`` / ``LBGLAP, KLEPFG, dummy, dummy``;
* line 4: ``NST, LOA, SFJ, SFBI``;
* NST station blocks: ``X, NPT, SID, SCD, sta#`` then NPT lines ``Z, Y, PTC``;
* optionally one double-rudder line (8 numbers, ORC Appendix A "double rudder").

Units: integer millimetres (metric) or hundredths of feet (imperial). Everything returned by
:func:`read_offsets` is in metres; x from the stem (aft positive), y from the centreline, z up
from the file's arbitrary waterline.

Fields are read comma-separated (whitespace-separated if a line has no comma), not by column,
so files with shifted columns are accepted; the writer produces the column layout of the doc.
A malformed file raises :class:`forces.errors.UserError` with one line naming the file, the
line number and what was expected. A well-formed file must also describe a hull
(:func:`check_hull`): an LOA of 2 to 45 m, at least :data:`MIN_STATIONS` stations at distinct
X spanning at least 30 % of it, points listed from the keel up, half-breadths that are not all
zero, and no negative half-breadth below -0.3 ft except at poke-through points (PTC 2, 8-11);
the hull must be at least 0.2 m wide and 0.1 m deep (a file in the wrong units is refused, not
processed into a 12 mm yacht).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import read_user_text

MM = 1e-3
FT100 = 0.3048 / 100.0
MAX_STATIONS = 180
MAX_POINTS = 180
MIN_STATIONS = 5
LOA_RANGE_M = (2.0, 45.0)
POKE_CODES = frozenset({2, 8, 9, 10, 11})
POKE_Y_M = -0.3 * 0.3048  # "a Y of less than -0.3 feet" is a poke-through


@dataclass(frozen=True)
class Station:
    """One transverse station: half-section points from the bottom up, metres."""

    x_m: float
    side: int  # SID: 1, 2 or 3 (both)
    code: int  # SCD: 0, 1 fwd freeboard, 2 aft freeboard, 3 shaft exit, 4 propeller hub
    z_m: np.ndarray
    y_m: np.ndarray
    ptc: np.ndarray  # point codes 0..16
    number: int = 0
    line: int = 0  # line number of the station header in the file

    @property
    def npt(self) -> int:
        return int(self.z_m.size)


@dataclass(frozen=True)
class DoubleRudder:
    """The extra double-rudder line of Appendix A (lengths in metres, angle in degrees)."""

    y_offset_m: float
    x_offset_m: float
    span_m: float
    chord_root_m: float
    chord_tip_m: float
    thickness_root_m: float
    thickness_tip_m: float
    angle_deg: float


@dataclass(frozen=True)
class OffsetsFile:
    """A parsed offsets file (metres)."""

    stations: tuple[Station, ...]
    units: str = "mm"  # "mm" or "ft100"
    us_variant: bool = False
    time: str = "00:00:00"
    date: str = "01/01/00"
    measurer: str = "0"
    machine: int = 1
    file_name: str = "HULL"
    class_name: str = ""
    age_date: str = "10100"
    line2: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # metres (US: raw)
    line3: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    loa_m: float = 0.0
    sfj_m: float = 0.0
    sfbi_m: float = 0.0
    double_rudder: DoubleRudder | None = None
    source: str = ""
    extra: dict[str, object] = field(default_factory=dict)

    @property
    def unit_m(self) -> float:
        return MM if self.units == "mm" else FT100

    def freeboard_stations(self) -> tuple[float | None, float | None, float, float]:
        """(x of the fwd freeboard station, x aft, sheer correction fwd, aft), metres.

        From the station codes SCD 1 / 2, else from header lines 2-3 (metric form).
        """
        xf = next((s.x_m for s in self.stations if s.code == 1), None)
        xa = next((s.x_m for s in reversed(self.stations) if s.code == 2), None)
        cf = ca = 0.0
        if not self.us_variant:
            if xf is None and self.line2[0] > 0:
                xf = self.line2[0]
            if xa is None and self.line3[0] > 0:
                xa = self.line3[0]
            cf, ca = self.line2[2], self.line3[2]
        return xf, xa, cf, ca


def _fields(text: str) -> list[str]:
    return [p.strip() for p in (text.split(",") if "," in text else text.split())]


class _Reader:
    def __init__(self, text: str, name: str) -> None:
        self.lines = text.splitlines()
        self.name = name
        self.i = 0

    def fail(self, lineno: int, what: str, got: str | None = None) -> UserError:
        shown = "" if got is None else f", got {got.strip()[:60]!r}"
        return UserError(f"{self.name}:{lineno}: expected {what}{shown}")

    def next(self, what: str) -> tuple[int, str]:
        while self.i < len(self.lines):
            line = self.lines[self.i]
            self.i += 1
            if line.strip():
                return self.i, line
        raise UserError(f"{self.name}:{len(self.lines) + 1}: expected {what}, "
                        "got the end of the file")

    def numbers(self, what: str, n_min: int, n_max: int | None = None
                ) -> tuple[int, str, list[float]]:
        lineno, line = self.next(what)
        parts = [p for p in _fields(line) if p != ""]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise self.fail(lineno, what, line) from None
        if len(vals) < n_min or (n_max is not None and len(vals) > n_max):
            raise self.fail(lineno, what, line)
        if not all(np.isfinite(vals)):
            raise self.fail(lineno, what, line)
        return lineno, line, vals


def _int_field(reader: _Reader, lineno: int, value: float, what: str, line: str,
               lo: int, hi: int) -> int:
    if value != int(value) or not lo <= int(value) <= hi:
        raise reader.fail(lineno, what, line)
    return int(value)


def parse_offsets(text: str, name: str = "<offsets>") -> OffsetsFile:
    """Parse the text of an offsets file (see the module docstring)."""
    r = _Reader(text, name)
    lineno, line1 = r.next("header line 1 'HH:MM:SS, DD/MM/YY, MEAS#, MACH, FILE, CLASS, 1MMYY'")
    f1 = [p.strip() for p in line1.split(",")]
    if len(f1) < 4:
        raise r.fail(lineno, "header line 1 with at least 4 comma-separated fields "
                     "'HH:MM:SS, DD/MM/YY, MEAS#, MACH, ...'", line1)
    try:
        mach = int(float(f1[3]))
    except (ValueError, OverflowError):  # inf, nan, 1e400
        raise r.fail(lineno, "a number for MACH (field 4 of header line 1; an integer, 1 "
                     "metric, 0 or -1 imperial)", line1) from None
    if abs(mach) > 10**6:
        raise r.fail(lineno, "a number for MACH (field 4 of header line 1; an integer, 1 "
                     "metric, 0 or -1 imperial)", line1)
    l2, _, v2 = r.numbers("header line 2: 4 numbers (SFFPs, SFFPp, FFPVs, FFPVp, or -99, ...)",
                          4, 4)
    _, _, v3 = r.numbers("header line 3: 4 numbers (SAFPs, SAFPp, FAPVs, FAPVp)", 4, 4)
    us = v2[0] == -99
    imperial = us or mach <= 0
    unit = FT100 if imperial else MM
    l4, line4, v4 = r.numbers("header line 4: 'NST, LOA, SFJ, SFBI' (4 numbers)", 4, 4)
    nst = _int_field(r, l4, v4[0], f"NST (number of stations) an integer 1..{MAX_STATIONS}",
                     line4, 1, MAX_STATIONS)
    stations: list[Station] = []
    x_prev = -np.inf
    # plausibility bound on every coordinate: a hull point lies within LOA of the file's axes
    loa_hdr = v4[1] * unit
    lim = loa_hdr if loa_hdr > 0 else 100.0
    lim_txt = f"LOA = {loa_hdr:.3f} m (header line 4)" if loa_hdr > 0 else "100 m"
    for k in range(nst):
        what = (f"station {k + 1} of {nst}: header 'X, NPT, SID, SCD[, sta#]' "
                "(4 or 5 numbers)")
        ls, lines_, vs = r.numbers(what, 4, 5)
        x = vs[0] * unit
        if vs[0] < 0:
            raise r.fail(ls, f"station {k + 1}: X >= 0 (stations from the stem aft)", lines_)
        if x < x_prev - 1e-9:
            raise r.fail(ls, f"station {k + 1}: X not less than the previous station's "
                         f"({x_prev / unit:g}); stations run from bow to stern", lines_)
        if x > 2.0 * lim:
            raise r.fail(ls, f"station {k + 1}: X at most twice {lim_txt}", lines_)
        x_prev = x
        npt = _int_field(r, ls, vs[1], f"station {k + 1}: NPT an integer 1..{MAX_POINTS}",
                         lines_, 1, MAX_POINTS)
        sid = _int_field(r, ls, vs[2], f"station {k + 1}: SID (side code) 1, 2 or 3",
                         lines_, 0, 3)
        scd = _int_field(r, ls, vs[3], f"station {k + 1}: SCD (station code) 0..4",
                         lines_, 0, 4)
        num = int(vs[4]) if len(vs) == 5 else k + 1
        z = np.empty(npt)
        y = np.empty(npt)
        c = np.zeros(npt, dtype=int)
        for j in range(npt):
            wp = f"station {k + 1} (line {ls}): point {j + 1} of {npt} 'Z, Y, PTC'"
            lp, linep, vp = r.numbers(wp, 2, 3)
            z[j] = vp[0] * unit
            y[j] = vp[1] * unit
            if abs(z[j]) > lim or abs(y[j]) > lim:
                raise r.fail(lp, f"{wp} with |Z| and |Y| at most {lim_txt}", linep)
            if len(vp) == 3:
                c[j] = _int_field(r, lp, vp[2], f"{wp}: PTC (point code) an integer 0..16",
                                  linep, 0, 16)
        stations.append(Station(x_m=x, side=sid, code=scd, z_m=z, y_m=y, ptc=c, number=num,
                                line=ls))
    double = None
    while r.i < len(r.lines):
        lineno, line = r.next("end of file")
        parts = [p for p in _fields(line) if p != ""]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise r.fail(lineno, "the end of the file or a double-rudder line of 8 numbers "
                         f"(NST = {nst} stations already read)", line) from None
        if len(vals) != 8 or double is not None:
            raise r.fail(lineno, "the end of the file or one double-rudder line of 8 numbers "
                         f"(NST = {nst} stations already read)", line)
        double = DoubleRudder(*(v * unit for v in vals[:7]), angle_deg=vals[7])
    if us:
        line2 = tuple(v2)
        line3 = tuple(v3)
    else:
        line2 = tuple(v * unit for v in v2)
        line3 = tuple(v * unit for v in v3)
    del l2
    return OffsetsFile(
        stations=tuple(stations), units="ft100" if imperial else "mm", us_variant=us,
        time=f1[0], date=f1[1] if len(f1) > 1 else "", measurer=f1[2] if len(f1) > 2 else "",
        machine=mach, file_name=f1[4] if len(f1) > 4 else "",
        class_name=f1[5] if len(f1) > 5 else "", age_date=f1[6] if len(f1) > 6 else "",
        line2=line2, line3=line3, loa_m=v4[1] * unit, sfj_m=v4[2] * unit, sfbi_m=v4[3] * unit,
        double_rudder=double, source=name,
    )


def check_hull(off: OffsetsFile, name: str | None = None) -> None:
    """Refuse a well-formed file that does not describe a hull (see the module docstring)."""
    name = name or off.source or "<offsets>"
    stations, loa_m = list(off.stations), off.loa_m

    def fail(st: Station | None, what: str) -> UserError:
        where = f":{st.line}" if st is not None and st.line else ""
        sta = f" (station {st.number} at X = {st.x_m:.3f} m)" if st is not None else ""
        return UserError(f"{name}{where}: {what}{sta}")

    if not LOA_RANGE_M[0] <= loa_m <= LOA_RANGE_M[1]:
        raise fail(None, f"LOA = {loa_m:.4g} m (header line 4, field 2): must be "
                   f"{LOA_RANGE_M[0]:g} to {LOA_RANGE_M[1]:g} m (metric files are in mm, "
                   "imperial in hundredths of feet)")
    xs = sorted({round(s.x_m, 6) for s in stations})
    if len(xs) < MIN_STATIONS:
        raise fail(None, f"{len(xs)} distinct station position(s): a hull needs at least "
                   f"{MIN_STATIONS} stations at different X")
    if xs[-1] - xs[0] < 0.3 * loa_m:
        raise fail(None, f"the stations span {xs[-1] - xs[0]:.3f} m, less than 30 % of LOA = "
                   f"{loa_m:.3f} m")
    for st in stations:
        if st.npt >= 2 and st.z_m[0] > st.z_m[-1]:
            raise fail(st, "points listed from the top down: list each station's points from "
                       "the keel (lowest Z) up to the sheer")
        poke = np.isin(st.ptc, list(POKE_CODES))
        bad = (st.y_m < POKE_Y_M) & ~poke
        if bad.any():
            j = int(np.argmax(bad))
            raise fail(st, f"point {j + 1}: Y = {st.y_m[j]:.3f} m: half-breadths are at least "
                       "0 (-0.3 ft at most at a measuring point; only poke-through points, "
                       "PTC 2 and 8-11, lie further inside)")
    ys = np.concatenate([s.y_m for s in stations])
    zs = np.concatenate([s.z_m for s in stations])
    if not (ys > 0).any():
        raise fail(None, "every half-breadth Y is 0 or negative: no hull")
    beam, depth = 2.0 * float(ys.max()), float(zs.max() - zs.min())
    if beam < 0.2 or depth < 0.1 or beam > 12.0:
        raise fail(None, f"the hull is {beam:.4g} m wide and {depth:.4g} m deep for LOA = "
                   f"{loa_m:.3f} m: check the units (metric files are in mm, MACH > 0; "
                   "imperial in hundredths of feet)")


def read_offsets(path: str | Path) -> OffsetsFile:
    """Read an offsets file; errors name the file and line."""
    p = Path(path)
    text = read_user_text(p, "offsets file", ".off", encoding="latin-1")
    off = parse_offsets(text, str(p))
    check_hull(off)
    return off


def format_offsets(off: OffsetsFile, units: str | None = None) -> str:
    """The text of ``off`` in the column layout of ORC Appendix A.2."""
    units = units or off.units
    u = MM if units == "mm" else FT100
    mach = off.machine if units == "mm" and off.machine > 0 else (1 if units == "mm" else 0)

    def q(v: float) -> float:
        return float(np.round(v / u))

    out = [f"{off.time:>9s},{off.date:>10s},{off.measurer:>5s},{mach:>4d},"
           f"{off.file_name[:7]:>7s},{off.class_name[:24]:>24s},{off.age_date:>5s}"]
    for vals in (off.line2, off.line3):
        vv = [q(v) for v in vals] if not off.us_variant else list(vals)
        out.append(f"{vv[0]:8.0f},{vv[1]:7.0f},{vv[2]:7.0f},{vv[3]:7.0f}")
    out.append(f"     {len(off.stations):3d},{q(off.loa_m):7.0f},{q(off.sfj_m):7.0f},"
               f"{q(off.sfbi_m):7.0f}")
    for k, s in enumerate(off.stations):
        out.append(f"{q(s.x_m):10.0f},{s.npt:3d},{s.side:3d},{s.code:3d},{k + 1:4d}")
        for z, y, c in zip(s.z_m, s.y_m, s.ptc, strict=True):
            out.append(f"{q(z):10.0f},{q(y):10.0f},{int(c):3d}")
    d = off.double_rudder
    if d is not None:
        vals = [d.y_offset_m, d.x_offset_m, d.span_m, d.chord_root_m, d.chord_tip_m,
                d.thickness_root_m, d.thickness_tip_m]
        out.append(",".join(f"{q(v):.0f}" for v in vals) + f",{d.angle_deg:.1f}")
    return "\n".join(out) + "\n"


def write_offsets(off: OffsetsFile, path: str | Path, units: str | None = None) -> Path:
    """Write ``off`` to ``path`` (atomic rename; the caller checks overwriting)."""
    from yachtsim.forces.files import write_atomic

    text = format_offsets(off, units)
    return write_atomic(path, lambda tmp: tmp.write_bytes(text.encode("latin-1")))


def with_stations(off: OffsetsFile, stations: list[Station]) -> OffsetsFile:
    return replace(off, stations=tuple(stations))
