"""Residuary resistance, ORC VPP section 6.3: canoe body from the ORC RR surfaces (Fn, LVR, BTR)
with the Froude-dependent composite length (Table 6.1) and the upwind construction-material
length factor (Table 6.3); appendages per strip (6.3.3, figure 6.7).

The 2023 ORC VPP averages the surfaces 50:50 with a neural network (6.3.2) whose weights are
not published: this implementation uses the surfaces alone.

Data: ``forces/data/orc_rr_surfaces_fn_lvr_btr.csv`` (rows LVR, columns BTR, one block per Fn;
RR[N] = value * displacement[kg] * 9.81 / 1000) and
``forces/data/orc_appendage_rr_baseline_digitised.csv``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from yachtsim.forces import interp

DATA = Path(__file__).resolve().parent.parent / "data"

# ORC Table 6.1: fractions of RRLSM1, RRLSM4, RRLSM6 in the composite length L vs Fn
TABLE_6_1_FN = np.array([0.125, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7])
TABLE_6_1_W1 = np.array([1.0, 0.6, 0.3, 0.0, 0.0, 0.0, 0.15, 0.3, 0.3, 0.3])
TABLE_6_1_W4 = np.array([0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.85, 0.7, 0.7, 0.7])
TABLE_6_1_W6 = np.array([0.0, 0.4, 0.7, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0])

# ORC Table 6.3 (construction-material length factor, upwind only)
MATERIAL_LENGTH_FACTOR = {"carbon": 1.000, "light": 0.995, "cored": 0.990, "solid": 0.985,
                          "standard": 0.990, "heavy": 0.985}


@dataclass(frozen=True)
class RRSurfaces:
    """The ORC canoe-body RR surfaces: ``values[i_fn, i_lvr, i_btr]`` (N per tonne / 9.81)."""

    fn: np.ndarray  # (24,)
    lvr: np.ndarray  # (41,)
    btr: np.ndarray  # (41,)
    values: np.ndarray  # (24, 41, 41)


@functools.cache
def load_rr_surfaces(path: str | None = None) -> RRSurfaces:
    """Parse the ORC CSV: blocks headed ``"RRmult(lvr_i,btr_j)",Fn=,<fn>``, then a row of BTR
    labels, then one row per LVR (first cell the LVR label)."""
    p = Path(path) if path else DATA / "orc_rr_surfaces_fn_lvr_btr.csv"
    fns: list[float] = []
    blocks: list[list[list[float]]] = []
    lvrs: list[float] = []
    btr: list[float] | None = None
    cur: list[list[float]] | None = None
    cur_lvr: list[float] = []
    import csv

    for raw in csv.reader(p.read_text().splitlines()):
        cells = [c.strip() for c in raw]
        if not cells:
            continue
        if "Fn=" in cells:
            if cur is not None:
                blocks.append(cur)
                lvrs = cur_lvr
            fns.append(float(cells[cells.index("Fn=") + 1]))
            cur, cur_lvr = [], []
            continue
        if cur is None:
            continue
        if cells[0] == "":
            labels = [float(c) for c in cells[1:] if c != ""]
            if labels:
                btr = labels
            continue
        try:
            row = [float(c) for c in cells if c != ""]
        except ValueError:
            continue
        cur_lvr.append(row[0])
        cur.append(row[1:])
    if cur is not None:
        blocks.append(cur)
        lvrs = cur_lvr
    values = np.array(blocks, dtype=float)
    assert btr is not None
    return RRSurfaces(fn=np.array(fns), lvr=np.array(lvrs), btr=np.array(btr), values=values)


@functools.cache
def _btr_slopes(path: str | None = None) -> np.ndarray:
    """PCHIP slopes of the surfaces along BTR, (24, 41, 41) like ``values`` (built once)."""
    surf = load_rr_surfaces(path)
    return np.moveaxis(interp.pchip_slopes(surf.btr, np.moveaxis(surf.values, 2, 0)), 0, 2)


def _along(knots: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Interval index, position t in [0, 1] and interval length of ``x`` (clamped: ORC
    6.3.1, outside the surface the closest point is used)."""
    i, t = interp.locate(knots, x)
    return i, t, knots[i + 1] - knots[i]


def surface_blocks(surf: RRSurfaces, lvr: np.ndarray, btr: np.ndarray,
                   path: str | None = None) -> np.ndarray:
    """Every Fn block at (lvr, btr), (..., 24): PCHIP along BTR, then along LVR (a C1
    tensor-product interpolation; both clamped to the surface, ORC 6.3.1)."""
    lvr, btr = np.broadcast_arrays(np.asarray(lvr, float), np.asarray(btr, float))
    shape = lvr.shape
    lv, bt = lvr.ravel(), btr.ravel()
    v = surf.values
    d = _btr_slopes(path) if surf is load_rr_surfaces(path) else np.moveaxis(
        interp.pchip_slopes(surf.btr, np.moveaxis(v, 2, 0)), 0, 2)
    j, t, h = _along(surf.btr, bt)
    vb = interp.hermite_eval(v[:, :, j], v[:, :, j + 1], d[:, :, j] * h, d[:, :, j + 1] * h, t)
    # vb (24, 41, n): along LVR for each query's own column
    dl = interp.pchip_slopes(surf.lvr, np.moveaxis(vb, 1, 0))  # (41, 24, n)
    i, s, hl = _along(surf.lvr, lv)
    k = np.arange(lv.size)
    out = interp.hermite_eval(vb[:, i, k], vb[:, i + 1, k], dl[i, :, k].T * hl,
                              dl[i + 1, :, k].T * hl, s)  # (24, n)
    return out.T.reshape(shape + (surf.fn.size,))


