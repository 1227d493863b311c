"""The 2-D charts of the rerun recordings: the polar (rings, spokes, dense curve, optima,
legends, crossover) and the tactical view (wind, ladder, marks, laylines, start line)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

rr = pytest.importorskip("rerun")

from rrd_read import chunks as _chunks  # noqa: E402
from rrd_read import column  # noqa: E402
from yachtsim.logs import chart2d  # noqa: E402
from yachtsim.logs.rerun_polar import polar_blueprint, polar_bounds  # noqa: E402
from yachtsim.logs.rerun_tactical import beat_angle_deg, true_wind  # noqa: E402
from yachtsim.logs.rerun_view import save_polar_rrd, save_run_rrd  # noqa: E402

from yachtsim.cli.main import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

POLAR = {"tws_kn": [6, 10, 16], "twa_deg": [45, 60, 90, 120, 150],
         "speed_kn": [[5, 6, 6.5, 6, 5], [6, 7, 7.5, 7.2, 6.5], [6.5, 7.5, 8.2, 8.5, None]],
         "sail": [["J1", "J1", "A2", "A2", "A4"], ["J1", "J1", "A2", "A2", "A4"],
                  ["J2", "J2", "A3", "A3", None]],
         "beat_angle_deg": [44, 42, None], "beat_speed_kn": [4.9, 5.9, None],
         "run_angle_deg": [150, 148, 160], "run_speed_kn": [5, 6.5, 8.0],
         "dense": {"twa_deg": [list(range(44, 151, 2)), list(range(42, 149, 2)), []],
                   "speed_kn": [[5 + 0.01 * k for k in range(54)],
                                [6 + 0.01 * k for k in range(54)], []]}}


def _static(entity_chunks: list, name: str) -> list:
    """The first static value of component ``name``."""
    return column(entity_chunks, name, static=True)[0]


@pytest.fixture(scope="module")
def polar_rrd(tmp_path_factory) -> dict[str, list]:
    return _chunks(save_polar_rrd(tmp_path_factory.mktemp("p") / "polar.rrd", POLAR))


def test_nice_steps_and_ticks() -> None:
    assert [chart2d.nice_step(x, 5) for x in (8.5, 13.0, 100.0, 120.0, 0.9)] == \
        [2.0, 5.0, 20.0, 50.0, 0.2]
    np.testing.assert_allclose(chart2d.ticks(-130.0, 240.0, 4), [-100, 0, 100, 200])
    assert chart2d.fmt(2.50) == "2.5" and chart2d.fmt(-0.0) == "0"


def test_polar_diagram_has_rings_spokes_and_labels(polar_rrd) -> None:
    ents = polar_rrd
    # speeds up to 8.5 kn: rings every 2 kn to 10 kn, labelled beside the wind axis
    assert _static(ents["/polar/diagram/grid/ring_labels"], "Points2D:labels") == \
        ["2 kn", "4 kn", "6 kn", "8 kn", "10 kn"]
    assert _static(ents["/polar/diagram/grid/angle_labels"], "Points2D:labels") == \
        ["0°", "30°", "60°", "90°", "120°", "150°", "180°"]
    strips = _static(ents["/polar/diagram/grid/lines"], "LineStrips2D:strips")
    assert len(strips) == 5 + 7
    r = np.linalg.norm(np.array(strips[4]), axis=1)
    assert r == pytest.approx(10.0, rel=1e-6)
    assert _static(ents["/polar/diagram/legend"], "Points2D:labels") == \
        ["TWS 6 kn", "TWS 10 kn", "TWS 16 kn"]


def test_polar_curves_are_dense_points_computed_and_optima_marked(polar_rrd) -> None:
    ents = polar_rrd
    curve = np.array(_static(ents["/polar/diagram/tws_6kn/curve"], "LineStrips2D:strips")[0])
    assert len(curve) == 54  # the dense curve, not the five points
    a = np.radians(44.0)
    assert curve[0] == pytest.approx([5 * math.sin(a), -5 * math.cos(a)], rel=1e-5)
    pts = _static(ents["/polar/diagram/tws_16kn/points"], "Points2D:positions")
    assert len(pts) == 4  # the None point is left out
    # no dense curve at 16 kn: the computed points are joined
    assert len(_static(ents["/polar/diagram/tws_16kn/curve"], "LineStrips2D:strips")[0]) == 4
    assert _static(ents["/polar/diagram/tws_6kn/optima"], "Points2D:labels") == \
        ["beat 44° 4.90 kn", "run 150° 5.00 kn"]
    assert _static(ents["/polar/diagram/tws_16kn/optima"], "Points2D:labels") == \
        ["run 160° 8.00 kn"]
    # speed vs TWA: x is the TWA in degrees, ticks labelled in degrees and knots
    x = np.array(_static(ents["/polar/speed_vs_twa/tws_6kn/curve"], "LineStrips2D:strips")[0])
    assert x[:, 0] == pytest.approx(np.arange(44, 151, 2))
    assert _static(ents["/polar/speed_vs_twa/axes/x_labels"], "Points2D:labels")[:3] == \
        ["40°", "60°", "80°"]
    assert "10 kn" in _static(ents["/polar/speed_vs_twa/axes/y_labels"], "Points2D:labels")


def test_crossover_has_a_legend_in_view(polar_rrd) -> None:
    ents = polar_rrd
    cls = _static(ents["/polar/crossover/cells"], "Points2D:class_ids")
    # sails sorted A2, A3, A4, J1, J2 -> ids 1..5; 14 valid cells
    assert len(cls) == 14 and cls[:5] == [4, 4, 1, 1, 3]
    assert _static(ents["/polar/crossover/legend"], "Points2D:labels") == \
        ["A2", "A3", "A4", "J1", "J2"]
    legend = np.array(_static(ents["/polar/crossover/legend"], "Points2D:positions"))
    (x0, x1), (y0, y1) = polar_bounds(POLAR)["crossover"]
    assert np.all((legend[:, 0] > x0) & (legend[:, 0] < x1 - 1.0))
    assert np.all((legend[:, 1] > y0) & (legend[:, 1] < y1))
    (dx0, _dx1), _ = polar_bounds(POLAR)["diagram"]
    dleg = np.array(_static(ents["/polar/diagram/legend"], "Points2D:positions"))
    assert np.all(dleg[:, 0] > dx0)
    assert polar_blueprint(POLAR) is not None
    with pytest.raises(ValueError, match="shape"):
        save_polar_rrd(Path("/nonexistent/never.rrd"), {"tws_kn": [6], "twa_deg": [45, 60],
                                                         "speed_kn": [[1, 2, 3]]})


@pytest.mark.slow
def test_view_of_a_full_polar_json_draws_the_smoothed_curve(tmp_path: Path,
                                                           monkeypatch) -> None:
    """`yachtsim view polar.json` of our JSON (with optima): the VPP's splined curve."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    d = {k: v for k, v in POLAR.items() if k != "dense"}
    d["tws_kn"], d["speed_kn"] = [6, 10], d["speed_kn"][:2]
    d["sail"] = d["sail"][:2]
    d.update(beat_angle_deg=[44, 42], beat_speed_kn=[4.9, 5.9], run_angle_deg=[150, 148],
             run_speed_kn=[5, 6.5], beat_vmg_kn=[4.9 * math.cos(math.radians(44)),
                                                   5.9 * math.cos(math.radians(42))],
             run_vmg_kn=[5 * math.cos(math.radians(30)), 6.5 * math.cos(math.radians(32))])
    pj = tmp_path / "p.json"
    pj.write_text(json.dumps(d))
    out = tmp_path / "p.rrd"
    assert main(["view", str(pj), "--rerun", str(out)]) == 0
    ents = _chunks(out)
    curve = np.array(_static(ents["/polar/speed_vs_twa/tws_6kn/curve"], "LineStrips2D:strips")[0])
    assert len(curve) > 30  # every 2 deg from the beat (44) to the run angle (150)
    assert curve[0, 0] == pytest.approx(44.0) and curve[-1, 0] == pytest.approx(150.0)
    assert "/polar/diagram/tws_10kn/optima" in ents


