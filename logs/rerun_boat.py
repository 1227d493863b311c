"""The 3-D boat in rerun: shaded meshes, sails trimmed by the state, wind arrows, the recent
track, the water and the frame the camera follows (entity names in ``docs/logs.md``).

World frame ``world`` = NED. Each boat ``world/<boat>`` carries its pose; ``world/follow/<boat>``
its position on the water (north, east, 0), north-aligned (a north arrow lies there), and its
child ``world/follow/<boat>/chase`` the turn to the boat's heading: the 3-D view's origin, so
the eye rides behind the boat's quarter as it turns, without rolling or pitching with it (heel
shows against the horizon; the tack shows as the sea, the trail and the true wind arrow
swinging round). Functions take plain arrays; ``times(t)`` builds rerun's index columns.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from yachtsim.logs.frames import euler_to_quat, quat_about_z
from yachtsim.logs.meshes import (
    Mesh,
    as_mesh,
    oriented,
    sail_camber,
    sails_up,
    single_sided,
    vertex_normals,
)
from yachtsim.logs.track import group_fields, group_time, pose_arrays

PART_CHILD = "mesh"  # world/<boat>/<part> = pivot offset, world/<boat>/<part>/mesh = rotation
WIND_ARROW_M_PER_KN = 1.0
WIND_ARROW_HEIGHT_M = 3.0
TRAIL_S = 30.0
TRAIL_STEP_S = 0.5
LOWERED = 1e-3  # scale of a sail that is not set
TRUE_WIND_RGBA = [80, 160, 255, 255]
APPARENT_WIND_RGBA = [255, 150, 30, 255]
WATER_RGBA = [40, 110, 160, 80]
WATER_GRID_RGBA = [90, 150, 190, 90]
NORTH_ARROW_M = [6.0, 0.0, 0.0]
NORTH_ARROW_AT_M = np.array([6.0, -9.0, -0.1])  # its middle, in body axes: ahead, to port

Times = Callable[[np.ndarray], list[Any]]


def _rgba8(rgba: Sequence[float]) -> list[int]:
    return [int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgba]


def masthead(meshes: Sequence[Mesh | Sequence] | None) -> np.ndarray | None:
    """Body coordinates of the top of the ``mast`` mesh (None without one)."""
    for m in (as_mesh(x) for x in (meshes or [])):
        if m.name == "mast" and len(m.vertices):
            return m.vertices[int(np.argmin(m.vertices[:, 2]))].copy()
    return None


def log_boat_static(rec: Any, boat: str, meshes: Sequence[Mesh | Sequence] | None,
                    colour: Sequence[int] = (230, 80, 60, 255)) -> None:
    """Meshes of one boat (static): closed meshes wound outward with vertex normals; sails
    with their camber (shaped per step by the part's scale) and drawn double-sided."""
    import rerun as rr

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
    rec.log(f"world/follow/{boat}/chase", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
    rec.log(f"world/follow/{boat}/north", rr.Arrows3D.from_fields(
        vectors=[NORTH_ARROW_M], colors=[[220, 220, 230, 255]], labels=["N"], show_labels=True,
        radii=[0.12]), static=True)
    # double-sided: rerun 0.41 culls our outward (counter-clockwise) faces as back faces in
    # a z-down frame, and a sail must show from both sides anyway; normals stay outward
    double = rr.components.MeshFaceRendering.DoubleSided
    for m in (as_mesh(x) for x in (meshes or [])):
        ent = f"world/{boat}/{m.name}"
        v = m.vertices
        if m.pivot is not None:  # pivot offset (static) on the part, its rotation on a child
            rec.log(ent, rr.Transform3D(translation=m.pivot), static=True)
            v = m.vertices - np.asarray(m.pivot)
            ent = f"{ent}/{PART_CHILD}"
        camber = sail_camber(m)
        if camber is not None:
            v = v + camber[:, None] * np.array([0.0, 1.0, 0.0])
            tris = single_sided(m)
        else:
            tris = oriented(m).triangles
        rec.log(ent, rr.Mesh3D(vertex_positions=v.astype(np.float32),
                               triangle_indices=tris.astype(np.uint32),
                               vertex_normals=vertex_normals(v, tris).astype(np.float32),
                               albedo_factor=_rgba8(m.rgba), face_rendering=double),
                static=True)
    for kind, colour in (("true", TRUE_WIND_RGBA), ("apparent", APPARENT_WIND_RGBA)):
        rec.log(f"world/wind/{boat}/{kind}", rr.Arrows3D.from_fields(
            colors=[colour], radii=[0.12], show_labels=True), static=True)
    trail = [min(255, int(c + 0.35 * (255 - c))) for c in list(colour)[:3]] + [255]
    rec.log(f"world/trail/{boat}", rr.LineStrips3D.from_fields(radii=[0.08], colors=[trail]),
            static=True)


def log_water(rec: Any, north_m: tuple[float, float], east_m: tuple[float, float],
              spacing_m: float = 10.0) -> None:
    """A translucent sea surface (z = 0) over the area with a grid every ``spacing_m``: the
    world-fixed reference that shows the boat moving while the camera follows it."""
    import rerun as rr

    n0, n1 = (spacing_m * np.floor(north_m[0] / spacing_m), spacing_m * np.ceil(north_m[1] /
                                                                                  spacing_m))
    e0, e1 = (spacing_m * np.floor(east_m[0] / spacing_m), spacing_m * np.ceil(east_m[1] /
                                                                                spacing_m))
    quad = np.array([[n0, e0, 0.0], [n1, e0, 0.0], [n1, e1, 0.0], [n0, e1, 0.0]], np.float32)
    rec.log("world/water", rr.Mesh3D(vertex_positions=quad, triangle_indices=[[0, 2, 1],
                                                                              [0, 3, 2]],
                                     vertex_normals=[[0.0, 0.0, -1.0]] * 4,
                                     albedo_factor=WATER_RGBA,
                                     face_rendering=rr.components.MeshFaceRendering.DoubleSided),
            static=True)
    lines = [np.array([[n, e0, -0.02], [n, e1, -0.02]]) for n in np.arange(n0, n1 + 1e-6,
                                                                           spacing_m)]
    lines += [np.array([[n0, e, -0.02], [n1, e, -0.02]]) for e in np.arange(e0, e1 + 1e-6,
                                                                           spacing_m)]
    rec.log("world/water/grid", rr.LineStrips3D(lines, colors=[WATER_GRID_RGBA], radii=0.03),
            static=True)


def _at(t_src: np.ndarray, y: np.ndarray, t: np.ndarray, hold: bool = False) -> np.ndarray:
    """``y(t_src)`` at ``t``: linear, or the last value at or before (``hold``)."""
    y = np.asarray(y, float)
    if len(t_src) == len(t) and np.array_equal(t_src, t):
        return y
    if hold:
        k = np.clip(np.searchsorted(t_src, t, side="right") - 1, 0, len(t_src) - 1)
        return y[k]
    return np.interp(t, t_src, y)


def sail_scales(track: Mapping[str, np.ndarray], sails: Sequence[Mesh], t: np.ndarray,
                sail_sets: Sequence[str] = ()) -> dict[str, np.ndarray]:
    """Per-sample (x, y, z) scale of each sail part at times ``t`` (display convention).

    * set or not: `logs.meshes.sails_up` of the ``sail_set`` index into ``sail_sets`` (all
      sails when neither is recorded); a sail that is down is scaled to nothing.
    * camber to leeward: y = -sign(AWA) x depth, depth = FLAT x (0.25 + 0.75 x sheet) (a
      released sheet luffs the sail).
    * hoist: z = REEF for the main (the reef lowers its head; headsails keep their height).
    """
    n = len(t)
    ctl = group_fields(track, "controls")
    tc = group_time(track, "controls") if ctl else None

    def control(name: str, default: float, hold: bool = False) -> np.ndarray:
        if tc is None or name not in ctl or not len(tc):
            return np.full(n, default)
        y = np.asarray(ctl[name], float)
        y = np.where(np.isfinite(y), y, default)
        return _at(tc, y, t, hold)

    flat = np.clip(control("flat", 1.0), 0.0, 1.0)
    reef = np.clip(control("reef", 1.0), 0.0, 1.0)
    sheet = np.clip(control("sheet", 1.0), 0.0, 1.0)
    idx = control("sail_set", np.nan, hold=True)
    if "awa_deg" in track:
        awa = _at(group_time(track, None), track["awa_deg"], t)
    else:
        awa = np.full(n, 1.0)
    side = np.where(awa >= 0.0, 1.0, -1.0)
    depth = flat * (0.25 + 0.75 * sheet)
    names = [m.name for m in sails]
    k = np.where(np.isfinite(idx), idx, -2).astype(int)  # -2: not recorded
    up_by_set = {int(i): sails_up(names, sail_sets, None if i == -2 else int(i))
                 for i in np.unique(k)}
    out = {}
    for m in sails:
        up = np.array([m.name in up_by_set[int(i)] for i in k], bool)
        z = reef if m.extra.get("role") == "main" else np.ones(n)
        sc = np.stack([np.ones(n), -side * depth, z], -1)
        out[m.name] = np.where(up[:, None], sc, LOWERED)
    return out


def log_boat_columns(rec: Any, boat: str, track: Mapping[str, np.ndarray], times: Times, *,
                     origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                     meshes: Sequence[Mesh | Sequence] | None = None,
                     sail_sets: Sequence[str] = (),
                     carry: dict[str, Any] | None = None) -> tuple[np.ndarray, ...] | None:
    """Pose, follow frame, parts (rudder, boom, sails trimmed), wind arrows and the recent
    trail of one boat; returns the pose arrays (t, n, e, d, roll, pitch, yaw) or None.
    ``carry`` (a dict kept between calls) continues the trail across batches (live view)."""
    import rerun as rr

    pose = pose_arrays(track, origin)
    if pose is None or not len(pose[0]):
        return None
    t, n, e, d, roll, pitch, yaw = pose
    q = euler_to_quat(roll, pitch, yaw)
    rec.send_columns(f"world/{boat}", indexes=times(t), columns=rr.Transform3D.columns(
        translation=np.stack([n, e, d], -1), quaternion=q))
    rec.send_columns(f"world/follow/{boat}", indexes=times(t), columns=rr.Transform3D.columns(
        translation=np.stack([n, e, np.zeros_like(n)], -1)))
    rec.send_columns(f"world/follow/{boat}/chase", indexes=times(t),
                     columns=rr.Transform3D.columns(quaternion=quat_about_z(yaw)))
    at = _rotate(quat_about_z(yaw), NORTH_ARROW_AT_M) - 0.5 * np.array(NORTH_ARROW_M)
    rec.send_columns(f"world/follow/{boat}/north", indexes=times(t),
                     columns=rr.Arrows3D.columns(origins=at))
    ms = [as_mesh(x) for x in (meshes or [])]
    pivots = {m.name for m in ms if m.pivot is not None}
    parts = group_fields(track, "parts")
    sails = [m for m in ms if m.extra.get("kind") == "sail"]
    tp = group_time(track, "parts") if parts else t
    scales = sail_scales(track, sails, tp, sail_sets) if sails and len(tp) else {}
    for name in sorted(set(parts) | set(scales)):
        ang = np.asarray(parts[name], float) if name in parts else np.zeros(len(tp))
        ok = np.isfinite(ang)
        if not ok.any():
            continue
        ent = f"world/{boat}/{name}/{PART_CHILD}" if name in pivots else f"world/{boat}/{name}"
        cols = {"quaternion": quat_about_z(ang[ok])}
        if name in scales:
            cols["scale"] = scales[name][ok]
        rec.send_columns(ent, indexes=times(tp[ok]), columns=rr.Transform3D.columns(**cols))
    _log_wind(rec, boat, track, times, pose, masthead(ms))
    _log_trail(rec, boat, times, t, n, e, carry)
    return pose


def _log_wind(rec: Any, boat: str, track: Mapping[str, np.ndarray], times: Times,
              pose: tuple[np.ndarray, ...], top: np.ndarray | None) -> None:
    """Wind arrows (direction = where the wind blows), labelled with their speed: the true
    wind ending `WIND_ARROW_HEIGHT_M` above the boat's origin, the apparent wind at the
    masthead (where the instruments measure it), else 5 m above the true wind's."""
    import rerun as rr

    if "t_s" not in track:
        return
    ts = group_time(track, None)
    th, n, e, d, roll, pitch, yaw = pose
    if not len(ts) or not len(th):
        return
    n, e = _at(th, n, ts), _at(th, e, ts)
    psi = np.radians(track["heading_deg"]) if "heading_deg" in track else \
        _at(th, np.unwrap(yaw), ts)
    tip_true = np.stack([n, e, np.full_like(n, -WIND_ARROW_HEIGHT_M)], -1)
    if top is not None:  # the masthead in NED: position + R(roll, pitch, yaw) top
        q = euler_to_quat(_at(th, roll, ts), _at(th, pitch, ts), _at(th, np.unwrap(yaw), ts))
        tip_app = np.stack([n, e, _at(th, d, ts)], -1) + _rotate(q, top)
    else:
        tip_app = tip_true + np.array([0.0, 0.0, -5.0])
    for kind, ang_f, spd_f, word, tip in (("true", "twa_deg", "tws_kn", "true wind", tip_true),
                                          ("apparent", "awa_deg", "aws_kn", "apparent", tip_app)):
        if ang_f not in track or spd_f not in track:
            continue
        frm = psi + np.radians(np.asarray(track[ang_f], float))  # direction the wind comes from
        spd_kn = np.asarray(track[spd_f], float)
        spd = spd_kn * WIND_ARROW_M_PER_KN
        vec = np.stack([-spd * np.cos(frm), -spd * np.sin(frm), np.zeros_like(spd)], -1)
        labels = [f"{word} {v:.1f} kn" for v in spd_kn]
        rec.send_columns(f"world/wind/{boat}/{kind}", indexes=times(ts),
                         columns=rr.Arrows3D.columns(origins=tip - vec, vectors=vec,
                                                     labels=labels))


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate the body vector ``v`` by the xyzw quaternions ``q`` (N, 4) -> (N, 3)."""
    u, w = q[:, :3], q[:, 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _log_trail(rec: Any, boat: str, times: Times, t: np.ndarray, n: np.ndarray, e: np.ndarray,
               carry: dict[str, Any] | None) -> None:
    """The last `TRAIL_S` of track at every sample, on the water (a wake, not the whole run)."""
    import rerun as rr

    prev = (carry or {}).get("trail")
    if prev is not None:
        t_all = np.concatenate([prev[0], t])
        n_all, e_all = np.concatenate([prev[1], n]), np.concatenate([prev[2], e])
    else:
        t_all, n_all, e_all = t, n, e
    lo = np.searchsorted(t_all, t_all[-len(t):] - TRAIL_S)
    dt = np.median(np.diff(t_all)) if len(t_all) > 1 else TRAIL_STEP_S
    step = max(1, int(round(TRAIL_STEP_S / max(float(dt), 1e-9))))
    pts = np.stack([n_all, e_all, np.full_like(n_all, -0.05)], -1).astype(np.float32)
    off = len(t_all) - len(t)
    strips = []
    for k in range(len(t)):
        i = off + k
        idx = np.r_[np.arange(lo[k], i, step), i]
        strips.append(pts[idx])
    rec.send_columns(f"world/trail/{boat}", indexes=times(t),
                     columns=rr.LineStrips3D.columns(strips=strips).partition([1] * len(t)))
    if carry is not None:
        keep = t_all >= t_all[-1] - TRAIL_S - 1.0
        carry["trail"] = (t_all[keep], n_all[keep], e_all[keep])
