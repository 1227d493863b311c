"""docs/boat.md documents every field of the boat model (its tables are generated)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from yachtsim.forces.boat.docs import TABLES, render

DOC = Path(__file__).resolve().parents[1] / "docs" / "boat.md"


def test_boat_md_is_current():
    text = DOC.read_text()
    assert text == render(text), "docs/boat.md is stale: run `python -m yachtsim.forces.boat.docs`"


def test_every_field_is_documented_with_a_unit_or_a_meaning():
    text = DOC.read_text()
    for cls, _key in TABLES:
        for f in dataclasses.fields(cls):
            if f.name == "source_file":
                continue
            assert f"| `{f.name}` |" in text, (cls.__name__, f.name)
            if f.metadata:
                assert f.metadata.get("doc"), (cls.__name__, f.name)
