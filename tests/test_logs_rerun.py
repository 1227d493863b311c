"""rerun run recordings: .rrd files read back with rr.chunk.RrdReader (entities, values), the
default blueprint (camera following the boat, time range, one view per unit, signs in the
titles), the live view, the view CLI, and the names against docs/logs.md."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

rr = pytest.importorskip("rerun")

from rrd_read import chunks as _chunks  # noqa: E402
from rrd_read import column as _column  # noqa: E402
from yachtsim.logs.mcap_writer import write_run  # noqa: E402
from yachtsim.logs.meshes import demo_boat_meshes  # noqa: E402
from yachtsim.logs.rerun_view import (  # noqa: E402
    FORCE_GROUPS,
    SAILING_PLOTS,
    LiveView,
    force_group,
    run_blueprint,
    run_blueprint_for,
    save_run_rrd,
)

from yachtsim.cli.main import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SETS = ("main+jib", "main+asym")


def _track(n: int = 200, dt: float = 0.1) -> dict[str, np.ndarray]:
    """A tack through north: heading 320 -> 40 deg between 5 and 15 s, wind from 0 deg."""
    t = dt * np.arange(n)
    f = np.clip((t - 5.0) / 10.0, 0.0, 1.0)
    heading = np.mod(320.0 + 80.0 * f, 360.0)
    twa = 40.0 - 80.0 * f  # TWA = TWD - heading
    v = 3.0 + 0 * t
    north = np.cumsum(v * np.cos(np.radians(heading))) * dt
    east = np.cumsum(v * np.sin(np.radians(heading))) * dt
    return {"t_s": t, "speed_kn": 6 + 0.1 * t, "sog_kn": 6 + 0.1 * t, "heel_deg": -0.5 * twa,
            "leeway_deg": 3 + 0 * t, "rudder_deg": np.sin(t), "twa_deg": twa,
            "awa_deg": 0.7 * twa, "tws_kn": 12 + 0 * t, "aws_kn": 17 + 0 * t,
            "heading_deg": heading, "cog_deg": np.mod(heading - 3.0, 360.0),
            "north_m": north, "east_m": east,
            "controls.flat": 0.9 + 0 * t, "controls.reef": np.where(t < 10, 1.0, 0.8),
            "controls.sheet": 1.0 + 0 * t, "controls.sail_set": np.where(t < 15, 0.0, 1.0),
            "forces.aero_X_N": 800 + t, "forces.hydro_X_N": -800 - t,
            "forces.aero_K_Nm": 9000 + 0 * t, "forces.hydro_leeway_rad": 0.05 + 0 * t,
            "forces.hydro_clr_x_m": 0.3 + 0 * t, "forces.hydro_induced_N": 50 + 0 * t,
            "parts.main": np.radians(0.5 * twa), "parts.boom": np.radians(0.5 * twa)}


def _scalars(chunks: list) -> np.ndarray:
    return np.array([v[0] for v in _column(chunks, "Scalars:scalars")])


@pytest.fixture(scope="module")
def run_rrd(tmp_path_factory) -> tuple[Path, dict[str, list]]:
    p = save_run_rrd(tmp_path_factory.mktemp("rrd") / "run.rrd", {"boat": _track()},
                     meshes={"boat": demo_boat_meshes()}, origin_lat_deg=50.8,
                     origin_lon_deg=-1.3, sail_sets=SETS)
    return p, _chunks(p)


def test_run_rrd_has_every_entity_and_reads_back(run_rrd) -> None:
    p, ents = run_rrd
    tr = _track()
    for e in ("/world/boat", "/world/boat/hull", "/world/boat/bottom", "/world/boat/deck",
              "/world/boat/keel", "/world/boat/mast", "/world/boat/rudder/mesh",
              "/world/boat/boom/mesh", "/world/boat/main/mesh", "/world/boat/jib/mesh",
              "/world/follow/boat", "/world/follow/boat/chase", "/world/wind/boat/true",
              "/world/wind/boat/apparent", "/world/trail/boat", "/world/water",
              "/world/water/grid", "/tactical/track/boat", "/tactical/boats/boat/position",
              "/tactical/ladder", "/tactical/wind", "/plots/speed/boat/stw",
              "/plots/heel/boat/heel", "/plots/angles/boat/twa", "/plots/angles/boat/awa",
              "/plots/trim/boat/reef", "/plots/forces/X/boat/aero_X_N",
              "/plots/forces/K/boat/aero_K_Nm", "/plots/forces/angles/boat/hydro_leeway_rad",
              "/plots/forces/lengths/boat/hydro_clr_x_m",
              "/plots/forces/components/boat/hydro_induced_N", "/geo/boat", "/geo/track/boat",
              "/geo/wind"):
        assert e in ents, e
    np.testing.assert_allclose(_scalars(ents["/plots/speed/boat/stw"]), tr["speed_kn"])
    # a rad force-model value is plotted in degrees
    assert _scalars(ents["/plots/forces/angles/boat/hydro_leeway_rad"])[0] == \
        pytest.approx(math.degrees(0.05), rel=1e-6)
    pos = _column(ents["/world/boat"], "Transform3D:translation")
    assert len(pos) == 200 and pos[-1][0][:2] == pytest.approx(
        [tr["north_m"][-1], tr["east_m"][-1]], rel=1e-5)
    # the camera's frame: the boat's place on the water (z = 0), turned to its heading
    fol = _column(ents["/world/follow/boat"], "Transform3D:translation")
    assert fol[-1][0] == pytest.approx([tr["north_m"][-1], tr["east_m"][-1], 0.0], rel=1e-5)
    q = _column(ents["/world/follow/boat/chase"], "Transform3D:quaternion")
    yaw = 2.0 * math.atan2(q[0][0][2], q[0][0][3])
    assert math.degrees(yaw) % 360.0 == pytest.approx(320.0, abs=1e-3)
    assert not _column(ents["/world/follow/boat/chase"], "Transform3D:translation")
    # apparent wind 28 deg to starboard of a 320 deg heading blows from 348 deg: the arrow
    # points to 168 deg, 17 m long (1 m per kn), labelled with its speed
    vec = _column(ents["/world/wind/boat/apparent"], "Arrows3D:vectors")[0][0]
    frm = math.radians(320.0 + 28.0)
    assert vec[:2] == pytest.approx([-17 * math.cos(frm), -17 * math.sin(frm)], abs=1e-4)
    assert _column(ents["/world/wind/boat/apparent"], "Arrows3D:labels")[0] == \
        ["apparent 17.0 kn"]
    # the apparent arrow ends at the masthead: 13 m above the deck of the demo boat
    org = np.array(_column(ents["/world/wind/boat/apparent"], "Arrows3D:origins")[0][0])
    assert (org + vec)[2] < -10.0
    geo = _column(ents["/geo/boat"], "GeoPoints:positions")
    assert geo[0][0] == pytest.approx([50.8, -1.3], abs=1e-4)
    reader = rr.chunk.RrdReader(str(p))
    assert [b.kind for b in reader.blueprints()] == ["blueprint"]  # the default layout is stored


def test_sails_trimmed_by_the_state(run_rrd) -> None:
    """Main: camber to leeward (y scale -sign(AWA) x FLAT), hoist = REEF; the jib is down
    once the sail set is main+asym; the boom turns with the main."""
    _p, ents = run_rrd
    t = _track()
    sc = np.array([v[0] for v in _column(ents["/world/boat/main/mesh"], "Transform3D:scale")])
    i0, i1 = 0, len(t["t_s"]) - 1  # starboard tack, full main / port tack, reefed
    assert sc[i0] == pytest.approx([1.0, -0.9, 1.0])
    assert sc[i1] == pytest.approx([1.0, 0.9, 0.8])
    jib = np.array([v[0] for v in _column(ents["/world/boat/jib/mesh"], "Transform3D:scale")])
    up = t["t_s"] < 15.0
    assert np.all(np.abs(jib[up, 2]) == 1.0) and np.all(np.abs(jib[~up]) < 0.01)
    boom = _column(ents["/world/boat/boom/mesh"], "Transform3D:quaternion")
    assert boom[0][0][2] == pytest.approx(math.sin(math.radians(0.5 * 40.0) / 2.0), abs=1e-6)


def test_trail_is_the_last_30_s(run_rrd) -> None:
    _p, ents = run_rrd
    strips = _column(ents["/world/trail/boat"], "LineStrips3D:strips")
    assert len(strips) == 200
    last = np.array(strips[-1][0])
    tr = _track()
    assert last[-1][:2] == pytest.approx([tr["north_m"][-1], tr["east_m"][-1]], rel=1e-5)
    # 19.9 s of track so far: 40 points every 0.5 s from the start, plus the current point
    assert len(last) == 41
    assert len(strips[0][0]) == 1


def test_heading_is_unwrapped_through_north(run_rrd) -> None:
    _p, ents = run_rrd
    h = _scalars(ents["/plots/heading/boat/heading"])
    assert np.max(np.abs(np.diff(h))) < 5.0  # no 359 -> 0 jump
    assert h[0] == pytest.approx(320.0) and h[-1] == pytest.approx(400.0)
    cog = _scalars(ents["/plots/heading/boat/cog"])
    assert cog[0] == pytest.approx(317.0) and cog[-1] == pytest.approx(397.0)


def test_series_names_carry_the_boat_only_when_there_are_several(tmp_path: Path,
                                                                  run_rrd) -> None:
    _p, ents = run_rrd
    assert _column(ents["/plots/angles/boat/twa"], "SeriesLines:names", static=True) == [["TWA"]]
    two = save_run_rrd(tmp_path / "two.rrd", {"a": _track(20), "b": _track(20)})
    e2 = _chunks(two)
    assert _column(e2["/plots/angles/b/twa"], "SeriesLines:names", static=True) == [["b TWA"]]
    ca = _column(e2["/plots/angles/a/twa"], "SeriesLines:colors", static=True)
    cb = _column(e2["/plots/angles/b/twa"], "SeriesLines:colors", static=True)
    assert ca != cb


def _views(container) -> list:
    out = []
    for x in getattr(container, "contents", []):
        out += _views(x) if hasattr(x, "contents") and not hasattr(x, "origin") else [x]
    return out


def test_blueprint_camera_follows_the_boat_and_plots_show_the_whole_run() -> None:
    bp = run_blueprint_for({"boat": _track()})
    views = _views(bp.root_container)
    v3 = [v for v in views if type(v).__name__ == "Spatial3DView"]
    assert len(v3) == 1
    v3 = v3[0]
    # the view's origin is the boat's chase frame: the eye moves and turns with the boat
    assert str(v3.origin) == "/world/follow/boat/chase"
    assert "/world/**" in str(v3.contents)
    eye = v3.properties["EyeControls3D"]
    pos = np.array(eye.position.as_arrow_array().to_pylist()[0])
    target = np.array(eye.look_target.as_arrow_array().to_pylist()[0])
    dist = float(np.linalg.norm(pos - target))
    assert 15.0 < dist < 50.0  # a 12 m boat with a 19 m mast fills the view
    assert pos[0] < 0 and pos[2] < target[2]  # astern, above (z down)
    assert not eye.tracking_entity  # nothing to track: the origin itself moves
    assert v3.properties["LineGrid3D"].visible.as_arrow_array().to_pylist() == [False]
    series = [v for v in views if type(v).__name__ == "TimeSeriesView"]
    assert len(series) == len(SAILING_PLOTS) + 9  # 6 axes + components, angles, lengths
    for v in series:  # the whole run, whatever the cursor: 0 .. 19.9 s
        assert _time_range(v) == (("Absolute", 0), ("Absolute", int(19.9e9))), v.name
    # live: the plots show the minute before the cursor
    live = [v for v in _views(run_blueprint(["boat"]).root_container)
            if type(v).__name__ == "TimeSeriesView"]
    assert {_time_range(v) for v in live} == {(("CursorRelative", -60_000_000_000),
                                              ("CursorRelative", 2_000_000_000))}


def _time_range(view) -> tuple[tuple[str, int], tuple[str, int]]:
    """(kind, ns) of the start and end of a time series view's x axis."""
    a = view.properties["TimeAxis"].view_range.as_arrow_array()
    out = []
    for end in ("start", "end"):
        u = a.field(end)
        code = u.type_codes[0].as_py()
        kind = u.type.field(list(u.type.type_codes).index(code)).name
        out.append((kind, u.to_pylist()[0]))
    return tuple(out)


