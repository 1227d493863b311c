"""rerun (.rrd) views of runs, replays and VPP polars, from plain arrays.

Entity layout (world frame = NED, declared with ``ViewCoordinates.RIGHT_HAND_Z_DOWN``):

* ``world/<boat>``: Transform3D (pose); fixed meshes are children (``world/<boat>/hull``...).
  A part (mesh with a pivot) is ``world/<boat>/<part>`` (static Transform3D to the pivot) with
  the mesh and its rotation (about body z, ``parts.<part>``) on ``world/<boat>/<part>/mesh``.
* ``world/wind/<boat>/true|apparent``: Arrows3D ending at the boat, 0.5 m per knot;
  ``world/track/<boat>``: LineStrips3D.
* ``plots/<quantity>/<boat>[/<series>]``: Scalars (speed, heel, leeway, rudder, TWA/AWA, wind,
  forces).
* ``geo/<boat>``: GeoPoints over time, ``geo/track/<boat>``: GeoLineStrings.

Timelines: ``sim_time`` (duration, s) and, when a start epoch is known, ``utc``. Bulk data goes
through ``send_columns``. `run_blueprint` is stored in the .rrd as its default layout.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.logs.frames import euler_to_quat, quat_about_z
from yachtsim.logs.meshes import Mesh, as_mesh
from yachtsim.logs.track import fix_arrays, group_fields, group_time, pose_arrays

ARROW_M_PER_KN = 0.5
PART_CHILD = "mesh"  # world/<boat>/<part> = pivot offset, world/<boat>/<part>/mesh = rotation
WIND_ARROW_HEIGHT_M = 6.0
_BOAT_COLOURS = [(230, 80, 60), (40, 120, 230), (40, 170, 80), (200, 150, 20), (150, 60, 200)]
# (plot entity, view title, [(series name, state field)])
PLOTS: tuple[tuple[str, str, tuple[tuple[str, str], ...]], ...] = (
    ("speed", "Boat speed [kn]", (("speed", "speed_kn"),)),
    ("heel", "Heel [deg]", (("heel", "heel_deg"),)),
    ("leeway", "Leeway [deg]", (("leeway", "leeway_deg"),)),
    ("rudder", "Rudder [deg]", (("rudder", "rudder_deg"),)),
    ("angles", "TWA / AWA [deg]", (("twa", "twa_deg"), ("awa", "awa_deg"))),
    ("wind_speed", "TWS / AWS [kn]", (("tws", "tws_kn"), ("aws", "aws_kn"))),
    ("heading", "Heading [deg]", (("heading", "heading_deg"),)),
)


def _rgba8(rgba: Sequence[float]) -> list[int]:
    return [int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgba]


def has_display() -> bool:
    """True when a native viewer window could open (macOS/Windows, or X11/Wayland set)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run_blueprint(boats: Sequence[str] = ("boat",)) -> Any:
    """Default layout: 3-D view tracking the first boat + map on the left, plots on the right."""
    import rerun.blueprint as rrb

    first = boats[0] if boats else "boat"
    plots = [rrb.TimeSeriesView(name=title, origin=f"/plots/{ent}") for ent, title, _ in PLOTS]
    plots.append(rrb.TimeSeriesView(name="Forces", origin="/plots/forces"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="3D", origin="/world", eye_controls=rrb.EyeControls3D(
                    tracking_entity=f"/world/{first}", position=[-22.0, -16.0, -11.0],
                    look_target=[0.0, 0.0, -4.0], eye_up=[0.0, 0.0, -1.0])),
                rrb.MapView(name="Map", origin="/geo", zoom=14.0),
                row_shares=[3, 2]),
            rrb.Grid(*plots, grid_columns=2),
            column_shares=[3, 2]),
        rrb.TimePanel(timeline="sim_time", play_state="paused"),
        collapse_panels=True)


