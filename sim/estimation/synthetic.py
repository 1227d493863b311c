"""A kinematic synthetic log with known truth, for testing the estimator and the replay.

The boat beats to windward in a steady true wind with tacks at given times (heading swung
through the wind over `tack_duration_s` with a smooth profile, speed dipping and recovering),
heel proportional to speed and to the tack side, leeway by the instrument model
lambda = K heel / u^2 and a constant current. Noise (one sigma) is added like the sensors
of the issue: GPS +-3 m, boat speed +-0.05 kn, AWA +-2 deg (and heading +-1 deg, AWS +-0.2 kn,
SOG +-0.1 kn, COG +-2 deg, heel +-1 deg).

`wind` here is the wind relative to the water (the sailor's "true wind"); with a current the
wind over the ground differs by the current vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.logs.imports.track import KN, Track
from yachtsim.sim.estimation.true_wind import wrap_pi

_D2R = math.pi / 180.0


@dataclass(frozen=True)
class SyntheticTruth:
    t_s: np.ndarray
    north_m: np.ndarray
    east_m: np.ndarray
    hdg_rad: np.ndarray
    yaw_rate_rps: np.ndarray
    u_mps: np.ndarray
    v_mps: np.ndarray
    heel_rad: np.ndarray
    beta_rad: np.ndarray
    current_n_mps: float
    current_e_mps: float
    tws_mps: float
    twd_rad: float
    twa_rad: np.ndarray
    tack_times_s: tuple[float, ...]


def kinematic_track(
    duration_s: float = 600.0,
    dt_s: float = 1.0,
    tws_kn: float = 12.0,
    twd_deg: float = 0.0,
    twa_deg: float = 42.0,
    speed_kn: float = 6.5,
    tack_times_s: tuple[float, ...] = (150.0, 300.0, 450.0),
    tack_duration_s: float = 8.0,
    current_n_kn: float = 0.6,
    current_e_kn: float = -0.4,
    heel_deg: float = 20.0,
    leeway_k: float = 10.0,
    noise: bool = True,
    seed: int = 1,
    origin: tuple[float, float] = (59.47, 24.80),
    sigma: dict[str, float] | None = None,
) -> tuple[Track, SyntheticTruth]:
    """(noisy Track, truth). Starts on starboard tack (TWA > 0)."""
    import pymap3d

    sg = {"gps_m": 3.0, "stw_kn": 0.05, "awa_deg": 2.0, "hdg_deg": 1.0, "aws_kn": 0.2,
          "sog_kn": 0.1, "cog_deg": 2.0, "heel_deg": 1.0}
    if sigma:
        sg.update(sigma)
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s + 1e-9, dt_s)
    twd = twd_deg * _D2R
    # side: +1 starboard, flips at each tack; TWA swings smoothly through 0
    twa = np.full(t.size, twa_deg * _D2R)
    spd = np.full(t.size, speed_kn * KN)
    side = 1.0
    for tt in tack_times_s:
        x = np.clip((t - (tt - tack_duration_s / 2)) / tack_duration_s, 0.0, 1.0)
        s = 0.5 - 0.5 * np.cos(np.pi * x)  # 0 -> 1 smoothly
        mask = t >= tt - tack_duration_s / 2
        twa[mask] = side * twa_deg * _D2R * (1.0 - 2.0 * s[mask])
        side = -side
        # speed loss: 35 % at the middle of the tack, recovering with a 20 s time constant
        dip = np.where(t < tt, np.exp(-((t - tt) / (tack_duration_s / 2)) ** 2),
                       np.exp(-(t - tt) / 20.0))
        spd *= 1.0 - 0.35 * dip
    hdg = np.mod(twd - twa, 2 * np.pi)
    r = np.gradient(np.unwrap(hdg), t)
    heel = -np.sign(twa) * heel_deg * _D2R * (spd / (speed_kn * KN)) ** 2 * np.minimum(
        np.abs(twa) / (twa_deg * _D2R), 1.0)
    u_kn = spd / KN
    beta = np.clip(_D2R * leeway_k * np.degrees(heel) / np.maximum(u_kn, 1.0) ** 2,
                   -12 * _D2R, 12 * _D2R)
    u = spd
    v = spd * np.tan(beta)
    cn, ce = current_n_kn * KN, current_e_kn * KN
    wn = u * np.cos(hdg) - v * np.sin(hdg)
    we = u * np.sin(hdg) + v * np.cos(hdg)
    vn, ve = wn + cn, we + ce
    north = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * np.diff(t))])
    east = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * np.diff(t))])
    # apparent wind: true wind (relative to water) plus the boat's water velocity (u, v),
    # read by a masthead instrument in the heeled mast plane (cross part x cos heel, ORC 7.2)
    tws = tws_kn * KN
    ax = tws * np.cos(twa) + u
    ay = (tws * np.sin(twa) + v) * np.cos(heel)
    aws, awa = np.hypot(ax, ay), wrap_pi(np.arctan2(ay, ax))

    def nz(scale: float) -> np.ndarray:
        return rng.normal(0.0, scale, t.size) if noise else np.zeros(t.size)

    n_m = north + nz(sg["gps_m"])
    e_m = east + nz(sg["gps_m"])
    lat, lon, _h = pymap3d.ned2geodetic(n_m, e_m, np.zeros_like(n_m), origin[0], origin[1], 0.0)
    sog = np.abs(np.hypot(vn, ve) + nz(sg["sog_kn"] * KN))
    cog = np.mod(np.arctan2(ve, vn) + nz(sg["cog_deg"] * _D2R), 2 * np.pi)
    track = Track(
        t_s=t, epoch_s=1.7e9, name="synthetic",
        lat_deg=np.asarray(lat), lon_deg=np.asarray(lon),
        sog_mps=sog, cog_rad=cog,
        hdg_rad=np.mod(hdg + nz(sg["hdg_deg"] * _D2R), 2 * np.pi),
        stw_mps=np.abs(u + nz(sg["stw_kn"] * KN)),
        awa_rad=wrap_pi(awa + nz(sg["awa_deg"] * _D2R)),
        aws_mps=np.abs(aws + nz(sg["aws_kn"] * KN)),
        twa_rad=np.full(t.size, np.nan), tws_mps=np.full(t.size, np.nan),
        twd_rad=np.full(t.size, np.nan),
        heel_rad=heel + nz(sg["heel_deg"] * _D2R),
        pitch_rad=np.full(t.size, np.nan), rudder_rad=np.full(t.size, np.nan),
    )
    truth = SyntheticTruth(
        t_s=t, north_m=north, east_m=east, hdg_rad=hdg, yaw_rate_rps=r, u_mps=u, v_mps=v,
        heel_rad=heel, beta_rad=beta, current_n_mps=cn, current_e_mps=ce, tws_mps=tws,
        twd_rad=twd, twa_rad=twa, tack_times_s=tuple(tack_times_s),
    )
    return track, truth


def simulated_track(
    boat: Any = None,
    duration_s: float = 180.0,
    tack_times_s: tuple[float, ...] = (90.0,),
    tws_kn: float = 12.0,
    twa_deg: float = 42.0,
    dt_s: float = 0.1,
    sample_s: float = 1.0,
    noise: bool = True,
    seed: int = 1,
    origin: tuple[float, float] = (59.47, 24.80),
) -> tuple[Track, dict[str, np.ndarray]]:
    """A log made by our own simulator (sim.api, autopilot on TWA, tacks as events), sampled
    every ``sample_s`` with the same sensor noise as `kinematic_track`. Returns (noisy Track,
    truth arrays from ``Simulation.observe()`` in SI/radians: t_s, north_m, east_m, hdg_rad,
    yaw_rate_rps, stw_mps, beta_rad, heel_rad, twa_rad, tws_mps, twd_rad)."""
    import pymap3d
    from yachtsim.forces.boat import load_boat
    from yachtsim.forces.wind import WindField
    from yachtsim.sim.api import BoatState, Simulation, steady_state
    from yachtsim.sim.manoeuvres import Event

    if boat is None:
        from yachtsim import scenarios
        boat = load_boat(Path(scenarios.__file__).parent / "boats" / "yd41.toml")
    wind = WindField(tws_ms=tws_kn * KN, twd_rad=0.0)
    init = BoatState.from_nav(speed_ms=3.0, heading_rad=-twa_deg * _D2R, heel_rad=-0.3,
                              crew=1.0)
    sim = Simulation.from_parts(boat, init, wind, controller="autopilot-twa",
                                target_deg=twa_deg, dt_s=dt_s)
    try:
        st, _info = steady_state(sim.dyn, sim.env, twa_deg * _D2R)
        sim.set_state(st)
    except Exception:  # noqa: BLE001 - a start from rest still gives a usable log
        pass
    for tt in tack_times_s:
        sim.events.append(Event(type="tack", t_s=np.array([tt]), params={}))
    every = max(1, int(round(sample_s / dt_s)))
    rows = []
    n_steps = int(round(duration_s / dt_s))
    for k in range(n_steps + 1):
        if k % every == 0:
            rows.append({key: float(np.asarray(v).reshape(-1)[0])
                         for key, v in sim.observe().items()})
        if k < n_steps:
            sim.step()
    g = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    truth = {
        "t_s": g["t_s"], "north_m": g["north_m"], "east_m": g["east_m"],
        "hdg_rad": np.radians(g["heading_deg"]), "yaw_rate_rps": np.radians(g["yaw_rate_deg_s"]),
        "stw_mps": g["speed_ms"], "beta_rad": np.radians(g["leeway_deg"]),
        "heel_rad": np.radians(g["heel_deg"]), "twa_rad": np.radians(g["twa_deg"]),
        "tws_mps": g["tws_kn"] * KN, "twd_rad": np.radians(g["twd_deg"]),
    }
    rng = np.random.default_rng(seed)
    t = truth["t_s"]

    def nz(scale: float) -> np.ndarray:
        return rng.normal(0.0, scale, t.size) if noise else np.zeros(t.size)

    n_m, e_m = g["north_m"] + nz(3.0), g["east_m"] + nz(3.0)
    lat, lon, _h = pymap3d.ned2geodetic(n_m, e_m, np.zeros_like(n_m), origin[0], origin[1], 0.0)
    track = Track(
        t_s=t - t[0], epoch_s=1.7e9, name="simulated",
        lat_deg=np.asarray(lat), lon_deg=np.asarray(lon),
        sog_mps=np.abs(g["sog_kn"] * KN + nz(0.1 * KN)),
        cog_rad=np.mod(np.radians(g["cog_deg"]) + nz(2.0 * _D2R), 2 * np.pi),
        hdg_rad=np.mod(truth["hdg_rad"] + nz(1.0 * _D2R), 2 * np.pi),
        stw_mps=np.abs(g["speed_ms"] + nz(0.05 * KN)),
        awa_rad=wrap_pi(np.radians(g["awa_deg"]) + nz(2.0 * _D2R)),
        aws_mps=np.abs(g["aws_kn"] * KN + nz(0.2 * KN)),
        twa_rad=np.full(t.size, np.nan), tws_mps=np.full(t.size, np.nan),
        twd_rad=np.full(t.size, np.nan),
        heel_rad=truth["heel_rad"] + nz(1.0 * _D2R),
        pitch_rad=np.radians(g["pitch_deg"]),
        rudder_rad=np.radians(g["rudder_deg"]) + nz(0.5 * _D2R),
    )
    return track, truth
