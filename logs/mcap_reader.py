"""Read run logs back into arrays: our files, and any MCAP with foxglove LocationFix /
FrameTransform channels (protobuf or JSON encoded).

The file is read as a stream of records (no seeking, no summary needed), so a file whose
writer was killed is recovered up to its last complete chunk (``RunData.complete = False``).
:func:`recover` copies what such a file holds (every schema, channel, metadata record and
message of its complete chunks) into a new, complete MCAP that any reader opens
(``yachtsim recover FILE.part -o FILE.mcap``).

Inputs go through :mod:`yachtsim.files` (a regular file within the log cap, never a FIFO or a
device); the file is memory-mapped, not read into memory, so a log of several GB costs its
decompressed messages only. Every problem with the file is one :class:`LogFormatError` line.
"""

from __future__ import annotations

import json
import math
import os
import struct
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.logs.errors import LogFormatError
from yachtsim.logs.frames import quat_to_euler
from yachtsim.logs.meshes import Mesh
from yachtsim.logs.track import JSON_GROUPS

__all__ = ["RunData", "LogFormatError", "read_run", "read_track", "recover"]

_TF = ("foxglove.FrameTransform", "foxglove.FrameTransforms")
_FIX = ("foxglove.LocationFix", "foxglove.LocationFixes")
_SCENE = "foxglove.SceneUpdate"


