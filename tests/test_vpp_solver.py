"""VPP solver machinery on the analytic stand-in model (tests/test_vpp_standin.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_vpp_standin import StandIn
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.vpp.equilibrium import Equilibrium, spinnaker_heel_penalty_N
from yachtsim.vpp.grids import solve_polar, steady_state, trim_table
from yachtsim.vpp.optimise import objective


@pytest.fixture(scope="module")
def polar():
    return solve_polar(StandIn(), check_optimality=True)


def test_residuals_and_status(polar):
    assert polar.n_not_converged == 0
    assert np.all(polar.converged)
    assert np.nanmax(polar.grid["residual_rel"]) < 1e-6
    assert np.nanmax(polar.beat["residual_rel"]) < 1e-6
    assert all(s == "converged" for row in polar.status for s in row)


def test_equilibrium_equations_hold_at_solution(polar):
    """Recompute drive - drag and HM - RM (ORC 3.1, 3.4) directly from the stand-in."""
    m = StandIn()
    i, j = 3, 1  # 12 kn, 60 deg
    v = polar.speed_kn[i, j] * KNOT
    heel = polar.grid["heel_deg"][i, j] * DEG
    flat, reef, crew = (polar.grid[k][i, j] for k in ("flat", "reef", "crew"))
    s = polar.sail_sets.index(polar.sail[i][j])
    t = m.orc(np.array([s]), 12 * KNOT, 60 * DEG, v, heel, flat, reef, crew)
    pen = spinnaker_heel_penalty_N(heel, m.displacement_kg) if s == 1 else 0.0
    assert abs(t.drive_N - t.drag_N - pen) / t.drag_N < 1e-6
    assert abs(t.heeling_moment_Nm - t.righting_moment_Nm) / t.righting_moment_Nm < 1e-6


def test_optimality_by_independent_perturbation(polar):
    """Perturb the trim one control at a time by +/-0.01 and re-solve: no speed gain. The jib
    (upwind) sets follow ORC's de-powering sequence (5.1.3: FLAT to Flat_MIN first, then the
    reef): they are perturbed along it (FLAT while REEF = 1, REEF once FLAT = Flat_MIN);
    the other sets in FLAT and REEF independently; the crew always."""
    from yachtsim.vpp.grids import path_flat_min

    m = StandIn()
    eq = Equilibrium(m, "orc")
    fmin_path = path_flat_min(m)
    rows = []
    for i in range(polar.tws_kn.size):
        for j in range(polar.twa_deg.size):
            s = polar.sail_sets.index(polar.sail[i][j])
            base = [polar.grid[k][i, j] for k in ("flat", "reef", "crew")]
            fp = fmin_path[s]
            for k, d in ((0, 0.01), (0, -0.01), (1, 0.01), (1, -0.01), (2, 0.01), (2, -0.01)):
                c = list(base)
                if np.isfinite(fp) and k < 2:  # one position on the sequence
                    pos = c[0] if c[1] >= 1.0 - 1e-12 else fp - (1.0 - c[1])
                    pos = min(pos + d, 1.0)
                    c[0], c[1] = max(pos, fp), 1.0 - max(fp - pos, 0.0)
                else:
                    c[k] = float(np.clip(c[k] + d, [m.flat_min[s], m.reef_min[s], -1][k], 1.0))
                rows.append((i, j, s, *c))
    r = np.array(rows)
    i, j, s = r[:, 0].astype(int), r[:, 1].astype(int), r[:, 2].astype(int)
    c = np.column_stack([r[:, 3:6], polar.twa_deg[j] * DEG])
    tws = polar.tws_kn[i] * KNOT
    x0 = np.column_stack([polar.speed_kn[i, j] * KNOT, polar.grid["heel_deg"][i, j] * DEG])
    sol = eq.solve(x0, c, s, tws)
    v = np.where(sol.converged, sol.x[:, 0] / KNOT, -np.inf)
    assert np.all(v <= polar.speed_kn[i, j] * (1 + 1e-7))
    assert np.nanmax(polar.grid["optimality_gain"]) < 1e-7


def test_beat_and_run_are_vmg_optima(polar):
    """Moving the beat / run angle by +/-0.5 deg does not raise the VMG."""
    m = StandIn()
    eq = Equilibrium(m, "orc")
    n_checked = 0
    for name, kind in (("beat", 1), ("run", 2)):
        d = getattr(polar, name)
        sails = getattr(polar, f"{name}_sail")
        for i in range(polar.tws_kn.size):
            s = polar.sail_sets.index(sails[i])
            for da in (-0.5, 0.5):
                a = min(d["angle_deg"][i] + da, 180.0) * DEG
                c = np.array([[d["flat"][i], d["reef"][i], d["crew"][i], a]])
                x0 = np.array([[d["speed_kn"][i] * KNOT, d["heel_deg"][i] * DEG]])
                sol = eq.solve(x0, c, np.array([s]), np.array([polar.tws_kn[i] * KNOT]))
                if not sol.converged[0]:  # e.g. would need heel to windward: infeasible
                    continue
                n_checked += 1
                f = objective("orc", sol.x, c, np.array([kind]))[0] / KNOT
                assert f <= d["vmg_kn"][i] * (1 + 1e-7)
    assert n_checked >= 14


def test_trends(polar):
    """Speed rises with TWS at every TWA (the stand-in de-powers, never slows); the beat
    angle narrows and the beat VMG grows with the wind; the run angle widens in light to
    medium air and the run VMG grows."""
    assert np.all(np.diff(polar.speed_kn, axis=0) > -1e-6)
    assert np.all(np.diff(polar.beat["angle_deg"]) < 0.05)
    assert np.all(np.diff(polar.beat["vmg_kn"]) > 0)
    assert np.all(np.diff(polar.run["angle_deg"][:4]) > 0)
    assert np.all(np.diff(polar.run["vmg_kn"]) > 0)
    # de-powering appears in strong wind upwind: flat or reef < 1 at 20 kn 52 deg
    assert min(polar.grid["flat"][-1, 0], polar.grid["reef"][-1, 0]) < 0.99


def test_spinnaker_soft_heel_limit(polar):
    """Under spinnaker the heel stays near 21.5 deg (ORC 5.2.3): the penalty makes the
    optimiser de-power instead of heeling further."""
    spin = np.array([[s == "main+asym" for s in row] for row in polar.sail])
    assert spin.any()
    assert np.all(polar.grid["heel_deg"][spin] < 23.0)
    # 20.5 deg start, 1 % of the weight at 21.5 deg, 8 % at 22.5 deg
    w = 6500 * 9.80665
    assert spinnaker_heel_penalty_N(21.5 * DEG, 6500) == pytest.approx(0.01 * w)
    assert spinnaker_heel_penalty_N(22.5 * DEG, 6500) == pytest.approx(0.08 * w)
    assert spinnaker_heel_penalty_N(20.5 * DEG, 6500) == 0.0


def test_balanced_mode_and_mirror_symmetry():
    m = StandIn()
    a = steady_state(m, 12 * KNOT, 60 * DEG, mode="balanced")
    b = steady_state(m, 12 * KNOT, -60 * DEG, mode="balanced")
    assert a.converged and b.converged
    assert a.residual_rel < 1e-6
    assert a.phi_rad < 0 and a.v_ms < 0  # starboard tack: heel and drift to port
    assert b.phi_rad == pytest.approx(-a.phi_rad, rel=1e-6)
    assert b.v_ms == pytest.approx(-a.v_ms, rel=1e-6)
    assert b.rudder_rad == pytest.approx(-a.rudder_rad, rel=1e-5, abs=1e-9)
    assert b.speed_ms == pytest.approx(a.speed_ms, rel=1e-8)
    o = steady_state(m, 12 * KNOT, 60 * DEG, mode="orc")
    # the stand-in's body view is the same physics with a rudder: within a few percent
    assert a.speed_ms == pytest.approx(o.speed_ms, rel=0.03)
    assert a.heel_rad == pytest.approx(o.heel_rad, abs=1.5 * DEG)
    assert math.isnan(o.rudder_rad)


def test_trim_table_lookup():
    tt = trim_table(StandIn(), tws_kn=(6, 12, 20), twa_deg=(45, 90, 150))
    assert tt.converged.all()
    got = tt.lookup(tt.aws_ms[2, 0], tt.awa_rad[2, 0])
    assert got["flat"] == tt.flat[2, 0] and got["reef"] == tt.reef[2, 0]
    many = tt.lookup(tt.aws_ms.reshape(-1), tt.awa_rad.reshape(-1))
    assert many["crew"].shape == (9,)


class _Broken(StandIn):
    """The stand-in with NaN forces above 18 kn at 52-60 deg: those points must be flagged."""

    def orc(self, sail_set, tws_ms, twa_rad, vs_ms, heel_rad, flat, reef, crew):
        t = super().orc(sail_set, tws_ms, twa_rad, vs_ms, heel_rad, flat, reef, crew)
        bad = (np.asarray(tws_ms) > 18 * KNOT) & (np.abs(twa_rad) < 65 * DEG)
        t.drive_N[...] = np.where(bad, np.nan, t.drive_N)
        return t


def test_non_converged_points_are_flagged_everywhere():
    from yachtsim.vpp.exports import (
        certificate_text,
        csv_text,
        expedition_text,
        orc_data_vpp,
        pol_text,
    )
    from yachtsim.vpp.handicap import compute_handicaps

    p = solve_polar(_Broken(), tws_kn=(12, 20), twa_deg=(52, 60, 90))
    assert p.converged.tolist() == [[True, True, True], [False, False, True]]
    assert not p.beat_converged[1]  # beat angles are < 65 deg too
    d = p.to_json_dict()
    assert d["speed_kn"][1][0] is None and d["speed_kn"][1][2] is not None
    assert d["converged"][1][:2] == [False, False]
    assert d["beat_vmg_kn"][1] is None and d["n_not_converged"] == 3
    assert d["status"][1][0] != "converged"
    csv = csv_text(p).splitlines()  # csv[0]: the "#" line naming how it was solved
    assert csv[2].split(",")[2] == "nc" and csv[4].split(",")[2] != "nc"
    pol = pol_text(p)  # routers: one header line, no comments; non-converged = empty cell
    assert not any(ln.startswith(("!", "#")) for ln in pol.splitlines())
    row52 = [ln for ln in pol.splitlines() if ln.startswith("52\t")][0]
    assert row52.split("\t")[2] == ""
    assert orc_data_vpp(p)["52"][1] is None
    exp = expedition_text(p).splitlines()
    assert "TWS 20 TWA 52" in exp[1] and exp[-1].startswith("20\t90.0\t")
    cert = certificate_text(p, compute_handicaps(p))
    assert "nc" in cert and "3 point(s) did not converge" in cert


def test_chunked_grid_matches_one_batch_and_reports_progress():
    m = StandIn()
    calls = []
    a = solve_polar(m, tws_kn=(8, 14, 20), twa_deg=(60, 120))
    b = solve_polar(m, tws_kn=(8, 14, 20), twa_deg=(60, 120), chunk_points=4,
                    progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]
    assert np.allclose(a.speed_kn, b.speed_kn, rtol=1e-9)
    assert np.allclose(a.beat["vmg_kn"], b.beat["vmg_kn"], rtol=1e-9)


def test_json_round_trip(polar):
    from yachtsim.vpp.polar import Polar

    d = polar.to_json_dict(timings=True)
    q = Polar.from_json_dict(d)
    assert np.allclose(q.speed_kn, polar.speed_kn)
    assert q.sail == polar.sail and q.beat_sail == polar.beat_sail
    assert np.allclose(q.run["angle_deg"], polar.run["angle_deg"])
    assert d["compute_s"] > 0 and d["solver"]["model_calls"] > 0


def test_unstable_low_speed_root_is_not_a_solution():
    """At low speed the induced drag FHA^2 / q falls as the boat speeds up, so drive - drag
    has a second, statically unstable root (more speed -> more drive than drag). A solve
    that lands there reports ``unstable``; a converged point always has d(drive-drag)/dV < 0
    and d(HM-RM)/dphi < 0."""
    from yachtsim.vpp.equilibrium import UNSTABLE

    m = StandIn()
    eq = Equilibrium(m, "orc")
    n = 40
    v0 = np.linspace(0.02, 5.0, n)
    c = np.tile([1.0, 1.0, 1.0, 52 * DEG], (n, 1))
    tws = np.full(n, 12 * KNOT)
    s = np.zeros(n, dtype=np.int64)
    sol = eq.solve(np.column_stack([v0, np.full(n, 0.35)]), c, s, tws)
    assert np.any(sol.status == UNSTABLE)
    ok = sol.converged
    assert ok.any()
    assert np.all(sol.jac[ok, 0, 0] < 0) and np.all(sol.jac[ok, 1, 1] < 0)
    # the unstable roots are the slow ones
    assert sol.x[sol.status == UNSTABLE, 0].max() < sol.x[ok, 0].min()
