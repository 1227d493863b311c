"""Automatic sail trim: FLAT, RED/REEF and crew follow the VPP optimum for the wind the crew
sees.

The table (:func:`trim_table_from_rows`, built by :func:`yachtsim.sim.api.trim_table_for`)
holds the VPP's ``balanced`` optimum trim of the sail set the boat carries, the model the
simulator integrates, on a grid of true wind speeds (rows) and of apparent wind angles (the
AWA of each solved TWA). The command is interpolated at the TWS at the boat (so the trim
follows gusts and a replayed wind) and at abs(AWA):

* the first point of every row is the optimum beat (the VMG optimum of the balanced model);
  closer to the wind the trim of the beat is HELD: a crew luffing through a tack does not
  power up the sails (the old table let the reef out from 0.70 to 1.0 in the luff of every
  tack, which made the 24.9 deg peak heel of the shipped tack an artefact);
* the crew comes in towards the centreline head to wind: 0 at AWA 0, back on the rail at
  :data:`CREW_IN_AWA_RAD` (it crosses during a tack while the boat turns), and only hikes
  while the sails are set and drawing (no sails or sheets released: no heeling moment to
  hike against);
* the scenario's initial steady state is inserted into the row of its TWS, so a run starts
  exactly on the table (the steady state and the table are the same model).

The commands then go through the actuators' crew-realistic rates (``sim/actuators.py``).
Without a VPP the defaults are full power: FLAT 1, REEF 1, crew fully to windward upwind
(abs(AWA) < 90 deg), half out at 135 deg, centred dead downwind.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.forces.jit import njit

CREW_IN_AWA_RAD = 10.0 * DEG
"""Below this apparent wind angle (head to wind in a tack) the crew comes in to the centreline."""


@dataclass(frozen=True)
class TrimRow:
    """The trim against abs(AWA) at one TWS: solved points only; outside them the end
    points are held (towards the wind: the beat's trim), and the crew comes in below
    :data:`CREW_IN_AWA_RAD`."""

    awa_rad: NDArray  # increasing, magnitude 0..pi
    flat: NDArray
    reef: NDArray
    crew: NDArray  # windward fraction 0..1

    def at(self, awa: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        a = np.abs(awa)
        crew = np.interp(a, self.awa_rad, self.crew) * np.minimum(a / CREW_IN_AWA_RAD, 1.0)
        return (np.interp(a, self.awa_rad, self.flat), np.interp(a, self.awa_rad, self.reef),
                crew)

    def with_point(self, awa_rad: float, flat: float, reef: float, crew: float,
                   halfwidth_rad: float = 5.0 * DEG) -> TrimRow:
        """The row with a known steady state's trim inserted at its AWA (neighbours closer
        than ``halfwidth_rad`` removed), so a boat started there stays in trim."""
        a = abs(float(awa_rad))
        keep = np.abs(self.awa_rad - a) >= halfwidth_rad
        aw = np.concatenate([self.awa_rad[keep], [a]])
        o = np.argsort(aw, kind="stable")
        return TrimRow(awa_rad=aw[o], flat=np.concatenate([self.flat[keep], [flat]])[o],
                       reef=np.concatenate([self.reef[keep], [reef]])[o],
                       crew=np.concatenate([self.crew[keep], [crew]])[o])


@dataclass(frozen=True)
class TrimTable:
    """Rows of :class:`TrimRow` at increasing TWS; linear in TWS between rows, the end rows
    held outside."""

    tws_ms: NDArray
    rows: tuple[TrimRow, ...]
    source: str = "default"
    notes: tuple[str, ...] = field(default_factory=tuple)
    tws_ref_ms: float | None = None  # the TWS it was built for (lookups without a TWS)

    def at(self, awa: NDArray, tws_ms: NDArray | float | None = None
           ) -> tuple[NDArray, NDArray, NDArray]:
        """(flat, reef, crew windward fraction) at the apparent wind angle ``awa`` (rad) and
        the true wind speed at the boat ``tws_ms`` (default: the TWS the table was built for,
        else the first row): :func:`trim1` for every element."""
        awa = np.asarray(awa, float)
        if tws_ms is None:
            tws_ms = self.tws_ref_ms
        if tws_ms is None:
            tws_ms = float(self.tws_ms[0])
        tws = np.broadcast_to(np.asarray(tws_ms, float), awa.shape)
        out = np.empty((awa.size, 3))
        tw, off, pts = self.arrays
        _trim_batch(tw, off, pts, np.ascontiguousarray(awa.reshape(-1)),
                    np.ascontiguousarray(tws.reshape(-1)), out)
        return tuple(out[:, j].reshape(awa.shape) for j in range(3))  # type: ignore

    @property
    def arrays(self) -> tuple[NDArray, NDArray, NDArray]:
        """(row TWS (R,), row offsets (R + 1,), points (P, 4): |AWA|, flat, reef, crew) for
        :func:`trim1`, built once."""
        cached = self.__dict__.get("_arrays")
        if cached is None:
            off = np.zeros(len(self.rows) + 1, dtype=np.int64)
            pts = []
            for i, r in enumerate(self.rows):
                pts.append(np.column_stack([r.awa_rad, r.flat, r.reef, r.crew]))
                off[i + 1] = off[i] + len(r.awa_rad)
            cached = (np.ascontiguousarray(self.tws_ms, dtype=float), off,
                      np.ascontiguousarray(np.concatenate(pts), dtype=float))
            object.__setattr__(self, "_arrays", cached)
        return cached

    @property
    def tws_list(self) -> list[float]:
        cached = self.__dict__.get("_tws_list")
        if cached is None:
            cached = [float(t) for t in self.tws_ms]
            object.__setattr__(self, "_tws_list", cached)
        return cached

    def with_point(self, tws_ms: float, awa_rad: float, flat: float, reef: float,
                   crew: float) -> TrimTable:
        """The table with a steady state's trim inserted in the row of its TWS (a row at
        that TWS must exist, :func:`sim.api.trim_table_for` adds it)."""
        i = int(np.argmin(np.abs(self.tws_ms - tws_ms)))
        rows = list(self.rows)
        rows[i] = rows[i].with_point(awa_rad, flat, reef, crew)
        return TrimTable(tws_ms=self.tws_ms, rows=tuple(rows), source=self.source + "+initial",
                         notes=self.notes, tws_ref_ms=tws_ms)


@njit
def _row1(pts: NDArray, lo: int, hi: int, a: float) -> tuple[float, float, float]:
    """One row at |AWA| ``a``: linear between its points, the end points held (np.interp);
    the crew comes in below :data:`CREW_IN_AWA_RAD`."""
    x = pts[lo:hi, 0]
    out = np.empty(3)
    for j in range(3):
        out[j] = np.interp(a, x, pts[lo:hi, j + 1])
    return out[0], out[1], out[2] * min(a / CREW_IN_AWA_RAD, 1.0)


@njit
def trim1(tws_rows: NDArray, off: NDArray, pts: NDArray, awa: float, tws: float
          ) -> tuple[float, float, float]:
    """(flat, reef, crew) of a :class:`TrimTable` (its :attr:`TrimTable.arrays`) at one
    apparent wind angle and true wind speed: the two rows around the TWS, linear between them
    (the end rows held outside). Compiled (``forces.jit``): the simulator's step calls it."""
    a = abs(awa)
    nr = tws_rows.shape[0]
    if nr == 1:
        return _row1(pts, off[0], off[1], a)
    k = np.searchsorted(tws_rows, tws) - 1
    k = min(max(k, 0), nr - 2)
    w = min(max((tws - tws_rows[k]) / (tws_rows[k + 1] - tws_rows[k]), 0.0), 1.0)
    f0, r0, c0 = _row1(pts, off[k], off[k + 1], a)
    f1, r1, c1 = _row1(pts, off[k + 1], off[k + 2], a)
    return f0 + (f1 - f0) * w, r0 + (r1 - r0) * w, c0 + (c1 - c0) * w


