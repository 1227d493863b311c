"""State estimation: synthetic track recovery, Appendix A error propagation, manoeuvres."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.logs.imports import import_log
from yachtsim.sim.estimation import (
    SensorErrors,
    apparent_from_true,
    detect_legs,
    detect_manoeuvres,
    estimate_state,
    true_from_apparent,
    true_wind_errors,
)
from yachtsim.sim.estimation.synthetic import kinematic_track

KN = 1852 / 3600
DATA = Path(__file__).parent / "data"


def _rms(x):
    return float(np.sqrt(np.nanmean(np.asarray(x) ** 2)))


def _ang(a):
    return np.angle(np.exp(1j * np.asarray(a)))


@pytest.fixture(scope="module")
def synth():
    track, truth = kinematic_track(seed=3)
    est = estimate_state(track, origin=(59.47, 24.80))
    return track, truth, est


def test_synthetic_track_is_recovered_within_the_expected_error(synth):
    track, truth, est = synth
    assert est.heading_source == "compass"
    # GPS +-3 m per axis: the smoother must do much better than the raw fixes
    assert _rms(est.north_m - truth.north_m) < 1.0
    assert _rms(est.east_m - truth.east_m) < 1.0
    assert math.degrees(_rms(_ang(est.hdg_rad - truth.hdg_rad))) < 1.0  # compass +-1 deg
    assert math.degrees(_rms(est.yaw_rate_rps - truth.yaw_rate_rps)) < 1.0  # deg/s, tacks 10 deg/s
    assert _rms(est.u_mps - truth.u_mps) / KN < 0.1
    # leeway (drift angle) ~4.7 deg rms in truth; recovered to about 1 deg
    assert math.degrees(_rms(est.beta_rad - truth.beta_rad)) < 1.5
    assert np.all(np.sign(est.beta_rad[10:140]) == -1)  # starboard tack: slides to port
    # current 0.6 kn north, -0.4 kn east: observable thanks to the tacks
    assert np.median(est.current_n_mps) == pytest.approx(truth.current_n_mps, abs=0.05)
    assert np.median(est.current_e_mps) == pytest.approx(truth.current_e_mps, abs=0.05)
    # stated uncertainties are honest (errors mostly within 3 sigma)
    err = np.hypot(est.north_m - truth.north_m, est.east_m - truth.east_m)
    assert np.mean(err < 3 * math.sqrt(2) * est.pos_sigma_m) > 0.95
    # true wind: per sample (raw AWA +-2 deg), so errors like Appendix A predicts
    e_tws = _rms(est.tws_mps - truth.tws_mps) / KN
    e_twa = math.degrees(_rms(_ang(est.twa_rad - truth.twa_rad)))
    assert 0.15 < e_tws < 0.35
    assert 2.0 < e_twa < 3.5
    assert e_twa == pytest.approx(math.degrees(np.median(est.twa_sigma_rad)), rel=0.25)


def test_true_wind_triangle_round_trip_and_signs():
    tws, twa, vb = 6.0, np.radians([40.0, -40.0, 150.0]), 3.0
    aws, awa = apparent_from_true(tws, twa, vb)
    assert np.all(np.sign(awa) == np.sign(twa))  # same side
    assert np.all(np.abs(awa) < np.abs(twa))  # apparent wind is forward of the true
    t2, a2, d2 = true_from_apparent(aws, awa, vb, heading=np.radians(10.0))
    assert np.allclose(t2, tws) and np.allclose(a2, twa)
    assert np.allclose(d2, np.mod(np.radians(10.0) + twa, 2 * np.pi))
    # hand value: TWS 10, TWA 90, VB 5 -> AWS sqrt(125) = 11.18, AWA atan2(10, 5) = 63.43 deg
    aws, awa = apparent_from_true(10.0, math.pi / 2, 5.0)
    assert float(aws) == pytest.approx(math.sqrt(125.0))
    assert math.degrees(float(awa)) == pytest.approx(63.434948822922)


def test_appendix_a_matches_a_numerical_jacobian():
    e = SensorErrors(awa_deg=2.0, aws_kn=0.2, stw_kn=0.05)
    rng = np.random.default_rng(0)
    aws = rng.uniform(3, 12, 20)
    awa = rng.uniform(-3.0, 3.0, 20)
    vb = rng.uniform(0.5, 5, 20)
    s_tws, s_twa, _ = true_wind_errors(aws, awa, vb, e)
    h = 1e-6
    sig = np.array([e.aws_mps, e.awa_rad, e.stw_mps])
    for i in range(20):
        x0 = np.array([aws[i], awa[i], vb[i]])
        J = np.zeros((2, 3))
        for j in range(3):
            dx = np.zeros(3)
            dx[j] = h
            tp, ap, _ = true_from_apparent(*(x0 + dx))
            tm, am, _ = true_from_apparent(*(x0 - dx))
            J[0, j] = (tp - tm) / (2 * h)
            J[1, j] = _ang(ap - am) / (2 * h)
        assert float(s_tws[i]) == pytest.approx(math.sqrt(np.sum((J[0] * sig) ** 2)), rel=1e-5)
        assert float(s_twa[i]) == pytest.approx(math.sqrt(np.sum((J[1] * sig) ** 2)), rel=1e-5)


def test_appendix_a_against_the_paper_ranges():
    """Binns 2008 figs 3/4: TWS error about 0.2-0.25 kn, TWA error about 2-3 deg, for AWA
    +-2 deg, AWS +-0.2 kn, boat speed +-0.05 kn, TWS 11-12 kn, close hauled to tacking
    (TWA 35-45 deg here), boat speed 0 to 7 kn (a stopping and a tack test).
    E.g. TWS 12, TWA 40, VB 7 kn: AWS 17.9 kn, AWA 25.5 deg, D = TWS^2 = 144 kn^2,
    d(TWA)/d(AWA) = (AWS^2 - AWS VB cos AWA) / D = (320.4 - 113.0) / 144 = 1.44 -> 2.9 deg."""
    tws = np.array([11.0, 12.0])[:, None, None] * KN
    twa = np.radians(np.array([35.0, 40.0, 45.0]))[None, :, None]
    vb = np.linspace(0.0, 7.0, 15)[None, None, :] * KN
    aws, awa = apparent_from_true(tws, twa, vb)
    s_tws, s_twa, s_twd = true_wind_errors(aws, awa, vb, SensorErrors())
    s_tws_kn, s_twa_deg = s_tws / KN, np.degrees(s_twa)
    assert s_tws_kn.min() == pytest.approx(0.2, abs=0.01)
    assert s_tws_kn.max() == pytest.approx(0.25, abs=0.02)
    assert s_twa_deg.min() == pytest.approx(2.0, abs=0.05)
    assert s_twa_deg.max() == pytest.approx(3.0, abs=0.2)
    aws1, awa1 = apparent_from_true(12 * KN, math.radians(40), 7 * KN)
    assert float(np.degrees(true_wind_errors(aws1, awa1, 7 * KN)[1])) == pytest.approx(
        1.44 * 2.0, abs=0.05)
    assert np.all(s_twd >= s_twa)  # heading error adds to the direction


def test_sensor_errors_are_configurable():
    aws, awa = apparent_from_true(6.0, math.radians(40), 3.0)
    small = true_wind_errors(aws, awa, 3.0, SensorErrors(awa_deg=1.0, aws_kn=0.1, stw_kn=0.02))
    big = true_wind_errors(aws, awa, 3.0, SensorErrors())
    assert small[0] < big[0] and small[1] < big[1]


def test_tacks_and_legs_on_the_synthetic_track(synth):
    _, truth, est = synth
    mans = detect_manoeuvres(est)
    assert [m.kind for m in mans] == ["tack", "tack", "tack"]
    for m, tt in zip(mans, truth.tack_times_s, strict=True):
        assert m.t_s == pytest.approx(tt, abs=3.0)
        assert m.t_start_s < tt < m.t_end_s
        assert abs(m.twa_before_deg) == pytest.approx(42.0, abs=5)
    legs = detect_legs(est, mans)
    assert len(legs) == 1 and legs[0].kind == "upwind" and legs[0].tacks == 3


def test_gybe_detection():
    track, truth = kinematic_track(twa_deg=150.0, speed_kn=7.0, tack_times_s=(200.0,),
                                   heel_deg=3.0, seed=5)
    est = estimate_state(track)
    mans = detect_manoeuvres(est)
    assert [m.kind for m in mans] == ["gybe"]
    assert detect_legs(est, mans)[0].kind == "downwind"


def test_real_tallinn_excerpt_estimates_and_reports_the_bad_compass():
    raw, _ = import_log(DATA / "tallinn-2024-05-08-excerpt.csv")
    est_raw = estimate_state(raw)
    # its wind runs ~48 s early (test_offsets): with that applied the tacks are clean
    track, _ = import_log(DATA / "tallinn-2024-05-08-excerpt.csv", time_offsets={"wind": 48.0})
    est = estimate_state(track)
    assert est.heading_source == "cog"
    assert any("compass ignored" in w for w in est.warnings)
    mans = detect_manoeuvres(est)
    # the race log shows two tacks in its first ~2000 s (COG swings 265 -> 5 deg at 944-953 s)
    assert [m.kind for m in mans] == ["tack", "tack"]
    assert 940 < mans[0].t_s < 960
    assert np.all(np.isfinite(est.north_m))
    # the log's own true wind (computed by its logger from AWA, AWS and SOG as they were
    # logged, offset and all) is reproduced from the same raw columns
    assert np.nanmedian(np.abs(est_raw.tws_mps - raw.tws_mps)) / KN < 0.05
    assert math.degrees(np.nanmedian(np.abs(_ang(est_raw.twa_rad - raw.twa_rad)))) < 0.5


def test_merrimac_at_the_dock_is_estimated_without_crash():
    track, _ = import_log(DATA / "merrimac-excerpt.nmea")
    est = estimate_state(track)
    assert est.heading_source == "compass"
    assert np.nanmax(est.sog_mps) < 0.5  # at the dock
    assert detect_manoeuvres(est) == []


@pytest.mark.slow
def test_track_made_by_our_simulator_is_recovered():
    """A 180 s beat of the YD-41 in 12 kn with one tack, from sim.api, sensor noise added
    (GPS 3 m, boat speed 0.05 kn, AWA 2 deg, heading 1 deg). The simulator's apparent wind
    is the aerodynamic one at the sail centre of effort (below the 10 m reference height of
    its TWS, and in the heeled plane), so the recovered TWS reads ~0.5 kn low and TWA ~1.7 deg
    narrow even without noise: a real masthead instrument differs from 10 m wind in the
    same way; the bounds below allow that bias."""
    pytest.importorskip("yachtsim.sim.api")
    from yachtsim.sim.estimation.synthetic import simulated_track

    track, tru = simulated_track(seed=2)
    # the instrument leeway calibration of this boat model: the simulator's beat at 42 deg
    # sails 5.2 deg of leeway at 8.1 kn and 22.7 deg heel, K = 5.2 * 8.1^2 / 22.7 = 15 (it was
    # 23 before the simulator moved horizontally, issue 13; the estimator's default K = 10 is
    # a typical masthead-instrument value)
    from yachtsim.sim.estimation.kalman import EstimatorConfig

    est = estimate_state(track, EstimatorConfig(leeway_k=15.0), origin=(59.47, 24.80))
    assert _rms(est.north_m - tru["north_m"]) < 1.0
    assert _rms(est.east_m - tru["east_m"]) < 1.0
    assert math.degrees(_rms(_ang(est.hdg_rad - tru["hdg_rad"]))) < 1.0
    assert math.degrees(_rms(est.yaw_rate_rps - tru["yaw_rate_rps"])) < 1.0
    assert _rms(est.u_mps - tru["u_mps"]) / KN < 0.1
    assert math.degrees(_rms(est.beta_rad - tru["beta_rad"])) < 2.0  # truth 7 deg rms
    assert abs(np.median(est.current_n_mps)) < 0.08 and abs(np.median(est.current_e_mps)) < 0.08
    assert abs(np.mean(est.tws_mps - tru["tws_mps"]) / KN) < 0.7
    assert math.degrees(_rms(_ang(est.twa_rad - tru["twa_rad"]))) < 5.0
    mans = detect_manoeuvres(est)
    assert [m.kind for m in mans] == ["tack"] and 90.0 <= mans[0].t_s <= 105.0


def test_compass_outliers_are_dropped():
    from dataclasses import replace

    track, truth = kinematic_track(seed=7, tack_times_s=())
    hdg = track.hdg_rad.copy()
    hdg[[50, 51, 300]] += np.radians(170.0)  # glitches
    est = estimate_state(replace(track, hdg_rad=hdg), origin=(59.47, 24.80))
    assert any("3 compass samples" in w for w in est.warnings)
    assert math.degrees(np.max(np.abs(_ang(est.hdg_rad - truth.hdg_rad)))) < 3.0
