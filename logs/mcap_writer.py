"""MCAP run logs for Foxglove / Lichtblick (foxglove-sdk writer, zstd chunks).

Topics (``<boat>`` is the boat's name, default ``"boat"``):

* ``/tf`` ``foxglove.FrameTransform``: ``map`` (ENU display root) -> ``world`` (NED, static),
  ``world`` -> ``<boat>`` (body frame: x fwd, y stbd, z down), ``<boat>`` -> ``<boat>/<part>``.
* ``/<boat>/pose`` ``foxglove.PoseInFrame`` (in ``world``), ``/<boat>/fix`` ``foxglove.LocationFix``
  (WGS-84 from the configured origin, pymap3d), ``/<boat>/scene`` ``foxglove.SceneUpdate``.
* ``/<boat>/state|controls|forces|wind|race``: JSON-schema channels (``yachtsim.State`` ...;
  ``race``: the start-line numbers of ``yachtsim live``).
* ``/events`` ``foxglove.Log``: markers on the timeline (a replay's manoeuvres: ``name`` is the
  boat, ``message`` the text); Foxglove's Log panel lists them and seeks to them.

``log_time = start_epoch_ns + round(t_s * 1e9)``; nothing reads the wall clock and
compression is single-threaded, so identical calls give byte-identical files.

Calls are queued in memory and written every ``flush_every`` records and on close; the LocationFix
conversion is done vectorised per batch (a scalar pymap3d call costs ~80 µs, a batched one
~0.15 µs per point). Leaving the ``with`` block (also through KeyboardInterrupt) closes the file
properly; a killed process loses the queue and the open chunk only (``yachtsim recover`` makes
a complete file of the rest, :func:`yachtsim.logs.mcap_reader.recover`).

Write errors are ``OSError``: a full disk is found before each flush (less than
:data:`MIN_FREE_BYTES` free on the file's device raises ``ENOSPC`` at once, instead of the
writer failing message by message) and any error the MCAP library reports at close is raised
as an ``OSError`` too, so callers handle one exception type.
"""

from __future__ import annotations

import errno
import json
import math
import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.logs.frames import NED_TO_ENU_XYZW, euler_to_quat, ned_to_geodetic
from yachtsim.logs.meshes import Mesh, as_mesh
from yachtsim.logs.track import (
    JSON_GROUPS,
    check_lengths,
    group_fields,
    group_time,
    pose_arrays,
    state_fields,
)

FORMAT = "yachtsim-log/1"
DEFAULT_START_EPOCH_NS = 1_767_225_600_000_000_000  # 2026-01-01T00:00:00Z
DEFAULT_CHUNK_SIZE = 256 * 1024
MIN_FREE_BYTES = 4 * DEFAULT_CHUNK_SIZE
_NUMBER_TYPES = frozenset({float, int, np.float64, np.float32, np.int64, np.int32})
_TITLES = {"state": "yachtsim.State", "controls": "yachtsim.Controls",
           "forces": "yachtsim.Forces", "wind": "yachtsim.Wind", "race": "yachtsim.Race"}


def _clean_value(v: Any) -> Any:
    if isinstance(v, dict):
        return {str(k): _clean_value(x) for k, x in v.items()}
    if isinstance(v, list | tuple | np.ndarray):
        return [_clean_value(x) for x in v]
    if isinstance(v, str | bool) or v is None:
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f if math.isfinite(f) else None


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "_"))
        else:
            out[key] = v
    return out


def _encode(t_s: float, values: Mapping[str, Any]) -> bytes:
    rec = {"t_s": t_s}
    rec.update(values)
    try:
        return json.dumps(rec, allow_nan=False, separators=(",", ":")).encode()
    except (TypeError, ValueError):
        return json.dumps(_clean_value(rec), allow_nan=False, separators=(",", ":")).encode()


