"""The quick chart of a results table: figures against a parameter, or a histogram.

``x`` and one or more ``y``: one panel per ``y`` over a shared x axis, one line per value of
``by`` (lines where x is unique within a group, points otherwise, such as random draws).
``x`` alone: a histogram (the spread of a Monte Carlo figure). Failed variants and missing
values are left out and counted in the title. Column names may be shortened to any unique
prefix (``gph`` for ``gph_s_per_nm``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import write_atomic
from yachtsim.sim.sweep.results import Table


def resolve_column(t: Table, name: str, source: str) -> str:
    """The column ``name`` names: itself, else the one column it is a prefix of."""
    if name in t.columns:
        return name
    hits = [c for c in t.columns if c.startswith(name)]
    if len(hits) == 1:
        return hits[0]
    names = list(t.columns)
    shown = ", ".join(hits[:12] if hits else names[:30])
    more = "" if len(hits or names) <= (12 if hits else 30) else ", ..."
    what = "matches several columns" if hits else "no such column"
    raise UserError(f"{source}: {name!r}: {what}: {shown}{more}")


def _num(v: Any) -> float | None:
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, int | float) and math.isfinite(v):
        return float(v)
    return None


def plot_png(t: Table, path: Path, x: str, ys: list[str], by: str | None = None,
             title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [i for i, s in enumerate(t.columns.get("status", [])) if s == "ok"] \
        if "status" in t.columns else list(range(t.n_rows))
    left_out = t.n_rows - len(ok)
    panels = ys or [None]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7.5, 2.2 + 2.6 * len(panels)),
                             sharex=True, squeeze=False)
    for ax, y in zip(axes[:, 0], panels, strict=True):
        if y is None:
            vals = [v for v in (_num(t.columns[x][i]) for i in ok) if v is not None]
            if not vals:
                raise UserError(f"{x}: no numbers to plot")
            ax.hist(vals, bins=min(40, max(5, int(math.sqrt(len(vals))) * 2)),
                    color="tab:blue", alpha=0.8)
            ax.set_ylabel(f"variants (of {len(vals)})")
            med = float(np.median(vals))
            ax.axvline(med, color="k", lw=1, ls="--", label=f"median {med:.4g}")
            ax.legend(loc="best", fontsize=8)
            continue
        groups: dict[Any, list[tuple[float, float]]] = {}
        for i in ok:
            xv, yv = _num(t.columns[x][i]), _num(t.columns[y][i])
            if xv is None or yv is None:
                continue
            groups.setdefault(t.columns[by][i] if by else None, []).append((xv, yv))
        if not groups:
            raise UserError(f"{y} against {x}: no numbers to plot")
        for key, pts in groups.items():
            pts.sort()
            xs, vs = [p[0] for p in pts], [p[1] for p in pts]
            label = f"{by} = {key}" if by else None
            if len(set(xs)) == len(xs) and len(xs) > 1:
                ax.plot(xs, vs, marker="o", ms=4, label=label)
            else:
                ax.plot(xs, vs, ls="none", marker="o", ms=3, alpha=0.6, label=label)
        ax.set_ylabel(y)
        ax.grid(True, alpha=0.3)
        if by:
            ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel(x)
    note = f" ({left_out} failed variant(s) left out)" if left_out else ""
    fig.suptitle((title or "sweep") + note, fontsize=10)
    fig.tight_layout()

    def writer(tmp: Path) -> None:
        fig.savefig(tmp, dpi=110, format="png", metadata={"Software": None})

    try:
        return write_atomic(path, writer)
    finally:
        plt.close(fig)
