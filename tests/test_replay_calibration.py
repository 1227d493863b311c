"""Clock offsets, instrument calibration from tack pairs, honest uncertainty (issue 15, item 1).

Synthetic logs with a known channel offset, AWA offset, upwash, boat-speed factor, leeway and
current are recovered within stated tolerances; the shipped Tallinn race log's wind clock
(about 49 s early) is found and removing it takes the jumps out of the wind direction.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from yachtsim.logs.imports import apply_time_offsets, import_log
from yachtsim.sim.estimation import (
    EstimatorConfig,
    detect_manoeuvres,
    detect_time_offsets,
    estimate_state,
    twd_scatter_deg,
)
from yachtsim.sim.estimation.calibration import calibrate, calibrated_config
from yachtsim.sim.estimation.synthetic import kinematic_track, twd_error_and_sigma

DATA = Path(__file__).parent / "data"
KN = 1852 / 3600


def _ang(a):
    return np.angle(np.exp(1j * np.asarray(a)))


@pytest.fixture(scope="module")
def long_beat():
    """25 minutes upwind, nine tacks, current 0.72 kn, the sensor noise of the paper."""
    return kinematic_track(seed=3, duration_s=1500.0, tack_times_s=tuple(range(150, 1500, 150)))


def test_known_channel_offsets_are_recovered(long_beat):
    track, _ = long_beat
    # the wind instrument's clock runs 30 s early, the compass 12 s late, the log 20 s early:
    # moving each channel by minus its offset makes such a log
    skewed = apply_time_offsets(track, {"wind": -30.0, "heading": 12.0, "speed": -20.0})
    found = {o.channel: o for o in detect_time_offsets(skewed)}
    assert found["wind"].offset_s == pytest.approx(30.0, abs=1.5)
    assert found["heading"].offset_s == pytest.approx(-12.0, abs=1.5)
    assert found["speed"].offset_s == pytest.approx(20.0, abs=3.0)
    for name in ("wind", "heading", "speed"):
        o = found[name]
        assert o.significant and o.turns >= 8 and 0 < o.sigma_s < 2.0
    # the clean log shows no offset
    clean = {o.channel: o for o in detect_time_offsets(track)}
    assert abs(clean["wind"].offset_s) < 1.5 and not clean["wind"].significant


@pytest.mark.slow
def test_tallinn_wind_clock_is_found_and_removing_it_steadies_the_wind():
    """The Tallinn 2024-05-08 race log: wind columns ~49 s ahead of the GPS columns (AWA
    flips at 905 s, the COG at 950 s in the first tack). The TWD scatter (|TWD - its 5 min
    circular running mean|) falls from 5.3 / 19.4 deg (median / p90) to 2.5 / 7.4 deg."""
    track, _ = import_log(DATA / "tallinn-2024-05-08-race.csv")
    off = {o.channel: o for o in detect_time_offsets(track)}
    w = off["wind"]
    assert w.significant and w.turns == 7
    assert w.offset_s == pytest.approx(49.0, abs=3.0) and w.sigma_s < 3.0
    before = twd_scatter_deg(*_twd(estimate_state(track)))
    after = twd_scatter_deg(*_twd(estimate_state(apply_time_offsets(track, {"wind": w.offset_s}))))
    assert before[0] == pytest.approx(5.3, abs=0.3) and before[1] == pytest.approx(19.4, abs=1)
    assert after[0] < 0.6 * before[0] and after[1] < 0.45 * before[1]


def _twd(est):
    return est.t_s, est.twd_rad


@pytest.mark.slow
def test_awa_offset_and_boat_speed_factor_from_tack_pairs(long_beat):
    track, truth = long_beat
    bad = replace(track, awa_rad=track.awa_rad + math.radians(3.0), stw_mps=track.stw_mps * 0.93)
    est = estimate_state(bad)
    cal = calibrate(bad, est, detect_manoeuvres(est))
    assert cal.awa_offset_deg.n == 9
    assert cal.awa_offset_deg.value == pytest.approx(3.0, abs=0.2)
    assert cal.awa_offset_deg.sigma < 0.2
    cfg, cal2 = calibrated_config(bad, EstimatorConfig(), detect_manoeuvres)
    assert cfg.awa_offset_deg == pytest.approx(3.0, abs=0.2)
    # the log reads 7 % low: factor 1 / 0.93 = 1.075 on both tacks (heel band 16+ deg)
    assert {f.side for f in cal2.stw_factors} == {"starboard", "port"}
    for f in cal2.stw_factors:
        assert f.factor == pytest.approx(1 / 0.93, abs=0.02)
        assert abs(f.factor - 1 / 0.93) < 3 * f.sigma + 0.005
    # calibrated, the true wind and the current come back
    e2 = estimate_state(bad, cfg)
    assert abs(np.mean(e2.tws_mps - truth.tws_mps)) / KN < 0.2
    assert math.degrees(abs(np.mean(_ang(e2.twa_rad - truth.twa_rad)))) < 0.5
    cn, ce = np.median(e2.current_n_mps), np.median(e2.current_e_mps)
    assert math.hypot(cn - truth.current_n_mps, ce - truth.current_e_mps) / KN < 0.12


@pytest.mark.slow
def test_upwash_shows_as_a_twd_jump_and_is_removed(long_beat):
    """A vane reading 2.5 deg wide on both tacks: no AWA offset, the TWD jumps at every
    tack (starboard higher); the calibrated estimate has no jump."""
    track, _ = long_beat
    wide = replace(track, awa_rad=track.awa_rad + np.sign(track.awa_rad) * math.radians(2.5))
    est = estimate_state(wide)
    mans = detect_manoeuvres(est)
    cal = calibrate(wide, est, mans)
    assert abs(cal.awa_offset_deg.value) < 0.3
    assert cal.twd_jump_upwind_deg.value > 3.0  # starboard minus port
    assert cal.upwash_upwind_deg.value == pytest.approx(cal.twd_jump_upwind_deg.value / 2)
    cfg, _ = calibrated_config(wide, EstimatorConfig(), detect_manoeuvres)
    e2 = estimate_state(wide, cfg)
    after = calibrate(wide, e2, detect_manoeuvres(e2), cfg)
    assert abs(after.twd_jump_upwind_deg.value) < 0.6


@pytest.mark.slow
def test_leeway_scale_needs_more_than_two_headings(long_beat):
    """The estimator's leeway model 20 % short (K 8 against the log's 10). On a beat (two
    headings) a common speed factor, the leeway scale and the current along the wind are
    one unknown too many: the scale is reported, not applied. A course with reaches
    separates them: the fit finds 1.25 within its sigma and the current comes back."""
    from yachtsim.sim.estimation.synthetic import scripted_track

    track, _ = long_beat
    _, cal = calibrated_config(track, EstimatorConfig(leeway_k=8.0), detect_manoeuvres)
    assert not cal.leeway_scale.usable
    assert any("not separable" in n for n in cal.notes)
    # beat, reach, gybe, reach, beat, reach, beat; current 0.72 kn
    script = [(200, -84), (400, -48), (600, -180), (800, -48), (1000, -84), (1200, -48),
              (1400, 48)]
    course, truth = scripted_track(script, duration_s=1600, current_n_kn=0.6,
                                   current_e_kn=-0.4, seed=2)
    cfg, cal = calibrated_config(course, EstimatorConfig(leeway_k=8.0), detect_manoeuvres)
    lee = cal.leeway_scale
    assert lee.usable and lee.sigma < 0.1
    assert abs(lee.value - 1.25) < 2.5 * lee.sigma + 0.03
    e = estimate_state(course, cfg)
    err = math.hypot(np.median(e.current_n_mps) - 0.6 * KN,
                     np.median(e.current_e_mps) + 0.4 * KN) / KN
    assert err < 0.08


def test_no_compass_no_paddle_wheel_calibration_and_it_says_why():
    track, _ = import_log(DATA / "tallinn-2024-05-08-race.csv", time_offsets={"wind": 49.0})
    est = estimate_state(track)
    cal = calibrate(track, est, detect_manoeuvres(est))
    assert cal.stw_factors == ()
    assert any("no usable compass" in n for n in cal.notes)
    assert any("COG" in n and "leeway" in n for n in cal.notes)
    assert cal.awa_offset_deg.n == 4 and math.isfinite(cal.awa_offset_deg.sigma)


@pytest.mark.slow
@pytest.mark.parametrize("drop", [(), ("hdg_rad",), ("hdg_rad", "stw_mps")])
def test_reported_sigmas_match_the_real_scatter(drop):
    """Honest uncertainty: over 5 seeds the reported one-sigma TWD error is within 25 % of
    the rms of the real error, and 2 to 7 % of samples lie beyond 2 sigma (4.6 % for a
    normal error), with the compass, with COG standing in for it, and without boat speed."""
    e, s = twd_error_and_sigma(drop)
    ratio = math.sqrt(np.mean(s**2)) / math.sqrt(np.mean(e**2))
    assert 0.85 < ratio < 1.25
    assert 0.02 < np.mean(np.abs(e) > 2 * s) < 0.07
