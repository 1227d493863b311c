"""MCAP writer/reader: round trip of every channel, schema names, determinism, data safety."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from yachtsim.logs.errors import LogFormatError
from yachtsim.logs.frames import NED_TO_ENU_XYZW, euler_to_quat, quat_mul, quat_to_euler
from yachtsim.logs.mcap_reader import read_run, read_track
from yachtsim.logs.mcap_writer import DEFAULT_START_EPOCH_NS, RunWriter, write_run
from yachtsim.logs.meshes import Mesh, box_mesh, sail_mesh

STATE_KEYS = ("speed_kn", "heel_deg", "heading_deg", "twa_deg", "tws_kn", "awa_deg", "aws_kn",
              "leeway_deg", "rudder_deg", "north_m", "east_m")
ORIGIN = (50.80, -1.30)


def _meshes() -> list[Mesh]:
    hull = box_mesh("hull", (0, 0, 0.3), (5.0, 1.5, 0.5), (0.9, 0.9, 1.0, 1.0))
    keel = box_mesh("keel", (0, 0, 1.5), (0.6, 0.06, 0.8), (0.2, 0.2, 0.2, 1.0))
    rudder = box_mesh("rudder", (-4.3, 0, 1.0), (0.3, 0.03, 0.5), pivot=(-4.1, 0.0, 0.0))
    main = sail_mesh("main", (1.0, 0, -1.5), (1.0, 0, -14.0), (-3.5, 0, -2.0))
    return [hull, keel, rudder, main]


def _step_values(i: int) -> dict:
    t = 0.02 * i
    state = {k: round(math.sin(0.1 * i + j), 6) for j, k in enumerate(STATE_KEYS)}
    state["north_m"], state["east_m"] = 0.5 * i, 0.25 * i
    return {
        "t": t, "state": state,
        "controls": {"rudder_deg": 2.0 + 0.01 * i, "main_sheet": 0.5},
        "forces": {"sail_X_N": 1000.0 + i, "hull_X_N": -1000.0 - i, "keel_Y_N": 3.5 * i},
        "wind": {"tws_kn": 12.0, "twd_deg": 45.0},
        "pose": (0.5 * i, 0.25 * i, 0.01, -0.2, 0.02, math.radians(40.0)),
        "parts": {"rudder": -0.05, "main": 0.4},
    }


def _write_steps(path: Path, n: int = 60, boats: tuple[str, ...] = ("boat",)) -> None:
    with RunWriter(path, origin_lat_deg=ORIGIN[0], origin_lon_deg=ORIGIN[1],
                   metadata={"run": {"boat_file": "b.toml", "seed": "7"}}) as w:
        for b in boats:
            w.write_scene(b, 0.0, _meshes())
        for i in range(n):
            v = _step_values(i)
            for k, b in enumerate(boats):
                pose = list(v["pose"])
                pose[1] += 100.0 * k
                w.write_step(b, v["t"], state=v["state"], controls=v["controls"],
                             forces=v["forces"], wind=v["wind"], pose=pose, parts=v["parts"])


def test_round_trip_every_channel(tmp_path: Path) -> None:
    p = tmp_path / "run.mcap"
    _write_steps(p, 60)
    run = read_run(p)
    assert run.ours and run.complete
    assert run.start_epoch_ns == DEFAULT_START_EPOCH_NS
    assert (run.origin_lat_deg, run.origin_lon_deg) == ORIGIN
    assert run.metadata["run"] == {"boat_file": "b.toml", "seed": "7"}
    assert run.metadata["yachtsim.log"]["writer"].startswith("yachtsim ")
    tr = run.tracks["boat"]
    t = 0.02 * np.arange(60)
    np.testing.assert_allclose(tr["t_s"], t, atol=1e-9)
    for k in STATE_KEYS:  # JSON floats round-trip exactly
        assert tr[k].tolist() == [_step_values(i)["state"][k] for i in range(60)], k
    assert tr["controls.rudder_deg"][10] == pytest.approx(2.1)
    assert tr["forces.keel_Y_N"][20] == 70.0
    assert tr["wind.twd_deg"].tolist() == [45.0] * 60
    np.testing.assert_allclose(tr["pose.t_s"], t, atol=1e-9)
    np.testing.assert_allclose(tr["pose.north_m"], 0.5 * np.arange(60))
    np.testing.assert_allclose(tr["pose.down_m"], 0.01)
    np.testing.assert_allclose(tr["pose.roll_rad"], -0.2, atol=1e-12)
    np.testing.assert_allclose(tr["pose.pitch_rad"], 0.02, atol=1e-12)
    np.testing.assert_allclose(tr["pose.yaw_rad"], math.radians(40.0), atol=1e-12)
    np.testing.assert_allclose(tr["parts.rudder"], -0.05, atol=1e-12)
    np.testing.assert_allclose(tr["parts.main"][1:], 0.4, atol=1e-12)
    # LocationFix: 1 minute of latitude is one nautical mile (1852 m) to within 0.6 %
    dlat_m = (tr["fix.lat_deg"][-1] - ORIGIN[0]) * 60.0 * 1852.0
    assert dlat_m == pytest.approx(0.5 * 59, rel=6e-3)
    assert tr["fix.lat_deg"][0] == pytest.approx(ORIGIN[0], abs=1e-12)
    # meshes come back in the body frame, with pivots
    ms = {m.name: m for m in run.meshes["boat"]}
    assert set(ms) == {"hull", "keel", "rudder", "main"}
    for m in _meshes():
        np.testing.assert_allclose(ms[m.name].vertices, m.vertices, atol=1e-12)
        assert ms[m.name].triangles.tolist() == m.triangles.tolist()
        assert ms[m.name].pivot == m.pivot
    assert ms["hull"].rgba == pytest.approx((0.9, 0.9, 1.0, 1.0))


def test_schema_names_and_topics(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    p = tmp_path / "run.mcap"
    _write_steps(p, 5)
    with open(p, "rb") as f:
        summary = make_reader(f).get_summary()
    got = {c.topic: (summary.schemas[c.schema_id].name, c.message_encoding)
           for c in summary.channels.values()}
    assert got == {
        "/tf": ("foxglove.FrameTransform", "protobuf"),
        "/boat/pose": ("foxglove.PoseInFrame", "protobuf"),
        "/boat/fix": ("foxglove.LocationFix", "protobuf"),
        "/boat/scene": ("foxglove.SceneUpdate", "protobuf"),
        "/boat/state": ("yachtsim.State", "json"),
        "/boat/controls": ("yachtsim.Controls", "json"),
        "/boat/forces": ("yachtsim.Forces", "json"),
        "/boat/wind": ("yachtsim.Wind", "json"),
    }
    state_schema = json.loads(summary.schemas[[c for c in summary.channels.values()
                                               if c.topic == "/boat/state"][0].schema_id].data)
    assert set(STATE_KEYS) | {"t_s"} <= set(state_schema["properties"])
    assert {ci.compression for ci in summary.chunk_indexes} == {"zstd"}


def test_log_time_is_epoch_plus_sim_time(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    p = tmp_path / "run.mcap"
    with RunWriter(p, start_epoch_ns=1_000_000_000_000_000_000) as w:
        w.write_state("boat", 1.25, {"speed_kn": 5.0})
    with open(p, "rb") as f:
        msgs = [(c.topic, m.log_time, m.publish_time)
                for _s, c, m in make_reader(f).iter_messages()]
    assert ("/boat/state", 1_000_000_001_250_000_000, 1_000_000_001_250_000_000) in msgs


def test_identical_inputs_give_identical_bytes(tmp_path: Path) -> None:
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    _write_steps(a, 40)
    _write_steps(b, 40)
    assert a.read_bytes() == b.read_bytes()
    c = tmp_path / "c.mcap"
    with RunWriter(c, origin_lat_deg=ORIGIN[0], origin_lon_deg=ORIGIN[1],
                   metadata={"run": {"boat_file": "b.toml", "seed": "8"}}) as w:
        w.write_state("boat", 0.0, {"speed_kn": 1.0})
    assert c.read_bytes() != a.read_bytes()  # the comparison can fail


def test_two_boats_one_file(tmp_path: Path) -> None:
    p = tmp_path / "two.mcap"
    _write_steps(p, 20, boats=("yd41", "j70"))
    tracks = read_track(p)
    assert set(tracks) == {"yd41", "j70"}
    np.testing.assert_allclose(tracks["j70"]["pose.east_m"] - tracks["yd41"]["pose.east_m"], 100.0)
    assert len(tracks["j70"]["speed_kn"]) == 20
    assert {m.name for m in read_run(p).meshes["j70"]} == {"hull", "keel", "rudder", "main"}


def test_nan_and_numpy_values(tmp_path: Path) -> None:
    p = tmp_path / "nan.mcap"
    with RunWriter(p) as w:
        w.write_state("boat", 0.0, {"speed_kn": np.float64(3.5), "heel_deg": float("nan"),
                                    "x": np.float32(0.5), "n": 3})
        w.write_forces("boat", 0.0, {"sail": {"X_N": 1.0, "Y_N": 2.0}})
    tr = read_track(p)["boat"]
    assert tr["speed_kn"][0] == 3.5 and math.isnan(tr["heel_deg"][0]) and tr["x"][0] == 0.5
    assert tr["n"][0] == 3 and tr["forces.sail_X_N"][0] == 1.0 and tr["forces.sail_Y_N"][0] == 2.0


def test_write_run_from_arrays_round_trip(tmp_path: Path) -> None:
    n = 300
    t = 0.1 * np.arange(n)
    track = {"t_s": t, "speed_kn": 6 + np.sin(t), "heel_deg": -15 + 0 * t,
             "heading_deg": 30 + t, "north_m": 3 * t, "east_m": 1 * t,
             "forces.sail_X_N": 500 + t, "parts.main": 0.3 + 0 * t,
             "wind.t_s": t[::10], "wind.tws_kn": 10 + t[::10]}
    p = write_run(tmp_path / "arr.mcap", {"boat": track}, meshes={"boat": _meshes()},
                  origin_lat_deg=ORIGIN[0], origin_lon_deg=ORIGIN[1])
    tr = read_track(p)["boat"]
    np.testing.assert_allclose(tr["t_s"], t, atol=1e-9)
    np.testing.assert_array_equal(tr["speed_kn"], track["speed_kn"])
    np.testing.assert_array_equal(tr["forces.sail_X_N"], track["forces.sail_X_N"])
    np.testing.assert_allclose(tr["wind.t_s"], t[::10], atol=1e-9)
    # pose derived from the state: roll = heel, yaw = heading
    np.testing.assert_allclose(tr["pose.north_m"], 3 * t)
    np.testing.assert_allclose(tr["pose.roll_rad"], math.radians(-15), atol=1e-12)
    np.testing.assert_allclose(np.degrees(tr["pose.yaw_rad"]), np.mod(30 + t, 360), atol=1e-9)
    np.testing.assert_allclose(tr["parts.main"], 0.3, atol=1e-12)
    again = write_run(tmp_path / "arr2.mcap", {"boat": track}, meshes={"boat": _meshes()},
                      origin_lat_deg=ORIGIN[0], origin_lon_deg=ORIGIN[1])
    assert again.read_bytes() == p.read_bytes()
    with pytest.raises(ValueError, match="speed_kn"):
        write_run(tmp_path / "bad.mcap", {"boat": {"t_s": t, "speed_kn": t[:5]}})


def test_ctrl_c_leaves_a_complete_file(tmp_path: Path) -> None:
    p = tmp_path / "int.mcap"
    with pytest.raises(KeyboardInterrupt):
        with RunWriter(p, flush_every=10_000) as w:  # everything still queued when interrupted
            for i in range(500):
                w.write_state("boat", 0.02 * i, {"speed_kn": float(i)})
                if i == 321:
                    raise KeyboardInterrupt
    run = read_run(p)
    assert run.complete
    assert run.tracks["boat"]["speed_kn"].tolist() == [float(i) for i in range(322)]
    from mcap.reader import make_reader

    with open(p, "rb") as f:  # the seeking reader needs the summary and footer
        assert make_reader(f).get_summary().statistics.message_count == 323  # + static /tf


def test_truncated_file_recovers_complete_chunks(tmp_path: Path) -> None:
    p = tmp_path / "full.mcap"
    with RunWriter(p, chunk_size=16 * 1024) as w:
        for i in range(3000):
            w.write_state("boat", 0.02 * i, {"speed_kn": float(i), "heel_deg": 1.0})
    data = p.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    run = read_run(cut)
    assert not run.complete
    spd = run.tracks["boat"]["speed_kn"]
    assert 500 < len(spd) < 3000
    assert spd.tolist() == [float(i) for i in range(len(spd))]  # a clean prefix of the run


def test_killed_writer_is_recovered(tmp_path: Path) -> None:
    p = tmp_path / "killed.mcap"
    code = textwrap.dedent(f"""
        import os, signal
        from yachtsim.logs.mcap_writer import RunWriter
        w = RunWriter({str(p)!r}, chunk_size=8 * 1024, flush_every=50)
        for i in range(4000):
            w.write_state("boat", 0.02 * i, {{"speed_kn": float(i)}})
            w.write_pose("boat", 0.02 * i, float(i), 0.0, 0.0, 0.0, 0.0, 0.0)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60)
    assert proc.returncode == -9
    run = read_run(p)
    assert not run.complete
    tr = run.tracks["boat"]
    assert 1000 < len(tr["speed_kn"]) <= 4000
    assert tr["speed_kn"].tolist() == [float(i) for i in range(len(tr["speed_kn"]))]
    assert abs(len(tr["pose.north_m"]) - len(tr["speed_kn"])) < 400