def polar_blueprint() -> Any:
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial2DView(name="Polar diagram (speed [kn])", origin="/polar/diagram"),
            rrb.Vertical(
                rrb.TimeSeriesView(name="Speed [kn] vs TWA [deg]", origin="/polar/speed_vs_twa"),
                rrb.Spatial2DView(name="Crossover: best sail (x TWA deg, y TWS kn)",
                                  origin="/polar/crossover"))),
        collapse_panels=True)


VIEWER_PORT = 9876


def _port_open(port: int) -> bool:
    import socket

    try:
        socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
        return True
    except OSError:
        return False


def _start_viewer(rec: Any, wait_s: float = 1.0) -> bool:
    """Use a viewer already listening on `VIEWER_PORT`, else spawn one (rr.spawn itself waits a
    few seconds for it to bind) and check it listens. False when none can be reached: then
    nothing is ever sent over the network."""
    import time

    import rerun as rr

    if _port_open(VIEWER_PORT):
        return True
    exe = Path(sys.executable).with_name("rerun")
    try:
        rr.spawn(port=VIEWER_PORT, connect=False, hide_welcome_screen=True, recording=rec,
                 executable_path=str(exe) if exe.exists() else None)
    except Exception:  # no viewer binary, cannot start
        return False
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        if _port_open(VIEWER_PORT):
            return True
        time.sleep(0.1)
    return False


def open_recording(path: str | os.PathLike[str] | None = None, *, spawn: bool = False,
                   application_id: str = "yachtsim", recording_id: str = "yachtsim-run",
                   blueprint: Any = None) -> Any:
    """A `rr.RecordingStream` writing to ``path`` (.rrd) and/or a spawned viewer.

    ``spawn`` only tries when `has_display()`: it reuses a viewer listening on port 9876 or starts
    one (up to ~7 s when the display is broken); a viewer that cannot be reached is ignored (the
    file sink, if any, keeps working) so nothing ever waits on the network later. With neither a
    path nor a viewer the stream discards data.
    A fixed ``recording_id`` keeps repeated runs comparable.
    """
    import rerun as rr

    rec = rr.RecordingStream(application_id, recording_id=recording_id, send_properties=False)
    sinks: list[Any] = []
    if path is not None:
        sinks.append(rr.FileSink(str(path)))
    if spawn and has_display() and _start_viewer(rec):
        sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{VIEWER_PORT}/proxy"))
    if sinks:
        rec.set_sinks(*sinks, default_blueprint=blueprint)
    else:
        rec.memory_recording()  # keep calls cheap and harmless; data is dropped at close
    rec.yachtsim_viewer = any(type(x).__name__ == "GrpcSink" for x in sinks)
    return rec


def viewer_attached(rec: Any) -> bool:
    """True when `open_recording` started a viewer for ``rec``."""
    return bool(getattr(rec, "yachtsim_viewer", False))


def close_recording(rec: Any, timeout_s: float = 2.0) -> None:
    """Flush (bounded) and disconnect: writes the .rrd footer. Never raises for a lost viewer."""
    try:
        rec.flush(timeout_sec=timeout_s)
    except Exception:
        pass
    try:
        rec.disconnect()
    except Exception:
        pass


def _boat_colour(i: int) -> list[int]:
    return list(_BOAT_COLOURS[i % len(_BOAT_COLOURS)]) + [255]


