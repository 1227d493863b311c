"""Wind: log profile (ORC eq. 7.1), wind triangle with heel (7.2-7.3), body-point wind, fields."""

from __future__ import annotations

import math

import numpy as np
import pytest
from yachtsim.forces.constants import KNOT
from yachtsim.forces.wind import (
    WindField,
    WindShift,
    apparent_wind_body,
    apparent_wind_orc,
    awa_aws_from_relative,
    rotation_body_to_ned,
    true_wind_from_apparent,
    wind_at_height,
)


def test_log_profile_eq_7_1():
    # at 2 m: ln(2/0.005)/ln(10/0.005) = ln(400)/ln(2000) = 5.99146/7.60090 = 0.788256
    assert wind_at_height(1.0, 2.0) == pytest.approx(0.788256, abs=1e-6)
    assert wind_at_height(7.0, 10.0) == pytest.approx(7.0)


def test_wind_triangle_hand_values():
    """TWS 10 kn, TWA 45 deg, boat speed 6 kn, heel 20 deg.

    At 10 m: x = 10 cos45 + 6 = 13.0711; y = 10 sin45 cos20 = 6.6446;
    AWS = sqrt(13.0711^2 + 6.6446^2) = 14.663 kn; AWA = atan(6.6446/13.0711) = 26.946 deg.
    At 2 m the true wind is 10 * 0.788256 = 7.8826 kn: x = 5.5738 + 6 = 11.5738,
    y = 5.5738 * 0.93969 = 5.2377; AWS = 12.704 kn; AWA = 24.349 deg.
    """
    aws, awa = apparent_wind_orc(10 * KNOT, math.radians(45), 6 * KNOT, math.radians(20),
                                 z_m=np.array([10.0, 2.0]))
    assert aws / KNOT == pytest.approx([14.663, 12.704], abs=1e-3)
    assert np.degrees(awa) == pytest.approx([26.946, 24.349], abs=1e-3)


def test_wind_triangle_mirror_and_inverse():
    twa = np.radians([-150, -45, 45, 150])
    aws, awa = apparent_wind_orc(8.0, twa, 3.0, 0.2)
    assert awa[0] == pytest.approx(-awa[3]) and awa[1] == pytest.approx(-awa[2])
    tws, twa2 = true_wind_from_apparent(aws, awa, 3.0, 0.2)
    assert tws == pytest.approx(8.0) and twa2 == pytest.approx(twa)


def test_rotation_matrix_is_orthonormal_and_heading():
    e = np.array([[0.3, -0.1, 2.0]])
    r = rotation_body_to_ned(e)[0]
    assert r @ r.T == pytest.approx(np.eye(3), abs=1e-12)
    # pure heading east: body x maps to NED east
    r2 = rotation_body_to_ned([0.0, 0.0, math.pi / 2])
    assert r2 @ [1, 0, 0] == pytest.approx([0, 1, 0], abs=1e-12)


def test_body_wind_matches_orc_triangle_upright():
    # heading north, wind from 45 deg (starboard bow), boat at 3 m/s, point at 10 m height
    tws = 6.0
    v, h = apparent_wind_body(tws, math.radians(45), [0, 0, 0], [3.0, 0, 0, 0, 0, 0],
                              [0.0, 0.0, -10.0], 0.0)
    assert h == pytest.approx(10.0)
    aws, awa = awa_aws_from_relative(v)
    aws_o, awa_o = apparent_wind_orc(tws, math.radians(45), 3.0, 0.0)
    assert aws == pytest.approx(aws_o) and awa == pytest.approx(awa_o)


def test_body_wind_includes_rotation():
    # calm air, boat at rest rolling at p = 0.5 rad/s: a point 10 m up (z = -10) moves to
    # starboard at p x r = (0.5,0,0) x (0,0,-10) = (0, 5, 0); the air it feels is -5 m/s in y
    v, _ = apparent_wind_body(0.0, 0.0, [0, 0, 0], [0, 0, 0, 0.5, 0, 0], [0, 0, -10.0])
    assert v == pytest.approx([0.0, -5.0, 0.0])


def test_wind_field_components_and_seed():
    f = WindField(tws_ms=6.0, twd_rad=0.0, ramp_ms_per_s=0.01, ramp_start_s=10,
                  ramp_end_s=110, shifts=(WindShift(t_s=50, dtwd_rad=0.2, rise_s=10),))
    s, d = f.at(np.array([0.0, 60.0, 200.0]))
    assert s == pytest.approx([6.0, 6.5, 7.0])
    assert d == pytest.approx([0.0, 0.2, 0.2])
    g1 = WindField(tws_ms=6.0, gust_sigma_ms=1.0, gust_tau_s=5.0, seed=3, horizon_s=2000)
    g2 = WindField(tws_ms=6.0, gust_sigma_ms=1.0, gust_tau_s=5.0, seed=3, horizon_s=2000)
    g3 = WindField(tws_ms=6.0, gust_sigma_ms=1.0, gust_tau_s=5.0, seed=4, horizon_s=2000)
    t = np.linspace(0, 2000, 20001)
    s1, s2, s3 = g1.at(t)[0], g2.at(t)[0], g3.at(t)[0]
    assert np.array_equal(s1, s2) and not np.array_equal(s1, s3)
    assert np.std(s1) == pytest.approx(1.0, rel=0.25)  # stationary sigma of the OU process
    osc = WindField(tws_ms=5.0, osc_amplitude_rad=0.1, osc_period_s=100.0)
    assert osc.at(25.0)[1] == pytest.approx(0.1)
