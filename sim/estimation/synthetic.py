"""A kinematic synthetic log with known truth, for testing the estimator and the replay.

The boat beats to windward in a steady true wind with tacks at given times (heading swung
through the wind over `tack_duration_s` with a smooth profile, speed dipping and recovering;
with ``twa_deg`` above 90 it runs and gybes, the stern swung through the wind),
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


#: one-sigma sensor noise of the synthetic logs (the issue's / the paper's figures)
SENSOR_SIGMA = {"gps_m": 3.0, "stw_kn": 0.05, "awa_deg": 2.0, "hdg_deg": 1.0, "aws_kn": 0.2,
                "sog_kn": 0.1, "cog_deg": 2.0, "heel_deg": 1.0}


def _instrumented_log(t, hdg, twa, u, v, heel, tws, cn, ce, noise, rng, origin, sg, name,
                      engine_rpm=None):
    """The Track a boat moving so logs (water velocity (u, v) in body axes, a current
    (cn, ce), a true wind TWS at TWA), with its instruments' noise, and the true positions:
    positions by the trapezoid rule; the masthead apparent wind of the wind relative to the
    water and the boat's water velocity in the heeled mast plane (cross part x cos heel,
    ORC 7.2). Returns (track, north_m, east_m)."""
    import pymap3d

    vn = u * np.cos(hdg) - v * np.sin(hdg) + cn
    ve = u * np.sin(hdg) + v * np.cos(hdg) + ce
    north = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * np.diff(t))])
    east = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * np.diff(t))])
    ax = tws * np.cos(twa) + u
    ay = (tws * np.sin(twa) + v) * np.cos(heel)
    aws, awa = np.hypot(ax, ay), wrap_pi(np.arctan2(ay, ax))

    def nz(scale: float) -> np.ndarray:
        return rng.normal(0.0, scale, t.size) if noise else np.zeros(t.size)

    n_m, e_m = north + nz(sg["gps_m"]), east + nz(sg["gps_m"])
    lat, lon, _h = pymap3d.ned2geodetic(n_m, e_m, np.zeros_like(n_m), origin[0], origin[1], 0.0)
    nan = np.full(t.size, np.nan)
    track = Track(
        t_s=t, epoch_s=1.7e9, name=name, lat_deg=np.asarray(lat), lon_deg=np.asarray(lon),
        sog_mps=np.abs(np.hypot(vn, ve) + nz(sg["sog_kn"] * KN)),
        cog_rad=np.mod(np.arctan2(ve, vn) + nz(sg["cog_deg"] * _D2R), 2 * np.pi),
        hdg_rad=np.mod(hdg + nz(sg["hdg_deg"] * _D2R), 2 * np.pi),
        stw_mps=np.abs(u + nz(sg["stw_kn"] * KN)),
        awa_rad=wrap_pi(awa + nz(sg["awa_deg"] * _D2R)),
        aws_mps=np.abs(aws + nz(sg["aws_kn"] * KN)),
        twa_rad=nan, tws_mps=nan.copy(), twd_rad=nan.copy(),
        heel_rad=heel + nz(sg["heel_deg"] * _D2R), pitch_rad=nan.copy(),
        rudder_rad=nan.copy(), engine_rpm=engine_rpm,
    )
    return track, north, east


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
    sg = dict(SENSOR_SIGMA)
    if sigma:
        sg.update(sigma)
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
        if twa_deg <= 90.0:  # a tack: through head to wind
            twa[mask] = side * twa_deg * _D2R * (1.0 - 2.0 * s[mask])
        else:  # a gybe: through dead downwind
            twa[mask] = wrap_pi(side * (twa_deg + (360.0 - 2.0 * twa_deg) * s[mask]) * _D2R)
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
    u, v = spd, spd * np.tan(beta)
    cn, ce = current_n_kn * KN, current_e_kn * KN
    track, north, east = _instrumented_log(t, hdg, twa, u, v, heel, tws_kn * KN, cn, ce, noise,
                                           np.random.default_rng(seed), origin, sg, "synthetic")
    tws = tws_kn * KN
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
    yaw_rate_rps, stw_mps, u_mps, beta_rad, heel_rad, twa_rad, tws_mps, twd_rad). The log's
    instruments are a paddle wheel (body-x water speed) and a masthead wind unit (the true
    wind of the simulation at its reference height and the boat's water velocity, in the
    heeled mast plane)."""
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

    # instruments: a paddle wheel reads the body-x water speed; a masthead unit reads the
    # apparent wind of the reference-height true wind and the boat's water velocity in the
    # heeled mast plane (cross part x cos heel, ORC 7.2), as `kinematic_track`; the
    # simulator's own "awa/aws" are the aerodynamic ones at the sail centre of effort
    lee = np.radians(g["leeway_deg"])
    ur, vr = g["speed_ms"] * np.cos(lee), g["speed_ms"] * np.sin(lee)
    ax = truth["tws_mps"] * np.cos(truth["twa_rad"]) + ur
    ay = (truth["tws_mps"] * np.sin(truth["twa_rad"]) + vr) * np.cos(truth["heel_rad"])
    mast_aws, mast_awa = np.hypot(ax, ay), np.arctan2(ay, ax)
    truth["u_mps"] = ur
    n_m, e_m = g["north_m"] + nz(3.0), g["east_m"] + nz(3.0)
    lat, lon, _h = pymap3d.ned2geodetic(n_m, e_m, np.zeros_like(n_m), origin[0], origin[1], 0.0)
    track = Track(
        t_s=t - t[0], epoch_s=1.7e9, name="simulated",
        lat_deg=np.asarray(lat), lon_deg=np.asarray(lon),
        sog_mps=np.abs(g["sog_kn"] * KN + nz(0.1 * KN)),
        cog_rad=np.mod(np.radians(g["cog_deg"]) + nz(2.0 * _D2R), 2 * np.pi),
        hdg_rad=np.mod(truth["hdg_rad"] + nz(1.0 * _D2R), 2 * np.pi),
        stw_mps=np.abs(ur + nz(0.05 * KN)),
        awa_rad=wrap_pi(mast_awa + nz(2.0 * _D2R)),
        aws_mps=np.abs(mast_aws + nz(0.2 * KN)),
        twa_rad=np.full(t.size, np.nan), tws_mps=np.full(t.size, np.nan),
        twd_rad=np.full(t.size, np.nan),
        heel_rad=truth["heel_rad"] + nz(1.0 * _D2R),
        pitch_rad=np.radians(g["pitch_deg"]),
        rudder_rad=np.radians(g["rudder_deg"]) + nz(0.5 * _D2R),
    )
    return track, truth


