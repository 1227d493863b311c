"""Load and validate boat files (TOML) into the frozen :class:`~forces.boat.model.Boat`.

The loader walks the dataclass fields of the model, so every field's unit and allowed range
(declared with :func:`forces.boat.spec.param`) is checked in one place. Every problem found
is reported, one line each, naming the file, the field (as a dotted TOML path), the value
and what is allowed; unknown keys are errors (with the closest allowed key suggested), so a
misspelled key is never silently ignored.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import reprlib
import types
import typing
import warnings
from pathlib import Path
from typing import Any

from yachtsim.forces.boat import model
from yachtsim.forces.errors import InputWarning, UserError
from yachtsim.forces.files import read_user_toml

_REPR = reprlib.Repr()  # keyword arguments only from Python 3.12
_REPR.maxlevel, _REPR.maxlist, _REPR.maxstring, _REPR.maxother = 2, 4, 40, 40


def shown_value(value: Any) -> str:
    """A value as an error message shows it: short, whatever its size or depth."""
    if isinstance(value, dict):
        return "{...}"
    if isinstance(value, float) or isinstance(value, bool):
        return repr(value)
    if isinstance(value, int) and abs(value) >= 10**18:
        return f"an integer of {len(str(abs(value)))} digits"
    shown = _REPR.repr(value)
    return shown if len(shown) <= 60 else shown[:57] + "..."

_HINTS: dict[type, dict[str, Any]] = {}


def _hints(cls: type) -> dict[str, Any]:
    if cls not in _HINTS:
        _HINTS[cls] = typing.get_type_hints(cls, vars(model))
    return _HINTS[cls]


def _strip_optional(tp: Any) -> tuple[Any, bool]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _type_name(tp: Any) -> str:
    if dataclasses.is_dataclass(tp):
        return "a table"
    if tp is bool:
        return "true or false"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        return "a string"
    return "a list"


class _Ctx:
    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[str] = []

    def error(self, path: str, value: Any, allowed: str) -> None:
        self.problems.append(f"{self.file}: {path} = {shown_value(value)}: {allowed}")


def _convert(ctx: _Ctx, path: str, value: Any, tp: Any, meta: dict[str, Any]) -> Any:
    tp, optional = _strip_optional(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            ctx.error(path, value, "must be a table")
            return None
        return _build(ctx, path, tp, value)
    origin = typing.get_origin(tp)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list):
            ctx.error(path, value, "must be a list")
            return None
        if len(args) == 2 and args[1] is Ellipsis:
            items = [_convert(ctx, f"{path}[{i}]", v, args[0], meta) for i, v in enumerate(value)]
        else:
            if len(value) != len(args):
                ctx.error(path, value, f"must be a list of {len(args)} values")
                return None
            items = [_convert(ctx, f"{path}[{i}]", v, a, meta)
                     for i, (v, a) in enumerate(zip(value, args, strict=True))]
        if any(item is None for item in items):
            return None
        return tuple(items)
    if tp is bool:
        if not isinstance(value, bool):
            ctx.error(path, value, "must be true or false")
            return None
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            ctx.error(path, value, "must be an integer")
            return None
        return _check_range(ctx, path, value, meta)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            ctx.error(path, value, "must be a number")
            return None
        try:
            number = float(value)
        except OverflowError:  # an integer beyond 1e308
            number = math.inf
        if not math.isfinite(number):
            ctx.error(path, value, "must be a finite number" + _range_text(meta, ", "))
            return None
        return _check_range(ctx, path, number, meta)
    if tp is str:
        if not isinstance(value, str):
            ctx.error(path, value, "must be a string")
            return None
        if len(value) > meta.get("max_len", 200):
            ctx.error(path, value, f"must be at most {meta.get('max_len', 200)} characters")
            return None
        if not all(c.isprintable() or c in "\n\t" for c in value):
            ctx.error(path, value, "must be printable text (no control characters)")
            return None
        choices = meta.get("choices")
        if choices and value not in choices:
            ctx.error(path, value, "allowed: " + ", ".join(repr(c) for c in choices))
            return None
        return value
    raise TypeError(f"unsupported field type {tp!r} at {path}")  # a model defect


def _range_text(meta: dict[str, Any], lead: str = "") -> str:
    """'between 2 and 40 m' (or 'greater than 0 m', 'at most 5 m'); '' without a range."""
    lo, hi = meta.get("min"), meta.get("max")
    unit = meta.get("unit") or ""
    u = f" {unit}" if unit and unit not in ("deg, m",) else ""
    if lo is not None and hi is not None:
        if meta.get("min_exclusive"):
            return f"{lead}greater than {lo:g} and at most {hi:g}{u}"
        return f"{lead}between {lo:g} and {hi:g}{u}"
    if lo is not None:
        return f"{lead}{'greater than' if meta.get('min_exclusive') else 'at least'} {lo:g}{u}"
    if hi is not None:
        return f"{lead}at most {hi:g}{u}"
    return ""


def _check_range(ctx: _Ctx, path: str, value: float, meta: dict[str, Any]) -> float | None:
    lo, hi = meta.get("min"), meta.get("max")
    low = lo is not None and (value <= lo if meta.get("min_exclusive") else value < lo)
    if low or (hi is not None and value > hi):
        ctx.error(path, value, "must be " + _range_text(meta))
        return None
    return value


def _build(ctx: _Ctx, prefix: str, cls: type, data: dict[str, Any]) -> Any:
    hints = _hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name != "source_file"}
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        path = f"{prefix}.{key}" if prefix else key
        if key not in fields:
            close = difflib.get_close_matches(key, list(fields), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            where = f"[{prefix}]" if prefix else "the top level"
            ctx.error(path, value, f"unknown key{hint}; allowed in {where}: "
                      + ", ".join(sorted(fields)))
            continue
        converted = _convert(ctx, path, value, hints[key], dict(fields[key].metadata))
        if converted is not None:
            kwargs[key] = converted
    missing = [
        name for name, f in fields.items()
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        and name not in kwargs and name not in data
    ]
    for name in missing:
        path = f"{prefix}.{name}" if prefix else name
        meta = fields[name].metadata
        unit = f" in {meta['unit']}" if meta.get("unit") else ""
        ctx.problems.append(
            f"{ctx.file}: {path} is missing: required ({meta.get('doc', name)}{unit})")
    if missing or any(k not in kwargs for k in data if k in fields):
        return None
    return cls(**kwargs)


def boat_from_dict(data: dict[str, Any], source: str = "<boat>") -> model.Boat:
    """Validate a parsed boat file and build the :class:`Boat` (raises :class:`UserError`)."""
    ctx = _Ctx(source)
    boat = _build(ctx, "", model.Boat, data)
    if boat is not None and not ctx.problems:  # cross checks only on a well-formed file
        from yachtsim.forces.boat.validate import cross_checks

        ctx.problems.extend(cross_checks(boat, source))
    if ctx.problems:
        raise UserError(*ctx.problems)
    assert boat is not None
    from yachtsim.forces.boat.validate import warnings_for

    for w in warnings_for(boat, source):
        warnings.warn(InputWarning(w), stacklevel=2)
    return dataclasses.replace(boat, source_file=source)


def load_boat(path: str | Path) -> model.Boat:
    """Read a boat TOML file. Errors: :class:`UserError`, one line per problem."""
    p = Path(path)
    return boat_from_dict(read_user_toml(p, "boat file"), str(p))


def boat_to_dict(boat: model.Boat) -> dict[str, Any]:
    """The inverse of :func:`boat_from_dict`: a plain dict (None fields left out)."""

    def conv(obj: Any) -> Any:
        if dataclasses.is_dataclass(obj):
            out = {}
            for f in dataclasses.fields(obj):
                if f.name == "source_file":
                    continue
                v = getattr(obj, f.name)
                if v is None:
                    continue
                out[f.name] = conv(v)
            return out
        if isinstance(obj, tuple):
            return [conv(v) for v in obj]
        return obj

    return conv(boat)


def dumps_toml(data: dict[str, Any]) -> str:
    """Write a plain dict (from :func:`boat_to_dict`) as TOML (tables and arrays of tables)."""

    def scalar(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int | float):
            return repr(v)
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        raise TypeError(v)

    lines: list[str] = []

    def table(prefix: str, d: dict[str, Any], header: str | None) -> None:
        simple = {k: v for k, v in d.items() if not _is_table(v)}
        if header is not None:
            lines.append("")
            lines.append(header)
        for k, v in simple.items():
            lines.append(f"{k} = {scalar(v)}")
        for k, v in d.items():
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                table(name, v, f"[{name}]")
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                for item in v:
                    table(name, item, f"[[{name}]]")

    table("", data, None)
    return "\n".join(lines).lstrip("\n") + "\n"


def _is_table(v: Any) -> bool:
    return isinstance(v, dict) or (isinstance(v, list) and bool(v)
                                   and all(isinstance(x, dict) for x in v))