def rr_surface_value(fn: np.ndarray, lvr: np.ndarray, btr: np.ndarray,
                     surf: RRSurfaces | None = None) -> np.ndarray:
    """RR per unit displacement (the CSV value) at (Fn, LVR, BTR), C1 in all three.

    LVR and BTR: :func:`surface_blocks` (PCHIP, clamped to the surface, ORC 6.3.1). Between
    Fn nodes: PCHIP through the 24 blocks plus (Fn 0, 0) (below Fn 0.125 the value goes to 0
    at Fn 0, shared/data/orc README). Above Fn 0.7: continued along the end tangent (ORC:
    "extrapolated"). The values at the table's own nodes are the CSV cells.
    """
    surf = surf or load_rr_surfaces()
    fn, lvr, btr = np.broadcast_arrays(np.asarray(fn, float), np.asarray(lvr, float),
                                       np.asarray(btr, float))
    shape = fn.shape
    fn = fn.ravel()
    blocks = surface_blocks(surf, lvr.ravel(), btr.ravel())  # (n, 24)
    nodes = np.concatenate([[0.0], surf.fn])
    vals = np.concatenate([np.zeros((fn.size, 1)), blocks], axis=1).T  # (25, n)
    d = interp.pchip_slopes(nodes, vals)  # (25, n)
    i, t, h = _along(nodes, fn)
    k = np.arange(fn.size)
    out = interp.hermite_eval(vals[i, k], vals[i + 1, k], d[i, k] * h, d[i + 1, k] * h, t)
    out = out + d[-1] * np.maximum(fn - nodes[-1], 0.0)
    out = np.where(fn <= 0.0, 0.0, out)
    return out.reshape(shape)


def composite_weights(fn: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ORC Table 6.1 fractions (RRLSM1, RRLSM4, RRLSM6) at Froude number ``fn``, linear in
    between as the doc's four phases (held below 0.125 and above 0.7). Reported only: the
    composite length itself is the C1 curve of :func:`composite_length`."""
    return (np.interp(fn, TABLE_6_1_FN, TABLE_6_1_W1), np.interp(fn, TABLE_6_1_FN, TABLE_6_1_W4),
            np.interp(fn, TABLE_6_1_FN, TABLE_6_1_W6))


def composite_length_curve(lsm1: float, lsm4: float, lsm6: float) -> interp.Cubic:
    """Composite length L (ORC 6.3.1, Table 6.1) as a C1 curve of Fn on LSM1: the lengths of
    the table's columns (its mixtures at Fn 0.125 ... 0.7), joined by PCHIP instead of the
    doc's straight lines, so that the RR curve has no slope break at the phase boundaries
    (a deviation from the doc's "linearly interpolated", docs/hydro.md). Held outside."""
    nodes = TABLE_6_1_W1 * lsm1 + TABLE_6_1_W4 * lsm4 + TABLE_6_1_W6 * lsm6
    return interp.pchip(TABLE_6_1_FN, nodes, "hold")


def composite_length(fn1: np.ndarray, lsm1: float, lsm4: float, lsm6: float) -> np.ndarray:
    """Composite length L of ORC 6.3.1 (Table 6.1) at Fn on LSM1 (C1, see
    :func:`composite_length_curve`)."""
    return composite_length_curve(lsm1, lsm4, lsm6)(fn1)


@functools.cache
def appendage_baseline() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ORC figure 6.7 (digitised): Fn, keel-strip and bulb RR per unit volume (x1000/(rho g))."""
    rows = [ln for ln in (DATA / "orc_appendage_rr_baseline_digitised.csv").read_text()
            .splitlines() if ln.strip() and not ln.startswith("#")]
    arr = np.array([[float(c) for c in r.split(",")] for r in rows])
    return arr[0], arr[1], arr[2]


@dataclass(frozen=True)
class AppendageRRElement:
    """One residuary element (keel strip or bulb): volume, depth of its centre below the
    static free surface, chord, and its bulb fraction (0 keel line, 1 bulb line)."""

    volume_m3: float
    depth_m: float
    chord_m: float
    bulb_fraction: float


def appendage_rr_weights(elements: list[AppendageRRElement], lsm1_m: float, rho: float,
                         g: float) -> tuple[float, float]:
    """Reduce the elements to two constants (kk, kb) so that
    ``Rr_app(Fn) = kk * keel_line(Fn) + kb * bulb_line(Fn)`` (ORC 6.3.3).

    Per element: volume x rho g / 1000 x depth attenuation x long-chord reduction.
    * Depth attenuation (ORC: "approximately linear"; the slope is not published): 1 at the
      standard depth (0.1 L keel strip, 0.2 L bulb), falling linearly to 0 at 0.4 L
      (assumption of this implementation, L = LSM1).
    * Long-chord reduction (ORC 6.3.3, 2011): 1 for c <= 0.05 LSM1, linear to 0 at 0.15 LSM1
      (applied to keel strips only).
    """
    kk = kb = 0.0
    for e in elements:
        base = e.volume_m3 * rho * g / 1000.0
        fk = max(0.0, (0.4 * lsm1_m - e.depth_m) / (0.3 * lsm1_m))
        fb = max(0.0, (0.4 * lsm1_m - e.depth_m) / (0.2 * lsm1_m))
        chord_red = float(np.clip((0.15 * lsm1_m - e.chord_m) / (0.10 * lsm1_m), 0.0, 1.0))
        kk += base * fk * chord_red * (1.0 - e.bulb_fraction)
        kb += base * fb * e.bulb_fraction
    return kk, kb


def bulb_fraction_from_chord_ratio(ratio: float) -> float:
    """ORC 6.3.3: bottom strip is a keel strip for chord ratio <= 1.0, a bulb for >= 1.5,
    linear interpolation in between."""
    return float(np.clip((ratio - 1.0) / 0.5, 0.0, 1.0))