@pytest.mark.slow
def test_polar_command_rerun_has_dense_curves_and_optima(tmp_path: Path, capsys) -> None:
    out = tmp_path / "p.rrd"
    rc = main(["polar", str(ROOT / "scenarios" / "boats" / "yd41.toml"), "--tws-kn", "10",
               "--twa-deg", "60,90,120", "--rerun", str(out), "--json"])
    capsys.readouterr()
    assert rc == 0
    ents = _chunks(out)
    curve = _static(ents["/polar/diagram/tws_10kn/curve"], "LineStrips2D:strips")[0]
    assert len(curve) > 20
    labels = _static(ents["/polar/diagram/tws_10kn/optima"], "Points2D:labels")
    assert labels[0].startswith("beat ") and labels[1].startswith("run ")


def _tack(n: int = 300) -> dict[str, np.ndarray]:
    t = 0.2 * np.arange(n)
    heading = np.where(t < 30, 320.0, 40.0)
    v = 4.0
    north = np.cumsum(v * np.cos(np.radians(heading))) * 0.2
    east = np.cumsum(v * np.sin(np.radians(heading))) * 0.2
    twa = np.where(t < 30, 40.0, -40.0)
    return {"t_s": t, "heading_deg": heading, "twa_deg": twa, "tws_kn": 12 + 0 * t,
            "north_m": north, "east_m": east}


