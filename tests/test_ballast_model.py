"""Boat-model fields of ORC 3.4-3.5 (canting keel, boards, water ballast, hydrofoils): the
shipped examples load, the ORC 3.4.4 tank defaults by hand, and every cross-check fires."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import pytest
from yachtsim.forces.boat import boat_from_dict, hull_parameters, load_boat
from yachtsim.forces.constants import G
from yachtsim.forces.errors import UserError

BOATS = Path(__file__).resolve().parents[1] / "scenarios" / "boats"


def _data(name: str) -> dict:
    return tomllib.loads((BOATS / name).read_text())


def test_shipped_examples_load_with_their_features():
    c = load_boat(BOATS / "canting.toml")
    assert c.keel.max_cant_deg == 38.0 and c.centreboard.kind == "daggerboard"
    assert c.water_ballast.volume_m3 == 1.0 and c.water_ballast.kind == "standard"
    f = load_boat(BOATS / "foiler.toml")
    assert f.hydrofoil.area_m2 == 0.40 and f.hydrofoil.cl_max == 0.9


def test_orc_344_tank_defaults_by_hand():
    from yachtsim.forces.stability.ballast import tank
    from yachtsim.forces.stability.righting import crew_moment

    b = load_boat(BOATS / "canting.toml")
    hp = hull_parameters(b)
    _, carm, _ = crew_moment(b, hp, 270.0)
    # CARM: 3 crew of 90 kg, LSM0 > 4.9 m: one on the rail over 0.53 m of deck,
    # 2.6 (1 - (0.53/15.24)^2 / 3) = 2.598952 m
    assert carm == pytest.approx(2.6 * (1 - (0.53 / 15.24) ** 2 / 3), rel=1e-9)
    t = tank(b, hp.loa_m, hp.lwl_m, carm)
    assert t.mass_kg == pytest.approx(1025.0)  # 1.0 m^3 of seawater
    assert t.vcg_m == pytest.approx(0.5 * 1.20)  # 0.50 x freeboard aft
    # 0.70 LOA from the bow = 10.668 m, minus the bow overhang 0.6 (15.24 - 15.00) = 0.144
    assert t.lcg_m == pytest.approx(10.524)
    assert t.arm_m == pytest.approx(0.9 * carm)


def test_tank_righting_moment_and_centred_fresh_ballast():
    import numpy as np
    from yachtsim.forces.hydro import build_hydro
    from yachtsim.forces.stability import righting_moment

    b = load_boat(BOATS / "canting.toml")
    full = build_hydro(b, water_ballast=True)
    centre = build_hydro(b, water_ballast="centre")
    empty = build_hydro(b)
    arm = full.stability.water_ballast_moment_kgm / 1025.0
    phi = math.radians(20.0)
    rm = float(righting_moment(full, phi, 4.0, 1.0).ballast_Nm)
    # 1025 g (arm cos 20 - (0.6 - 0) sin 20): the boat's VCG is not given (waterline)
    assert rm == pytest.approx(1025 * G * (arm * math.cos(phi) - 0.6 * math.sin(phi)))
    assert float(righting_moment(centre, phi, 4.0, 1.0).ballast_Nm) == 0.0
    assert centre.hp.displacement_kg == full.hp.displacement_kg \
        == pytest.approx(empty.hp.displacement_kg + 1025.0)
    # odd in heel
    r2 = righting_moment(full, np.array([-phi, phi]), 4.0, 1.0).ballast_Nm
    assert r2[0] == pytest.approx(-r2[1])


BAD = [  # (file, path, value, fragment)
    ("canting.toml", ("keel", "ballast_kg"), 0.0, "a canting keel"),
    ("canting.toml", ("centreboard", "lateral_offset_m"), 0.8, "is on the centreline"),
    ("canting.toml", ("centreboard", "retract_fraction"), 1.5, "must be between 0 and 1"),
    ("canting.toml", ("water_ballast", "volume_m3"), 5.0, "at most 60 % of the displacement"),
    ("canting.toml", ("water_ballast", "volume_m3"), 0.0, "must be"),
    ("canting.toml", ("water_ballast", "arm_m"), 2.9, "at most half the beam"),
    ("canting.toml", ("water_ballast", "vcg_m"), 1.9, "at most the freeboard"),
    ("canting.toml", ("water_ballast", "lcg_m"), 20.0, "must lie within the hull"),
    ("canting.toml", ("water_ballast", "kind"), "salt", "standard"),
    ("canting.toml", ("stability", "water_ballast_kg"), 500.0, "give the water ballast once"),
    ("foiler.toml", ("hydrofoil", "cl_max"), 1.2, "must be between 0.05 and 0.9"),
    ("foiler.toml", ("hydrofoil", "span_m"), 8.0, "aspect ratio"),
    ("foiler.toml", ("hydrofoil", "lateral_arm_m"), 3.5, "at most 1.5 x the beam"),
    ("foiler.toml", ("stability", "dss_area_m2"), 0.3, "either a DSS foil"),
]


@pytest.mark.parametrize("name,path,value,fragment", BAD,
                         ids=[".".join(b[1]) + f"={b[2]}" for b in BAD])
def test_each_gate_fires(name, path, value, fragment):
    d = copy.deepcopy(_data(name))
    d.setdefault(path[0], {})[path[1]] = value
    with pytest.raises(UserError) as e:
        boat_from_dict(d, name)
    msg = str(e.value)
    assert fragment in msg and f"{path[0]}." in msg, msg


def test_bilgeboards_need_a_lateral_offset():
    d = _data("canting.toml")
    d["centreboard"]["kind"] = "bilgeboards"
    with pytest.raises(UserError, match="bilge boards sit off the centreline"):
        boat_from_dict(d, "canting.toml")
    d["centreboard"].update(lateral_offset_m=1.2, inclination_deg=10.0, retract_fraction=0.6)
    b = boat_from_dict(d, "canting.toml")
    assert b.centreboard.retract_fraction == 0.6


def test_a_foil_that_can_never_lift_the_boat_is_refused():
    # eq. 3.11: 640 kg on 0.012 m^2 at CL 0.9:
    # sqrt(640 g / (0.5 1025 0.9 0.012)) = 33.67 m/s = 65.5 kn
    d = _data("foiler.toml")
    d["hydrofoil"].update(area_m2=0.012, span_m=0.5)
    with pytest.raises(UserError, match=r"hydrofoil.area_m2 = 0.012: the take-off speed "
                                        r"\(ORC eq. 3.11\) would be 65 kn"):
        boat_from_dict(d, "foiler.toml")
