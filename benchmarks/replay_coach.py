"""Figures of the race analysis (issue 15): clock offsets, TWD scatter, calibration, round
trip, manoeuvre counts, sigma honesty. Prints a table; reads only tests/data and synthetic
logs. ``python benchmarks/replay_coach.py [--no-sim]`` (--no-sim: skip the round trip)."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
KN = 1852 / 3600


def _ang(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def offsets() -> None:
    from yachtsim.logs.imports import apply_time_offsets, import_log
    from yachtsim.sim.estimation import detect_time_offsets, estimate_state, twd_scatter_deg
    from yachtsim.sim.estimation.synthetic import kinematic_track

    print("== clock offsets (offset added to the channel's times; truth in brackets)")
    tr, _ = kinematic_track(seed=3, duration_s=1500.0, tack_times_s=tuple(range(150, 1500, 150)))
    sk = apply_time_offsets(tr, {"wind": -30.0, "heading": 12.0, "speed": -20.0})
    truth = {"wind": 30.0, "heading": -12.0, "speed": 20.0, "heel": 0.0}
    for o in detect_time_offsets(sk):
        print(f"  synthetic {o.channel:8s} {o.offset_s:+6.1f} +- {o.sigma_s:.1f} s "
              f"[{truth[o.channel]:+.0f}]  {o.turns} turns, r={o.correlation:.2f}")
    for name in ("tallinn-2024-05-08-race.csv", "tallinn-2024-05-15-race.csv"):
        track, _ = import_log(DATA / name)
        found = detect_time_offsets(track)
        for o in found:
            print(f"  {name[8:18]} {o.channel:8s} {o.offset_s:+6.1f} +- {o.sigma_s:5.1f} s  "
                  f"{o.turns} turns r={o.correlation:.2f} significant={o.significant}")
        sig = {o.channel: o.offset_s for o in found if o.significant}
        a = estimate_state(track)
        b = estimate_state(apply_time_offsets(track, sig))
        s0, s1 = twd_scatter_deg(a.t_s, a.twd_rad), twd_scatter_deg(b.t_s, b.twd_rad)
        print(f"  {name[8:18]} TWD scatter median/p90: {s0[0]:.1f}/{s0[1]:.1f} deg -> "
              f"{s1[0]:.1f}/{s1[1]:.1f} deg")


def calibration() -> None:
    from yachtsim.sim.estimation import EstimatorConfig, detect_manoeuvres
    from yachtsim.sim.estimation.calibration import calibrated_config
    from yachtsim.sim.estimation.synthetic import kinematic_track, scripted_track

    print("== calibration from tack pairs")
    tr, _ = kinematic_track(seed=3, duration_s=1500.0, tack_times_s=tuple(range(150, 1500, 150)))
    bad = replace(tr, awa_rad=tr.awa_rad + math.radians(3.0), stw_mps=tr.stw_mps * 0.93)
    _, cal = calibrated_config(bad, EstimatorConfig(), detect_manoeuvres)
    f = cal.awa_offset_deg
    print(f"  AWA offset {f.value:+.2f} +- {f.sigma:.2f} deg [+3.00], {f.n} pairs")
    for s in cal.stw_factors:
        print(f"  log factor {s.side} heel {s.heel_lo_deg:.0f}-{s.heel_hi_deg:.0f}: "
              f"{s.factor:.4f} +- {s.sigma:.4f} [{1 / 0.93:.4f}]")
    wide = replace(tr, awa_rad=tr.awa_rad + np.sign(tr.awa_rad) * math.radians(2.5))
    _, cal = calibrated_config(wide, EstimatorConfig(), detect_manoeuvres)
    print(f"  vane 2.5 deg wide: TWD jump {cal.twd_jump_upwind_deg.value:+.2f} deg, upwash "
          f"{cal.upwash_upwind_deg.value:+.2f} +- {cal.upwash_upwind_deg.sigma:.2f} deg")
    script = [(200, -84), (400, -48), (600, -180), (800, -48), (1000, -84), (1200, -48),
              (1400, 48)]
    course, _ = scripted_track(script, duration_s=1600, current_n_kn=0.6, current_e_kn=-0.4,
                               seed=2)
    _, cal = calibrated_config(course, EstimatorConfig(leeway_k=8.0), detect_manoeuvres)
    print(f"  leeway model 20 % short, a course with reaches: scale "
          f"{cal.leeway_scale.value:.3f} +- {cal.leeway_scale.sigma:.3f} [1.25]")


def sigmas() -> None:
    from yachtsim.sim.estimation.synthetic import twd_error_and_sigma

    print("== sigma honesty (synthetic beat, 5 seeds, steady samples): reported vs real TWD")
    for drop, label in (((), "compass"), (("hdg_rad",), "COG as heading"),
                        (("hdg_rad", "stw_mps"), "COG, no log")):
        e, s = (np.degrees(x) for x in twd_error_and_sigma(drop))
        beyond = np.mean(np.abs(e) > 2 * s)
        print(f"  {label:15s} reported rms {math.sqrt(np.mean(s**2)):.2f} deg, real rms "
              f"{math.sqrt(np.mean(e**2)):.2f} deg, beyond 2 sigma {beyond:.1%}")


def counts() -> None:
    from yachtsim.logs.imports import apply_time_offsets, import_log
    from yachtsim.sim.estimation import (
        LEG_KINDS,
        count_kinds,
        detect_legs,
        detect_manoeuvres,
        detect_time_offsets,
        estimate_state,
        sample_labels,
    )

    print("== manoeuvres and legs on the shipped logs (hand counts: "
          "tests/test_replay_manoeuvres.py)")
    for name in ("tallinn-2024-05-08-race.csv", "tallinn-2024-05-15-race.csv",
                 "tallinn-2023-09-27-excerpt.gpx", "merrimac-excerpt.nmea"):
        track, _ = import_log(DATA / name)
        offs = {o.channel: o.offset_s for o in detect_time_offsets(track) if o.significant}
        est = estimate_state(apply_time_offsets(track, offs))
        lab, _, _ = sample_labels(est)
        mans = detect_manoeuvres(est, exclude=lab == LEG_KINDS.index("motoring"),
                                 outside_race=(lab == 4) | (lab == 5))
        legs = detect_legs(est, mans, labels=lab)
        c = {k: v for k, v in count_kinds(mans).items() if v}
        print(f"  {name:32s} {c}  legs {[lg.kind for lg in legs]}")


def round_trip() -> None:
    from yachtsim.forces.boat import load_boat
    from yachtsim.sim.estimation import EstimatorConfig, estimate_state
    from yachtsim.sim.estimation.leeway import leeway_model_for
    from yachtsim.sim.estimation.synthetic import simulated_track
    from yachtsim.sim.replay import branch

    print("== round trip (YD-41, 12 kn, tack at 60 s; keep-heading branch from 40 s)")
    boat = load_boat(ROOT / "scenarios" / "boats" / "yd41.toml")
    t0 = time.perf_counter()
    lm = leeway_model_for(boat, 12.0)
    print(f"  leeway model: {time.perf_counter() - t0:.1f} s, {lm.source}")
    for noise in (False, True):
        track, tru = simulated_track(boat, duration_s=120.0, tack_times_s=(60.0,), noise=noise,
                                     seed=2)
        for cfg, label in ((EstimatorConfig(), "K=10"), (EstimatorConfig(leeway_model=lm),
                                                        "boat's own")):
            est = estimate_state(track, cfg, origin=(59.47, 24.80))
            cur = math.hypot(np.median(est.current_n_mps), np.median(est.current_e_mps)) / KN
            tws = np.mean(est.tws_mps - tru["tws_mps"]) / KN
            twa = math.degrees(np.mean(_ang(est.twa_rad - tru["twa_rad"])))
            res = branch(track, est, boat, 40.0, "keep-heading", duration_s=25.0, dt_s=0.05)
            sep = {round(r["t_s"]): r["separation_m"] for r in res.comparison["series"]}
            print(f"  noise={noise!s:5s} leeway {label:10s}: current {cur:.3f} kn, TWS "
                  f"{tws:+.3f} kn, TWA {twa:+.2f} deg; apart at 55/60/65 s "
                  f"{sep[55]:.2f}/{sep[60]:.2f}/{sep[65]:.2f} m")


if __name__ == "__main__":
    print(time.strftime("%Y-%m-%d"))
    offsets()
    calibration()
    sigmas()
    counts()
    if "--no-sim" not in sys.argv:
        round_trip()
