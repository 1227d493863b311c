"""Manoeuvres and legs as a coach reads them (issue 15, item 2): every kind on a scripted log
and on the shipped real logs (counted by hand, below), motoring, pre-start and post-finish,
per-manoeuvre losses by the project's one distance-lost definition."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from yachtsim.logs.imports import import_log
from yachtsim.sim.estimation import (
    LEG_KINDS,
    count_kinds,
    detect_legs,
    detect_manoeuvres,
    estimate_state,
    sample_labels,
    with_constant_wind,
)
from yachtsim.sim.estimation.manoeuvres import circ_mean
from yachtsim.sim.estimation.synthetic import kinematic_track, scripted_track

DATA = Path(__file__).parent / "data"
KN = 1852 / 3600


def _analyse(est, **kw):
    lab, window, notes = sample_labels(est, **kw)
    mot = lab == LEG_KINDS.index("motoring")
    out = (lab == LEG_KINDS.index("prestart")) | (lab == LEG_KINDS.index("postfinish"))
    mans = detect_manoeuvres(est, exclude=mot, outside_race=out, loa_m=12.5)
    return mans, detect_legs(est, mans, labels=lab), window, notes


@pytest.fixture(scope="module")
def course():
    """Tack, bear away at the windward mark, gybe, luff up at the leeward mark, a penalty
    circle, tack."""
    script = [(150, -84), (350, -108), (550, -60), (750, -108), (950, 360), (1150, -84)]
    track, truth = scripted_track(script, duration_s=1350, seed=4)
    return track, truth, estimate_state(track)


def test_every_kind_on_a_scripted_course(course):
    _, _, est = course
    mans, legs, _, _ = _analyse(est)
    assert [m.kind for m in mans] == ["tack", "mark_windward", "gybe", "mark_leeward", "turn",
                                      "tack"]
    for m, t in zip(mans, (150, 350, 550, 750, 950, 1150), strict=True):
        assert t - 2 <= m.t_s <= t + 12 and m.t_start_s <= m.t_s <= m.t_end_s
    tack, wmark, gybe, lmark, turn, _ = mans
    assert tack.includes == ("tack",) and tack.heading_change_deg == pytest.approx(84, abs=5)
    assert wmark.twa_before_deg == pytest.approx(-42, abs=4)
    assert wmark.twa_after_deg == pytest.approx(-150, abs=4)
    assert gybe.includes == ("gybe",) and gybe.heading_change_deg == pytest.approx(60, abs=5)
    assert abs(gybe.twa_before_deg) > 140 and np.sign(gybe.twa_before_deg) != np.sign(
        gybe.twa_after_deg)
    assert lmark.twa_after_deg == pytest.approx(42, abs=4)
    assert sorted(turn.includes) == ["gybe", "tack"] and turn.heading_change_deg == \
        pytest.approx(-360, abs=10)
    assert [lg.kind for lg in legs] == ["upwind", "downwind", "upwind"]
    assert [lg.tacks for lg in legs] == [1, 0, 1] and legs[1].gybes == 1


def test_per_manoeuvre_losses_use_the_one_distance_lost(course):
    """The tack's loss is sim.losses.distance_lost from the start of the turn to the
    recovery against the entry VMG along the wind: recomputed here from the track."""
    from yachtsim.sim.losses import distance_lost

    track, truth, est = course
    m = _analyse(est)[0][0]
    assert m.entry_speed_kn == pytest.approx(
        float(np.interp(140.0, truth["t_s"], truth["speed_mps"])) / KN, abs=0.15)
    assert m.min_speed_kn < 0.8 * m.entry_speed_kn
    assert 15 < m.time_to_recover_s < 60 and 5 < m.duration_s < 30
    t = est.t_s
    i0 = int(np.searchsorted(t, m.t_start_s))
    i1 = int(np.searchsorted(t, max(m.t_start_s + m.time_to_recover_s, m.t_end_s + 10)))
    sel = (t >= m.t_start_s - 30) & (t < m.t_start_s)
    rate = float(np.mean(est.vn_mps[sel]))  # wind from the north: the wind axis is north
    ref = distance_lost(est.north_m, est.east_m, t, i0, i1, 0.0, rate, 12.5)
    assert m.reference == "wind axis"
    assert m.distance_lost_m == pytest.approx(float(ref["distance_lost_m"]), abs=1.5)
    assert m.distance_lost_boat_lengths == pytest.approx(m.distance_lost_m / 12.5)
    assert 2.0 < m.distance_lost_m < 25.0
    d = m.to_dict()
    for key in ("entry_speed_kn", "min_speed_kn", "time_to_recover_s", "distance_lost_m",
                "distance_lost_boat_lengths", "heading_change_deg", "duration_s"):
        assert key in d


@pytest.mark.slow
def test_gybe_near_dead_downwind_and_no_gybe_without_a_course_change():
    """Running at TWA 172: a gybe to -172 (a 16 deg turn) is one gybe; running on at 178
    with the wind instrument's noise flipping the side is none (circular statistics:
    +-178 deg average to 180, not to 0)."""
    track, _ = scripted_track([(300, 16)], twa0_deg=172.0, duration_s=600, seed=7)
    est = estimate_state(track)
    mans = detect_manoeuvres(est)
    assert [m.kind for m in mans] == ["gybe"]
    assert abs(mans[0].heading_change_deg) == pytest.approx(16, abs=4)
    assert abs(circ_mean(np.radians([178.0, -178.0]))) == pytest.approx(math.pi)
    track, _ = scripted_track([], twa0_deg=179.0, duration_s=600, seed=8)
    est = estimate_state(track)
    assert detect_manoeuvres(est) == []


def test_drifting_and_moored_boats_do_not_manoeuvre():
    track, _ = kinematic_track(seed=2, speed_kn=0.8, current_n_kn=0, current_e_kn=0)
    est = estimate_state(track)
    assert detect_manoeuvres(est) == []  # tacks at 0.8 kn: below the 1.5 kn entry speed
    track, _ = import_log(DATA / "merrimac-excerpt.nmea")
    assert detect_manoeuvres(estimate_state(track)) == []


@pytest.mark.parametrize("rpm", [False, True])
def test_motoring_segment_is_detected(rpm):
    """Five minutes motoring into the wind at 6 kn (12 kn of wind, TWA 5): a motoring leg,
    from the wind alone or from a logged engine rpm; no manoeuvres in it."""
    track, truth = scripted_track([(150, -84), (900, 84)], duration_s=1200,
                                  motoring=(400, 700), log_rpm=rpm, seed=3)
    est = estimate_state(track)
    mans, legs, _, _ = _analyse(est)
    mot = [lg for lg in legs if lg.kind == "motoring"]
    assert len(mot) == 1
    assert mot[0].t_start_s == pytest.approx(400, abs=40)
    assert mot[0].t_end_s == pytest.approx(700, abs=40)
    assert [m.kind for m in mans] == ["tack", "tack"]
    assert not any(400 < m.t_s < 700 for m in mans)


def test_engine_off_is_never_motoring():
    track, _ = scripted_track([(150, -84)], duration_s=900, motoring=(400, 700), log_rpm=True)
    off = replace(track, engine_rpm=np.zeros(len(track)))
    _, legs, _, _ = _analyse(estimate_state(off))
    assert "motoring" not in [lg.kind for lg in legs]


def test_prestart_and_postfinish_from_the_gun_and_finish(course):
    _, _, est = course
    mans, legs, window, notes = _analyse(est, gun_s=300.0, finish_s=1000.0)
    assert [lg.kind for lg in legs][0] == "prestart" and legs[0].t_end_s <= 300.0 + 1
    assert legs[-1].kind == "postfinish" and legs[-1].t_start_s == pytest.approx(1000, abs=2)
    assert window.how == "start: gun; finish: finish"
    assert not any("heuristic" in n for n in notes)
    # the penalty circle at 950 s is inside the race; the tack at 1150 s is after it
    assert [m.kind for m in mans] == ["tack", "mark_windward", "gybe", "mark_leeward", "turn",
                                      "tack"]
    # no marks outside the race: the bear-away at 350 s before a gun at 400 s is a turn
    mans, _, _, _ = _analyse(est, gun_s=400.0)
    assert mans[1].kind == "turn" and "outside the race" in mans[1].notes[0]


def test_legs_have_the_coach_numbers(course):
    from yachtsim.sim.estimation import Targets
    from yachtsim.vpp.polar_io import read_polar

    _, _, est = course
    tg = Targets.from_polar(read_polar(DATA / "club-cruiser-speed-guide.csv"))
    mans, _, _, _ = _analyse(est)
    lab, _, _ = sample_labels(est, targets=tg)
    legs = detect_legs(est, mans, labels=lab, targets=tg)
    up = legs[0]
    assert up.tws_kn == pytest.approx(12.0, abs=0.3) and up.twd_deg == pytest.approx(0, abs=2)
    assert up.twa_deg == pytest.approx(42, abs=3)
    assert up.vmg_kn == pytest.approx(up.speed_kn * math.cos(math.radians(42)), abs=0.4)
    # the speed guide's 12 kn, 42 deg target: the scripted log sails its own made-up polar
    assert up.target_speed_kn == pytest.approx(float(tg.speed(12.0, 42.0)[0]), abs=0.2)
    assert up.speed_pct == pytest.approx(100 * up.speed_kn / up.target_speed_kn, rel=0.02)
    assert math.isfinite(up.vmg_pct) and math.isnan(legs[1].target_vmg_kn) is False
    assert up.starboard_s > 0 and up.port_s > 0
    assert up.lifted_s + up.headed_s <= up.duration_s  # a steady wind: little of either


# ----------------------------------------------------------------- the shipped real logs
def _real(name, **kw):
    from yachtsim.logs.imports import apply_time_offsets
    from yachtsim.sim.estimation import detect_time_offsets

    track, _ = import_log(DATA / name)
    offs = {o.channel: o.offset_s for o in detect_time_offsets(track) if o.significant}
    est = estimate_state(apply_time_offsets(track, offs))
    return _analyse(est, **kw)


def test_tallinn_2024_05_08_counted_by_hand():
    """Counted by hand from the log (times on the GPS clock, minutes from 15:38:37 UTC): the
    log starts racing upwind on starboard; tacks at 15.9, 34.0, 38.0 and 51.1 (COG 265 -> 5,
    338 -> 245, 255 -> 335, 322 -> 238); the windward mark at 56.2 (COG 230 -> 135, AWA 46 ->
    154); a slow gybe on the run at 72.1-73.2 (TWA +165 -> -168, COG 138 -> 116, back to
    129, then down to 90); at 92-106 the AWA
    wobbles about 180 deg on a steady 115 deg COG (no gybe); at 107.1 it gybes onto starboard
    and luffs to a reach after the finish (AWA -170 -> +110)."""
    mans, legs, _, _ = _real("tallinn-2024-05-08-race.csv")
    assert count_kinds(mans) == {"tack": 4, "gybe": 2, "mark_windward": 1, "mark_leeward": 0,
                                 "turn": 0}
    for m, want in zip(mans, (15.9, 34.0, 38.0, 51.1, 56.2, 72.5, 107.1), strict=True):
        assert m.t_start_s - 20 <= want * 60 <= m.t_end_s + 20
    assert [lg.kind for lg in legs] == ["upwind", "downwind"]
    assert legs[0].tacks == 4 and legs[1].gybes == 2


def test_tallinn_2024_05_15_counted_by_hand():
    """Counted by hand: a pre-start of two course reversals (at 1.3 min COG 224 -> 26 and at
    3.2 min 27 -> 229, reaching away from the line and back), the beat from about 5 min with
    tacks at 8.8, 24.9, 28.1 and 31.3; becalmed 38-47 min; the windward mark at 53.8 (a tack
    onto port and the bear-away 10 s later: one rounding by the 30 s merge rule); a slow run
    with no gybe; from 83 min drifting at 0.1-0.3 kn; from 152 min motoring home at 5 kn in
    3 kn of wind (AWA 40 deg at 2.6 kn apparent)."""
    mans, legs, window, notes = _real("tallinn-2024-05-15-race.csv")
    assert count_kinds(mans) == {"tack": 4, "gybe": 0, "mark_windward": 1, "mark_leeward": 0,
                                 "turn": 2}
    assert [m.kind for m in mans][:2] == ["turn", "turn"]
    assert [lg.kind for lg in legs] == ["prestart", "upwind", "downwind", "postfinish",
                                        "motoring"]
    assert legs[1].t_start_s / 60 == pytest.approx(5.0, abs=1.0)
    assert legs[4].t_start_s / 60 == pytest.approx(151, abs=3)
    assert window.how == "start: heuristic; finish: heuristic"
    assert any("heuristics" in n for n in notes)


def test_gps_watch_track_without_wind_counted_by_hand():
    """The GPX excerpt (13 min, positions only): a mid-turn start, then turns at 2.2 min
    (COG 305 -> 175, with back-and-forth to 3.6 min), 4.5 (166 -> 264) and 9.0 (264 -> 180).
    Without wind they are only turns, and there are no legs; with a wind they are named."""
    track, _ = import_log(DATA / "tallinn-2023-09-27-excerpt.gpx")
    est = estimate_state(track)
    mans, legs, _, notes = _analyse(est)
    assert count_kinds(mans) == {"tack": 0, "gybe": 0, "mark_windward": 0, "mark_leeward": 0,
                                 "turn": 3}
    assert legs == [] and any("--wind" in n for n in notes)
    assert all("no wind" in m.notes[0] for m in mans)
    # with a westerly: the 264 deg leg is a beat, the 180 deg leg a reach
    mans, legs, _, _ = _analyse(with_constant_wind(est, 10 * KN, math.radians(300.0)))
    assert [m.kind for m in mans][-1] == "mark_windward"
