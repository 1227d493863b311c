"""Dotted parameter names: ``rig.p_m``, ``headsails[0].hlp_m``, ``manoeuvres[1].t_s``.

A name addresses one value in the parsed TOML of a boat or scenario file: table keys joined
by dots, list items by ``[i]``. :func:`set_value` writes a value into a copy of the parsed
file, making missing tables on the way (a field the base file leaves at its default), but
never list items (``headsails[2]`` needs a base file with three headsails).
"""

from __future__ import annotations

import copy
import re
from typing import Any

_KEY = r"[A-Za-z0-9_-]+"
_NAME_RE = re.compile(rf"^{_KEY}(\[\d+\])*(\.{_KEY}(\[\d+\])*)*$")
_PART_RE = re.compile(rf"({_KEY})|\[(\d+)\]")

Part = str | int


def parse_name(name: str) -> list[Part] | None:
    """The keys (str) and list indices (int) of a dotted name, or None if malformed."""
    if not _NAME_RE.match(name):
        return None
    return [m.group(1) if m.group(1) is not None else int(m.group(2))
            for m in _PART_RE.finditer(name)]


def set_value(data: dict[str, Any], parts: list[Part], value: Any) -> str | None:
    """Set ``value`` at ``parts`` in ``data`` (in place). Returns None, or what is wrong (the
    path does not lead to a table or list item of the base file)."""
    node: Any = data
    done = ""
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(part, int):
            if not isinstance(node, list):
                return f"{done} is not a list in the base file"
            if part >= len(node):
                return (f"the base file has {len(node)} item(s) in {done}"
                        + (f" ({done}[0] .. {done}[{len(node) - 1}])" if node else ""))
            if last:
                node[part] = copy.deepcopy(value)
                return None
            node = node[part]
            done = f"{done}[{part}]"
            continue
        if not isinstance(node, dict):
            return f"{done} is not a table in the base file"
        if last:
            node[part] = copy.deepcopy(value)
            return None
        nxt = parts[i + 1]
        if part not in node:
            if isinstance(nxt, int):
                return f"the base file has no {_join(done, part)} list"
            node[part] = {}
        node = node[part]
        done = _join(done, part)
    return None


def _join(done: str, key: str) -> str:
    return f"{done}.{key}" if done else key