def test_one_view_per_unit_and_signs_in_the_titles() -> None:
    names = [k.split(".", 1)[1] for k in _track() if k.startswith("forces.")]
    bp = run_blueprint(["boat"], time_range_s=(0.0, 20.0), force_names=names)
    views = {str(v.origin): v.name for v in _views(bp.root_container)}
    units = {"X": "[N]", "Y": "[N]", "Z": "[N]", "K": "[N m]", "M": "[N m]", "N": "[N m]",
             "components": "[N]", "angles": "[deg]", "lengths": "[m]"}
    for g, unit in units.items():
        title = str(views[f"/plots/forces/{g}"])
        assert re.findall(r"\[[^\]]+\]", title) == [unit], title  # one unit per view
    # every force series lands in the view of its unit
    for n in names:
        g, _label, _f = force_group(n)
        assert f"/plots/forces/{g}" in views, n
    assert force_group("total_K_Nm") == ("K", "total", 1.0)
    assert force_group("hydro_rudder_lift_N")[:2] == ("components", "hydro rudder lift")
    assert [g for g, *_ in FORCE_GROUPS[:6]] == ["X", "Y", "Z", "K", "M", "N"]
    # a signed quantity says what + means; every title names its unit and fits a plot
    for p in SAILING_PLOTS:
        assert re.search(r"\[(kn|deg|0\.\.1)\]", p.title), p.title
        assert len(p.title) <= 30, p.title
    for ent in ("heel", "angles", "rudder", "leeway"):
        title = next(p.title for p in SAILING_PLOTS if p.entity == ent)
        assert "+ =" in title and "stbd" in title, title


