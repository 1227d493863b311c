"""rerun output: .rrd files read back with rr.chunk.RrdReader, polar charts, live view, CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

rr = pytest.importorskip("rerun")

from yachtsim.logs.mcap_writer import write_run  # noqa: E402
from yachtsim.logs.meshes import demo_boat_meshes  # noqa: E402
from yachtsim.logs.rerun_view import LiveView, save_polar_rrd, save_run_rrd  # noqa: E402

from yachtsim.cli.main import main  # noqa: E402


def _track(n: int = 200) -> dict[str, np.ndarray]:
    t = 0.05 * np.arange(n)
    return {"t_s": t, "speed_kn": 6 + 0.1 * t, "heel_deg": -12 + 0 * t, "leeway_deg": 3 + 0 * t,
            "rudder_deg": np.sin(t), "twa_deg": 45 + 0 * t, "awa_deg": 30 + 0 * t,
            "tws_kn": 12 + 0 * t, "aws_kn": 17 + 0 * t, "heading_deg": 0 + 0 * t,
            "north_m": 3 * t, "east_m": 0 * t, "forces.sail_X_N": 800 + t,
            "forces.hull_X_N": -800 - t, "parts.main": -0.35 + 0 * t}


def _chunks(path: Path) -> dict[str, list]:
    store = rr.chunk.RrdReader(str(path)).stream().collect()
    out: dict[str, list] = {}
    for ch in store.stream():
        out.setdefault(ch.entity_path, []).append(ch)
    return out


def _column(chunks: list, name: str) -> list:
    vals: list = []
    for ch in chunks:
        if ch.is_static:
            continue
        rb = ch.to_record_batch()
        if name in rb.schema.names:
            vals.extend(rb.column(rb.schema.names.index(name)).to_pylist())
    return vals


def test_run_rrd_has_every_view_and_reads_back(tmp_path: Path) -> None:
    p = save_run_rrd(tmp_path / "run.rrd", {"boat": _track()},
                     meshes={"boat": demo_boat_meshes()}, origin_lat_deg=50.8,
                     origin_lon_deg=-1.3)
    ents = _chunks(p)
    for e in ("/world/boat", "/world/boat/hull", "/world/boat/keel", "/world/boat/rudder/mesh",
              "/world/boat/main/mesh", "/world/wind/boat/true", "/world/wind/boat/apparent",
              "/world/track/boat", "/plots/speed/boat", "/plots/heel/boat", "/plots/leeway/boat",
              "/plots/rudder/boat", "/plots/angles/boat/twa", "/plots/angles/boat/awa",
              "/plots/forces/boat/sail_X_N", "/geo/boat", "/geo/track/boat"):
        assert e in ents, e
    speed = [v[0] for v in _column(ents["/plots/speed/boat"], "Scalars:scalars")]
    np.testing.assert_allclose(speed, _track()["speed_kn"])
    tr = _column(ents["/world/boat"], "Transform3D:translation")
    assert len(tr) == 200 and tr[-1][0] == [pytest.approx(3 * 0.05 * 199, rel=1e-6), 0.0, 0.0]
    # the main is trimmed: a quaternion about z of -0.35 rad
    q = _column(ents["/world/boat/main/mesh"], "Transform3D:quaternion")[0][0]
    assert q[2] == pytest.approx(math.sin(-0.175), abs=1e-6)
    # apparent wind from 30 deg to starboard of a north heading blows towards south-west:
    # vector = -aws*0.5*(cos 30, sin 30)
    vec = _column(ents["/world/wind/boat/apparent"], "Arrows3D:vectors")[0][0]
    assert vec[:2] == pytest.approx([-8.5 * math.cos(math.radians(30)),
                                     -8.5 * math.sin(math.radians(30))], abs=1e-5)
    geo = _column(ents["/geo/boat"], "GeoPoints:positions")
    assert geo[0][0] == pytest.approx([50.8, -1.3])
    reader = rr.chunk.RrdReader(str(p))
    assert [b.kind for b in reader.blueprints()] == ["blueprint"]  # the default layout is stored


def test_rrd_from_an_mcap_of_two_boats(tmp_path: Path) -> None:
    mc = write_run(tmp_path / "two.mcap", {"a": _track(50), "b": _track(50)},
                   meshes={"a": demo_boat_meshes()})
    out = tmp_path / "two.rrd"
    assert main(["view", str(mc), "--rerun", str(out)]) == 0
    ents = _chunks(out)
    assert {"/world/a", "/world/b", "/world/a/hull", "/plots/speed/b"} <= set(ents)


def test_polar_and_crossover(tmp_path: Path) -> None:
    polar = {"tws_kn": [6, 10, 16], "twa_deg": [45, 60, 90, 120, 150],
             "speed_kn": [[5, 6, 6.5, 6, 5], [6, 7, 7.5, 7.2, 6.5], [6.5, 7.5, 8.2, 8.5, None]],
             "sail": [["J1", "J1", "A2", "A2", "A4"], ["J1", "J1", "A2", "A2", "A4"],
                      ["J2", "J2", "A3", "A3", None]]}
    p = save_polar_rrd(tmp_path / "polar.rrd", polar)
    ents = _chunks(p)
    sp = [v[0] for v in _column(ents["/polar/speed_vs_twa/tws_16kn"], "Scalars:scalars")]
    assert sp == [6.5, 7.5, 8.2, 8.5]  # the None point is skipped
    st = [c for c in ents["/polar/crossover/cells"] if c.is_static][0].to_record_batch()
    cls = st.column(st.schema.names.index("Points2D:class_ids")).to_pylist()[0]
    # sails sorted A2, A3, A4, J1, J2 -> ids 1..5; 14 valid cells
    assert len(cls) == 14 and cls[:5] == [4, 4, 1, 1, 3]
    with pytest.raises(ValueError, match="shape"):
        save_polar_rrd(tmp_path / "bad.rrd", {"tws_kn": [6], "twa_deg": [45, 60],
                                              "speed_kn": [[1, 2, 3]]})


def test_live_view_without_display_never_blocks(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "live.rrd"
    tr = _track(100)
    with LiveView(("boat",), meshes={"boat": demo_boat_meshes()}, path=out, spawn=True,
                  every_n=2, batch=7) as lv:
        for i in range(100):
            lv.log_step("boat", float(tr["t_s"][i]),
                        {k: float(tr[k][i]) for k in ("speed_kn", "heel_deg", "twa_deg",
                                                      "awa_deg", "tws_kn", "aws_kn")},
                        pose=(float(tr["north_m"][i]), 0.0, 0.0, -0.2, 0.0, 0.0),
                        parts={"main": -0.3})
    ents = _chunks(out)
    assert len(_column(ents["/plots/speed/boat"], "Scalars:scalars")) == 50  # every 2nd step
    assert "/world/track/boat" in ents


def test_view_cli_polar_json_and_errors(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    pj = tmp_path / "polar.json"
    pj.write_text(json.dumps({"tws_kn": [8], "twa_deg": [60, 90], "speed_kn": [[6.0, 6.5]],
                              "sail": [["J1", "A2"]]}))
    assert main(["view", str(pj)]) == 0  # no display: writes polar.rrd next to it
    assert (tmp_path / "polar.rrd").is_file()
    assert main(["view", str(pj)]) == 2  # will not overwrite without --force
    assert "already exists" in capsys.readouterr().err
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x00" * 40)
    assert main(["view", str(bad), "--rerun", str(tmp_path / "o.rrd")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"yachtsim: error: {bad}: not an MCAP file"
    mc = write_run(tmp_path / "one.mcap", {"boat": _track(20)})
    assert main(["view", str(mc), "--spawn"]) == 0  # no display: falls back to one.rrd
    assert "no display for --spawn" in capsys.readouterr().out
    assert "/plots/speed/boat" in _chunks(tmp_path / "one.rrd")
    assert main(["view", str(tmp_path / "none.mcap")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not (tmp_path / "o.rrd").exists()