@njit
def _trim_batch(tw, off, pts, awa, tws, out):
    for i in range(awa.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = trim1(tw, off, pts, awa[i], tws[i])


def default_table() -> TrimTable:
    awa = np.array([CREW_IN_AWA_RAD / DEG, 90, 135, 180]) * DEG
    row = TrimRow(awa_rad=awa, flat=np.ones(4), reef=np.ones(4),
                  crew=np.array([1.0, 1.0, 0.5, 0.0]))
    return TrimTable(tws_ms=np.zeros(1), rows=(row,), source="default")


def trim_row_from_points(awa_rad, flat, reef, crew) -> TrimRow | None:
    """A row from solved points (NaN = not converged: dropped)."""
    a = np.abs(np.asarray(awa_rad, dtype=float))
    f, r, c = (np.asarray(v, dtype=float) for v in (flat, reef, crew))
    ok = np.isfinite(a) & np.isfinite(f) & np.isfinite(r) & np.isfinite(c)
    if ok.sum() < 2:
        return None
    o = np.argsort(a[ok], kind="stable")
    a, f, r, c = (v[ok][o] for v in (a, f, r, c))
    keep = np.concatenate([[True], np.diff(a) > 1e-6])
    return TrimRow(awa_rad=a[keep], flat=f[keep], reef=r[keep], crew=c[keep])


def trim_table_from_rows(tws_ms, rows: list[TrimRow | None], source: str,
                         tws_ref_ms: float | None = None) -> TrimTable:
    """The table from rows at ``tws_ms`` (rows that could not be solved are dropped);
    ``tws_ref_ms`` the TWS it is built for (the default of :meth:`TrimTable.at`)."""
    pairs = [(float(t), r) for t, r in zip(np.asarray(tws_ms, float), rows, strict=True)
             if r is not None]
    if not pairs:
        return default_table()
    pairs.sort(key=lambda p: p[0])
    return TrimTable(tws_ms=np.array([p[0] for p in pairs]), rows=tuple(p[1] for p in pairs),
                     source=source, tws_ref_ms=tws_ref_ms)


def trim_table_from_points(awa_rad, flat, reef, crew, source: str) -> TrimTable:
    """One-row table from solved points (kept for callers with a single TWS)."""
    row = trim_row_from_points(awa_rad, flat, reef, crew)
    return default_table() if row is None else TrimTable(tws_ms=np.zeros(1), rows=(row,),
                                                         source=source)