def test_rrd_from_an_mcap_of_two_boats(tmp_path: Path) -> None:
    mc = write_run(tmp_path / "two.mcap", {"a": _track(50), "b": _track(50)},
                   meshes={"a": demo_boat_meshes()})
    out = tmp_path / "two.rrd"
    assert main(["view", str(mc), "--rerun", str(out)]) == 0
    ents = _chunks(out)
    assert {"/world/a", "/world/b", "/world/a/hull", "/world/a/main/mesh",
            "/plots/speed/b/stw", "/tactical/track/b"} <= set(ents)


def test_live_view_without_display_never_blocks(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "live.rrd"
    tr = _track(200)
    with LiveView(("boat",), meshes={"boat": demo_boat_meshes()}, path=out, spawn=True,
                  every_n=2, batch=7, threaded=False, sail_sets=SETS) as lv:
        for i in range(200):
            lv.log_step("boat", float(tr["t_s"][i]),
                        {k: float(tr[k][i]) for k in ("speed_kn", "heel_deg", "twa_deg",
                                                      "awa_deg", "tws_kn", "aws_kn",
                                                      "heading_deg")},
                        pose=(float(tr["north_m"][i]), float(tr["east_m"][i]), 0.0, -0.2, 0.0,
                              math.radians(float(tr["heading_deg"][i]))),
                        parts={"main": -0.3}, controls={"reef": 0.8, "sail_set": 0.0})
    ents = _chunks(out)
    assert len(_column(ents["/plots/speed/boat/stw"], "Scalars:scalars")) == 100  # every 2nd
    h = _scalars(ents["/plots/heading/boat/heading"])  # unwrapped across the batches too
    assert np.max(np.abs(np.diff(h))) < 10.0 and h[-1] == pytest.approx(400.0, abs=0.1)
    strips = _column(ents["/world/trail/boat"], "LineStrips3D:strips")
    assert len(strips[-1][0]) > 10  # the trail continues across batches
    sc = _column(ents["/world/boat/main/mesh"], "Transform3D:scale")
    assert sc[-1][0][2] == pytest.approx(0.8)
    for e in ("/tactical/track/boat", "/geo/track/boat", "/world/water"):
        assert e in ents, e


def test_view_cli_polar_json_and_errors(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    pj = tmp_path / "polar.json"
    pj.write_text(json.dumps({"tws_kn": [8], "twa_deg": [60, 90], "speed_kn": [[6.0, 6.5]],
                              "sail": [["J1", "A2"]]}))
    assert main(["view", str(pj)]) == 0  # no display: writes polar.rrd next to it
    assert (tmp_path / "polar.rrd").is_file()
    before = (tmp_path / "polar.rrd").read_bytes()
    assert main(["view", str(pj)]) == 0  # the recording is there: says where, keeps it
    assert f"a rerun recording is already there: {tmp_path / 'polar.rrd'}" in \
        capsys.readouterr().out
    assert (tmp_path / "polar.rrd").read_bytes() == before
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x00" * 40)
    assert main(["view", str(bad), "--rerun", str(tmp_path / "o.rrd")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"yachtsim: error: {bad}: not an MCAP file"
    mc = write_run(tmp_path / "one.mcap", {"boat": _track(20)})
    assert main(["view", str(mc), "--spawn"]) == 0  # no display: falls back to one.rrd
    assert "no display for --spawn" in capsys.readouterr().out
    assert "/plots/speed/boat/stw" in _chunks(tmp_path / "one.rrd")
    assert main(["view", str(tmp_path / "none.mcap")]) == 2
    assert "no such log file" in capsys.readouterr().err
    assert not (tmp_path / "o.rrd").exists()


def _documented() -> list[re.Pattern]:
    """Entity patterns of the tables in docs/logs.md (`<boat>` etc. match one path part)."""
    text = (ROOT / "docs" / "logs.md").read_text()
    pats = []
    for m in re.finditer(r"^\| `([a-z_/<>*.]+)`(?:, `([a-z_/<>*.]+)`)*", text, re.M):
        for cell in re.findall(r"`([a-z_/<>*.]+)`", m.group(0)):
            if "/" not in cell and cell not in ("world",):
                continue
            rx = re.escape(cell).replace(r"\.\.\.", r"[^ ]*").replace(r"\*", r"[^/]+")
            rx = re.sub(r"<[a-z]+>", r"[^/]+", rx.replace(r"\<", "<").replace(r"\>", ">"))
            pats.append(re.compile(rx + "$"))
    return pats


def test_docs_name_every_entity(run_rrd, tmp_path: Path) -> None:
    from yachtsim.logs.rerun_view import save_polar_rrd

    _p, ents = run_rrd
    polar = save_polar_rrd(tmp_path / "p.rrd", {
        "tws_kn": [6, 10], "twa_deg": [45, 90, 150], "speed_kn": [[5, 6, 5], [6, 7.5, 7]],
        "sail": [["J1", "A2", "A2"], ["J1", "J1", "A2"]], "beat_angle_deg": [42, 40],
        "beat_speed_kn": [5, 6], "run_angle_deg": [150, 150], "run_speed_kn": [5, 7]})
    pats = _documented()
    for e in list(ents) + list(_chunks(polar)):
        if e in ("/__properties", "/") or e.startswith("/__"):
            continue
        path = e.lstrip("/")
        # a documented entity or a child of one (a part's mesh, a chart's sub-layers)
        parts = path.split("/")
        ok = any(p.match("/".join(parts[:k])) for p in pats for k in range(len(parts), 0, -1)
                 if "/".join(parts[:k]) != "world" or k == len(parts))
        assert ok, f"{e} is not in docs/logs.md"


def test_live_view_a_second_boat_joining_later(tmp_path: Path, monkeypatch) -> None:
    """A live session's peer comes with its first sample: it gets the own boat's meshes, and
    from then on every series name says whose it is."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "live2.rrd"
    with LiveView(("boat",), meshes={"boat": demo_boat_meshes()}, path=out, spawn=False,
                  every_n=1, batch=5, threaded=False) as lv:
        for i in range(20):
            for b in ("boat", "peer") if i >= 5 else ("boat",):
                lv.log_step(b, 0.1 * i, {"twa_deg": 40.0, "speed_kn": 6.0},
                            pose=(float(i), 0.0, 0.0, 0.0, 0.0, 0.0),
                            forces={"aero_X_N": 100.0})
    ents = _chunks(out)
    assert "/world/peer/hull" in ents and "/world/peer/main/mesh" in ents
    names = _column(ents["/plots/angles/boat/twa"], "SeriesLines:names", static=True)
    assert names[0] == ["TWA"] and names[-1] == ["boat TWA"]  # the last static write wins
    assert _column(ents["/plots/angles/peer/twa"], "SeriesLines:names", static=True)[-1] == \
        ["peer TWA"]
    assert _column(ents["/plots/forces/X/peer/aero_X_N"], "SeriesLines:names",
                   static=True)[-1] == ["peer aero"]
