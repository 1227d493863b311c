"""Automatic sail trim: FLAT, RED/REEF and crew follow the VPP optimum for the apparent wind.

At scenario start the VPP solves its optimum trim at the scenario's TWS over a grid of TWA
(:func:`trim_table_from_vpp`); the table is re-indexed by the apparent wind angle of each
solution so that during a manoeuvre the trim follows the *apparent* wind the crew sees.
Without a VPP (or where it did not converge) the defaults are full power: FLAT 1, REEF 1, crew
fully to windward upwind (abs(AWA) < 90 deg), half out at 135 deg, centred dead downwind.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG

CREW_IN_AWA_RAD = 10.0 * DEG
"""Below this apparent wind angle (head to wind in a tack) the crew comes in to the centreline."""


@dataclass(frozen=True)
class TrimTable:
    awa_rad: NDArray  # increasing, magnitude 0..pi
    flat: NDArray
    reef: NDArray
    crew: NDArray  # windward fraction 0..1
    source: str = "default"

    def with_point(self, awa_rad: float, flat: float, reef: float, crew: float,
                   halfwidth_rad: float = 5.0 * DEG) -> TrimTable:
        """The table with the trim of a known steady state inserted at its AWA (neighbours
        closer than ``halfwidth_rad`` removed), so a boat started there stays in trim."""
        a = abs(float(awa_rad))
        keep = np.abs(self.awa_rad - a) >= halfwidth_rad
        aw = np.concatenate([self.awa_rad[keep], [a]])
        o = np.argsort(aw, kind="stable")
        return TrimTable(awa_rad=aw[o],
                         flat=np.concatenate([self.flat[keep], [flat]])[o],
                         reef=np.concatenate([self.reef[keep], [reef]])[o],
                         crew=np.concatenate([self.crew[keep], [crew]])[o],
                         source=self.source + "+initial")

    def at(self, awa: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        a = np.abs(awa)
        return (np.interp(a, self.awa_rad, self.flat), np.interp(a, self.awa_rad, self.reef),
                np.interp(a, self.awa_rad, self.crew))


def default_table() -> TrimTable:
    awa = np.array([0, 90, 135, 180]) * DEG
    return TrimTable(awa_rad=awa, flat=np.ones(4), reef=np.ones(4),
                     crew=np.array([1.0, 1.0, 0.5, 0.0]), source="default")


def trim_table_from_points(awa_rad, flat, reef, crew, source: str) -> TrimTable:
    a = np.abs(np.asarray(awa_rad, dtype=float))
    ok = np.isfinite(a) & np.isfinite(flat) & np.isfinite(reef) & np.isfinite(crew)
    if ok.sum() < 2:
        return default_table()
    o = np.argsort(a[ok])
    a = a[ok][o]
    f, r, c = (np.asarray(v, dtype=float)[ok][o] for v in (flat, reef, crew))
    # extend to 0 and pi with the end values, except the crew: it is on the centreline head
    # to wind (0 at AWA 0, back on the rail at CREW_IN_AWA_RAD), so in a tack it crosses
    # while the boat turns instead of staying on the old rail until the AWA changes sign
    # (a sportboat, whose stability is mostly crew, heeled 41 deg on the new tack before)
    a0 = [CREW_IN_AWA_RAD] if a[0] > CREW_IN_AWA_RAD else []
    a = np.concatenate([[0.0], a0, a, [np.pi]])
    f, r = (np.concatenate([[v[0]], [v[0]] * len(a0), v, [v[-1]]]) for v in (f, r))
    c = np.concatenate([[0.0], [c[0]] * len(a0), c, [c[-1]]])
    return TrimTable(awa_rad=a, flat=f, reef=r, crew=c, source=source)
