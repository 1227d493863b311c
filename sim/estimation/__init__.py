"""State estimation of recorded logs (see docs/replay.md for why it lives in `sim`).

    from yachtsim.logs.imports import import_log
    from yachtsim.sim.estimation import estimate_state, detect_manoeuvres, detect_legs
    track, report = import_log("race.nmea")
    est = estimate_state(track)               # smoothed position, velocity, heading, yaw rate,
                                              # heel, leeway (drift angle), current, true wind
    tacks = detect_manoeuvres(est)
"""

from yachtsim.sim.estimation.kalman import (
    EstimatedState,
    EstimatorConfig,
    estimate_state,
    smooth_cv,
    to_local_ned,
    with_constant_wind,
)
from yachtsim.sim.estimation.manoeuvres import (
    Leg,
    Manoeuvre,
    detect_legs,
    detect_manoeuvres,
    smoothed_twd,
)
from yachtsim.sim.estimation.true_wind import (
    SensorErrors,
    apparent_from_true,
    true_from_apparent,
    true_wind_errors,
)

__all__ = [
    "EstimatedState",
    "EstimatorConfig",
    "Leg",
    "Manoeuvre",
    "SensorErrors",
    "apparent_from_true",
    "detect_legs",
    "detect_manoeuvres",
    "estimate_state",
    "smooth_cv",
    "smoothed_twd",
    "to_local_ned",
    "true_from_apparent",
    "true_wind_errors",
    "with_constant_wind",
]
