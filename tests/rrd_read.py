"""Reading .rrd recordings back in tests (rerun 0.41: rr.chunk.RrdReader)."""

from __future__ import annotations

from pathlib import Path


def chunks(path: Path) -> dict[str, list]:
    """The recording's chunks by entity path."""
    import rerun as rr

    store = rr.chunk.RrdReader(str(path)).stream().collect()
    out: dict[str, list] = {}
    for ch in store.stream():
        out.setdefault(ch.entity_path, []).append(ch)
    return out


def column(entity_chunks: list, name: str, static: bool = False) -> list:
    """Every row of component ``name`` ("Scalars:scalars") in an entity's temporal (or
    static) chunks, in file order."""
    vals: list = []
    for ch in entity_chunks:
        if ch.is_static != static:
            continue
        rb = ch.to_record_batch()
        if name in rb.schema.names:
            vals.extend(rb.column(rb.schema.names.index(name)).to_pylist())
    return vals