def test_true_wind_and_beat_angle_from_the_tracks() -> None:
    tr = _tack()
    assert true_wind({"b": tr}) == pytest.approx((0.0, 12.0), abs=1e-9)
    tr2 = dict(tr, **{"wind.t_s": tr["t_s"], "wind.twd_deg": 355.0 + 0 * tr["t_s"]})
    assert true_wind({"b": tr2})[0] == pytest.approx(355.0)
    assert beat_angle_deg({"b": tr}) == pytest.approx(40.0)
    assert true_wind({"b": {"t_s": tr["t_s"]}}) is None


def test_tactical_view_ladder_marks_laylines_and_start_line(tmp_path: Path) -> None:
    tr = _tack()
    course = {"marks": {"windward": (400.0, 0.0)}, "start_line": ((0.0, -50.0), (0.0, 50.0))}
    p = save_run_rrd(tmp_path / "t.rrd", {"boat": tr}, course=course)
    ents = _chunks(p)
    labels = _static(ents["/tactical/ladder/labels"], "Points2D:labels")
    assert "start" in labels and "+100 m upwind" in labels
    for rung in _static(ents["/tactical/ladder"], "LineStrips2D:strips"):
        d = np.diff(np.array(rung), axis=0)[0]
        assert abs(d[1]) < 1e-6 * abs(d[0])  # wind from the north: rungs run east-west
    assert _static(ents["/tactical/wind"], "Arrows2D:labels") == ["true wind from 0°, 12.0 kn"]
    vec = _static(ents["/tactical/wind"], "Arrows2D:vectors")[0]
    assert vec[0] == pytest.approx(0.0, abs=1e-6) and vec[1] > 0  # blowing south: down
    assert _static(ents["/tactical/marks"], "Points2D:labels") == ["windward"]
    lay = [np.array(s) for s in _static(ents["/tactical/laylines"], "LineStrips2D:strips")]
    assert len(lay) == 2
    for s in lay:  # from the mark (east 0, north 400 -> screen (0, -400)) back downwind at 40°
        assert s[0] == pytest.approx([0.0, -400.0], abs=1e-6)
        d = s[1] - s[0]
        assert math.degrees(math.atan2(abs(d[0]), d[1])) == pytest.approx(40.0, abs=1e-6)
    assert _static(ents["/tactical/start_line"], "LineStrips2D:labels") == ["start line"]
    ticks = _static(ents["/tactical/track/boat/time"], "Points2D:labels")
    assert ticks == ["0 s", "10 s", "20 s", "30 s", "40 s", "50 s"]  # about 6 ticks


def test_start_lines_from_a_scenario_a_live_log_and_lat_lon() -> None:
    from types import SimpleNamespace

    from yachtsim.logs.rerun_tactical import start_line_course
    from yachtsim.sim.logging import scenario_course

    from yachtsim.cli.view import _course

    def setup(start):
        return SimpleNamespace(scenario=SimpleNamespace(section=lambda name: dict(start)))

    assert scenario_course(setup({"pin_m": [0, -150], "committee_m": [10, 150]}),
                           (59.47, 24.8)) == {"start_line": ((0.0, -150.0), (10.0, 150.0))}
    assert scenario_course(setup({}), (59.47, 24.8)) is None
    # 0.001 deg of latitude north of the origin at 59.47 N: a meridian degree is
    # 111132.95 - 559.82 cos 2phi + 1.18 cos 4phi = 111132.95 + 270.8 - 0.6 = 111403 m -> 111.4 m
    c = scenario_course(setup({"pin_deg": [59.471, 24.8], "committee_deg": [59.47, 24.8]}),
                        (59.47, 24.8))
    assert c["start_line"][0][0] == pytest.approx(111.4, abs=0.1)
    assert c["start_line"][1] == pytest.approx((0.0, 0.0), abs=1e-6)
    meta = {"live": {k: repr(v) for k, v in {"pin_north_m": 0.0, "pin_east_m": -150.0,
                                             "committee_north_m": 10.0,
                                             "committee_east_m": 150.0}.items()}}
    assert _course(meta) == start_line_course((0, -150), (10, 150))
    assert _course({"run": {}}) is None


def test_map_zoom_fits_the_area() -> None:
    from yachtsim.logs.rerun_tactical import map_zoom

    # 1000 m over 250 px at the equator: 4 m/px; a zoom-z tile of 256 px spans
    # 40 075 016 / 2^z m, so 2^z = 40 075 016 / (256 x 4) = 39 136 -> z = 15.26 -> 15.25
    assert map_zoom((0.0, 1000.0, 0.0, 10.0), 0.0) == 15.25
    # at 60 N the tiles are half as wide: one level less
    assert map_zoom((0.0, 1000.0, 0.0, 10.0), 60.0) == 14.25
