"""The public Python API: Controls in degrees or radians, observe() for one boat and for an
ensemble, signed speed through the water (docs/conventions.md)."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import KNOT
from yachtsim.forces.wind import WindField
from yachtsim.sim.api import BoatState, Controls, Simulation

BOAT = "scenarios/boats/yd41.toml"


@lru_cache(maxsize=1)
def boat():
    return load_boat(BOAT)


def sim(n: int = 1, speed_ms=3.0) -> Simulation:
    st = BoatState.from_nav(speed_ms=speed_ms, heading_rad=0.5, sail_set=-1, n=n)
    return Simulation.from_parts(boat(), st, WindField(tws_ms=0.0), controller="none",
                                 autotrim=False, dt_s=0.05)


def test_controls_take_degrees_or_radians_not_both():
    c = Controls(rudder_deg=5.0, tab_deg=-2.0, cant_deg=10.0)
    assert c.rudder_rad == pytest.approx(math.radians(5.0))
    assert c.tab_rad == pytest.approx(math.radians(-2.0))
    assert c.cant_rad == pytest.approx(math.radians(10.0))
    with pytest.raises(ValueError, match="rudder_deg or rudder_rad, not both"):
        Controls(rudder_deg=5.0, rudder_rad=0.1)
    s1, s2 = sim(), sim()
    for _ in range(20):
        s1.step(Controls(rudder_deg=10.0))
        s2.step(Controls(rudder_rad=math.radians(10.0)))
    assert s1.observe()["rudder_deg"] == pytest.approx(s2.observe()["rudder_deg"])
    assert s1.observe()["rudder_deg"] > 5.0


def test_observe_gives_floats_for_one_boat_and_arrays_for_an_ensemble():
    one = sim().observe()
    assert all(type(v) is float for v in one.values())
    many = sim(n=3).observe()
    assert all(isinstance(v, np.ndarray) and v.shape == (3,) for v in many.values())
    assert one["speed_kn"] == pytest.approx(3.0 / KNOT)


def test_speed_is_signed_negative_astern_and_sog_unsigned():
    """docs/conventions.md: speed_kn is the signed speed through the water (negative astern);
    sog_kn the unsigned speed over ground."""
    o = sim(speed_ms=-1.5).observe()
    assert o["speed_kn"] == pytest.approx(-1.5 / KNOT)
    assert o["speed_ms"] == pytest.approx(-1.5)
    assert o["sog_kn"] == pytest.approx(1.5 / KNOT)
    assert o["u_ms"] < 0.0
    # the ensemble path: one boat ahead, one astern
    s = Simulation.from_parts(boat(), BoatState.from_nav(speed_ms=np.array([2.0, -2.0]),
                                                         sail_set=-1),
                              WindField(tws_ms=0.0), controller="none", autotrim=False)
    assert np.allclose(s.observe()["speed_ms"], [2.0, -2.0])
    assert np.allclose(s.speed_ms(), [2.0, -2.0])