def test_foreign_mcap_with_json_tf_and_protobuf_fix(tmp_path: Path) -> None:
    import foxglove
    from foxglove.channels import LocationFixChannel
    from foxglove.messages import LocationFix, Timestamp
    from mcap.writer import Writer

    # JSON-encoded foxglove.FrameTransform written with plain mcap (another tool's log)
    p = tmp_path / "foreign_tf.mcap"
    with open(p, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="other")
        sid = w.register_schema("foxglove.FrameTransform", "jsonschema", b"{}")
        cid = w.register_channel("/tf", "json", sid)
        for i in range(10):
            t = 5_000_000_000 + i * 100_000_000
            w.add_message(cid, log_time=t, publish_time=t, sequence=i, data=json.dumps({
                "timestamp": {"sec": t // 10**9, "nsec": t % 10**9}, "parent_frame_id": "odom",
                "child_frame_id": "base_link", "translation": {"x": 2.0 * i, "y": 1.0, "z": 0.0},
                "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}).encode())
        w.finish()
    run = read_run(p)
    assert not run.ours and run.start_epoch_ns == 5_000_000_000
    tr = run.tracks["base_link"]
    np.testing.assert_allclose(tr["t_s"], 0.1 * np.arange(10))
    np.testing.assert_allclose(tr["pose.x_m"], 2.0 * np.arange(10))
    assert "pose.north_m" not in tr  # a foreign frame is not assumed to be NED
    # protobuf LocationFix from foxglove-sdk, frame "gps"
    q = tmp_path / "foreign_fix.mcap"
    ctx = foxglove.Context()
    with foxglove.open_mcap(str(q), context=ctx):
        ch = LocationFixChannel("/gnss", context=ctx)
        for i in range(5):
            ch.log(LocationFix(timestamp=Timestamp(sec=10 + i, nsec=0), frame_id="gps",
                               latitude=43.0 + 1e-4 * i, longitude=7.0, altitude=1.0),
                   log_time=(10 + i) * 10**9)
    tr = read_track(q)["gps"]
    np.testing.assert_allclose(tr["fix.lat_deg"], 43.0 + 1e-4 * np.arange(5))
    np.testing.assert_allclose(tr["t_s"], np.arange(5.0))


def test_reader_errors(tmp_path: Path) -> None:
    with pytest.raises(LogFormatError, match="no such log file"):
        read_run(tmp_path / "missing.mcap")
    bad = tmp_path / "bad.mcap"
    bad.write_text("not an mcap\n")
    with pytest.raises(LogFormatError, match="not an MCAP"):
        read_run(bad)
    empty = tmp_path / "empty.mcap"
    with RunWriter(empty):
        pass
    with pytest.raises(LogFormatError, match="no boat track"):
        read_track(empty)


def test_writer_refuses_existing_file_and_bad_names(tmp_path: Path) -> None:
    p = tmp_path / "x.mcap"
    p.write_bytes(b"keep")
    with pytest.raises(FileExistsError):
        RunWriter(p)
    assert p.read_bytes() == b"keep"
    with RunWriter(tmp_path / "y.mcap") as w:
        with pytest.raises(ValueError, match="boat name"):
            w.write_state("a/b", 0.0, {"speed_kn": 1.0})


def test_frames_quaternions() -> None:
    # zyx Euler -> quaternion -> Euler round trip
    r, p, y = np.array([0.3, -0.2]), np.array([0.1, 0.05]), np.array([1.0, 5.5])
    back = quat_to_euler(euler_to_quat(r, p, y))
    np.testing.assert_allclose(np.stack(back), np.stack([r, p, y]), atol=1e-12)
    # yaw 90 deg (heading east): body x (forward) points east in NED
    q = euler_to_quat(0.0, 0.0, math.pi / 2)
    v = quat_mul(quat_mul(q, [1.0, 0, 0, 0]), q * [-1, -1, -1, 1])[:3]
    np.testing.assert_allclose(v, [0, 1, 0], atol=1e-12)
    # map <- world: north -> ENU y, east -> ENU x, down -> ENU -z
    qm = np.array(NED_TO_ENU_XYZW)
    for ned, enu in (([1, 0, 0], [0, 1, 0]), ([0, 1, 0], [1, 0, 0]), ([0, 0, 1], [0, 0, -1])):
        out = quat_mul(quat_mul(qm, [*ned, 0.0]), qm * [-1, -1, -1, 1])[:3]
        np.testing.assert_allclose(out, enu, atol=1e-12)


def test_mesh_validation() -> None:
    with pytest.raises(ValueError, match="triangle index"):
        Mesh("m", np.zeros((3, 3)), [[0, 1, 3]])
    b = box_mesh("b", (0, 0, 0), (1, 2, 3))
    assert b.vertices.shape == (8, 3) and b.triangles.shape == (12, 3)
    # a closed box: every edge is shared by exactly two triangles
    edges: dict[tuple[int, int], int] = {}
    for tri in b.triangles.tolist():
        for k in range(3):
            e = tuple(sorted((tri[k], tri[(k + 1) % 3])))
            edges[e] = edges.get(e, 0) + 1
    assert set(edges.values()) == {2}


if os.name != "posix":  # pragma: no cover
    test_killed_writer_is_recovered = pytest.mark.skip("needs SIGKILL")(
        test_killed_writer_is_recovered)
