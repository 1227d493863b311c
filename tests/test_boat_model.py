"""Boat data model: loading, validation messages, round trip, derived hull parameters."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
from yachtsim.forces.boat import boat_from_dict, boat_to_dict, hull_parameters, load_boat
from yachtsim.forces.boat.derive import area_curve_exponent, default_crew_weight_kg, lsm_closed_form
from yachtsim.forces.boat.load import dumps_toml
from yachtsim.forces.errors import UserError

BOATS = Path(__file__).resolve().parents[1] / "scenarios" / "boats"
YD41 = BOATS / "yd41.toml"


def minimal() -> dict:
    return {
        "name": "t",
        "hull": {"lwl_m": 10.0, "bwl_m": 3.0, "tc_m": 0.4, "volume_m3": 5.0},
        "rig": {"p_m": 14.0, "e_m": 5.0, "i_m": 14.0, "j_m": 4.5},
    }


def test_all_shipped_boats_load():
    files = sorted(BOATS.glob("*.toml"))
    assert YD41 in files
    for f in files:
        boat = load_boat(f)
        assert boat.name
        hp = hull_parameters(boat)
        assert hp.displacement_kg > 0 and hp.lsm1_m > 0 and hp.btr > 0


def test_yd41_values_from_the_book():
    b = load_boat(YD41)
    assert b.hull.lwl_m == 11.90 and b.hull.bwl_m == 3.18 and b.hull.tc_m == 0.40
    assert b.keel.root_chord_m == 1.00 and b.keel.span_m == 1.90
    assert b.rudder.tip_chord_m == 0.22
    assert b.rig.p_m == 16.60 and b.rig.j_m == 5.10 and b.rig.hbi_m == 1.8
    assert b.headsails[0].hlp_m == 5.40
    assert b.spinnakers[0].area_m2 == 150.0
    assert b.stability.gz_m[2] == (20.0, 0.73)
    hp = hull_parameters(b)
    # Cp = V / (Amax LWL) = 6.05 / (1.051 * 11.90) = 0.48373
    assert hp.cp == pytest.approx(6.05 / (1.051 * 11.90), rel=1e-12)
    # Cm = Amax / (BWL Tc) = 1.051 / (3.18 * 0.40) = 0.82626
    assert hp.cm == pytest.approx(0.826258, rel=1e-5)


def test_round_trip_dict_and_toml(tmp_path):
    b = load_boat(YD41)
    d = boat_to_dict(b)
    b2 = boat_from_dict(d, "x")
    assert dataclasses.replace(b2, source_file="") == dataclasses.replace(b, source_file="")
    p = tmp_path / "again.toml"
    p.write_text(dumps_toml(d))
    b3 = load_boat(p)
    assert dataclasses.replace(b3, source_file="") == dataclasses.replace(b, source_file="")


BAD = [
    # (mutation, expected fragment of the one-line message)
    (lambda d: d["hull"].update(lwll_m=11.0),
     "hull.lwll_m = 11.0: unknown key (did you mean 'lwl_m'?)"),
    (lambda d: d.update(colour="red"), "colour = 'red': unknown key"),
    (lambda d: d["hull"].update(lwl_m=-1.0), "hull.lwl_m = -1.0: must be between 2 and 40 m"),
    (lambda d: d["hull"].update(lwl_m="ten"), "hull.lwl_m = 'ten': must be a number"),
    (lambda d: d["hull"].update(cp=1.2), "hull.cp = 1.2: must be between 0.3 and 0.9"),
    (lambda d: d.update(keel={"root_chord_m": 1.0, "tip_chord_m": 0.7, "span_m": -1.0}),
     "keel.span_m = -1.0: must be between 0.05 and 8 m"),
    (lambda d: d.update(keel={"root_chord_m": 1.0, "tip_chord_m": 0.7}),
     "keel.span_m is missing: required"),
    (lambda d: d.update(spinnakers=[{"name": "s", "type": "symetric", "area_m2": 100.0}]),
     "spinnakers[0].type = 'symetric': allowed: 'symmetric', 'asymmetric_pole', "
     "'asymmetric_centreline'"),
    (lambda d: d.update(spinnakers=[{"name": "s", "type": "symmetric", "slu_m": 15.0}]),
     "spinnakers[0].sfl_m = None: spinnaker 's' of type 'symmetric' with measured girths "
     "needs SLU, SFL and SHW"),
    (lambda d: d.update(headsails=[{"name": "main", "hlu_m": 14.0, "hlp_m": 4.0}]),
     "headsails.name = 'main': sail names must be unique"),
    (lambda d: d.update(stability={"gz_m": [[0.0, 0.0], [20.0, 0.5], [10.0, 0.3]]}),
     "stability.gz_m = [[0.0, 0.0], [20.0, 0.5], [10.0, 0.3]]: heel angles must increase"),
    (lambda d: d.update(rudders=[{"root_chord_m": 0.4, "tip_chord_m": 0.2, "span_m": 1.0,
                                  "twin": True}]),
     "rudders[0].lateral_offset_m = 0.0: twin rudders need a lateral offset"),
    (lambda d: d.pop("rig"), "rig is missing: required table [rig]"),
    (lambda d: d["rig"].update(config={"spreaders": 1.5}),
     "rig.config.spreaders = 1.5: must be an integer"),
    (lambda d: d["hull"].update(loa_m=9.0), "hull.loa_m = 9.0: must be at least hull.lwl_m"),
    (lambda d: d.update(crew={"hiking": "yes"}), "crew.hiking = 'yes': allowed: 'none'"),
]


@pytest.mark.parametrize("mutate,expected", BAD)
def test_bad_inputs_give_one_clear_line(mutate, expected):
    d = minimal()
    mutate(d)
    with pytest.raises(UserError) as info:
        boat_from_dict(d, "boat.toml")
    lines = info.value.problems
    assert any(line.startswith("boat.toml: ") and expected in line for line in lines), lines
    assert all("\n" not in line for line in lines)


def test_every_problem_reported_at_once():
    d = minimal()
    d["hull"]["lwl_m"] = -1.0
    d["hull"]["bwll_m"] = 3.0
    with pytest.raises(UserError) as info:
        boat_from_dict(d, "b.toml")
    assert len(info.value.problems) >= 2


def test_toml_syntax_error_and_missing_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("name = \n")
    with pytest.raises(UserError, match=r"bad.toml: not valid TOML"):
        load_boat(p)
    with pytest.raises(UserError, match=r"nope.toml: no such boat file"):
        load_boat(tmp_path / "nope.toml")


def test_area_curve_exponent_reproduces_cp():
    # n = 1 is a parabolic area curve: Cp = 2/3 exactly
    assert area_curve_exponent(2.0 / 3.0) == pytest.approx(1.0, abs=1e-9)
    for cp in (0.5, 0.55, 0.6):
        n = area_curve_exponent(cp)
        cpn = math.sqrt(math.pi) * math.exp(math.lgamma(n + 1) - math.lgamma(n + 1.5)) / 2
        assert cpn == pytest.approx(cp, abs=1e-9)


def test_lsm_closed_form_uniform_limit():
    # n -> 0 (a prism): s5 uniform over L, variance L^2/12, LSM = 3.9232 L / sqrt(12)
    assert lsm_closed_form(10.0, 0.0, 0.3) == pytest.approx(3.9232 * 10 / math.sqrt(12))


def test_default_crew_weight_eq_4_1():
    # CW = 25.8 * 10^1.4262 = 25.8 * 26.68 = 688.4 kg
    assert default_crew_weight_kg(10.0, 1e5) == pytest.approx(25.8 * 10**1.4262)
    assert default_crew_weight_kg(10.0, 1000.0) == 500.0  # capped at half the light ship
