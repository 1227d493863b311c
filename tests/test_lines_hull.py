"""Lines processing of a yacht hull: stripping codes, convergence, the shipped ORC-40 offsets,
boat-model integration, meshes and the `yachtsim hydrostatics` command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import hull_parameters, load_boat
from yachtsim.forces.lines.lpp import Flotation, process
from yachtsim.forces.lines.mesh import hull_mesh
from yachtsim.forces.lines.offsets import (
    OffsetsFile,
    Station,
    format_offsets,
    parse_offsets,
    read_offsets,
)
from yachtsim.forces.lines.parametric import parametric_offsets
from yachtsim.forces.lines.stripping import strip

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
ORC40 = ROOT / "scenarios" / "boats" / "orc40.toml"
ORC40_OFF = ROOT / "scenarios" / "boats" / "orc40-offsets.toml"
HULL = ROOT / "scenarios" / "hulls" / "orc40.off"


def _st(x: float, pts: list[tuple[float, float, int]]) -> Station:
    a = np.array(pts, float)
    return Station(x_m=x, side=3, code=0, z_m=a[:, 0], y_m=a[:, 1], ptc=a[:, 2].astype(int))


HULLPTS = [(-0.45, 0.0, 0), (-0.45, 0.3, 0), (-0.2, 1.0, 0), (0.5, 1.5, 1)]
KEELPTS = [(-2.0, 0.0, 0), (-2.0, 0.05, 0), (-0.5, 0.06, 0), (-0.45, 0.3, 0), (-0.2, 1.0, 0),
           (0.5, 1.5, 1)]


def _file(test: list[tuple[float, float, int]]) -> OffsetsFile:
    return OffsetsFile(stations=(_st(1.0, HULLPTS), _st(2.0, test), _st(3.0, HULLPTS)),
                       loa_m=3.0)


def test_keel_clipped_at_the_left_turn() -> None:
    sh = strip(_file(KEELPTS))
    assert sh.root_z[1] == pytest.approx(-0.5)
    # canoe closed by a parabolic bottom through the clip point: k = 0.05 / (0.3^2 - 0.06^2)
    # = 0.5787, z = -0.5 - 0.5787 * 0.06^2 = -0.50208
    assert sh.canoe.zmin[1] == pytest.approx(-0.5 - 0.05 / (0.09 - 0.0036) * 0.0036, abs=1e-9)
    assert sh.appendage.zmin[1] == pytest.approx(-2.0)
    assert [c.name for c in sh.components] == ["keel"]


def test_point_codes_12_to_16() -> None:
    no_clip = [p if i != 2 else (p[0], p[1], 12) for i, p in enumerate(KEELPTS)]
    assert strip(_file(no_clip)).components == ()  # code 12: no clip at the left turn
    forced = [p if i != 3 else (p[0], p[1], 16) for i, p in enumerate(KEELPTS)]
    assert strip(_file(forced)).root_z[1] == pytest.approx(-0.45)  # code 16: clip here
    whole = [p if i != 0 else (p[0], p[1], 14) for i, p in enumerate(KEELPTS)]
    sh14 = strip(_file(whole))
    assert sh14.canoe.pieces[1] == () and sh14.root_z[1] == -np.inf  # code 14: all clipped
    keep = [p if i != 0 else (p[0], p[1], 15) for i, p in enumerate(KEELPTS)]
    assert strip(_file(keep)).components == ()  # code 15: never clipped
    narrow = [(-0.3, 0.0, 0), (0.3, 0.04, 1)]  # 0.08 m wide < 3 % of BMAX = 3 m
    assert strip(_file(narrow)).root_z[1] == -np.inf
    narrow13 = [(-0.3, 0.0, 13), (0.3, 0.04, 1)]
    assert np.isnan(strip(_file(narrow13)).root_z[1])


def test_poke_through_separates_an_appendage() -> None:
    rudder = [(-1.5, 0.0, 0), (-1.5, 0.02, 0), (-0.6, 0.03, 0), (-0.6, 0.0, 0),
              (-0.55, -0.2, 9), (-0.45, 0.0, 0), (-0.45, 0.3, 0), (-0.2, 1.0, 0), (0.5, 1.5, 1)]
    sh = strip(_file(rudder))
    assert len(sh.full.pieces[1]) == 2  # rudder blade and hull, the gap not surface
    assert sh.canoe.zmin[1] == pytest.approx(-0.45)
    assert sh.appendage.zmax[1] == pytest.approx(-0.6)
    # Y < -0.3 ft with code 0 is a poke-through too
    auto = [(z, y, 0 if c == 9 else c) for z, y, c in rudder]
    assert len(strip(_file(auto)).full.pieces[1]) == 2


@pytest.fixture(scope="module")
def orc40_runs():
    boat = load_boat(ORC40)
    out = []
    for density in (1, 2):
        off, _, _ = parametric_offsets(boat, density)
        off = parse_offsets(format_offsets(off), f"d{density}.off")
        out.append(process(off, Flotation(waterline_z_m=0.0), vcg_m=-0.18,
                           heel_deg=np.array([0.0, 10.0, 30.0, 60.0, 90.0])))
    return out


def test_station_doubling_changes_results_by_less_than_half_a_percent(orc40_runs) -> None:
    a, b = (r.to_dict() for r in orc40_runs)
    keys = ["displacement_kg", "lcb_m", "lsm0_m", "lsm1_m", "lsm4_m", "lsm6_m", "b_eff_m",
            "t_eff_m", "btr", "ams1_m2", "ams2_m2", "mhsd_m"]
    for k in keys:
        assert b[k] == pytest.approx(a[k], rel=5e-3), k
    for k in ("awp_m2", "wetted_area_canoe_m2", "lwl_m", "cp", "lcf_m"):
        assert b["sailing_trim"][k] == pytest.approx(a["sailing_trim"][k], rel=5e-3), k
    keel_a = a["sailing_trim"]["wetted_area_appendages_m2"]["keel"]
    keel_b = b["sailing_trim"]["wetted_area_appendages_m2"]["keel"]
    assert keel_b == pytest.approx(keel_a, rel=5e-3)
    gz_a = np.array(a["gz_m"])[1:, 1]
    gz_b = np.array(b["gz_m"])[1:, 1]
    np.testing.assert_allclose(gz_b, gz_a, rtol=5e-3)


def test_shipped_offsets_match_the_orc40_main_dimensions() -> None:
    boat = load_boat(ORC40)
    h = boat.hull
    r = process(read_offsets(HULL), Flotation(waterline_z_m=0.0))
    su = r.sailing.hydro
    assert r.loa_m == pytest.approx(h.loa_m, abs=1e-3)
    assert r.bmax_m == pytest.approx(h.beam_max_m, abs=2e-3)
    assert su.lwl_m == pytest.approx(h.lwl_m, rel=0.01)
    assert su.bwl_m == pytest.approx(h.bwl_m, rel=0.01)
    assert su.volume_canoe_m3 == pytest.approx(h.volume_m3, rel=0.01)
    assert su.tmax_m == pytest.approx(h.draft_max_m, rel=0.01)
    assert su.tc_m == pytest.approx(h.tc_m, rel=0.05)
    assert su.lcb_canoe_m - su.x_fwd_m == pytest.approx(h.lcb_m, abs=0.05)
    assert r.transom.depth_m == pytest.approx(h.transom_depth_m, abs=0.005)
    assert r.transom.beam_wl_m == pytest.approx(h.transom_beam_m, rel=0.03)
    names = [c.name for c in r.stripped.components]
    assert names == ["keel", "rudder"]
    assert r.mhsd.bulb is not None and r.mhsd.bulb.flag_bulb and not r.mhsd.bulb.flag_wing
    assert r.strips["keel"][0].bulb and not r.strips["keel"][1].bulb
    assert -0.025 * r.mhsd.bulb.dhk0_m <= r.mhsd.bulb.delta_d_m < 0


def test_measurement_trim_from_freeboards_then_orc_sailing_trim() -> None:
    off = read_offsets(HULL)
    sh = strip(off)
    xf, xa, _, _ = off.freeboard_stations()
    fb_f = float(np.interp(xf, sh.x, sh.sheer_z))  # water exactly at z = 0 there
    fb_a = float(np.interp(xa, sh.x, sh.sheer_z))
    r = process(off, Flotation(freeboard_fwd_m=fb_f, freeboard_aft_m=fb_a))
    assert float(r.measurement.plane.c(xf)) == pytest.approx(0.0, abs=1e-9)
    assert float(r.measurement.plane.c(xa)) == pytest.approx(0.0, abs=1e-9)
    added = sum(w.kg for w in r.weights)
    assert r.sailing.displacement_kg == pytest.approx(r.measurement.displacement_kg + added)
    crew = next(w for w in r.weights if w.name == "crew")
    assert crew.kg == pytest.approx(25.8 * r.lsm0_m**1.4262)
    assert r.sailing.hydro.volume_total_m3 * 1025 == pytest.approx(r.sailing.displacement_kg,
                                                                   rel=1e-6)
    # crew aft of the LCB: the boat trims by the stern
    assert r.sailing.plane.tau > r.measurement.plane.tau


def test_boat_with_offsets_feeds_the_boat_model() -> None:
    boat = load_boat(ORC40_OFF)
    hp = hull_parameters(boat)
    main = hull_parameters(load_boat(ORC40))
    assert hp.source == "offsets"
    assert hp.displacement_kg == pytest.approx(7840.0, rel=1e-6)
    for k in ("lwl_m", "bwl_m", "lsm1_m"):
        assert getattr(hp, k) == pytest.approx(getattr(main, k), rel=0.06), k
    assert 2.5 < hp.btr < 9.0 and 0 < hp.mhsd_m < hp.draft_max_m
    from yachtsim.forces.lines.to_boat import righting_arm_curve

    gz = dict(righting_arm_curve(boat))
    for h, g in boat.stability.gz_m:  # the file's curve was computed by this code
        assert gz[h] == pytest.approx(g, abs=2e-3)


def test_meshes_from_offsets_and_from_main_dimensions() -> None:
    boat = load_boat(ORC40_OFF)
    meshes = hull_mesh(boat)
    names = [m[0] for m in meshes]
    assert names == ["hull", "keel", "bulb", "rudder"]
    hp = hull_parameters(boat)
    for _name, v, t in meshes:
        assert v.dtype == np.float64 and v.shape[1] == 3 and t.shape[1] == 3
        assert t.min() >= 0 and t.max() < v.shape[0] and np.isfinite(v).all()
        np.testing.assert_allclose(np.sort(v[:, 1]), np.sort(-v[:, 1]), atol=1e-12)
    hv = meshes[0][1]
    assert hv[:, 0].max() - hv[:, 0].min() == pytest.approx(hp.loa_m, abs=1e-6)
    assert hv[:, 1].max() == pytest.approx(hp.beam_max_m / 2, abs=2e-3)
    bulb = meshes[2][1]
    assert bulb[:, 2].min() == pytest.approx(-hp.draft_max_m, abs=0.01)
    para = hull_mesh(load_boat(ROOT / "scenarios" / "boats" / "yd41.toml"))
    assert [m[0] for m in para] == ["hull", "keel", "rudder"]
    yd = load_boat(ROOT / "scenarios" / "boats" / "yd41.toml")
    assert para[1][1][:, 2].min() == pytest.approx(-yd.hull.draft_max_m, abs=0.02)


@pytest.mark.slow
def test_cli_json_and_text(capsys) -> None:
    rc = main(["hydrostatics", str(HULL), "--vcg-m", "-0.18", "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    for k in ("displacement_kg", "lcb_m", "lsm0_m", "lsm1_m", "btr", "mhsd_m", "gz_m"):
        assert k in d
    assert len(d["gz_m"]) == 37 and d["gz_m"][-1][0] == 180.0
    assert d["displacement_kg"] == pytest.approx(1025 * d["sailing_trim"]["volume_total_m3"])
    rc = main(["hydrostatics", str(HULL), "--displacement-kg", "8300", "--boat", str(ORC40)])
    out = capsys.readouterr().out
    assert rc == 0 and "LSM1" in out and "Righting arm" in out and "8300" in out


def test_cli_errors_and_generate(tmp_path, capsys) -> None:
    assert main(["hydrostatics", str(HULL), "--freeboard-fwd-m", "1.3"]) == 2
    assert "give both measured freeboards" in capsys.readouterr().err
    bad = tmp_path / "bad.off"
    bad.write_text("garbage\n")
    assert main(["hydrostatics", str(bad)]) == 2
    assert f"{bad}:1: expected header line 1" in capsys.readouterr().err
    out = tmp_path / "yd41.off"
    yd = str(ROOT / "scenarios" / "boats" / "yd41.toml")
    assert main(["hydrostatics", "--generate", yd, "-o", str(out)]) == 0
    assert read_offsets(out).stations
    assert main(["hydrostatics", "--generate", yd, "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err


def test_heeled_freeboard() -> None:
    from yachtsim.forces.lines.lpp import heeled_freeboard

    r = process(read_offsets(HULL), Flotation(waterline_z_m=0.0), vcg_m=-0.18)
    up = heeled_freeboard(r, 0.0)
    np.testing.assert_allclose(up["lee_m"], up["windward_m"], atol=1e-9)
    # upright: the sheer height above z = 0 (the level flotation at the design waterline,
    # re-solved on the trapezoidal full-section volume: within a millimetre)
    np.testing.assert_allclose(up["lee_m"], r.stripped.sheer_z, atol=1e-3)
    h20 = heeled_freeboard(r, 20.0)
    assert h20["lee_m"].mean() < up["lee_m"].mean() < h20["windward_m"].mean()
    assert h20["profile_area_m2"] > up["profile_area_m2"] * 0.9


def test_heeled_parameters_match_upright_at_zero_and_narrow_with_heel() -> None:
    from yachtsim.forces.lines.lpp import heeled_parameters

    r = process(read_offsets(HULL), Flotation(displacement_kg=8300.0), vcg_m=-0.18,
                with_gz=False)
    h = heeled_parameters(r, [0.0, 10.0, 20.0, 30.0])
    assert bool(np.all(h["converged"]))
    su = r.sailing.hydro
    assert h["volume_canoe_m3"][0] == pytest.approx(su.volume_canoe_m3, rel=1e-3)
    assert h["lsm1_m"][0] == pytest.approx(r.lsm1_m, rel=1e-3)
    assert h["b_eff_m"][0] == pytest.approx(r.beam_depth.b_eff_m, rel=1e-3)
    assert h["btr"][0] == pytest.approx(r.beam_depth.btr, rel=1e-3)
    assert h["wetted_area_m2"][0] == pytest.approx(su.wetted_canoe_m2, rel=2e-3)
    assert h["awp_m2"][0] == pytest.approx(su.awp_m2, rel=2e-3)
    # heeled, a beamy shallow hull narrows and deepens: BTR and the waterplane fall
    assert np.all(np.diff(h["btr"]) < 0) and np.all(np.diff(h["awp_m2"]) < 0)


def test_centreboard_deepens_mhsd_by_eqs_4_21_to_4_26() -> None:
    import tomllib

    from yachtsim.forces.boat import boat_from_dict
    from yachtsim.forces.lines.to_boat import lpp_for_boat

    data = tomllib.loads(ORC40_OFF.read_text())
    base = boat_from_dict(data, str(ORC40_OFF))
    data["centreboard"] = {"root_chord_m": 0.8, "tip_chord_m": 0.5, "span_m": 2.6,
                           "x_root_le_m": 4.0}
    cb = boat_from_dict(data, str(ORC40_OFF))
    m0 = lpp_for_boat(base).mhsd
    m1 = lpp_for_boat(cb).mhsd
    assert m1.centreboard_m is not None and m1.centreboard_m > m0.mhsd_nodelta_m
    assert m1.mhsd_m > m0.mhsd_m
