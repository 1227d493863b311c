"""A sweep's results: one row per variant, written to Parquet or CSV, and read back.

Columns: ``variant`` (the index), ``sample`` (the draw, for ``lhs`` / ``random`` designs),
the varied parameters (by their dotted names, in the sweep file's order; lists and tables as
JSON text), ``status`` (``ok`` or ``error``), ``error`` (the message of a failed variant),
``warnings`` (what the loaders and the task warned about for this variant), then the task's
figures (:mod:`.tasks`). Rows are sorted by variant index. Missing values
(a failed variant, a point that did not converge) are null in Parquet and empty in CSV.

The sweep file's text, its path, the task, the design and the software version go into the
file's metadata: Parquet key-value metadata (``yachtsim.*`` keys), CSV ``#`` comment lines
before the header. Nothing in either depends on the time or the machine, so identical inputs
give identical bytes. Floats are written in full (the shortest text that reads back to the
same number).

:func:`summary` describes random draws: per combination of the listed parameters and per
figure the count, mean, standard deviation and percentiles (for true/false figures the
fraction that is true).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import write_atomic, write_text_atomic

PERCENTILES = (5, 25, 50, 75, 95)
FORMATS = (".parquet", ".csv")


@dataclass
class Table:
    """Columns of equal length (Python scalars or None) plus text metadata."""

    columns: dict[str, list[Any]]
    meta: dict[str, str] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)  # column -> kind where not inferred

    @property
    def n_rows(self) -> int:
        return len(next(iter(self.columns.values()), []))

    def rows(self) -> list[dict[str, Any]]:
        names = list(self.columns)
        return [dict(zip(names, vals, strict=True))
                for vals in zip(*self.columns.values(), strict=True)]


def _cell(v: Any) -> Any:
    if isinstance(v, list | dict):
        return json.dumps(v, sort_keys=True)
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def assemble(spec: Any, variants: list[Any], outcomes: dict[int, dict[str, Any]],
             meta: dict[str, str]) -> Table:
    """The results table of a finished sweep (every variant has an outcome)."""
    sampled = spec.design in ("lhs", "random")
    cols: dict[str, list[Any]] = {"variant": []}
    if sampled:
        cols["sample"] = []
    for name in spec.parameter_names:
        cols[name] = []
    cols["status"] = []
    cols["error"] = []
    cols["warnings"] = []
    figures: dict[str, None] = {}
    ordered = sorted(variants, key=lambda v: v.index)
    for v in ordered:
        for k in outcomes[v.index].get("figures", {}):
            figures.setdefault(k, None)
    clash = [k for k in figures if k in cols]
    for k in clash:  # a figure never hides a parameter of the same name
        figures.pop(k)
        figures[f"result.{k}"] = None
    for k in figures:
        cols[k] = []
    for v in ordered:
        o = outcomes[v.index]
        cols["variant"].append(v.index)
        if sampled:
            cols["sample"].append(v.sample)
        for name in spec.parameter_names:
            cols[name].append(_cell(v.params[name]))
        cols["status"].append(o["status"])
        cols["error"].append(o.get("error"))
        said = list(v.warnings) + [w for w in o.get("warnings") or [] if w not in v.warnings]
        cols["warnings"].append("; ".join(said) or None)
        figs = o.get("figures", {})
        for k in figures:
            key = k[7:] if k.startswith("result.") and k[7:] in clash else k
            cols[k].append(_cell(figs.get(key)))
    return Table(cols, dict(meta), {"status": "str", "error": "str", "warnings": "str"})


# -------------------------------------------------------------------------- writing
def _kind(values: list[Any]) -> str:
    kinds = {type(v) for v in values if v is not None}
    if not kinds:
        return "float"
    if kinds == {bool}:
        return "bool"
    if kinds == {int}:
        return "int"
    if kinds <= {int, float}:
        return "float"
    return "str"


def _text(v: Any, kind: str) -> str:
    if v is None:
        return ""
    if kind == "bool":
        return "true" if v else "false"
    if kind == "float":
        return repr(float(v))
    return str(v)


def csv_text(t: Table) -> str:
    buf = io.StringIO()
    for k, v in t.meta.items():
        for i, line in enumerate(str(v).split("\n")):
            buf.write(f"# {k}: {line}\n" if i == 0 else f"#   {line}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(t.columns))
    kinds = [t.kinds.get(k) or _kind(vals) for k, vals in t.columns.items()]
    for row in zip(*t.columns.values(), strict=True):
        w.writerow([_text(v, k) for v, k in zip(row, kinds, strict=True)])
    return buf.getvalue()


def arrow_table(t: Table) -> Any:
    import pyarrow as pa

    types = {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(), "str": pa.string()}
    arrays, names = [], []
    for name, vals in t.columns.items():
        kind = t.kinds.get(name) or _kind(vals)
        if kind == "float":
            vals = [None if v is None else float(v) for v in vals]
        elif kind == "str":
            vals = [None if v is None else str(v) for v in vals]
        arrays.append(pa.array(vals, type=types[kind]))
        names.append(name)
    table = pa.Table.from_arrays(arrays, names=names)
    return table.replace_schema_metadata({f"yachtsim.{k}": str(v) for k, v in t.meta.items()})


def write_table(t: Table, path: Path) -> Path:
    """Write ``t`` to ``path`` (.parquet or .csv), to a temporary name then renamed."""
    if path.suffix.lower() == ".csv":
        return write_text_atomic(path, csv_text(t))

    def writer(tmp: Path) -> None:
        import pyarrow.parquet as pq

        pq.write_table(arrow_table(t), tmp, compression="zstd")

    return write_atomic(path, writer)


# -------------------------------------------------------------------------- reading
def read_table(path: str | Path) -> Table:
    """A results file written by :func:`write_table` (or any Parquet / CSV table)."""
    p = Path(path)
    if not p.is_file():
        raise UserError(f"{p}: no such results file")
    if p.suffix.lower() == ".parquet":
        try:
            import pyarrow.parquet as pq

            at = pq.read_table(p)
        except Exception as exc:  # noqa: BLE001 - any unreadable file is the user's mistake
            raise UserError(f"{p}: not a Parquet file ({type(exc).__name__})") from None
        meta = {k.decode()[9:]: v.decode() for k, v in (at.schema.metadata or {}).items()
                if k.startswith(b"yachtsim.")}
        return Table({n: at.column(n).to_pylist() for n in at.column_names}, meta)
    if p.suffix.lower() == ".csv":
        from yachtsim.forces.files import read_user_text

        text = read_user_text(p, "results file", ".csv", content="UTF-8 CSV")
        meta: dict[str, str] = {}
        key = None
        for ln in text.splitlines():
            if not ln.startswith("#"):
                break
            if ln.startswith("#   ") and key is not None:
                meta[key] += "\n" + ln[4:]
            elif ": " in ln:
                key, _, val = ln[2:].partition(": ")
                meta[key] = val
        lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
        rows = list(csv.reader(lines))
        if not rows:
            raise UserError(f"{p}: empty results file")
        head = rows[0]
        cols: dict[str, list[Any]] = {h: [] for h in head}
        for r in rows[1:]:
            for h, v in zip(head, r, strict=False):
                cols[h].append(_parse(v))
        return Table(cols, meta)
    raise UserError(f"{p}: results are .parquet or .csv files")


def _parse(v: str) -> Any:
    if v == "":
        return None
    if v in ("true", "false"):
        return v == "true"
    try:
        return int(v)
    except ValueError:
        pass
    try:
        return float(v)
    except ValueError:
        return v


# -------------------------------------------------------------------------- summary
def summary(t: Table, group_by: list[str], skip: set[str]) -> Table:
    """Statistics of every numeric or true/false figure of the ``ok`` rows, per combination
    of ``group_by`` columns (in their first-seen order)."""
    ok = [i for i, s in enumerate(t.columns["status"]) if s == "ok"]
    figures = [k for k, vals in t.columns.items() if k not in skip and k not in group_by
               and _kind(vals) in ("float", "int", "bool")]
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i in ok:
        groups.setdefault(tuple(t.columns[g][i] for g in group_by), []).append(i)
    cols: dict[str, list[Any]] = {g: [] for g in group_by}
    stats = ["n", "mean", "sd", "min", *[f"p{q}" for q in PERCENTILES], "max"]
    cols["figure"] = []
    for s in stats:
        cols[s] = []
    for key, idx in groups.items():
        for name in figures:
            vals = [t.columns[name][i] for i in idx if t.columns[name][i] is not None]
            for g, kv in zip(group_by, key, strict=True):
                cols[g].append(kv)
            cols["figure"].append(name)
            cols["n"].append(len(vals))
            if _kind(t.columns[name]) == "bool":
                row = {"mean": float(np.mean(vals)) if vals else None}
            elif vals:
                a = np.asarray(vals, dtype=float)
                row = {"mean": float(np.mean(a)), "sd": float(np.std(a, ddof=1))
                       if a.size > 1 else None, "min": float(a.min()), "max": float(a.max())}
                row.update({f"p{q}": float(v) for q, v in
                            zip(PERCENTILES, np.percentile(a, PERCENTILES), strict=True)})
            else:
                row = {}
            for s in stats[1:]:
                cols[s].append(row.get(s))
    return Table(cols, dict(t.meta))