def log_static(rec: Any, boat: str, meshes: Sequence[Mesh | Sequence] | None,
               colour_index: int = 0, force_names: Sequence[str] = ()) -> None:
    """Meshes and series styles of one boat (static)."""
    import rerun as rr

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
    col = _boat_colour(colour_index)
    for m in (as_mesh(x) for x in (meshes or [])):
        ent = f"world/{boat}/{m.name}"
        v = m.vertices
        if m.pivot is not None:  # pivot offset (static) on the part, its rotation on a child
            rec.log(ent, rr.Transform3D(translation=m.pivot), static=True)
            v = m.vertices - np.asarray(m.pivot)
            ent = f"{ent}/{PART_CHILD}"
        rec.log(ent, rr.Mesh3D(vertex_positions=v.astype(np.float32),
                               triangle_indices=m.triangles.astype(np.uint32),
                               albedo_factor=_rgba8(m.rgba)), static=True)
    rec.log(f"world/{boat}/axes", rr.TransformAxes3D(2.0), static=True)
    for ent, _title, series in PLOTS:
        for name, _f in series:
            path = f"plots/{ent}/{boat}" + (f"/{name}" if len(series) > 1 else "")
            shade = col if name in ("speed", "heel", "leeway", "rudder", "twa", "tws", "heading") \
                else [min(255, c + 90) for c in col[:3]] + [255]
            rec.log(path, rr.SeriesLines(colors=[shade], names=[f"{boat} {name}"]), static=True)
    for name in force_names:
        rec.log(f"plots/forces/{boat}/{name}", rr.SeriesLines(names=[f"{boat} {name}"]),
                static=True)


def _times(rr: Any, t: np.ndarray, start_epoch_ns: int | None) -> list[Any]:
    idx = [rr.TimeColumn("sim_time", duration=np.asarray(t, float))]
    if start_epoch_ns is not None:
        ns = np.int64(start_epoch_ns) + np.round(np.asarray(t, float) * 1e9).astype(np.int64)
        idx.append(rr.TimeColumn("utc", timestamp=ns.astype("datetime64[ns]")))
    return idx


def log_columns(rec: Any, boat: str, track: Mapping[str, Any], *,
                origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                meshes: Sequence[Mesh | Sequence] | None = None,
                start_epoch_ns: int | None = None) -> None:
    """The time-varying part of one boat's track (pose, parts, wind, plots, map) as columns."""
    import rerun as rr

    track = {k: np.asarray(v) for k, v in track.items()}
    pose = pose_arrays(track, origin)
    heading = None
    if pose is not None:
        t, n, e, d, roll, pitch, yaw = pose
        if len(t):
            q = euler_to_quat(roll, pitch, yaw)
            rec.send_columns(f"world/{boat}", indexes=_times(rr, t, start_epoch_ns),
                             columns=rr.Transform3D.columns(
                                 translation=np.stack([n, e, d], -1), quaternion=q))
            heading = (t, n, e, yaw)
    # parts: sails, rudder...
    parts = group_fields(track, "parts")
    pivots = {m.name: m.pivot for m in (as_mesh(x) for x in (meshes or []))
              if m.pivot is not None}
    if parts:
        tp = group_time(track, "parts")
        for name, ang in parts.items():
            ang = np.asarray(ang, float)
            ok = np.isfinite(ang)
            if not ok.any():
                continue
            ent = f"world/{boat}/{name}/{PART_CHILD}" if name in pivots else f"world/{boat}/{name}"
            rec.send_columns(ent, indexes=_times(rr, tp[ok], start_epoch_ns),
                             columns=rr.Transform3D.columns(quaternion=quat_about_z(ang[ok])))
    # state plots
    ts = group_time(track, None) if "t_s" in track else None
    if ts is not None:
        for ent, _title, series in PLOTS:
            for name, field in series:
                if field not in track:
                    continue
                y = np.asarray(track[field], float)
                path = f"plots/{ent}/{boat}" + (f"/{name}" if len(series) > 1 else "")
                rec.send_columns(path, indexes=_times(rr, ts, start_epoch_ns),
                                 columns=rr.Scalars.columns(scalars=y))
        _log_wind(rec, boat, track, ts, heading, start_epoch_ns)
    forces = group_fields(track, "forces")
    if forces:
        tf = group_time(track, "forces")
        for name, y in forces.items():
            rec.send_columns(f"plots/forces/{boat}/{name}", indexes=_times(rr, tf, start_epoch_ns),
                             columns=rr.Scalars.columns(scalars=np.asarray(y, float)))
    fix = fix_arrays(track, origin)
    if fix is not None and len(fix[0]):
        tfix, lat, lon, _alt = fix
        rec.send_columns(f"geo/{boat}", indexes=_times(rr, tfix, start_epoch_ns),
                         columns=rr.GeoPoints.columns(positions=np.stack([lat, lon], -1)))


