"""Field metadata for the boat data model: unit, meaning and allowed range of every field.

Every dataclass field of the boat model is declared with :func:`param`, so the unit and the
allowed values live next to the field. The TOML loader (:mod:`forces.boat.load`) reads this
metadata to validate a file and to write error messages that name the field, the value and
what is allowed.
"""

from __future__ import annotations

import dataclasses
from typing import Any

_MISSING = dataclasses.MISSING


def param(
    doc: str,
    unit: str = "",
    default: Any = _MISSING,
    *,
    min: float | None = None,
    max: float | None = None,
    min_exclusive: bool = False,
    choices: tuple[str, ...] | None = None,
    max_len: int = 200,
    default_factory: Any = _MISSING,
) -> Any:
    """A dataclass field with its unit, meaning and allowed range.

    ``min``/``max`` bound numeric values (inclusive unless ``min_exclusive``); ``choices``
    lists the allowed strings; ``max_len`` caps the length of a string (printable text only).
    ``None`` as a default means "derived by the model" (the docstring of the field says how).
    """
    meta = {
        "doc": doc,
        "unit": unit,
        "min": min,
        "max": max,
        "min_exclusive": min_exclusive,
        "choices": choices,
        "max_len": max_len,
    }
    if default_factory is not _MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=meta)
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def describe(cls: type) -> list[tuple[str, str, str]]:
    """(name, unit, doc) for every field of a boat-model dataclass (for docs and --help)."""
    return [
        (f.name, f.metadata.get("unit", ""), f.metadata.get("doc", ""))
        for f in dataclasses.fields(cls)
    ]
