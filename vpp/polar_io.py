"""The one polar reader: every polar file the project writes, and third-party ones.

:func:`read_polar` returns a :class:`~yachtsim.vpp.polar.Polar` from

- our JSON (``yachtsim polar -o x.json``, or ``certificate --json``);
- our CSV (a ``twa_deg`` column, one column per TWS, then ``beat_*`` / ``run_*`` rows);
- a speed-guide CSV (one row per point with columns ``TWS``, ``TWA``, ``BTV`` and optionally
  ``VMG``, ``AWS``, ``AWA``, ``Heel``, ``Reef``, ``Flat``; names are case-insensitive);
- a ``.pol`` table as OpenCPN, qtVlm and Expedition read it: a header cell ``TWA\\TWS``
  (or ``TWA/TWS``, ``twa``) followed by the wind speeds, then one row per TWA; tab,
  semicolon, comma or blank separated; comment lines start with ``!`` or ``#``; an empty
  cell is a point with no value; the TWA 0 row is dropped;
- Expedition's polar rows (one row per TWS, then TWA / boat-speed pairs);
- targets (``yachtsim polar -o x.targets.txt``: a header ``TWS UpTWA UpBSP UpHeel UpAWA
  UpAWS DnTWA DnBSP DnHeel DnAWA DnAWS``, one row per TWS).

Speeds are knots and angles degrees, as in every one of those formats. When a file carries
no beat / run optimum, it is found on the table: boat speed is interpolated along TWA with
a shape-preserving cubic (PCHIP, which never overshoots the given points) and the VMG
maximum is searched at 0.1 deg steps between the first and the last given angle.
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import read_user_text
from yachtsim.vpp.polar import GRID_KEYS, Polar

Arr = NDArray[np.float64]

#: speed-guide column (lower case) -> Polar grid key
GUIDE_COLUMNS = {"btv": "speed_kn", "heel": "heel_deg", "aws": "aws_kn", "awa": "awa_deg",
                 "reef": "reef", "flat": "flat", "leeway": "leeway_deg"}


def read_polar(path: str | Path) -> Polar:
    """Read any polar file the project writes or a router uses (see the module text)."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        return Polar.load(p)
    text = read_user_text(p, "polar file", ".json, .csv, .pol or .txt")
    text = text.lstrip("\ufeff")
    lines = [ln for ln in text.splitlines() if ln.strip() and ln.lstrip()[:1] not in "!#"]
    if not lines:
        raise UserError(f"{p}: empty polar file (no table rows)")
    first = lines[0].strip()
    low = first.lower()
    if low.startswith("twa_deg"):
        return _our_csv(p, lines)
    cells = _split(first)
    names = [c.strip().lower() for c in cells]
    if "tws" in names and "twa" in names and "btv" in names:
        return _speed_guide(p, lines)
    if names[:1] == ["tws"] and "uptwa" in names and "dntwa" in names:
        return _targets(p, lines)
    if re.match(r"^\s*twa\s*([\\/]\s*tws)?\b", low) or low.startswith("twa"):
        return _table(p, lines)
    if all(_is_num(c) for c in cells) and len(cells) >= 3 and len(cells) % 2 == 1:
        return _expedition(p, lines)
    raise UserError(f"{p}: line 1: {first[:60]!r}: not a polar table (expected a header "
                    "'TWA\\TWS' with the wind speeds, our CSV 'twa_deg,...', a speed guide "
                    "with columns TWS, TWA, BTV, or Expedition rows 'TWS TWA BSP ...')")


def _split(line: str) -> list[str]:
    for sep in ("\t", ";", ","):
        if sep in line:
            return [c.strip() for c in line.split(sep)]
    return line.split()


def _is_num(s: str) -> bool:
    try:
        return math.isfinite(float(s))
    except ValueError:
        return False


def _num(p: Path, lineno: int, what: str, s: str, empty_ok: bool = True) -> float:
    s = s.strip()
    if s == "" or s.lower() in ("nc", "nan", "-", "null"):
        if empty_ok:
            return float("nan")
        raise UserError(f"{p}: line {lineno}: {what} is empty")
    try:
        v = float(s)
    except ValueError:
        raise UserError(f"{p}: line {lineno}: {what} = {s!r}: not a number") from None
    if not math.isfinite(v):
        raise UserError(f"{p}: line {lineno}: {what} = {s!r}: not a finite number")
    return v


