"""Start a live session from any instant of a recording (``yachtsim live --from LOG --at T``):
the paper's "stop the playback, start a simulation with the actual parameters as initial
conditions" (Binns 2008, section 6), on the replay developer's reading of a log.

The log is imported and smoothed exactly as ``yachtsim replay`` does (``logs.imports.import_log``,
``sim.estimation.estimate_state``); the initial state is ``sim.replay.initial_nav`` at ``T``
(speed through the water, heading, heel, drift angle, yaw and roll rates, position, rudder),
the wind is the recorded true wind from ``T`` on (``sim.replay.recorded_wind``: its smoothed
steps become persistent shifts), the geographic origin is the log's, and sim time 0 is the
recorded instant ``T`` (so NMEA times continue the recording's clock).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class ResumePoint:
    t_log_s: float  # the instant in the log (s from its start)
    epoch_s: float  # UTC of that instant
    origin_deg: tuple[float, float]
    state: Any  # BoatState
    wind: Any  # WindField from the instant on
    tws_ms: float
    notes: list[str] = field(default_factory=list)


def resume_point(path: str, at: str, *, mapping: str | None = None, fmt: str | None = None,
                 horizon_s: float = 6 * 3600.0) -> ResumePoint:
    """Read ``path`` and build the state at ``at`` (seconds from the log start or ISO-8601
    UTC). Raises ``logs.imports.ImportSetupError`` or ``sim.replay.ReplayError`` (both
    ValueErrors with a one-line message)."""
    from yachtsim.logs.imports import import_log
    from yachtsim.sim.estimation import estimate_state
    from yachtsim.sim.replay import (
        initial_nav,
        initial_state,
        make_wind_field,
        parse_time,
        recorded_wind,
    )

    track, _rep = import_log(path, fmt=fmt, mapping=mapping)
    t0 = parse_time(at, track)
    est = estimate_state(track)
    nav = initial_nav(est, t0, track)
    remaining = float(track.t_s[-1] - t0)
    tws0, twd0, shifts = recorded_wind(est, t0, max(remaining, 1.0))
    wind = make_wind_field(tws0, twd0, shifts, horizon_s)
    notes: list[str] = []
    state = initial_state(nav, notes, "the session")
    return ResumePoint(t_log_s=t0, epoch_s=float(track.epoch_s) + t0,
                       origin_deg=(float(est.origin_lat_deg), float(est.origin_lon_deg)),
                       state=state, wind=wind, tws_ms=float(tws0), notes=notes)


def apply_resume(setup: Any, rp: ResumePoint) -> None:
    """Put the scenario's simulation at the resume point (its boat, autopilot and trim
    settings are kept; the state, the wind and the trim table are the recording's)."""
    from yachtsim.sim.api import trim_table_for

    sim = setup.sim
    sim.env.wind = rp.wind
    if sim.trim_table is not None and setup.dyn.aero_model is not None and rp.tws_ms > 0.1:
        sim.trim_table = trim_table_for(setup.boat, rp.tws_ms)
    sim.set_state(rp.state, t_s=0.0)
    if not np.isfinite(sim.state.eta).all():
        raise ValueError("the recorded state at that instant is not complete")
