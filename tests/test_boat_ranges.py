"""The field ranges and cross-checks admit the boats users race and refuse impossible ones.

Four boats built to published main dimensions (rounded; the remaining fields are typical
values, not measurements) load without an error or a warning, and their forces can be built:
a Class 40 (12.19 m, about 4.5 t, water ballast, twin rudders), an IMOCA 60 (18.28 m, about
8 t, canting keel, foils as a DSS), a foiling sportboat in the spirit of the Persico 69F
(6.9 m, about 0.4 t, foils as a daggerboard) and a 100 ft maxi (30.48 m, about 30 t, canting
keel). Every numeric field of the model has a lower and an upper bound.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import warnings

import pytest
from yachtsim.forces.boat import boat_from_dict, hull_parameters, model
from yachtsim.forces.errors import UserError

SPIN_FIELDS = ("name", "type")


def _boat(name, loa, lwl, bmax, bwl, tc, tmax, vol, mass, keel, rudder, rig, sails, crew,
          **extra):
    d = {"name": name,
         "hull": {"loa_m": loa, "lwl_m": lwl, "beam_max_m": bmax, "bwl_m": bwl, "tc_m": tc,
                  "draft_max_m": tmax, "volume_m3": vol},
         "keel": keel, "rudders": [rudder], "rig": rig, "crew": crew, "mass": {"mass_kg": mass},
         **sails}
    for k, v in extra.items():
        d.setdefault(k, {}).update(v) if isinstance(v, dict) and k in d else d.__setitem__(k, v)
    return d


CLASS40 = _boat(
    "Class 40", 12.19, 12.0, 4.5, 3.7, 0.36, 3.0, 4.2, 4500.0,
    {"root_chord_m": 0.62, "tip_chord_m": 0.48, "span_m": 2.55, "thickness_ratio": 0.13,
     "bulb_length_m": 2.2, "bulb_width_m": 0.38, "bulb_height_m": 0.36, "ballast_kg": 1750.0},
    {"root_chord_m": 0.36, "tip_chord_m": 0.24, "span_m": 1.55, "twin": True,
     "lateral_offset_m": 1.5, "inclination_deg": 12.0, "x_root_le_m": 11.7},
    {"p_m": 17.6, "e_m": 6.3, "i_m": 17.4, "j_m": 5.3, "isp_m": 19.0, "tps_m": 7.8,
     "bas_m": 1.2, "hbi_m": 1.4},
    {"headsails": [{"name": "jib", "hlu_m": 17.5, "hlp_m": 5.2}],
     "spinnakers": [{"name": "A2", "type": "asymmetric_centreline", "area_m2": 215.0}],
     "flying_headsails": [{"name": "code0", "hlu_m": 19.5, "area_m2": 95.0, "tack_m": 2.4}]},
    {"weight_kg": 180.0}, stability={"water_ballast_kg": 750.0})

IMOCA = _boat(
    "IMOCA 60", 18.28, 18.0, 5.85, 4.6, 0.42, 4.5, 7.2, 8000.0,
    {"root_chord_m": 0.70, "tip_chord_m": 0.55, "span_m": 4.0, "thickness_ratio": 0.15,
     "bulb_length_m": 3.0, "bulb_width_m": 0.46, "bulb_height_m": 0.46, "ballast_kg": 3100.0,
     "max_cant_deg": 38.0},
    {"root_chord_m": 0.45, "tip_chord_m": 0.30, "span_m": 2.3, "twin": True,
     "lateral_offset_m": 2.2, "inclination_deg": 15.0, "x_root_le_m": 17.4},
    {"p_m": 26.5, "e_m": 8.2, "i_m": 26.0, "j_m": 6.8, "isp_m": 28.0, "tps_m": 9.5,
     "bas_m": 1.6, "hbi_m": 2.0},
    {"headsails": [{"name": "J2", "hlu_m": 26.5, "hlp_m": 6.9}],
     "spinnakers": [{"name": "FR0", "type": "asymmetric_centreline", "area_m2": 560.0}],
     "flying_headsails": [{"name": "J0", "hlu_m": 28.5, "area_m2": 250.0, "tack_m": 2.0}]},
    {"weight_kg": 190.0}, stability={"dss_area_m2": 1.6, "dss_arm_m": 3.4})

FOILER = _boat(
    "foiling sportboat", 6.9, 6.5, 2.25, 1.45, 0.17, 1.45, 0.60, 640.0,
    {"root_chord_m": 0.30, "tip_chord_m": 0.26, "span_m": 1.25, "thickness_ratio": 0.10,
     "bulb_length_m": 0.9, "bulb_width_m": 0.16, "bulb_height_m": 0.16, "ballast_kg": 90.0},
    {"root_chord_m": 0.22, "tip_chord_m": 0.16, "span_m": 1.25, "x_root_le_m": 6.55},
    {"p_m": 9.2, "e_m": 3.0, "i_m": 8.0, "j_m": 2.4, "isp_m": 9.0, "tps_m": 3.6,
     "bas_m": 0.5, "hbi_m": 0.5},
    {"headsails": [{"name": "jib", "hlu_m": 8.1, "hlp_m": 2.3}],
     "spinnakers": [{"name": "gennaker", "type": "asymmetric_centreline", "area_m2": 50.0}]},
    {"weight_kg": 240.0, "hiking": "hiking", "sportboat": True, "z_m": 0.6},
    centreboard={"kind": "daggerboard", "root_chord_m": 0.25, "tip_chord_m": 0.20,
                 "span_m": 1.6, "thickness_ratio": 0.12, "lateral_offset_m": 0.0})

MAXI = _boat(
    "100 ft maxi", 30.48, 30.0, 7.8, 6.0, 0.75, 6.5, 27.0, 30000.0,
    {"root_chord_m": 1.25, "tip_chord_m": 1.0, "span_m": 5.7, "thickness_ratio": 0.14,
     "bulb_length_m": 4.8, "bulb_width_m": 0.95, "bulb_height_m": 0.9, "ballast_kg": 11000.0,
     "max_cant_deg": 40.0},
    {"root_chord_m": 0.85, "tip_chord_m": 0.55, "span_m": 3.0, "twin": True,
     "lateral_offset_m": 2.4, "inclination_deg": 10.0, "x_root_le_m": 28.8},
    {"p_m": 42.0, "e_m": 12.8, "i_m": 43.0, "j_m": 11.5, "isp_m": 46.0, "tps_m": 17.0,
     "spl_m": 11.5, "bas_m": 2.2, "hbi_m": 2.5},
    {"headsails": [{"name": "J1", "hlu_m": 44.0, "hlp_m": 11.8}],
     "spinnakers": [{"name": "A2", "type": "asymmetric_centreline", "area_m2": 850.0},
                    {"name": "S2", "type": "symmetric", "slu_m": 45.0, "sfl_m": 26.0,
                     "shw_m": 24.0}],
     "flying_headsails": [{"name": "code0", "hlu_m": 47.0, "area_m2": 400.0}]},
    {"weight_kg": 2200.0, "z_m": 1.6})

BOATS = {"class40": CLASS40, "imoca": IMOCA, "foiler": FOILER, "maxi": MAXI}


@pytest.mark.parametrize("name", list(BOATS))
def test_real_classes_load_without_warnings(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        boat = boat_from_dict(copy.deepcopy(BOATS[name]), f"{name}.toml")
    hp = hull_parameters(boat)
    assert hp.lwl_m == BOATS[name]["hull"]["lwl_m"]
    from yachtsim.forces.aero import build_aero
    from yachtsim.forces.hydro import build_hydro

    aero, hydro = build_aero(boat), build_hydro(boat)
    assert aero.inventory()["sails"] and math.isfinite(hydro.rm4_m)


def _with(d, path, value):
    d = copy.deepcopy(d)
    t = d
    for k in path[:-1]:
        t = t[k]
    t[path[-1]] = value
    return d


IMPOSSIBLE = [  # (boat, path, value, fragment of the message)
    (MAXI, ("hull", "lwl_m"), 30000.0, "hull.lwl_m = 30000.0: must be between 2 and 40 m"),
    (CLASS40, ("mass", "mass_kg"), 45000.0, "does not float on the hull"),
    (CLASS40, ("mass", "mass_kg"), 4.5, "mass.mass_kg = 4.5: must be between 20 and 250000 kg"),
    (IMOCA, ("keel", "ballast_kg"), 80000.0, "must weigh less than the whole boat"),
    (FOILER, ("rudders", 0, "span_m"), 115.0, "must be between 0.05 and 8 m"),
    (FOILER, ("rig", "p_m"), 30.2, "must be at most 3.5 x the waterline length"),
    (CLASS40, ("spinnakers", 0, "area_m2"), 2900.0, "must be at most 6 x ISP x max(J, SPL, TPS)"),
    (IMOCA, ("crew", "weight_kg"), 6000.0, "must be between 30 and 4000 kg"),
    (MAXI, ("keel", "span_m"), 7.9, "must not exceed hull.draft_max_m"),
]


@pytest.mark.parametrize("boat,path,value,fragment", IMPOSSIBLE,
                         ids=[".".join(map(str, c[1])) for c in IMPOSSIBLE])
def test_impossible_variants_are_refused(boat, path, value, fragment):
    with pytest.raises(UserError) as e:
        boat_from_dict(_with(boat, path, value), "b.toml")
    assert fragment in str(e.value)
    assert len(e.value.problems) >= 1


def _numeric_fields():
    for cls in (model.Hull, model.Foil, model.Keel, model.Rudder, model.Centreboard,
                model.TrimTab, model.Propeller, model.Stability, model.Crew, model.RigConfig,
                model.Rig, model.Mainsail, model.Headsail, model.Spinnaker,
                model.FlyingHeadsail, model.Mizzen, model.MassProperties, model.Dynamics):
        for f in dataclasses.fields(cls):
            tp = str(f.type)
            if ("float" in tp or "int" in tp) and "tuple" not in tp:
                yield cls.__name__, f


def test_every_numeric_field_has_a_range():
    missing = [f"{c}.{f.name}" for c, f in _numeric_fields()
               if f.metadata.get("min") is None or f.metadata.get("max") is None]
    assert not missing, missing