def _check_axes(p: Path, tws: Arr, twa: Arr) -> None:
    if tws.size == 0 or np.any(tws <= 0) or np.any(tws > 100) or np.any(np.diff(tws) <= 0):
        raise UserError(f"{p}: wind speeds {tws.tolist()}: expected increasing values in "
                        "(0, 100] kn")
    if twa.size == 0 or np.any(twa <= 0) or np.any(twa > 180) or np.any(np.diff(twa) <= 0):
        raise UserError(f"{p}: wind angles {twa.tolist()}: expected increasing values in "
                        "(0, 180] deg (one row each)")


def _check_speeds(p: Path, speed: Arr) -> None:
    bad = speed[np.isfinite(speed) & ((speed < 0) | (speed > 100))]
    if bad.size:
        raise UserError(f"{p}: boat speed {bad[0]:g} kn: expected 0-100 kn")


def _table(p: Path, lines: list[str]) -> Polar:
    head = _split(lines[0])
    tws = np.array([_num(p, 1, f"wind speed {c!r}", c, empty_ok=False) for c in head[1:]
                    if c != ""])
    rows: dict[float, list[float]] = {}
    for k, ln in enumerate(lines[1:], start=2):
        cells = _split(ln)
        a = _num(p, k, "TWA", cells[0], empty_ok=False)
        vals = [_num(p, k, f"speed at TWS {tws[i]:g}", cells[i + 1]) if i + 1 < len(cells)
                else float("nan") for i in range(tws.size)]
        if len(cells) - 1 > tws.size and any(c != "" for c in cells[tws.size + 1:]):
            raise UserError(f"{p}: line {k}: {len(cells) - 1} speeds for {tws.size} wind "
                            "speeds in the header")
        if a == 0:
            continue
        if a in rows:
            raise UserError(f"{p}: line {k}: TWA {a:g} given twice")
        rows[a] = vals
    twa = np.array(sorted(rows))
    _check_axes(p, tws, twa)
    speed = np.array([rows[a] for a in twa]).T
    _check_speeds(p, speed)
    return polar_from_table(tws, twa, {"speed_kn": speed}, source=str(p))


def _our_csv(p: Path, lines: list[str]) -> Polar:
    reader = list(csv.reader(io.StringIO("\n".join(lines))))
    tws = np.array([_num(p, 1, f"wind speed {c!r}", c, empty_ok=False) for c in reader[0][1:]])
    grid_rows: dict[float, list[float]] = {}
    extra: dict[str, list[float]] = {}
    for k, cells in enumerate(reader[1:], start=2):
        if cells and re.fullmatch(r"(config|regime)_[a-z0-9_.]+", cells[0]):
            continue  # the run-configuration block (vpp.exports.config_block)
        if len(cells) != tws.size + 1:
            raise UserError(f"{p}: line {k}: {len(cells) - 1} values for {tws.size} wind "
                            "speeds in the header")
        vals = [_num(p, k, f"{cells[0]} at TWS {tws[i]:g}", c) for i, c in
                enumerate(cells[1:])]
        if _is_num(cells[0]):
            grid_rows[float(cells[0])] = vals
        elif re.fullmatch(r"(beat|run)_[a-z_]+", cells[0]):
            extra[cells[0]] = vals
        else:
            raise UserError(f"{p}: line {k}: row label {cells[0]!r}: expected a TWA or a "
                            "beat_/run_ row")
    twa = np.array(sorted(grid_rows))
    _check_axes(p, tws, twa)
    speed = np.array([grid_rows[a] for a in twa]).T
    _check_speeds(p, speed)
    beat = {k[5:]: np.array(v) for k, v in extra.items() if k.startswith("beat_")}
    run = {k[4:]: np.array(v) for k, v in extra.items() if k.startswith("run_")}
    return polar_from_table(tws, twa, {"speed_kn": speed}, beat=beat or None, run=run or None,
                            source=str(p))


