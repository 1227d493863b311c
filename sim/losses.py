"""Distance and time lost in a manoeuvre: one definition for ``yachtsim run`` and replay.

The loss is measured along a reference direction, the wind axis (towards the wind upwind,
away from it downwind), against sailing on at the entry state's velocity made good along
that axis (VMG): with entry at ``t0`` and the end of the window at ``t1``,

    lost = rate * (t1 - t0) - (r(t1) - r(t0)) . d

where ``r`` is the position (north, east), ``d`` the unit vector of the reference direction
and ``rate`` the entry VMG along it. Time lost is ``lost / rate``; boat lengths use LOA.
On a reach (the entry course more than 80 deg off the wind axis) the wind axis says little,
and the direction is the entry course and the rate the entry speed over ground.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: a course further than this from the wind axis is a reach: losses are along the course
REACH_LIMIT_RAD = np.radians(80.0)


def reference_direction(twd_rad: ArrayLike, twa_rad: ArrayLike,
                        course_rad: ArrayLike) -> NDArray:
    """Direction (rad from north) along which a loss is measured, given the true wind
    direction (where it blows from), the entry TWA (signed) and the entry course."""
    twd = np.asarray(twd_rad, dtype=float)
    twa = np.abs(np.asarray(twa_rad, dtype=float))
    upwind = twa < np.pi / 2
    near_axis = (twa < REACH_LIMIT_RAD) | (twa > np.pi - REACH_LIMIT_RAD)
    axis = np.where(upwind, twd, twd + np.pi)
    return np.where(near_axis, axis, np.asarray(course_rad, dtype=float))


def distance_lost(north_m: ArrayLike, east_m: ArrayLike, t_s: ArrayLike, i0: ArrayLike,
                  i1: ArrayLike, direction_rad: ArrayLike, rate_ms: ArrayLike,
                  loa_m: float) -> dict[str, NDArray]:
    """Distance lost between samples ``i0`` (entry) and ``i1`` (end) of a track.

    ``north_m``/``east_m`` are (n_samples,) or (n_samples, n_boats); ``t_s`` (n_samples,);
    ``i0``, ``i1``, ``direction_rad`` and ``rate_ms`` scalars or (n_boats,). Returns
    ``distance_lost_m``, ``distance_lost_boat_lengths``, ``time_lost_s`` (NaN when the rate
    is not positive) and ``progress_m`` (made along the direction)."""
    n = np.asarray(north_m, dtype=float)
    e = np.asarray(east_m, dtype=float)
    t = np.asarray(t_s, dtype=float)
    i0 = np.asarray(i0)
    i1 = np.asarray(i1)
    if n.ndim == 1:
        n0, n1, e0, e1 = n[i0], n[i1], e[i0], e[i1]
    else:
        cols = np.arange(n.shape[1])
        n0, n1, e0, e1 = n[i0, cols], n[i1, cols], e[i0, cols], e[i1, cols]
    d = np.asarray(direction_rad, dtype=float)
    rate = np.asarray(rate_ms, dtype=float)
    progress = (n1 - n0) * np.cos(d) + (e1 - e0) * np.sin(d)
    lost = rate * (t[i1] - t[i0]) - progress
    with np.errstate(divide="ignore", invalid="ignore"):
        time_lost = np.where(rate > 0, lost / np.where(rate > 0, rate, 1.0), np.nan)
    return {"distance_lost_m": lost, "distance_lost_boat_lengths": lost / loa_m,
            "time_lost_s": time_lost, "progress_m": progress}