def polar_speed_kn(twa_deg: np.ndarray, tws_kn: float = 12.0) -> np.ndarray:
    """A smooth made-up polar for scripted logs: 0 in irons, best on a reach."""
    a = np.abs(np.asarray(twa_deg, float))
    vmax = 9.0 * (1.0 - math.exp(-tws_kn / 6.5))
    return vmax * np.interp(a, [0, 25, 36, 44, 52, 75, 90, 110, 135, 150, 165, 180],
                            [0.0, 0.15, 0.68, 0.80, 0.85, 0.93, 0.97, 1.0, 0.94, 0.85, 0.76,
                             0.70])


def scripted_track(
    script: list[tuple[float, float]],
    twa0_deg: float = 42.0,
    duration_s: float | None = None,
    turn_s: float = 10.0,
    tws_kn: float = 12.0,
    twd_deg: float = 0.0,
    dt_s: float = 1.0,
    current_n_kn: float = 0.0,
    current_e_kn: float = 0.0,
    noise: bool = True,
    seed: int = 1,
    origin: tuple[float, float] = (59.47, 24.80),
    motoring: tuple[float, float] | None = None,
    log_rpm: bool = False,
) -> tuple[Track, dict[str, Any]]:
    """A log sailed to a script: ``script`` lists (t_s, delta_twa_deg): at t_s the bow turns
    by delta (a signed change of the TWA, unwrapped: 42 -> -42 is a tack of -84, -42 -> -150
    a bear-away of -108, -150 -> -210 a gybe of -60, +360 a full circle) over ``turn_s``.
    Speed follows `polar_speed_kn` through a 15 s lag; heel, leeway, apparent wind and sensor
    noise as `kinematic_track`. ``motoring`` (t0, t1): motor straight into the wind at
    6 kn (engine rpm 2000 when ``log_rpm``). Returns (Track, truth: t_s, twa_deg (unwrapped
    path), kinds expected are the caller's)."""
    end = duration_s if duration_s is not None else (script[-1][0] + 200.0 if script else 300.0)
    t = np.arange(0.0, end + 1e-9, dt_s)
    path = np.full(t.size, float(twa0_deg))
    for ts, d in script:
        x = np.clip((t - ts) / turn_s, 0.0, 1.0)
        path += d * (0.5 - 0.5 * np.cos(np.pi * x))
    twa = wrap_pi(np.radians(path))
    target = polar_speed_kn(np.degrees(twa), tws_kn) * KN
    spd = np.empty(t.size)
    spd[0] = target[0]
    for k in range(1, t.size):  # first-order lag
        spd[k] = spd[k - 1] + (target[k] - spd[k - 1]) * min(dt_s / 15.0, 1.0)
    mot = np.zeros(t.size, dtype=bool)
    if motoring is not None:
        mot = (t >= motoring[0]) & (t <= motoring[1])
        twa = np.where(mot, np.radians(5.0), twa)
        spd = np.where(mot, 6.0 * KN, spd)
    twd = twd_deg * _D2R
    hdg = np.mod(twd - twa, 2 * np.pi)
    heel = -np.sign(twa) * 20.0 * _D2R * np.clip(np.cos(twa), 0.0, 1.0) * (spd / (6.5 * KN)) ** 2
    heel = np.where(mot, 0.0, heel)
    beta = np.clip(_D2R * 10.0 * np.degrees(heel) / np.maximum(spd / KN, 1.0) ** 2,
                   -12 * _D2R, 12 * _D2R)
    u, v = spd, spd * np.tan(beta)
    track, north, east = _instrumented_log(
        t, hdg, twa, u, v, heel, tws_kn * KN, current_n_kn * KN, current_e_kn * KN, noise,
        np.random.default_rng(seed), origin, dict(SENSOR_SIGMA), "scripted",
        engine_rpm=np.where(mot, 2000.0, 0.0) if log_rpm else None)
    truth = {"t_s": t, "twa_path_deg": path, "speed_mps": spd, "north_m": north,
             "east_m": east, "motoring": mot}
    return track, truth


def twd_error_and_sigma(drop: tuple[str, ...] = (), seeds: int = 5, away_from_tacks_s: float = 15.0
                        ) -> tuple[np.ndarray, np.ndarray]:
    """The estimator's real TWD error and its reported one-sigma (rad) on the steady samples of
    ``seeds`` synthetic beats (:func:`kinematic_track`, samples within ``away_from_tacks_s`` of a
    tack left out), with the track channels named in ``drop`` blanked (e.g. ``("hdg_rad",)``:
    COG stands in for the compass). One definition for the sigma-honesty test and benchmark."""
    from dataclasses import replace

    from yachtsim.sim.estimation.kalman import estimate_state

    err, sig = [], []
    for seed in range(seeds):
        track, truth = kinematic_track(seed=seed)
        track = replace(track, **{c: np.full(len(track), np.nan) for c in drop})
        est = estimate_state(track)
        m = np.ones(len(track), bool)
        for tt in truth.tack_times_s:
            m &= np.abs(truth.t_s - tt) > away_from_tacks_s
        err.append(wrap_pi(est.twd_rad - truth.twd_rad)[m])
        sig.append(est.twd_sigma_rad[m])
    return np.concatenate(err), np.concatenate(sig)