def _log_wind(rec: Any, boat: str, track: Mapping[str, np.ndarray], ts: np.ndarray,
              heading: tuple[np.ndarray, ...] | None, start_epoch_ns: int | None) -> None:
    """True/apparent wind arrows ending above the boat (direction = where the wind blows)."""
    import rerun as rr

    if heading is None or len(ts) == 0:
        return
    th, n, e, yaw = heading
    if len(th) != len(ts) or not np.allclose(th, ts):
        n, e, yaw = (np.interp(ts, th, a) for a in (n, e, np.unwrap(yaw)))
    psi = np.radians(track["heading_deg"]) if "heading_deg" in track else yaw
    for kind, ang_f, spd_f, colour in (("true", "twa_deg", "tws_kn", [80, 160, 255]),
                                       ("apparent", "awa_deg", "aws_kn", [255, 140, 0])):
        if ang_f not in track or spd_f not in track:
            continue
        frm = psi + np.radians(np.asarray(track[ang_f], float))  # direction the wind comes from
        spd = np.asarray(track[spd_f], float) * ARROW_M_PER_KN
        vec = np.stack([-spd * np.cos(frm), -spd * np.sin(frm), np.zeros_like(spd)], -1)
        tip = np.stack([n, e, np.full_like(n, -WIND_ARROW_HEIGHT_M)], -1)
        rec.log(f"world/wind/{boat}/{kind}", rr.Arrows3D.from_fields(colors=[colour]),
                static=True)
        rec.send_columns(f"world/wind/{boat}/{kind}", indexes=_times(rr, ts, start_epoch_ns),
                         columns=rr.Arrows3D.columns(origins=tip - vec, vectors=vec))


def log_track_line(rec: Any, boat: str, track: Mapping[str, Any], *,
                   origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                   colour_index: int = 0) -> None:
    """The whole track as a static line (3-D, at the waterline) and a map line string."""
    import rerun as rr

    track = {k: np.asarray(v) for k, v in track.items()}
    col = _boat_colour(colour_index)
    pose = pose_arrays(track, origin)
    if pose is not None and len(pose[0]) > 1:
        _t, n, e = pose[:3]
        pts = np.stack([n, e, np.zeros_like(n)], -1).astype(np.float32)
        rec.log(f"world/track/{boat}", rr.LineStrips3D([pts], radii=0.1, colors=[col]),
                static=True)
    fix = fix_arrays(track, origin)
    if fix is not None and len(fix[0]) > 1:
        rec.log(f"geo/track/{boat}", rr.GeoLineStrings(lat_lon=[np.stack([fix[1], fix[2]], -1)],
                                                       radii=rr.Radius.ui_points(2.0),
                                                       colors=[col]), static=True)


def log_run(rec: Any, tracks: Mapping[str, Mapping[str, Any]], *,
            meshes: Mapping[str, Sequence[Mesh | Sequence]] | None = None,
            origin_lat_deg: float = 0.0, origin_lon_deg: float = 0.0, origin_alt_m: float = 0.0,
            start_epoch_ns: int | None = None) -> None:
    """Log whole runs ``{boat: track dict}`` (docs/logs.md) into a recording."""
    origin = (float(origin_lat_deg), float(origin_lon_deg), float(origin_alt_m))
    for i, (boat, track) in enumerate(tracks.items()):
        ms = (meshes or {}).get(boat)
        log_static(rec, boat, ms, i, force_names=list(group_fields(track, "forces")))
        log_columns(rec, boat, track, origin=origin, meshes=ms, start_epoch_ns=start_epoch_ns)
        log_track_line(rec, boat, track, origin=origin, colour_index=i)


