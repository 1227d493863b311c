"""Target boat speeds and VMGs from a polar, as plain arrays (what "% of target" divides by).

`Targets.from_polar` takes the VPP's `Polar` (`vpp.polar_io.read_polar`: our JSON/CSV/.pol,
third-party tables, speed guides); the tables are interpolated bilinearly in (TWS, |TWA|),
the beat/run VMG linearly in TWS; outside the table's wind range the value is NaN (no
target is invented). A polar's TWA is the angle to the course through the water (ORC) or to
the heading; the estimate's TWA is to the heading (or to the COG when no compass): the
difference, the leeway, is within the polar's own accuracy and is not corrected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Targets:
    tws_kn: np.ndarray  # (n_tws,) increasing
    twa_deg: np.ndarray  # (n_twa,) increasing, 0..180
    speed_kn: np.ndarray  # (n_tws, n_twa), NaN = no value
    beat_vmg_kn: np.ndarray  # (n_tws,)
    run_vmg_kn: np.ndarray  # (n_tws,)
    beat_angle_deg: np.ndarray  # (n_tws,)
    run_angle_deg: np.ndarray
    source: str = ""

    @classmethod
    def from_polar(cls, polar, source: str = "") -> Targets:
        def vec(d: dict, key: str) -> np.ndarray:
            v = d.get(key)
            return np.full(polar.tws_kn.size, np.nan) if v is None else np.asarray(v, float)

        sp = np.where(np.asarray(polar.converged, bool), np.asarray(polar.speed_kn, float),
                      np.nan)
        return cls(tws_kn=np.asarray(polar.tws_kn, float), twa_deg=np.asarray(polar.twa_deg,
                                                                               float),
                   speed_kn=sp, beat_vmg_kn=vec(polar.beat, "vmg_kn"),
                   run_vmg_kn=np.abs(vec(polar.run, "vmg_kn")),
                   beat_angle_deg=vec(polar.beat, "angle_deg"),
                   run_angle_deg=vec(polar.run, "angle_deg"), source=source or polar.boat)

    def speed(self, tws_kn, twa_deg) -> np.ndarray:
        """Target boat speed (kn) at TWS (kn) and TWA (deg, either sign)."""
        tws = np.atleast_1d(np.asarray(tws_kn, float))
        twa = np.abs(np.atleast_1d(np.asarray(twa_deg, float)))
        tws, twa = np.broadcast_arrays(tws, twa)
        out = np.full(tws.shape, np.nan)
        T, A, S = self.tws_kn, self.twa_deg, self.speed_kn
        if T.size < 1 or A.size < 2:
            return out
        ok = np.isfinite(tws) & np.isfinite(twa) & (tws >= T[0]) & (tws <= T[-1]) & (
            twa >= A[0]) & (twa <= A[-1])
        if T.size == 1:
            ok &= np.isclose(tws, T[0])
        for k in np.flatnonzero(ok):
            i = int(np.clip(np.searchsorted(T, tws[k]) - 1, 0, max(T.size - 2, 0)))
            j = int(np.clip(np.searchsorted(A, twa[k]) - 1, 0, A.size - 2))
            fa = (twa[k] - A[j]) / (A[j + 1] - A[j])
            row = []
            for ii in ((i, i + 1) if T.size > 1 else (0, 0)):
                row.append(S[ii, j] * (1 - fa) + S[ii, j + 1] * fa)
            ft = 0.0 if T.size == 1 else (tws[k] - T[i]) / (T[i + 1] - T[i])
            out[k] = row[0] * (1 - ft) + row[1] * ft
        return out

    def vmg(self, tws_kn, upwind) -> np.ndarray:
        """Target VMG (kn, positive) upwind (beat) or downwind (run) at TWS."""
        tws = np.atleast_1d(np.asarray(tws_kn, float))
        up = np.broadcast_to(np.asarray(upwind, bool), tws.shape)
        out = np.full(tws.shape, np.nan)
        for arr, sel in ((self.beat_vmg_kn, up), (self.run_vmg_kn, ~up)):
            fin = np.isfinite(arr)
            if fin.sum() >= 1:
                T = self.tws_kn[fin]
                ok = sel & np.isfinite(tws) & (tws >= T[0]) & (tws <= T[-1])
                out[ok] = np.interp(tws[ok], T, arr[fin])
        return out


def pct(value: float, target: float) -> float:
    """value / target in per cent (NaN when either is missing or the target is not > 0)."""
    if not (math.isfinite(value) and math.isfinite(target)) or target <= 0:
        return math.nan
    return 100.0 * value / target
