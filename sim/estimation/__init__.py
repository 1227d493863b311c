"""State estimation of recorded logs (see docs/replay.md for why it lives in `sim`).

    from yachtsim.logs.imports import import_log
    from yachtsim.sim.estimation import estimate_state, detect_manoeuvres, detect_legs
    track, report = import_log("race.nmea")
    est = estimate_state(track)               # smoothed position, velocity, heading, yaw rate,
                                              # heel, leeway (drift angle), current, true wind
    mans = detect_manoeuvres(est)            # tacks, gybes, mark roundings, turns
    labels, window, notes = sample_labels(est)   # upwind/reach/downwind/motoring/pre/post
    legs = detect_legs(est, mans, labels=labels)
"""

from yachtsim.sim.estimation.kalman import (
    EstimatedState,
    EstimatorConfig,
    LeewayModel,
    estimate_state,
    smooth_cv,
    to_local_ned,
    with_constant_wind,
)
from yachtsim.sim.estimation.legs import (
    LEG_KINDS,
    Leg,
    RaceWindow,
    detect_legs,
    motoring_mask,
    race_window,
    sample_labels,
)
from yachtsim.sim.estimation.manoeuvres import (
    KINDS,
    Manoeuvre,
    circ_mean,
    count_kinds,
    detect_manoeuvres,
    detection_twa,
    smoothed_twd,
)
from yachtsim.sim.estimation.offsets import TimeOffset, detect_time_offsets, twd_scatter_deg
from yachtsim.sim.estimation.targets import Targets
from yachtsim.sim.estimation.true_wind import (
    SensorErrors,
    apparent_from_true,
    true_from_apparent,
    true_wind_errors,
)

__all__ = [
    "KINDS",
    "LEG_KINDS",
    "EstimatedState",
    "EstimatorConfig",
    "LeewayModel",
    "Leg",
    "Manoeuvre",
    "RaceWindow",
    "SensorErrors",
    "Targets",
    "TimeOffset",
    "apparent_from_true",
    "circ_mean",
    "count_kinds",
    "detect_legs",
    "detect_manoeuvres",
    "detect_time_offsets",
    "detection_twa",
    "motoring_mask",
    "race_window",
    "sample_labels",
    "estimate_state",
    "smooth_cv",
    "smoothed_twd",
    "to_local_ned",
    "true_from_apparent",
    "true_wind_errors",
    "twd_scatter_deg",
    "with_constant_wind",
]