def save_run_rrd(path: str | os.PathLike[str], tracks: Mapping[str, Mapping[str, Any]], *,
                 meshes: Mapping[str, Sequence[Mesh | Sequence]] | None = None,
                 origin_lat_deg: float = 0.0, origin_lon_deg: float = 0.0,
                 start_epoch_ns: int | None = None, recording_id: str = "yachtsim-run") -> Path:
    """Write an .rrd of whole runs with the default blueprint; returns the path."""
    rec = open_recording(path, blueprint=run_blueprint(list(tracks)), recording_id=recording_id)
    try:
        log_run(rec, tracks, meshes=meshes, origin_lat_deg=origin_lat_deg,
                origin_lon_deg=origin_lon_deg, start_epoch_ns=start_epoch_ns)
    finally:
        close_recording(rec)
    return Path(path)


class LiveView:
    """rerun view of a running simulation that never blocks it.

    ``log_step`` only appends numbers to a list (a few µs). A daemon thread sends what has
    gathered every ``interval_s`` of wall time with ``send_columns`` (rerun's sinks are themselves
    asynchronous), so the work happens while a real-time loop sleeps, and a missing or slow viewer
    costs the simulation nothing: no flush happens until `close`, whose wait is bounded.
    ``threaded=False`` sends from the caller every ``batch`` logged steps instead (tests).
    ``every_n`` decimates (2: 25 Hz of a 50 Hz run). ``spawn`` without a display, or a viewer
    that fails to start, falls back to the ``path`` file (or nothing).
    """

    def __init__(self, boats: Sequence[str] = ("boat",), *,
                 meshes: Mapping[str, Sequence[Mesh | Sequence]] | None = None,
                 path: str | os.PathLike[str] | None = None, spawn: bool = True,
                 origin_lat_deg: float = 0.0, origin_lon_deg: float = 0.0,
                 every_n: int = 2, batch: int = 25, start_epoch_ns: int | None = None,
                 threaded: bool = True, interval_s: float = 0.25) -> None:
        import threading

        self.rec = open_recording(path, spawn=spawn, blueprint=run_blueprint(list(boats)))
        self.origin = (float(origin_lat_deg), float(origin_lon_deg), 0.0)
        self.meshes = dict(meshes or {})
        self.every_n = max(1, int(every_n))
        self.batch = max(1, int(batch))
        self.start_epoch_ns = start_epoch_ns
        self._boats: dict[str, int] = {}
        self._calls: dict[str, int] = {}
        self._buf: dict[str, list[dict[str, float]]] = {}
        self._all: dict[str, list[dict[str, float]]] = {}
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._closed = False
        for b in boats:
            self._add_boat(b)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if threaded:
            self._thread = threading.Thread(target=self._run, args=(float(interval_s),),
                                            name="yachtsim-rerun-live", daemon=True)
            self._thread.start()

    @property
    def viewer(self) -> bool:
        """True when a viewer was started."""
        return viewer_attached(self.rec)

    def _add_boat(self, boat: str) -> None:
        if boat not in self._boats:
            with self._lock:
                self._boats[boat] = len(self._boats)
                self._calls[boat] = 0
                self._buf[boat] = []
                self._all[boat] = []
            log_static(self.rec, boat, self.meshes.get(boat), self._boats[boat])

    def log_step(self, boat: str, t_s: float, state: Mapping[str, float], *,
                 pose: Sequence[float] | None = None, forces: Mapping[str, float] | None = None,
                 parts: Mapping[str, float] | None = None) -> None:
        """One step (decimated by ``every_n``); ``pose`` = (n, e, d, roll, pitch, yaw)."""
        if self._closed:
            return
        if boat not in self._boats:
            self._add_boat(boat)
        i = self._calls[boat]
        self._calls[boat] = i + 1
        if i % self.every_n:
            return
        row = {"t_s": float(t_s)}
        row.update(state)
        if pose is not None:
            row.update(zip(("pose.north_m", "pose.east_m", "pose.down_m", "pose.roll_rad",
                            "pose.pitch_rad", "pose.yaw_rad"), pose, strict=True))
        for pre, d in (("forces.", forces), ("parts.", parts)):
            if d:
                row.update((pre + k, v) for k, v in d.items())
        with self._lock:
            self._buf[boat].append(row)
            n = len(self._buf[boat])
        if self._thread is None and n >= self.batch:
            self._send(boat)

    def _run(self, interval_s: float) -> None:
        while not self._stop.wait(interval_s):
            for boat in list(self._boats):
                self._send(boat)

    @staticmethod
    def _rows_to_track(rows: list[dict[str, float]]) -> dict[str, np.ndarray]:
        keys: dict[str, None] = {}
        for r in rows:
            keys.update(dict.fromkeys(r))
        return {k: np.array([float(r.get(k, np.nan)) for r in rows]) for k in keys}

    def _send(self, boat: str) -> None:
        with self._send_lock:
            with self._lock:
                rows, self._buf[boat] = self._buf[boat], []
                self._all[boat].extend(rows)
            if not rows:
                return
            try:
                log_columns(self.rec, boat, self._rows_to_track(rows), origin=self.origin,
                            meshes=self.meshes.get(boat), start_epoch_ns=self.start_epoch_ns)
            except Exception:  # a viewer problem must never stop the simulation
                pass

    def close(self, timeout_s: float = 2.0) -> None:
        """Send the rest and the whole track line; bounded wait for a viewer. Idempotent."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=timeout_s)
        for boat in list(self._boats):
            self._send(boat)
            if len(self._all[boat]) > 1:
                try:
                    log_track_line(self.rec, boat, self._rows_to_track(self._all[boat]),
                                   origin=self.origin, colour_index=self._boats[boat])
                except Exception:
                    pass
        close_recording(self.rec, timeout_s=timeout_s)

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# ---------------------------------------------------------------------------- polars
def _polar_arrays(polar: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    def arr(key: str, value: Any) -> np.ndarray:
        try:
            return np.asarray(value, float)
        except (TypeError, ValueError):
            shown = repr(value)
            shown = shown if len(shown) <= 40 else shown[:37] + "..."
            raise ValueError(f"{key} = {shown}: must be numbers") from None

    tws = arr("tws_kn", polar["tws_kn"]).reshape(-1)
    twa = arr("twa_deg", polar["twa_deg"]).reshape(-1)
    try:
        rows = [list(r) for r in polar["speed_kn"]]
    except TypeError:
        raise ValueError("speed_kn: must be a list of rows (one per TWS) of speeds") from None
    spd = arr("speed_kn", [[np.nan if v is None else v for v in row] for row in rows])
    sails = polar.get("sail")
    if spd.shape == (len(twa), len(tws)) and len(twa) != len(tws):
        spd = spd.T
        sails = None if sails is None else [list(r) for r in zip(*sails, strict=True)]
    if spd.shape != (len(tws), len(twa)):
        raise ValueError(f"polar speed_kn has shape {spd.shape}; expected "
                         f"(len(tws_kn), len(twa_deg)) = ({len(tws)}, {len(twa)})")
    return tws, twa, spd, sails or []


def log_polar(rec: Any, polar: Mapping[str, Any]) -> None:
    """A VPP polar: diagram, speed vs TWA per TWS, and the crossover chart (best sail per cell).

    ``polar = {"tws_kn": [..], "twa_deg": [..], "speed_kn": [[per TWA] per TWS], "sail": [[..]]}``
    (None/NaN speeds are skipped; a (TWA, TWS)-shaped table is transposed). The speed-vs-TWA
    plot uses a ``twa_deg`` sequence timeline (TWA rounded to whole degrees).
    """
    import rerun as rr

    tws, twa, spd, sails = _polar_arrays(polar)
    cmap = [(230, 80, 60), (40, 120, 230), (40, 170, 80), (200, 150, 20), (150, 60, 200),
            (0, 170, 170), (120, 120, 120), (230, 120, 200)]
    rec.log("polar", rr.ViewCoordinates.RIGHT_HAND_Y_DOWN, static=True)
    for i, w in enumerate(tws):
        ok = np.isfinite(spd[i])
        a = np.radians(twa[ok])
        s = spd[i][ok]
        name = f"tws_{w:g}kn"
        col = list(cmap[i % len(cmap)]) + [255]
        pts = np.stack([s * np.sin(a), -s * np.cos(a)], -1)  # wind from the top of the view
        rec.log(f"polar/diagram/{name}", rr.LineStrips2D([pts], colors=[col],
                                                         labels=[f"TWS {w:g} kn"]), static=True)
        rec.log(f"polar/speed_vs_twa/{name}", rr.SeriesLines(colors=[col],
                                                             names=[f"TWS {w:g} kn"]), static=True)
        if ok.any():
            rec.send_columns(f"polar/speed_vs_twa/{name}",
                             indexes=[rr.TimeColumn("twa_deg",
                                                    sequence=np.round(twa[ok]).astype(np.int64))],
                             columns=rr.Scalars.columns(scalars=s))
    if sails:
        names = sorted({str(x) for row in sails for x in row if x not in (None, "")})
        ids = {n: k + 1 for k, n in enumerate(names)}
        rec.log("polar/crossover", rr.AnnotationContext(
            [(ids[n], n, cmap[(ids[n] - 1) % len(cmap)]) for n in names]), static=True)
        xs, ys, cls, labels = [], [], [], []
        dtwa = float(np.min(np.diff(twa))) if len(twa) > 1 else 10.0
        dtws = float(np.min(np.diff(tws))) if len(tws) > 1 else 2.0
        sy = dtwa / dtws  # square cells: TWS scaled to the TWA step
        for i, w in enumerate(tws):
            for j, a in enumerate(twa):
                sname = sails[i][j] if j < len(sails[i]) else None
                if sname in (None, "") or not np.isfinite(spd[i, j]):
                    continue
                xs.append(a)
                ys.append(-w * sy)
                cls.append(ids[str(sname)])
                labels.append(f"{sname} {spd[i, j]:.2f} kn")
        if xs:
            rec.log("polar/crossover/cells", rr.Points2D(
                np.stack([xs, ys], -1), radii=0.48 * dtwa, class_ids=cls, labels=labels,
                show_labels=False), static=True)
            rec.log("polar/crossover/tws_axis", rr.Points2D(
                [[float(twa[0]) - dtwa, -w * sy] for w in tws], labels=[f"{w:g} kn" for w in tws],
                radii=0.1), static=True)
            rec.log("polar/crossover/legend", rr.Points2D(
                [[float(twa[-1]) + 2.5 * dtwa, -(float(tws[-1]) * sy) + k * 1.2 * dtwa]
                 for k in range(len(names))], radii=0.48 * dtwa,
                class_ids=[ids[n] for n in names], labels=names, show_labels=True), static=True)
            rec.log("polar/crossover/twa_axis", rr.Points2D(
                [[a, -float(tws[0]) * sy + dtwa] for a in twa], labels=[f"{a:g}°" for a in twa],
                radii=0.1), static=True)


def save_polar_rrd(path: str | os.PathLike[str], polar: Mapping[str, Any],
                   recording_id: str = "yachtsim-polar") -> Path:
    """Write a polar .rrd (with its blueprint); returns the path."""
    rec = open_recording(path, application_id="yachtsim_polar", recording_id=recording_id,
                         blueprint=polar_blueprint())
    try:
        log_polar(rec, polar)
    finally:
        close_recording(rec)
    return Path(path)
