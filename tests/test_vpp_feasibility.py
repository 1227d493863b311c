"""Does a steady state exist (vpp/feasibility.py), the static stability of orc roots
(vpp.equilibrium.orc_stable), and the solver's speed bound: hand values on a toy model, the
close-hauled edge and the planing sportboat on the shipped boats."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.vpp.equilibrium import CONVERGED, Equilibrium, orc_stable
from yachtsim.vpp.feasibility import best_margin, heel_balance, speed_root
from yachtsim.vpp.model import OrcTerms

ROOT = Path(__file__).resolve().parents[1]
BOATS = ROOT / "scenarios" / "boats"

A_N, E_N, C_NS2M2, V0_MS = 1000.0, 400.0, 100.0, 3.0
K_NM = 50000.0  # righting moment K sin(heel); heeling moment K flat: sin(heel) = flat


class Toy:
    """drive = A FLAT cos(heel), drag = C (V - V0)^2 + E, HM = K FLAT, RM = K sin(heel):
    the balancing heel is asin(FLAT) and the best drive, A FLAT sqrt(1 - FLAT^2), is A/2 at
    FLAT = 1/sqrt(2) (heel 45 deg), at any speed; the drag is least at V0."""

    sail_sets = ("main+jib",)
    kinds = ("upwind",)
    flat_min = np.array([0.42])
    reef_min = np.array([1.0])
    displacement_kg = 6000.0
    lwl_m = 11.0

    def __init__(self, e_n: float = E_N) -> None:
        self.e_n = e_n

    def orc(self, sail_set, tws_ms, twa_rad, vs_ms, heel_rad, flat, reef, crew):
        v, h, f = (np.asarray(a, dtype=float) for a in (vs_ms, heel_rad, flat))
        z = 0.0 * v
        return OrcTerms(drive_N=A_N * f * np.cos(h), drag_N=C_NS2M2 * (v - V0_MS) ** 2 + self.e_n,
                        heeling_moment_Nm=K_NM * f + z, righting_moment_Nm=K_NM * np.sin(h),
                        heeling_force_N=z, leeway_rad=z, aws_ms=z, awa_rad=z)


def _toy_case(e_n: float):
    eq = Equilibrium(Toy(e_n), "orc")
    s = np.zeros(1, dtype=np.int64)
    lo = np.array([[0.42, 1.0, -1.0, 0.7]])
    hi = np.array([[1.0, 1.0, 1.0, 0.7]])
    free = np.array([[True, False, True, False]])
    return eq, s, lo, hi, free


def test_heel_balance_finds_the_stable_heel_and_the_surge_there():
    # FLAT 0.5: sin(heel) = 0.5, heel 30 deg; drive 1000 x 0.5 x cos 30 = 433.0 N; at V = V0
    # the drag is E = 400 N: surge (433.0 - 400) / 400 = +0.0825
    eq, s, *_ = _toy_case(E_N)
    c = np.array([[0.5, 1.0, 1.0, 0.7]])
    heel, surge, found = heel_balance(eq, c, s, np.array([10.0]), np.array([V0_MS]))
    assert found[0]
    assert heel[0] == pytest.approx(30.0 * DEG, abs=1e-6)
    assert surge[0] == pytest.approx((500.0 * math.cos(30 * DEG) - 400.0) / 400.0, rel=1e-6)


def test_best_margin_is_the_hand_optimum_and_its_sign_decides():
    # best drive A/2 = 500 N at FLAT 1/sqrt(2) = 0.7071 (heel 45 deg), speed V0 = 3 m/s:
    # E = 400 N: margin (500 - 400) / 400 = +0.25, an equilibrium exists where
    # C (V - V0)^2 = 100 N, V = 3 + sqrt(100 / 100) = 4.0 m/s;
    # E = 600 N: margin (500 - 600) / 600 = -0.1667: none at any trim and speed
    for e_n, want in ((400.0, 0.25), (600.0, -1.0 / 6.0)):
        eq, s, lo, hi, free = _toy_case(e_n)
        fz = best_margin(eq, s, np.array([10.0]), np.array([0.7]), lo, hi, free)
        assert fz.margin[0] == pytest.approx(want, abs=1e-4)
        assert fz.controls[0, 0] == pytest.approx(1.0 / math.sqrt(2.0), abs=2e-3)
        assert fz.v_ms[0] == pytest.approx(V0_MS, rel=2e-3)
        assert fz.heel_rad[0] == pytest.approx(45.0 * DEG, abs=0.2 * DEG)
    eq, s, lo, hi, free = _toy_case(400.0)
    fz = best_margin(eq, s, np.array([10.0]), np.array([0.7]), lo, hi, free)
    x, ok = speed_root(eq, fz.controls, s, np.array([10.0]), fz.v_ms)
    assert ok[0] and x[0, 0] == pytest.approx(4.0, rel=1e-5)
    sol = eq.solve(x, fz.controls, s, np.array([10.0]))
    assert sol.status[0] == CONVERGED and sol.x[0, 0] == pytest.approx(4.0, rel=1e-6)


def test_orc_stability_is_det_j_positive_with_a_restoring_roll():
    # the YD-41's close-hauled edge (26 kn, TWA 37 deg, scaled Jacobian): J00 = +0.063 (more
    # speed at the same heel adds drive) but det J = 0.063 x (-1.575) - (-1.229) x 0.131
    # = -0.0996 + 0.1610 = +0.061 > 0: along the roll-balanced states the surge slope is
    # J00 - J01 J10 / J11 = 0.063 - 0.102 = -0.039 < 0, stable (the old per-equation test
    # called it unstable)
    edge = np.array([[[0.063, -1.229], [0.131, -1.575]]])
    assert orc_stable(edge, np.array([False])).tolist() == [True]
    # the stalled low-speed root: more speed, more drive than drag, weak coupling: unstable
    slow = np.array([[[0.4, -0.1], [0.05, -1.5]]])  # det = -0.6 + 0.005 < 0
    assert orc_stable(slow, np.array([False])).tolist() == [False]
    # past the RM peak: the roll does not restore
    assert orc_stable(np.array([[[-0.5, 0.0], [0.0, 0.3]]]), np.array([False])).tolist() == [False]
    # on the spinnaker heel limit (the penalty stands in for ORC's constraint) a surge slope
    # J00 < 0 is enough although the steep penalty makes det J < 0: -0.2 x -1 - (-5) x -0.1
    # = 0.2 - 0.5 = -0.3
    pen = np.array([[[-0.2, -5.0], [-0.1, -1.0]]])
    assert orc_stable(pen, np.array([True])).tolist() == [True]
    assert orc_stable(pen, np.array([False])).tolist() == [False]


@pytest.mark.slow
def test_close_hauled_edge_converges_where_a_steady_state_exists():
    # YD-41, ORC sea. 26 kn TWA 37 deg: the best drive exceeds drag by 0.13 % at FLAT_MIN with
    # REEF 0.75 (a 61 x 61 x 161 brute-force scan: +0.03 %); it was "stalled" (the starts
    # missed the narrow band, and the per-equation stability test rejected the root). 27 kn
    # TWA 38 deg: drive falls 1.6 % short of drag at the best trim and speed (brute force
    # -1.58 %), so no steady state: it was "stalled", now no_equilibrium with that margin.
    from yachtsim.vpp.grids import solve_polar

    from yachtsim.cli.polar import not_converged_lines

    p = solve_polar(BOATS / "yd41.toml", tws_kn=(26, 27), twa_deg=(37, 38))
    assert p.converged.tolist() == [[True, True], [False, False]]
    assert 4.5 < p.speed_kn[0, 0] < 5.5
    assert p.meta["solver"]["rescued"] >= 1  # found from the margin's speed root
    assert p.meta["solver"]["no_equilibrium"] == 2
    assert p.status[1] == ["no_equilibrium", "no_equilibrium"]
    assert p.meta["drive_margin"][1][1] == pytest.approx(-0.0156, abs=0.0005)
    assert "drive 1.6 % short of drag" in not_converged_lines(p)[-1]


def test_planing_sportboat_is_not_capped_by_the_solver_speed_bound():
    # Sprint 570 (LWL 4.8 m) at 27 kn TWA 138 deg: the speed unknown was bounded at
    # Fn 1.2 = 1.2 sqrt(9.81 x 4.8) = 8.23 m/s = 16.00 kn and the optimum sat on it with the
    # sails flattened to 0.71; the bound is Fn 2.4 now and the sails are fuller
    from yachtsim.vpp.grids import solve_polar

    p = solve_polar(BOATS / "sportboat.toml", tws_kn=(27,), twa_deg=(138,))
    v = p.speed_kn[0, 0]
    assert v > 16.5
    assert v < 2.4 * math.sqrt(9.81 * 4.8) / KNOT - 1.0


@pytest.mark.slow
def test_knocked_down_start_does_not_hide_the_de_powered_branch():
    # YD-41, ORC sea, 27 kn TWA 49 deg: the FLAT 0.6 start settles at 48 deg heel and 3.97 kn
    # (a converged, statically stable knocked-down branch); it kept the de-powered starts
    # from being tried and left a 48 % hole between 7.59 kn (TWA 48) and 7.77 kn (TWA 50).
    # Now the de-powered start wins: on the line between its neighbours within 0.5 %, heel
    # about 25 deg like theirs
    from yachtsim.vpp.grids import solve_polar

    p = solve_polar(BOATS / "yd41.toml", tws_kn=(27,), twa_deg=(48, 49, 50))
    v = p.speed_kn[0]
    assert p.converged.all()
    assert v[1] == pytest.approx(0.5 * (v[0] + v[2]), rel=5e-3)
    assert np.all(p.grid["heel_deg"][0] < 30.0)
