"""The environment of a run: the wind field of a scenario's ``[wind]`` section, and the
:class:`~yachtsim.sim.dynamics.Env` (wind, per-member TWS scale and TWD offset, current)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.forces.wind import WindField, WindShift
from yachtsim.sim.dynamics import Env

__all__ = ["make_env", "wind_from_section"]


def wind_from_section(sec: dict[str, Any], seed: int, horizon_s: float) -> WindField:
    shifts = tuple(WindShift(t_s=float(s.get("t_s", 0.0)),
                             dtwd_rad=float(s.get("dtwd_deg", 0.0)) * DEG,
                             dtws_ms=float(s.get("dtws_kn", 0.0)) * KNOT,
                             rise_s=float(s.get("rise_s", 10.0)))
                   for s in sec.get("shifts", []))
    return WindField(
        tws_ms=float(sec.get("tws_kn", 12.0)) * KNOT,
        twd_rad=float(sec.get("twd_deg", 0.0)) * DEG,
        ramp_ms_per_s=float(sec.get("ramp_kn_per_s", 0.0)) * KNOT,
        ramp_rad_per_s=float(sec.get("ramp_deg_per_s", 0.0)) * DEG,
        ramp_start_s=float(sec.get("ramp_start_s", 0.0)),
        ramp_end_s=float(sec.get("ramp_end_s", math.inf)),
        osc_amplitude_rad=float(sec.get("osc_amplitude_deg", 0.0)) * DEG,
        osc_period_s=float(sec.get("osc_period_s", 0.0)),
        osc_phase_rad=float(sec.get("osc_phase_deg", 0.0)) * DEG,
        shifts=shifts,
        gust_sigma_ms=float(sec.get("gust_sigma_kn", 0.0)) * KNOT,
        gust_dir_sigma_rad=float(sec.get("gust_dir_sigma_deg", 0.0)) * DEG,
        gust_tau_s=float(sec.get("gust_tau_s", 20.0)), seed=seed,
        horizon_s=max(horizon_s + 10.0, 60.0))


def make_env(wind: WindField | None, n: int = 1, current_kn: float = 0.0,
             current_toward_deg: float = 0.0, tws_scale=None, twd_offset_rad=None) -> Env:
    c = current_kn * KNOT
    cur = np.array([[c * math.cos(current_toward_deg * DEG), c * math.sin(current_toward_deg
                                                                        * DEG), 0.0]])
    return Env(wind=wind, n=n,
               tws_scale=np.ones(n) if tws_scale is None else np.asarray(tws_scale, float),
               twd_offset_rad=np.zeros(n) if twd_offset_rad is None
               else np.asarray(twd_offset_rad, float),
               current_ned_ms=np.repeat(cur, n, axis=0))