def _speed_guide(p: Path, lines: list[str]) -> Polar:
    sep = "\t" if "\t" in lines[0] else (";" if ";" in lines[0] else ",")
    reader = list(csv.reader(io.StringIO("\n".join(lines)), delimiter=sep))
    names = [c.strip().lower() for c in reader[0]]
    pts: dict[tuple[float, float], dict[str, float]] = {}
    for k, cells in enumerate(reader[1:], start=2):
        if len(cells) < len(names):
            cells = cells + [""] * (len(names) - len(cells))
        row = {n: _num(p, k, n.upper(), c) for n, c in zip(names, cells, strict=False)
               if n in GUIDE_COLUMNS or n in ("tws", "twa")}
        if not (math.isfinite(row["tws"]) and math.isfinite(row["twa"])):
            raise UserError(f"{p}: line {k}: TWS and TWA are required on every row")
        twa = abs(row["twa"])
        pts[(row["tws"], twa)] = row
    tws = np.array(sorted({k[0] for k in pts}))
    twa = np.array(sorted({k[1] for k in pts}))
    _check_axes(p, tws, twa)
    grid = {}
    for col, key in GUIDE_COLUMNS.items():
        if col in names:
            g = np.full((tws.size, twa.size), np.nan)
            for (s, a), row in pts.items():
                g[np.searchsorted(tws, s), np.searchsorted(twa, a)] = row[col]
            grid[key] = np.abs(g) if key in ("awa_deg", "heel_deg") else g
    _check_speeds(p, grid["speed_kn"])
    return polar_from_table(tws, twa, grid, source=str(p))


def _expedition(p: Path, lines: list[str]) -> Polar:
    data: dict[float, dict[float, float]] = {}
    for k, ln in enumerate(lines, start=1):
        cells = [c for c in _split(ln) if c != ""]
        if len(cells) % 2 != 1:
            raise UserError(f"{p}: line {k}: expected TWS then TWA / boat-speed pairs")
        t = _num(p, k, "TWS", cells[0], empty_ok=False)
        row = data.setdefault(t, {})
        for j in range(1, len(cells), 2):
            a = _num(p, k, "TWA", cells[j], empty_ok=False)
            if a != 0:
                row[a] = _num(p, k, f"speed at TWA {a:g}", cells[j + 1], empty_ok=False)
    tws = np.array(sorted(data))
    twa = np.array(sorted({a for r in data.values() for a in r}))
    _check_axes(p, tws, twa)
    speed = np.array([[data[t].get(a, np.nan) for a in twa] for t in tws])
    _check_speeds(p, speed)
    return polar_from_table(tws, twa, {"speed_kn": speed}, source=str(p))


def _targets(p: Path, lines: list[str]) -> Polar:
    """Expedition-style targets (``yachtsim polar -o x.targets.txt``): a row per TWS with
    UpTWA, UpBSP, ... DnAWS. The grid holds each TWS's two targets (NaN elsewhere)."""
    names = [c.strip().lower() for c in _split(lines[0])]
    rows: dict[float, dict[str, float]] = {}
    for k, ln in enumerate(lines[1:], start=2):
        cells = _split(ln)
        if len(cells) != len(names):
            raise UserError(f"{p}: line {k}: {len(cells)} values for {len(names)} columns")
        row = {n: _num(p, k, n, c) for n, c in zip(names, cells, strict=True)}
        if not math.isfinite(row["tws"]):
            raise UserError(f"{p}: line {k}: TWS is required on every row")
        rows[row["tws"]] = row
    tws = np.array(sorted(rows))
    angles = sorted({abs(r[c]) for r in rows.values() for c in ("uptwa", "dntwa")
                     if math.isfinite(r.get(c, np.nan))})
    twa = np.array(angles)
    _check_axes(p, tws, twa)
    grid = {k: np.full((tws.size, twa.size), np.nan) for k in ("speed_kn", "heel_deg",
                                                                "awa_deg", "aws_kn")}
    side: dict[str, dict[str, Arr]] = {"up": {}, "dn": {}}
    for key, col in (("angle_deg", "twa"), ("speed_kn", "bsp"), ("heel_deg", "heel"),
                     ("awa_deg", "awa"), ("aws_kn", "aws")):
        for s in ("up", "dn"):
            side[s][key] = np.array([abs(rows[t].get(s + col, np.nan)) for t in tws])
    for i in range(tws.size):
        for s in ("up", "dn"):
            a = side[s]["angle_deg"][i]
            if math.isfinite(a):
                j = int(np.searchsorted(twa, a))
                for key in grid:
                    src = side[s]["speed_kn" if key == "speed_kn" else key]
                    grid[key][i, j] = src[i]
    _check_speeds(p, grid["speed_kn"])
    beat, run = dict(side["up"]), dict(side["dn"])
    return polar_from_table(tws, twa, grid, beat=beat, run=run, source=str(p))


