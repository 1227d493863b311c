"""The *track dict*: one boat's run as named numpy arrays (see docs/logs.md).

``"t_s"`` plus unprefixed state fields; ``"<group>.<field>"`` for the groups in `GROUPS`;
a group's own time is ``"<group>.t_s"`` (defaults to ``"t_s"``). These helpers derive the pose
and the fix when a track does not carry them, so writers and viewers agree.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from yachtsim.logs.frames import enu_flu_to_ned_frd, geodetic_to_ned, ned_to_geodetic, quat_to_euler

GROUPS: tuple[str, ...] = ("controls", "forces", "wind", "race", "pose", "fix", "parts")
JSON_GROUPS: tuple[str, ...] = ("controls", "forces", "wind", "race")
POSE_FIELDS: tuple[str, ...] = ("north_m", "east_m", "down_m", "roll_rad", "pitch_rad", "yaw_rad")

Track = Mapping[str, np.ndarray]


def state_fields(track: Track) -> dict[str, np.ndarray]:
    """The unprefixed (state) arrays, ``t_s`` excluded."""
    return {k: np.asarray(v) for k, v in track.items() if "." not in k and k != "t_s"}


def group_fields(track: Track, group: str) -> dict[str, np.ndarray]:
    """Arrays of ``group`` without the prefix, its ``t_s`` excluded."""
    p = group + "."
    return {k[len(p):]: np.asarray(v) for k, v in track.items()
            if k.startswith(p) and k != p + "t_s"}


def group_time(track: Track, group: str | None) -> np.ndarray:
    key = "t_s" if group is None else f"{group}.t_s"
    if key in track:
        return np.asarray(track[key], dtype=float)
    if "t_s" not in track:
        raise ValueError(f"track has no {key!r} and no 't_s'")
    return np.asarray(track["t_s"], dtype=float)


def check_lengths(track: Track) -> None:
    """Every array must match the length of its group's time base."""
    groups = {None, *(k.split(".", 1)[0] for k in track if "." in k)}
    for g in groups:
        fields = state_fields(track) if g is None else group_fields(track, g)
        if not fields and g is not None:
            continue
        n = len(group_time(track, g))
        for k, v in fields.items():
            if np.shape(v)[:1] != (n,):
                name = k if g is None else f"{g}.{k}"
                raise ValueError(f"track field {name!r} has shape {np.shape(v)}, expected ({n},)")


def pose_arrays(track: Track, origin: tuple[float, float, float] | None = None
                ) -> tuple[np.ndarray, ...] | None:
    """(t_s, north, east, down, roll, pitch, yaw) or None when nothing locates the boat.

    Order of preference: ``pose.north_m``...; a foreign ``pose.x_m``/``pose.q*`` (taken as a
    ROS ENU/FLU pose); the state ``north_m``/``east_m`` (roll = ``heel_deg``, pitch =
    ``pitch_deg``, yaw = ``heading_deg``); the fix relative to ``origin`` (or its first point).
    """
    if "pose.north_m" in track:
        t = group_time(track, "pose")
        n = len(t)
        vals = [np.asarray(track.get(f"pose.{f}", np.zeros(n)), float) for f in POSE_FIELDS]
        return (t, *vals)
    if "pose.x_m" in track:
        t = group_time(track, "pose")
        n = len(t)
        q = np.stack([np.asarray(track.get(f"pose.q{c}", np.full(n, 1.0 if c == "w" else 0.0)),
                                 float) for c in "xyzw"], axis=-1)
        north, east, down, qn = enu_flu_to_ned_frd(track["pose.x_m"], track.get("pose.y_m", 0 * t),
                                                   track.get("pose.z_m", 0 * t), q)
        roll, pitch, yaw = quat_to_euler(qn)
        return t, north, east, down, roll, pitch, yaw
    if "north_m" in track and "east_m" in track:
        t = group_time(track, None)
        zero = np.zeros(len(t))
        down = np.asarray(track.get("down_m", zero), float)
        roll = np.radians(np.asarray(track.get("heel_deg", zero), float))
        pitch = np.radians(np.asarray(track.get("pitch_deg", zero), float))
        yaw = np.radians(np.asarray(track.get("heading_deg", zero), float))
        return (t, np.asarray(track["north_m"], float), np.asarray(track["east_m"], float), down,
                roll, pitch, yaw)
    if "fix.lat_deg" in track:
        t = group_time(track, "fix")
        lat = np.asarray(track["fix.lat_deg"], float)
        lon = np.asarray(track["fix.lon_deg"], float)
        alt = np.asarray(track.get("fix.alt_m", np.zeros(len(t))), float)
        if origin is None:
            origin = (float(lat[0]), float(lon[0]), 0.0) if len(lat) else (0.0, 0.0, 0.0)
        north, east, down = geodetic_to_ned(lat, lon, alt, *origin)
        yaw = np.zeros(len(t))
        if len(t) > 1:  # course over ground as the heading of a position-only track
            yaw = np.mod(np.arctan2(np.gradient(east), np.gradient(north)), 2 * np.pi)
        return t, north, east, down, np.zeros(len(t)), np.zeros(len(t)), yaw
    return None


def fix_arrays(track: Track, origin: tuple[float, float, float]) -> tuple[np.ndarray, ...] | None:
    """(t_s, lat_deg, lon_deg, alt_m): the track's own fix, else the pose from the origin."""
    if "fix.lat_deg" in track:
        t = group_time(track, "fix")
        alt = np.asarray(track.get("fix.alt_m", np.zeros(len(t))), float)
        return t, np.asarray(track["fix.lat_deg"], float), np.asarray(track["fix.lon_deg"],
                                                                         float), alt
    pose = pose_arrays(track, origin)
    if pose is None:
        return None
    t, n, e, d = pose[:4]
    lat, lon, alt = ned_to_geodetic(n, e, d, *origin)
    return t, lat, lon, alt