@dataclass
class RunData:
    """Everything `read_run` found in a log."""

    tracks: dict[str, dict[str, np.ndarray]]
    meshes: dict[str, list[Mesh]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    start_epoch_ns: int = 0
    origin_lat_deg: float = 0.0
    origin_lon_deg: float = 0.0
    origin_alt_m: float = 0.0
    complete: bool = True
    ours: bool = False


def _get(msg: Any, name: str, default: Any = None) -> Any:
    if isinstance(msg, dict):
        return msg.get(name, default)
    return getattr(msg, name, default)


_JSON = json.JSONDecoder()


def _json_bytes(data: bytes) -> Any:
    return _JSON.decode(data.decode())


def _decoder(schema: Any, encoding: str) -> Callable[[bytes], Any] | None:
    if encoding == "json":
        return _json_bytes
    if encoding == "protobuf" and schema is not None:
        from mcap_protobuf.decoder import DecoderFactory

        return DecoderFactory().decoder_for("protobuf", schema)
    return None


class _Collector:
    def __init__(self) -> None:
        # boat -> group -> list of (t_ns, dict)
        self.rows: dict[str, dict[str, list[tuple[int, dict[str, float]]]]] = defaultdict(
            lambda: defaultdict(list))
        self.meshes: dict[str, dict[str, Mesh]] = defaultdict(dict)
        self.first_ns: int | None = None

    def add(self, boat: str, group: str, t_ns: int, rec: dict[str, float]) -> None:
        self.rows[boat][group].append((t_ns, rec))


def _tf_records(msg: Any) -> list[Any]:
    tfs = _get(msg, "transforms")
    return list(tfs) if tfs is not None and not _get(msg, "child_frame_id") else [msg]


def _tf_values(tf: Any) -> tuple[str, str, float, float, float, float, float, float, float]:
    if not isinstance(tf, dict):  # protobuf: every field exists (proto3 defaults)
        tr, rot = tf.translation, tf.rotation
        return (tf.parent_frame_id, tf.child_frame_id, tr.x, tr.y, tr.z, rot.x, rot.y, rot.z,
                rot.w)
    tr, rot = tf.get("translation") or {}, tf.get("rotation") or {}
    x, y, z = (float(tr.get(c, 0.0) or 0.0) for c in "xyz")
    qx, qy, qz = (float(rot.get(c, 0.0) or 0.0) for c in "xyz")
    qw = float(rot["w"]) if rot.get("w") is not None else 1.0
    return (tf.get("parent_frame_id") or "", tf.get("child_frame_id") or "", x, y, z, qx, qy, qz,
            qw)


def _handle_tf(col: _Collector, t_ns: int, msg: Any) -> None:
    for tf in _tf_records(msg):
        parent, child, x, y, z, qx, qy, qz, qw = _tf_values(tf)
        if not child or (parent == "map" and child == "world"):
            continue
        if "/" in child and parent == child.split("/", 1)[0]:  # our part frame: about body z
            ang = 2.0 * math.atan2(qz, qw)
            ang = (ang + math.pi) % (2 * math.pi) - math.pi
            col.add(parent, "parts", t_ns, {child.split("/", 1)[1]: ang})
            continue
        rec = {"x_m": x, "y_m": y, "z_m": z, "qx": qx, "qy": qy, "qz": qz, "qw": qw}
        if parent == "world":  # ours: NED world, FRD body (Euler angles added per track)
            rec.update(north_m=x, east_m=y, down_m=z)
        col.add(child, "pose", t_ns, rec)


def _handle_fix(col: _Collector, t_ns: int, msg: Any, topic: str) -> None:
    fixes = _get(msg, "fixes")
    items = list(fixes) if fixes is not None and _get(msg, "latitude") is None else [msg]
    for fx in items:
        boat = _get(fx, "frame_id", "") or topic.strip("/").split("/")[0] or "boat"
        lat, lon = _get(fx, "latitude"), _get(fx, "longitude")
        if lat is None or lon is None:
            continue
        col.add(boat, "fix", t_ns, {"lat_deg": float(lat), "lon_deg": float(lon),
                                    "alt_m": float(_get(fx, "altitude", 0.0) or 0.0)})


def _handle_scene(col: _Collector, msg: Any, topic: str) -> None:
    for ent in _get(msg, "entities", []) or []:
        frame = _get(ent, "frame_id", "") or ""
        boat = frame.split("/", 1)[0] or topic.strip("/").split("/")[0]
        meta = {_get(kv, "key"): _get(kv, "value") for kv in (_get(ent, "metadata", []) or [])}
        pivot = None
        if "pivot_m" in meta:
            pivot = tuple(float(c) for c in str(meta.pop("pivot_m")).split(","))
        verts: list[np.ndarray] = []
        tris: list[np.ndarray] = []
        rgba = (0.8, 0.8, 0.8, 1.0)
        for prim in _get(ent, "triangles", []) or []:
            pts = np.array([[float(_get(p, c, 0.0) or 0.0) for c in "xyz"]
                            for p in (_get(prim, "points", []) or [])], float).reshape(-1, 3)
            idx = np.asarray(list(_get(prim, "indices", []) or []), np.int64)
            if idx.size == 0:
                idx = np.arange(len(pts))
            c = _get(prim, "color")
            if c is not None:
                rgba = tuple(float(_get(c, k, 1.0) or 0.0) for k in "rgba")
            off = sum(len(v) for v in verts)
            verts.append(pts)
            tris.append(idx.reshape(-1, 3) + off)
        if not verts:
            continue
        v = np.concatenate(verts)
        if pivot is not None:
            v = v + np.asarray(pivot)
        name = str(_get(ent, "id", "") or f"mesh{len(col.meshes[boat])}")
        col.meshes[boat][name] = Mesh(name, v, np.concatenate(tris), rgba, pivot,
                                      {str(k): str(x) for k, x in meta.items()})


_MAGIC = b"\x89MCAP0\r\n"
_OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_METADATA = 2, 3, 4, 5, 6, 12


_MAX_CHUNK = 1 << 30


class _Truncated(Exception):
    pass


def _str(buf: memoryview, pos: int) -> tuple[str, int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    end = pos + 4 + n
    if end > len(buf):
        raise _Truncated
    return bytes(buf[pos + 4:end]).decode(), end


def _map(buf: memoryview, pos: int) -> tuple[dict[str, str], int]:
    (n,) = struct.unpack_from("<I", buf, pos)
    end = pos + 4 + n
    pos += 4
    out: dict[str, str] = {}
    while pos < end:
        k, pos = _str(buf, pos)
        v, pos = _str(buf, pos)
        out[k] = v
    return out, end


def _records(buf: memoryview, out: list[tuple], top: bool) -> bool:
    """Parse MCAP records of ``buf`` into ``out``; True when a Footer was reached.

    Message tuples are ``("m", channel_id, log_time, data)``; stops quietly at a truncated
    record (a killed writer leaves its open chunk with a placeholder length)."""
    from mcap.records import Schema

    unpack_from = struct.unpack_from
    pos, n = 0, len(buf)
    while pos + 9 <= n:
        op, length = unpack_from("<BQ", buf, pos)
        start = pos + 9
        end = start + length
        if end > n:
            return False
        if op == _OP_MESSAGE:
            cid, seq, log_time, pub = unpack_from("<HIQQ", buf, start)
            out.append(("m", cid, log_time, buf[start + 22:end], pub, seq))
        elif op == _OP_CHUNK and top:
            _t0, _t1, usize, _crc = unpack_from("<QQQI", buf, start)
            comp, p = _str(buf, start + 28)
            (clen,) = unpack_from("<Q", buf, p)
            data = buf[p + 8:p + 8 + clen]
            if p + 8 + clen > end:
                return False
            if usize > _MAX_CHUNK:  # a damaged header: no real writer makes such chunks
                raise _Truncated
            if comp == "zstd":
                import zstandard

                raw = zstandard.ZstdDecompressor().decompress(bytes(data), max_output_size=usize)
            elif comp == "lz4":
                import lz4.frame

                raw = lz4.frame.decompress(bytes(data))
            elif comp == "":
                raw = bytes(data)
            else:
                raise ValueError(f"unknown chunk compression {comp!r}")
            _records(memoryview(raw), out, top=False)
        elif op == _OP_SCHEMA:
            (sid,) = unpack_from("<H", buf, start)
            name, p = _str(buf, start + 2)
            enc, p = _str(buf, p)
            (dlen,) = unpack_from("<I", buf, p)
            out.append(("s", Schema(id=sid, name=name, encoding=enc,
                                    data=bytes(buf[p + 4:p + 4 + dlen]))))
        elif op == _OP_CHANNEL:
            cid, sid = unpack_from("<HH", buf, start)
            topic, p = _str(buf, start + 4)
            enc, p = _str(buf, p)
            meta, p = _map(buf, p)
            out.append(("c", cid, sid, topic, enc, meta))
        elif op == _OP_METADATA:
            name, p = _str(buf, start)
            meta, p = _map(buf, p)
            out.append(("d", name, meta))
        elif op == _OP_FOOTER and top:
            return True
        pos = end
    return False


def _records_slow(path: Path) -> tuple[list[tuple], bool]:
    """The same records through mcap's StreamReader (used if the fast parser fails)."""
    from mcap.records import Channel, Footer, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    out: list[tuple] = []
    complete = False
    with open(path, "rb") as f:
        try:
            for rec in StreamReader(f, emit_chunks=False).records:
                if isinstance(rec, Message):
                    out.append(("m", rec.channel_id, rec.log_time, rec.data, rec.publish_time,
                                rec.sequence))
                elif isinstance(rec, Schema):
                    out.append(("s", rec))
                elif isinstance(rec, Channel):
                    out.append(("c", rec.id, rec.schema_id, rec.topic, rec.message_encoding,
                                dict(rec.metadata)))
                elif isinstance(rec, Metadata):
                    out.append(("d", rec.name, dict(rec.metadata)))
                elif isinstance(rec, Footer):
                    complete = True
        except Exception:  # a truncated tail: keep every complete record before it
            complete = False
    return out, complete


def _iter_records(path: Path) -> tuple[list[tuple], bool]:
    import mmap

    from yachtsim import files

    with files.open_binary(path, "log file", ".mcap", error=LogFormatError) as fh:
        try:
            size = os.fstat(fh.fileno()).st_size
            head = fh.read(8)
        except OSError as exc:
            raise LogFormatError(f"{path}: cannot read the log ({exc.strerror})") from None
        if size == 0:
            raise LogFormatError(f"{path}: empty file, not an MCAP log")
        if head != _MAGIC:
            raise LogFormatError(f"{path}: not an MCAP file")
        try:
            data = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
        except (OSError, ValueError) as exc:
            raise LogFormatError(f"{path}: cannot read the log ({exc})") from None
    out: list[tuple] = []
    view = memoryview(data)
    try:
        try:
            complete = _records(view[8:], out, top=True)
        except (_Truncated, struct.error):
            complete = False
        except Exception:
            out = []
            complete = False
        if not complete and not any(r[0] == "m" for r in out):
            try:  # the record parser of the mcap library, in case ours stopped early
                slow, slow_complete = _records_slow(path)
            except Exception:  # noqa: BLE001 - damaged beyond both parsers
                slow, slow_complete = [], False
            if len(slow) > len(out):
                out, complete = slow, slow_complete
        # message payloads must outlive the map: copy them out
        out = [(r[0], r[1], r[2], bytes(r[3]), *r[4:])
               if r[0] == "m" and isinstance(r[3], memoryview) and r[3].obj is data else r
               for r in out]
    finally:
        view.release()
        data.close()
    return out, complete


def read_run(path: str | os.PathLike[str]) -> RunData:
    """Read a log into `RunData` (tracks, meshes, metadata, origin, start epoch)."""
    path = Path(path)
    records, complete = _iter_records(path)
    schemas: dict[int, Any] = {}
    channels: dict[int, tuple[str, str, Callable[[bytes], Any] | None, str]] = {}
    metadata: dict[str, dict[str, str]] = {}
    col = _Collector()
    for rec in records:
        kind = rec[0]
        if kind == "m":
            cid, log_time, data = rec[1], rec[2], rec[3]
            ch = channels.get(cid)
            if ch is None:
                continue
            topic, sname, dec, _enc = ch
            if col.first_ns is None or log_time < col.first_ns:
                col.first_ns = log_time
            if dec is None:
                continue
            parts = topic.strip("/").split("/")
            ours_json = len(parts) == 2 and parts[1] in ("state", *JSON_GROUPS) and \
                sname.startswith("yachtsim.")
            if not (ours_json or sname in _TF or sname in _FIX or sname == _SCENE):
                continue
            try:
                msg = dec(bytes(data))
            except Exception:
                continue
            if ours_json:
                flat = {k: (np.nan if v is None else v) for k, v in msg.items()
                        if isinstance(v, int | float) or v is None}
                col.add(parts[0], parts[1], log_time, flat)
            elif sname in _TF:
                _handle_tf(col, log_time, msg)
            elif sname in _FIX:
                _handle_fix(col, log_time, msg, topic)
            else:
                _handle_scene(col, msg, topic)
        elif kind == "s":
            schemas[rec[1].id] = rec[1]
        elif kind == "c":
            cid, sid, topic, enc = rec[1:5]
            sch = schemas.get(sid)
            sname = sch.name if sch is not None else ""
            try:
                dec = _decoder(sch, enc)
            except ImportError:  # a missing dependency is a defect, not a foreign channel
                raise
            except Exception:  # a foreign channel whose schema we cannot decode: skipped
                dec = None
            channels[cid] = (topic, sname, dec, enc)
        elif kind == "d":
            metadata[rec[1]] = rec[2]

    info = metadata.get("yachtsim.log", {})
    ours = info.get("format", "").startswith("yachtsim-log/")
    try:
        start = int(info["start_epoch_ns"]) if ours else int(col.first_ns or 0)
        origin = tuple(float(info.get(k, 0.0)) for k in
                       ("origin_lat_deg", "origin_lon_deg", "origin_alt_m")) if ours else None
    except (KeyError, ValueError):
        raise LogFormatError(f"{path}: metadata yachtsim.log is damaged: {info}") from None

    tracks: dict[str, dict[str, np.ndarray]] = {}
    for boat, groups in col.rows.items():
        tr: dict[str, np.ndarray] = {}
        for group, rows in groups.items():
            rows.sort(key=lambda r: r[0])
            if group == "parts":
                rows = _merge_parts(rows)
            t = (np.array([r[0] for r in rows], dtype=np.int64) - start) / 1e9
            keys: list[str] = []
            for _t, rec in rows:
                for k in rec:
                    if k not in keys and k != "t_s":
                        keys.append(k)
            pre = "" if group == "state" else f"{group}."
            tr[f"{pre}t_s"] = t
            for k in keys:
                tr[pre + k] = np.array([float(rec.get(k, np.nan)) for _t, rec in rows])
        if "pose.north_m" in tr:
            q = np.stack([tr[f"pose.q{c}"] for c in "xyzw"], axis=-1)
            tr["pose.roll_rad"], tr["pose.pitch_rad"], tr["pose.yaw_rad"] = quat_to_euler(q)
        if "t_s" not in tr:  # foreign or pose-only: the first group's time is the track time
            for g in ("pose", "fix", *JSON_GROUPS, "parts"):
                if f"{g}.t_s" in tr:
                    tr["t_s"] = tr[f"{g}.t_s"]
                    break
        tracks[boat] = tr
    if not origin:
        origin = (0.0, 0.0, 0.0)
        for tr in tracks.values():
            if "fix.lat_deg" in tr and len(tr["fix.lat_deg"]):
                origin = (float(tr["fix.lat_deg"][0]), float(tr["fix.lon_deg"][0]), 0.0)
                break
    meshes = {b: list(ms.values()) for b, ms in col.meshes.items()}
    return RunData(tracks=tracks, meshes=meshes, metadata=metadata, start_epoch_ns=start,
                   origin_lat_deg=origin[0], origin_lon_deg=origin[1], origin_alt_m=origin[2],
                   complete=complete, ours=ours)


def _merge_parts(rows: list[tuple[int, dict[str, float]]]) -> list[tuple[int, dict[str, float]]]:
    """One row per time with every part's angle (part transforms are separate messages)."""
    merged: dict[int, dict[str, float]] = {}
    for t, rec in rows:
        merged.setdefault(t, {}).update(rec)
    return sorted(merged.items())


def read_track(path: str | os.PathLike[str]) -> dict[str, dict[str, np.ndarray]]:
    """``{boat: {field: array}}`` (docs/logs.md "track dict")."""
    run = read_run(path)
    if not run.tracks:
        raise LogFormatError(f"{path}: no boat track (no yachtsim state, FrameTransform or "
                             "LocationFix channel)")
    return run.tracks


@dataclass
class Recovered:
    """What :func:`recover` copied."""

    messages: int
    channels: int
    metadata: int
    complete: bool  # the source had its footer (nothing was missing)
    first_s: float  # log time of the first and last message, s since the epoch
    last_s: float


def recover(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> Recovered:
    """Write every schema, channel, metadata record and message readable in ``src`` (an MCAP
    whose writer was killed: no summary, no footer, an open chunk) to ``dst`` as a complete,
    indexed MCAP (zstd chunks). Raises :class:`LogFormatError` when ``src`` holds no message."""
    from mcap.writer import CompressionType, Writer

    src = Path(src)
    records, complete = _iter_records(src)
    n_msg = sum(1 for r in records if r[0] == "m")
    if n_msg == 0:
        raise LogFormatError(f"{src}: no complete message to recover (the writer was stopped "
                             "before its first chunk was written)")
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    pending: dict[int, tuple] = {}
    n_meta = 0
    times: list[int] = []
    with open(dst, "wb") as fh:
        w = Writer(fh, compression=CompressionType.ZSTD, chunk_size=1 << 20)
        w.start(profile="", library="yachtsim recover")
        for rec in records:
            kind = rec[0]
            if kind == "s":
                sch = rec[1]
                if sch.id not in schemas:
                    schemas[sch.id] = w.register_schema(sch.name, sch.encoding, sch.data)
            elif kind == "c":
                cid, sid, topic, enc, meta = rec[1:6]
                if cid in channels:
                    continue
                if sid != 0 and sid not in schemas:
                    pending[cid] = rec  # its schema comes later (should not happen)
                    continue
                channels[cid] = w.register_channel(topic, enc, schemas.get(sid, 0), meta)
            elif kind == "d":
                w.add_metadata(rec[1], rec[2])
                n_meta += 1
            elif kind == "m":
                cid = rec[1]
                if cid not in channels and cid in pending:
                    _k, _c, sid, topic, enc, meta = pending.pop(cid)
                    channels[cid] = w.register_channel(topic, enc, schemas.get(sid, 0), meta)
                if cid not in channels:
                    continue
                w.add_message(channels[cid], rec[2], bytes(rec[3]), rec[4], rec[5])
                times.append(rec[2])
        w.finish()
        fh.flush()
        os.fsync(fh.fileno())
    return Recovered(messages=len(times), channels=len(channels), metadata=n_meta,
                     complete=complete, first_s=min(times) / 1e9, last_s=max(times) / 1e9)