def vmg_optima(twa_deg: Arr, speed_kn: Arr) -> tuple[Arr, Arr, Arr, Arr]:
    """Beat and run optimum per TWS row of ``speed_kn`` (n_tws, n_twa), found on a PCHIP
    interpolation along TWA at 0.1 deg steps within the given angles: returns
    (beat_angle_deg, beat_speed_kn, run_angle_deg, run_speed_kn), NaN where a row has fewer
    than two values on that side."""
    from scipy.interpolate import PchipInterpolator

    n = speed_kn.shape[0]
    out = [np.full(n, np.nan) for _ in range(4)]
    for i in range(n):
        ok = np.isfinite(speed_kn[i])
        if ok.sum() < 2:
            continue
        a, s = twa_deg[ok], speed_kn[i, ok]
        fine = np.arange(a[0], a[-1] + 1e-9, 0.1)
        sf = PchipInterpolator(a, s)(fine)
        vmg = sf * np.cos(np.radians(fine))
        up, dn = fine < 90, fine > 90
        if up.sum() >= 2 and (a < 90).any():
            j = int(np.argmax(np.where(up, vmg, -np.inf)))
            out[0][i], out[1][i] = fine[j], sf[j]
        if dn.sum() >= 2 and (a > 90).any():
            j = int(np.argmax(np.where(dn, -vmg, -np.inf)))
            out[2][i], out[3][i] = fine[j], sf[j]
    return out[0], out[1], out[2], out[3]


def polar_from_table(tws_kn: Arr, twa_deg: Arr, grid: dict[str, Arr], *,
                     beat: dict[str, Arr] | None = None, run: dict[str, Arr] | None = None,
                     boat: str = "", mode: str = "table", source: str = "") -> Polar:
    """A :class:`Polar` from plain tables (NaN = no value). Beat / run optima not given are
    found on the table (:func:`vmg_optima`)."""
    tws = np.asarray(tws_kn, dtype=float)
    twa = np.asarray(twa_deg, dtype=float)
    grid = {k: np.asarray(v, dtype=float) for k, v in grid.items() if k in GRID_KEYS}
    speed = grid["speed_kn"]
    conv = np.isfinite(speed)
    nt, na = speed.shape
    if beat is None or run is None:
        ba, bs, ra, rs = vmg_optima(twa, speed)
        if beat is None:
            beat = {"angle_deg": ba, "speed_kn": bs, "vmg_kn": bs * np.cos(np.radians(ba))}
        if run is None:
            run = {"angle_deg": ra, "speed_kn": rs, "vmg_kn": -rs * np.cos(np.radians(ra))}
    for d in (beat, run):
        if "vmg_kn" not in d and "speed_kn" in d and "angle_deg" in d:
            d["vmg_kn"] = np.abs(d["speed_kn"] * np.cos(np.radians(d["angle_deg"])))
    bc = np.isfinite(beat.get("vmg_kn", np.full(nt, np.nan))) & np.isfinite(
        beat.get("angle_deg", np.full(nt, np.nan)))
    rc = np.isfinite(run.get("vmg_kn", np.full(nt, np.nan))) & np.isfinite(
        run.get("angle_deg", np.full(nt, np.nan)))
    return Polar(tws_kn=tws, twa_deg=twa, grid=grid, converged=conv,
                 sail=[[None] * na for _ in range(nt)],
                 status=[["converged" if c else "no_value" for c in row] for row in conv],
                 iterations=np.zeros((nt, na), dtype=np.int64), beat=beat, run=run,
                 beat_converged=bc, run_converged=rc, beat_sail=[None] * nt,
                 run_sail=[None] * nt, boat=boat or Path(source).stem, mode=mode,
                 meta={"source": source} if source else {})