def _writer_versions() -> str:
    """``yachtsim <v>; foxglove-sdk <v>`` (the software that wrote the file)."""
    from importlib import metadata

    out = []
    for dist in ("yachtsim", "foxglove-sdk"):
        try:
            out.append(f"{dist} {metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            out.append(f"{dist} unknown")
    return "; ".join(out)


def _check_boat(boat: str) -> str:
    if not boat or "/" in boat or boat in ("map", "world") or boat.strip() != boat:
        raise ValueError(f"boat name {boat!r}: use a non-empty name without '/' "
                         "other than 'map' and 'world'")
    return boat


class RunWriter:
    """Write one run (one or more boats) to an MCAP file; use as a context manager.

    ``metadata`` maps record names to ``{key: str}`` dicts written as MCAP metadata (boat and
    scenario files, versions, seed...). ``origin_*`` is the geographic point of NED (0, 0, 0).
    """

    def __init__(self, path: str | os.PathLike[str], *,
                 start_epoch_ns: int = DEFAULT_START_EPOCH_NS,
                 origin_lat_deg: float = 0.0, origin_lon_deg: float = 0.0,
                 origin_alt_m: float = 0.0,
                 metadata: Mapping[str, Mapping[str, str]] | None = None,
                 overwrite: bool = False, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 flush_every: int = 200, compression: str = "zstd") -> None:
        import foxglove
        from foxglove.mcap import MCAPCompression, MCAPWriteOptions

        self.path = Path(path)
        if self.path.exists() and not overwrite:
            raise FileExistsError(f"{self.path}: already exists")
        if not (-90.0 <= origin_lat_deg <= 90.0 and -180.0 <= origin_lon_deg <= 180.0):
            raise ValueError(f"origin ({origin_lat_deg}, {origin_lon_deg}) is not a lat/lon")
        self.start_epoch_ns = int(start_epoch_ns)
        self.origin = (float(origin_lat_deg), float(origin_lon_deg), float(origin_alt_m))
        self._min_free = max(MIN_FREE_BYTES, 4 * int(chunk_size))
        self._check_space()
        self.flush_every = max(1, int(flush_every))
        comp = {"zstd": MCAPCompression.Zstd, "lz4": MCAPCompression.Lz4, "none": None}[compression]
        self._ctx = foxglove.Context()
        self._writer = foxglove.open_mcap(
            str(self.path), allow_overwrite=True, context=self._ctx,
            writer_options=MCAPWriteOptions(compression=comp, profile="", chunk_size=chunk_size,
                                            compression_threads=0))
        self._fg = foxglove
        self._json: dict[tuple[str, str], Any] = {}
        self._chan_queued: set[tuple[str, str]] = set()
        self._templates: dict[tuple[str, str], tuple[tuple[str, ...], str]] = {}
        self._vec_cache: dict[tuple[float, float, float], Any] = {}
        self._proto: dict[tuple[str, str], Any] = {}
        self._pivots: dict[str, dict[str, tuple[float, float, float]]] = {}
        self._boats: list[str] = []
        self._pending: list[tuple[int, str, str, Any]] = []
        self._closed = False
        self._writer.write_metadata("yachtsim.log", {
            "format": FORMAT, "writer": _writer_versions(),
            "start_epoch_ns": str(self.start_epoch_ns),
            "origin_lat_deg": repr(self.origin[0]), "origin_lon_deg": repr(self.origin[1]),
            "origin_alt_m": repr(self.origin[2])})
        for name, rec in (metadata or {}).items():
            self.add_metadata(name, rec)
        # the static display root: map (ENU, z up) -> world (NED)
        self._pending.append((self.start_epoch_ns, "static", "", None))

    # ----------------------------------------------------------------- plumbing
    def log_time_ns(self, t_s: float) -> int:
        return self.start_epoch_ns + round(float(t_s) * 1e9)

    def add_metadata(self, name: str, record: Mapping[str, Any]) -> None:
        """One MCAP metadata record; values are converted with ``str``."""
        self._writer.write_metadata(str(name), {str(k): str(v) for k, v in record.items()})

    def _boat(self, boat: str) -> str:
        if boat not in self._pivots:
            _check_boat(boat)
            self._pivots[boat] = {}
            self._boats.append(boat)
        return boat

    def _queue(self, t_s: float, kind: str, boat: str, payload: Any) -> None:
        if self._closed:
            raise ValueError(f"{self.path}: writer is closed")
        self._pending.append((self.log_time_ns(t_s), kind, self._boat(boat), payload))
        if len(self._pending) >= self.flush_every:
            self.flush()

    def _json_channel(self, boat: str, group: str, first: Mapping[str, Any]) -> Any:
        key = (boat, group)
        ch = self._json.get(key)
        if ch is None:
            props = {"t_s": {"type": "number", "description": "sim time, s"}}
            props.update({k: {"type": ["number", "null"]} for k in first if k != "t_s"})
            schema = {"title": _TITLES[group], "type": "object", "properties": props}
            ch = self._fg.Channel(f"/{boat}/{group}", context=self._ctx, schema=schema)
            self._json[key] = ch
        return ch

    def _proto_channel(self, topic: str, kind: str) -> Any:
        ch = self._proto.get((topic, kind))
        if ch is None:
            from foxglove import channels as c

            cls = {"tf": c.FrameTransformChannel, "pose": c.PoseInFrameChannel,
                   "fix": c.LocationFixChannel, "scene": c.SceneUpdateChannel,
                   "log": c.LogChannel}[kind]
            ch = cls(topic, context=self._ctx)
            self._proto[(topic, kind)] = ch
        return ch

    # ----------------------------------------------------------------- records
    def _write_json(self, boat: str, group: str, t_s: float, values: Mapping[str, Any]) -> None:
        key = (boat, group)
        if key not in self._chan_queued:
            self._chan_queued.add(key)
            self._boat(boat)
            self._pending.append((self.log_time_ns(t_s), "chan", boat, (group, list(values))))
        if group == "forces" and any(type(v) is dict for v in values.values()):
            values = _flatten(values)
        if self._closed:
            raise ValueError(f"{self.path}: writer is closed")
        t = float(t_s)
        self._pending.append((self.start_epoch_ns + round(t * 1e9), "json", boat,
                              (group, self._encode_fast(key, t, values))))
        if len(self._pending) >= self.flush_every:
            self.flush()

    def _encode_fast(self, key: tuple[str, str], t_s: float, values: Mapping[str, Any]) -> bytes:
        """JSON of ``{"t_s": t_s, **values}`` by a %-template when all values are finite numbers
        (about 2x faster than json.dumps); anything else goes through json."""
        names = tuple(values)
        tpl = self._templates.get(key)
        if tpl is None or tpl[0] != names:
            if any('"' in k or "\\" in k or "%" in k or not k.isprintable() for k in names):
                return _encode(t_s, values)
            body = "".join(f',"{k}":%s' for k in names)
            tpl = (names, '{"t_s":%s' + body + "}")
            self._templates[key] = tpl
        vals = (t_s, *values.values())
        if set(map(type, vals)) <= _NUMBER_TYPES and math.isfinite(sum(vals)):
            return (tpl[1] % vals).encode()
        return _encode(t_s, values)

    def write_state(self, boat: str, t_s: float, state: Mapping[str, float]) -> None:
        """``/<boat>/state``: the full state record (``t_s`` is added)."""
        self._write_json(boat, "state", t_s, state)

    def write_controls(self, boat: str, t_s: float, controls: Mapping[str, float]) -> None:
        self._write_json(boat, "controls", t_s, controls)

    def write_forces(self, boat: str, t_s: float, forces: Mapping[str, Any]) -> None:
        """Named force breakdown (flat, or nested dicts flattened with ``_``)."""
        self._write_json(boat, "forces", t_s, forces)

    def write_wind(self, boat: str, t_s: float, wind: Mapping[str, float]) -> None:
        self._write_json(boat, "wind", t_s, wind)

    def write_race(self, boat: str, t_s: float, race: Mapping[str, float]) -> None:
        """``/<boat>/race``: start-line and boat-on-boat numbers of a live session."""
        self._write_json(boat, "race", t_s, race)

    @property
    def context(self) -> Any:
        """The foxglove-sdk context the channels log to: a live server started with it
        (``foxglove.start_server(context=w.context)``) serves the same channels."""
        return self._ctx

    def write_pose(self, boat: str, t_s: float, north_m: float, east_m: float, down_m: float,
                   roll_rad: float, pitch_rad: float, yaw_rad: float) -> None:
        """``/tf`` world -> boat, ``/<boat>/pose`` and ``/<boat>/fix``."""
        self._queue(t_s, "pose", boat, (float(north_m), float(east_m), float(down_m),
                                        float(roll_rad), float(pitch_rad), float(yaw_rad)))

    def write_parts(self, boat: str, t_s: float, angles_rad: Mapping[str, float]) -> None:
        """``/tf`` ``<boat>`` -> ``<boat>/<part>``: each part rotated about body z at its pivot."""
        self._queue(t_s, "parts", boat, {str(k): float(v) for k, v in angles_rad.items()})

    def write_event(self, boat: str, t_s: float, message: str, level: str = "info") -> None:
        """A marker on the ``/events`` channel (``foxglove.Log``) at ``t_s``."""
        self._queue(t_s, "event", boat, (str(message), level))

    def write_scene(self, boat: str, t_s: float, meshes: Sequence[Mesh | Sequence]) -> None:
        """``/<boat>/scene``: one SceneEntity (TriangleListPrimitive) per mesh, frame-locked."""
        ms = [as_mesh(m) for m in meshes]
        self._boat(boat)
        for m in ms:
            if m.pivot is not None:
                self._pivots[boat][m.name] = m.pivot
        self._queue(t_s, "scene", boat, ms)
        moving = {m.name: 0.0 for m in ms if m.pivot is not None}
        if moving:
            self._queue(t_s, "parts", boat, moving)

    def write_step(self, boat: str, t_s: float, *, state: Mapping[str, float] | None = None,
                   controls: Mapping[str, float] | None = None,
                   forces: Mapping[str, Any] | None = None,
                   wind: Mapping[str, float] | None = None,
                   pose: Sequence[float] | None = None,
                   parts: Mapping[str, float] | None = None) -> None:
        """Everything of one step; ``pose`` = (north, east, down, roll, pitch, yaw)."""
        if state is not None:
            self.write_state(boat, t_s, state)
        if controls is not None:
            self.write_controls(boat, t_s, controls)
        if forces is not None:
            self.write_forces(boat, t_s, forces)
        if wind is not None:
            self.write_wind(boat, t_s, wind)
        if pose is not None:
            self.write_pose(boat, t_s, *pose)
        if parts is not None:
            self.write_parts(boat, t_s, parts)

    def write_track(self, boat: str, track: Mapping[str, Any],
                    meshes: Sequence[Mesh | Sequence] | None = None) -> None:
        """A whole run of one boat from a track dict (docs/logs.md), time-ordered."""
        track = {k: np.asarray(v) for k, v in track.items()}
        check_lengths(track)
        self._boat(boat)
        self.flush()
        rows: list[tuple[int, int, str, Any]] = []  # (t_ns, order, kind, payload)
        order = 0
        if meshes:
            t0 = float(group_time(track, None)[0]) if len(group_time(track, None)) else 0.0
            self.write_scene(boat, t0, meshes)
            self.flush()
        groups = [("state", None, state_fields(track))]
        groups += [(g, g, group_fields(track, g)) for g in JSON_GROUPS]
        for group, gkey, fields in groups:
            if not fields:
                continue
            t = group_time(track, gkey)
            names = list(fields)
            cols = [fields[n].tolist() for n in names]
            t_list = t.tolist()
            ns = self.start_epoch_ns + np.round(t * 1e9).astype(np.int64)
            if len(t) and (boat, group) not in self._chan_queued:
                self._chan_queued.add((boat, group))
                rows.append((int(ns[0]), order, "chan", (group, names)))
            for i, row in enumerate(zip(*cols, strict=True)):
                rows.append((int(ns[i]), order, "json",
                             (group, _encode(t_list[i], dict(zip(names, row, strict=True))))))
            order += 1
        pose = pose_arrays(track, self.origin)
        if pose is not None:
            t = pose[0]
            ns = self.start_epoch_ns + np.round(t * 1e9).astype(np.int64)
            arr = np.stack(pose[1:], axis=-1).tolist()
            rows.extend((int(ns[i]), order, "pose", tuple(arr[i])) for i in range(len(t)))
            order += 1
        parts = group_fields(track, "parts")
        if parts:
            t = group_time(track, "parts")
            ns = self.start_epoch_ns + np.round(t * 1e9).astype(np.int64)
            names = list(parts)
            cols = [parts[n].astype(float).tolist() for n in names]
            rows.extend((int(ns[i]), order, "parts", dict(zip(names, row, strict=True)))
                        for i, row in enumerate(zip(*cols, strict=True)))
        rows.sort(key=lambda r: (r[0], r[1]))  # stable: step order within a time
        for i in range(0, len(rows), 20_000):
            self._pending.extend((r[0], r[2], boat, r[3]) for r in rows[i:i + 20_000])
            self.flush()

    # ----------------------------------------------------------------- flushing
    def _check_space(self) -> None:
        folder = self.path.parent if str(self.path.parent) else Path(".")
        try:
            free = shutil.disk_usage(folder).free
        except OSError:
            return
        if free < self._min_free:
            raise OSError(errno.ENOSPC, f"no space left on the device of {folder} "
                          f"({free} bytes free)", str(self.path))

    def flush(self) -> None:
        """Encode and hand the queued records to the MCAP writer."""
        pending, self._pending = self._pending, []
        if not pending:
            return
        self._check_space()
        from foxglove.messages import (
            FrameTransform,
            LocationFix,
            LocationFixPositionCovarianceType,
            Pose,
            PoseInFrame,
            Quaternion,
            Timestamp,
            Vector3,
        )

        poses = [p for p in pending if p[1] == "pose"]
        geo_iter = iter(())
        quat_iter = iter(())
        if poses:
            a = np.array([p[3] for p in poses], dtype=float)
            lat, lon, alt = ned_to_geodetic(a[:, 0], a[:, 1], a[:, 2], *self.origin)
            q = euler_to_quat(a[:, 3], a[:, 4], a[:, 5])
            geo_iter = iter(zip(lat.tolist(), lon.tolist(), alt.tolist(), strict=True))
            quat_iter = iter(q.tolist())
        tf = self._proto_channel("/tf", "tf")
        json_chans = self._json
        for t_ns, kind, boat, payload in pending:
            if kind == "json":
                json_chans[(boat, payload[0])].base.log(payload[1], t_ns, None)
                continue
            if kind == "chan":
                self._json_channel(boat, payload[0], dict.fromkeys(payload[1]))
                continue
            ts = Timestamp(sec=t_ns // 1_000_000_000, nsec=t_ns % 1_000_000_000)
            if kind == "pose":
                n, e, d, _r, _p, yaw = payload
                qx, qy, qz, qw = next(quat_iter)
                la, lo, al = next(geo_iter)
                rot = Quaternion(x=qx, y=qy, z=qz, w=qw)
                pos = Vector3(x=n, y=e, z=d)
                tf.log(FrameTransform(timestamp=ts, parent_frame_id="world", child_frame_id=boat,
                                      translation=pos, rotation=rot), log_time=t_ns)
                self._proto_channel(f"/{boat}/pose", "pose").log(
                    PoseInFrame(timestamp=ts, frame_id="world", pose=Pose(position=pos,
                                                                           orientation=rot)),
                    log_time=t_ns)
                self._proto_channel(f"/{boat}/fix", "fix").log(
                    LocationFix(timestamp=ts, frame_id=boat, latitude=la, longitude=lo,
                                altitude=al, position_covariance=[0.0] * 9,
                                position_covariance_type=LocationFixPositionCovarianceType.Unknown,
                                heading=yaw),
                    log_time=t_ns)
            elif kind == "parts":
                piv = self._pivots.get(boat, {})
                for name, ang in payload.items():
                    vec = self._vec_cache.get(piv.get(name, (0.0, 0.0, 0.0)))
                    if vec is None:
                        px, py, pz = piv.get(name, (0.0, 0.0, 0.0))
                        vec = self._vec_cache[(px, py, pz)] = Vector3(x=px, y=py, z=pz)
                    tf.log(FrameTransform(timestamp=ts, parent_frame_id=boat,
                                          child_frame_id=f"{boat}/{name}", translation=vec,
                                          rotation=Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * ang),
                                                              w=math.cos(0.5 * ang))),
                           log_time=t_ns)
            elif kind == "scene":
                self._proto_channel(f"/{boat}/scene", "scene").log(
                    self._scene_update(boat, ts, payload), log_time=t_ns)
            elif kind == "event":
                from foxglove.messages import Log, LogLevel

                lvl = {"info": LogLevel.Info, "warning": LogLevel.Warning}.get(payload[1],
                                                                             LogLevel.Info)
                self._proto_channel("/events", "log").log(
                    Log(timestamp=ts, level=lvl, message=payload[0], name=boat, file="",
                        line=0), log_time=t_ns)
            elif kind == "static":
                qx, qy, qz, qw = NED_TO_ENU_XYZW
                tf.log(FrameTransform(timestamp=ts, parent_frame_id="map", child_frame_id="world",
                                      translation=Vector3(x=0.0, y=0.0, z=0.0),
                                      rotation=Quaternion(x=qx, y=qy, z=qz, w=qw)),
                       log_time=t_ns)

    @staticmethod
    def _scene_update(boat: str, ts: Any, meshes: list[Mesh]) -> Any:
        from foxglove.messages import (
            Color,
            Duration,
            KeyValuePair,
            Point3,
            Pose,
            Quaternion,
            SceneEntity,
            SceneUpdate,
            TriangleListPrimitive,
            Vector3,
        )

        ents = []
        for m in meshes:
            v = m.vertices if m.pivot is None else m.vertices - np.asarray(m.pivot)
            pts = [Point3(x=x, y=y, z=z) for x, y, z in v.tolist()]
            r, g, b, a = m.rgba
            prim = TriangleListPrimitive(
                pose=Pose(position=Vector3(x=0.0, y=0.0, z=0.0),
                          orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
                points=pts, color=Color(r=r, g=g, b=b, a=a),
                indices=m.triangles.reshape(-1).tolist())
            meta = [KeyValuePair(key=k, value=v) for k, v in m.extra.items()]
            if m.pivot is not None:
                meta.append(KeyValuePair(key="pivot_m", value=",".join(repr(c) for c in m.pivot)))
            ents.append(SceneEntity(
                timestamp=ts, frame_id=boat if m.pivot is None else f"{boat}/{m.name}",
                id=m.name, lifetime=Duration(sec=0, nsec=0), frame_locked=True,
                metadata=meta, triangles=[prim]))
        return SceneUpdate(entities=ents)

    def close(self) -> None:
        """Write what is queued and finish the file (summary, footer). Idempotent."""
        if self._closed:
            return
        try:
            self.flush()
        finally:
            self._closed = True
            try:
                self._writer.close()
            except RuntimeError as exc:  # the MCAP library's I/O errors
                text = str(exc)
                code = errno.ENOSPC if "space" in text.lower() else errno.EIO
                raise OSError(code, text, str(self.path)) from None

    def __del__(self) -> None:  # a writer dropped without close(): still finish the file
        try:
            if not self._closed:
                self.close()
        except Exception:
            pass

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_run(path: str | os.PathLike[str], tracks: Mapping[str, Mapping[str, Any]], *,
              meshes: Mapping[str, Sequence[Mesh | Sequence]] | None = None,
              events: Sequence[tuple[str, float, str]] = (),
              **writer_kwargs: Any) -> Path:
    """Write whole runs (``{boat: track dict}``) to ``path`` at once (replays, batch runs);
    ``events`` are (boat, t_s, message) markers for the ``/events`` channel."""
    with RunWriter(path, **writer_kwargs) as w:
        for boat, track in tracks.items():
            w.write_track(boat, track, (meshes or {}).get(boat))
        for boat, t_s, msg in sorted(events, key=lambda e: (e[1], e[0], e[2])):
            w.write_event(boat, t_s, msg)
    return Path(path)
