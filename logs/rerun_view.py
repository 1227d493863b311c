"""rerun (.rrd) views of runs and replays, from plain arrays (entity names in docs/logs.md).

One function builds the layout (`run_blueprint`), one logs samples of a boat (`log_columns`,
whole runs and live batches alike); `log_run` / `save_run_rrd` do a whole run, `LiveView` a
running simulation. What is drawn:

* 3-D (``/world``, NED): the boat (`rerun_boat`) followed by the camera, sails trimmed by the
  state, wind arrows, a 30 s trail, the sea with a grid;
* tactical (``/tactical``): the top-down coach's view (`rerun_tactical`);
* map (``/geo``): GeoPoints and the track line, with a true wind arrow;
* plots (``/plots``): sailing quantities with their sign conventions in the titles, heading
  unwrapped; forces grouped by axis and unit (one view per group).

Timelines: ``sim_time`` (duration, s) and, when a start epoch is known, ``utc``. Bulk data goes
through ``send_columns``. The blueprint is stored in the .rrd as its default layout.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.logs.frames import ned_to_geodetic
from yachtsim.logs.meshes import Mesh
from yachtsim.logs.rerun_boat import log_boat_columns, log_boat_static, log_water
from yachtsim.logs.rerun_polar import log_polar, polar_arrays, polar_blueprint
from yachtsim.logs.rerun_tactical import (
    log_marker_style,
    log_tactical_columns,
    log_tactical_static,
    map_zoom,
    tactical_bounds,
    tactical_box,
    true_wind,
)
from yachtsim.logs.track import fix_arrays, group_fields, group_time, pose_arrays

__all__ = ["LiveView", "close_recording", "has_display", "log_columns", "log_polar", "log_run",
           "log_static", "open_recording", "polar_arrays", "polar_blueprint", "run_blueprint",
           "save_polar_rrd", "save_run_rrd", "viewer_attached"]

_BOAT_COLOURS = [(230, 80, 60), (40, 120, 230), (40, 170, 80), (200, 150, 20), (150, 60, 200)]
_SERIES_COLOURS = [(255, 110, 70), (90, 170, 255), (130, 220, 120), (240, 200, 60),
                   (200, 130, 255), (0, 200, 200)]
# one colour per force source in every force view (one boat)
SOURCE_COLOURS = {"aero": (255, 150, 30), "hydro": (80, 160, 255), "damping": (210, 200, 90),
                  "restoring": (120, 220, 120), "total": (240, 240, 240)}
CHASE_EYE_M = (-25.0, -16.0, -11.0)  # 25 m aft, 16 m to port, 11 m up, turning with the boat
CHASE_TARGET_M = (0.0, 0.0, -7.0)
LIVE_WINDOW_S = 60.0
LIVE_SEA_HALF_M = 1000.0


@dataclass(frozen=True)
class Series:
    key: str  # entity leaf: plots/<plot>/<boat>/<key>
    label: str  # legend name (prefixed with the boat's name when there are several)
    field: str  # track field ("speed_kn", "controls.flat")


@dataclass(frozen=True)
class Plot:
    entity: str
    title: str
    series: tuple[Series, ...]


# titles carry the unit and what a positive value means (docs/conventions.md); short enough
# (<= 30 characters) to show whole in a plot of the default layout
SAILING_PLOTS: tuple[Plot, ...] = (
    Plot("speed", "Speed [kn], STW − = astern",
         (Series("stw", "STW", "speed_kn"), Series("sog", "SOG", "sog_kn"),
          Series("vmg", "|VMG| up/downwind", "vmg_kn"))),
    Plot("heel", "Heel [deg], + = stbd down", (Series("heel", "heel", "heel_deg"),)),
    Plot("angles", "TWA, AWA [deg], + = stbd tack",
         (Series("twa", "TWA", "twa_deg"), Series("awa", "AWA", "awa_deg"))),
    Plot("rudder", "Rudder [deg], + = bow to stbd",
         (Series("rudder", "rudder", "rudder_deg"),
          Series("command", "command", "controls.rudder_cmd_deg"))),
    Plot("leeway", "Leeway [deg], + = to stbd", (Series("leeway", "leeway", "leeway_deg"),)),
    Plot("heading", "Heading [deg], unwrapped",
         (Series("heading", "heading", "heading_deg"), Series("cog", "COG", "cog_deg"))),
    Plot("wind_speed", "TWS, AWS [kn]", (Series("tws", "TWS", "tws_kn"),
                                         Series("aws", "AWS", "aws_kn"))),
    Plot("trim", "Trim [0..1], sheet 1 = in",
         (Series("flat", "FLAT", "controls.flat"), Series("reef", "REEF", "controls.reef"),
          Series("sheet", "sheet", "controls.sheet"))),
)
UNWRAPPED = ("heading_deg", "cog_deg")
MAGNITUDE = ("vmg_kn",)  # plotted without sign: downwind VMG would halve the speed axis
# in a tab of their own: six plots in the Sailing tab leave each tall enough for its y axis to
# be labelled every 10 deg
WIND_TRIM_PLOTS = ("wind_speed", "trim")

# force groups: (group, view title, name suffix, factor to the unit shown)
FORCE_GROUPS: tuple[tuple[str, str, str, float], ...] = (
    ("X", "Drive X [N], + = forward", "_X_N", 1.0),
    ("Y", "Side Y [N], + = to stbd", "_Y_N", 1.0),
    ("Z", "Vertical Z [N], + = down", "_Z_N", 1.0),
    ("K", "Roll K [N m], + = stbd down", "_K_Nm", 1.0),
    ("M", "Pitch M [N m], + = bow up", "_M_Nm", 1.0),
    ("N", "Yaw N [N m], + = bow to stbd", "_N_Nm", 1.0),
    ("components", "Force components [N]", "_N", 1.0),
    ("angles", "Angles [deg]", "_rad", 180.0 / np.pi),
    ("lengths", "Lengths [m]", "_m", 1.0),
)
_AXIS_GROUPS = tuple(g[0] for g in FORCE_GROUPS[:6])


def force_group(name: str) -> tuple[str, str, float]:
    """(group, series label, factor) of a ``forces.<name>`` field: ``aero_X_N`` ->
    ("X", "aero", 1); ``hydro_rudder_lift_N`` -> ("components", "hydro rudder lift", 1);
    ``hydro_leeway_rad`` -> ("angles", "hydro leeway", 57.3); else ("other", name, 1)."""
    for group, _title, suffix, factor in FORCE_GROUPS:
        if name.endswith(suffix):
            return group, name[: -len(suffix)].replace("_", " ") or name, factor
    return "other", name.replace("_", " "), 1.0


def has_display() -> bool:
    """True when a native viewer window could open (macOS/Windows, or X11/Wayland set)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _time_axis(time_range_s: tuple[float, float] | None, live_window_s: float) -> Any:
    """The plots' x axis: the whole run when its range is known, else (live) the last
    ``live_window_s`` before the time cursor."""
    import rerun.blueprint as rrb

    if time_range_s is None:
        rng = rrb.TimeRange(start=rrb.TimeRangeBoundary.cursor_relative(seconds=-live_window_s),
                            end=rrb.TimeRangeBoundary.cursor_relative(seconds=2.0))
    else:
        t0, t1 = (float(x) for x in time_range_s)
        rng = rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=t0),
                            end=rrb.TimeRangeBoundary.absolute(seconds=max(t1, t0 + 1.0)))
    return rrb.TimeAxis(view_range=rng, link="Independent")


def force_views(force_names: Sequence[str] | None) -> list[tuple[str, str]]:
    """(group, title) of the force views: the six body axes, plus each other group present."""
    present = {force_group(n)[0] for n in (force_names or ())}
    out = [(g, t) for g, t, _s, _f in FORCE_GROUPS if g in _AXIS_GROUPS or g in present]
    if "other" in present:
        out.append(("other", "Other force-model values"))
    return out


def run_blueprint(boats: Sequence[str] = ("boat",), *,
                  time_range_s: tuple[float, float] | None = None,
                  force_names: Sequence[str] | None = None,
                  live_window_s: float = LIVE_WINDOW_S,
                  tactical_box_m: tuple[float, float, float, float] | None = None,
                  map_zoom_level: float = 15.0) -> Any:
    """The default layout of a run or a live view.

    Left: the 3-D view chasing the first boat (origin ``/world/follow/<boat>/chase``: an eye
    25 m aft, 16 m to port and 11 m above it that turns with its heading), over the tactical
    view and the map. Right, in tabs: the sailing plots (speed, heel, TWA/AWA, rudder, leeway,
    heading), wind speeds and sail trim, the forces and moments on the six body axes (one view
    each: N or N m), and the force model's other values by unit. Time
    series show ``time_range_s`` (the whole run) or, live, the last minute;
    the tactical view shows ``tactical_box_m`` (n0, n1, e0, e1) when given, else fits its data;
    the map opens at ``map_zoom_level`` (15: about 500 m across).
    """
    import rerun.blueprint as rrb

    first = boats[0] if boats else "boat"
    several = len(boats) > 1
    axis = _time_axis(time_range_s, live_window_s)

    def ts(name: str, origin: str, n_series: int) -> Any:
        legend = rrb.PlotLegend(corner="LeftTop", visible=several or n_series > 1)
        return rrb.TimeSeriesView(name=name, origin=origin, axis_x=axis, plot_legend=legend)

    sailing = [ts(p.title, f"/plots/{p.entity}", len(p.series)) for p in SAILING_PLOTS
               if p.entity not in WIND_TRIM_PLOTS]
    wind_trim = [ts(p.title, f"/plots/{p.entity}", len(p.series)) for p in SAILING_PLOTS
                 if p.entity in WIND_TRIM_PLOTS]
    fviews = force_views(force_names)
    forces = [ts(title, f"/plots/forces/{g}", 2) for g, title in fviews if g in _AXIS_GROUPS]
    details = [ts(title, f"/plots/forces/{g}", 2) for g, title in fviews
               if g not in _AXIS_GROUPS]
    tabs = [rrb.Grid(*sailing, grid_columns=2, name="Sailing"),
            rrb.Vertical(*wind_trim, name="Wind, trim"),
            rrb.Grid(*forces, grid_columns=2, name="Forces")]
    if details:
        tabs.append(rrb.Grid(*details, grid_columns=2, name="Force details"))
    view3d = rrb.Spatial3DView(
        name=f"3-D: chasing {first} from its port quarter",
        origin=f"/world/follow/{first}/chase",
        contents=["/world/**"], line_grid=rrb.LineGrid3D(visible=False),
        background=[18, 24, 32, 255],
        eye_controls=rrb.EyeControls3D(kind="Orbital", position=list(CHASE_EYE_M),
                                       look_target=list(CHASE_TARGET_M),
                                       eye_up=[0.0, 0.0, -1.0]))
    kw = {}
    if tactical_box_m is not None:
        xr, yr = tactical_bounds(tactical_box_m)
        kw["visual_bounds"] = rrb.VisualBounds2D(x_range=xr, y_range=yr)
    tactical = rrb.Spatial2DView(name="Tactical: north up, metres", origin="/tactical",
                                 background=[18, 24, 32, 255], **kw)
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(view3d,
                         rrb.Horizontal(tactical, rrb.MapView(name="Map", origin="/geo",
                                                              zoom=map_zoom_level)),
                         row_shares=[3, 2]),
            rrb.Tabs(*tabs, active_tab=0),
            column_shares=[3, 2]),
        rrb.TimePanel(timeline="sim_time", play_state="paused", state="collapsed"),
        collapse_panels=True)


VIEWER_PORT = 9876


def _port_open(port: int) -> bool:
    import socket

    try:
        socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
        return True
    except OSError:
        return False


VIEWER_BIND_ENV = "YACHTSIM_VIEWER_BIND"
"""Address a spawned viewer listens on: 127.0.0.1 (this machine only) unless this environment
variable names another (``0.0.0.0`` to accept connections from the network)."""


def viewer_command(exe: str, port: int = VIEWER_PORT) -> list[str]:
    """The command line of a spawned rerun viewer: its gRPC server on 127.0.0.1 only (rerun's
    own default, and ``rr.spawn``'s, is 0.0.0.0: every interface)."""
    bind = os.environ.get(VIEWER_BIND_ENV, "").strip() or "127.0.0.1"
    return [exe, "--port", str(port), "--bind", bind, "--hide-welcome-screen",
            "--memory-limit", "75%"]


def _start_viewer(rec: Any, wait_s: float = 5.0) -> bool:
    """Use a viewer already listening on `VIEWER_PORT`, else start one bound to 127.0.0.1
    (:func:`viewer_command`; no shell) and wait up to ``wait_s`` for it to listen. False when
    none can be reached: then nothing is ever sent over the network."""
    import shutil
    import subprocess
    import time

    del rec
    if _port_open(VIEWER_PORT):
        return True
    exe = Path(sys.executable).with_name("rerun" + (".exe" if sys.platform == "win32" else ""))
    path = str(exe) if exe.exists() else shutil.which("rerun")
    if path is None:
        return False
    opts: dict[str, Any] = {"stdin": subprocess.DEVNULL, "stdout": subprocess.DEVNULL,
                            "stderr": subprocess.DEVNULL,
                            "env": {**os.environ, "RERUN_APP_ONLY": "true"}}
    if sys.platform == "win32":
        opts["creationflags"] = getattr(subprocess, "DETACHED_PROCESS", 0)
    else:
        opts["start_new_session"] = True  # outlives the command, as rr.spawn's does
    try:
        subprocess.Popen(viewer_command(path), **opts)
    except OSError:  # cannot start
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


def save_polar_rrd(path: str | os.PathLike[str], polar: Mapping[str, Any],
                   recording_id: str = "yachtsim-polar") -> Path:
    """Write a polar .rrd (`rerun_polar`'s views, with its blueprint); returns the path."""
    rec = open_recording(path, application_id="yachtsim_polar", recording_id=recording_id,
                         blueprint=polar_blueprint(polar))
    try:
        log_polar(rec, polar)
    finally:
        close_recording(rec)
    return Path(path)


def _boat_colour(i: int) -> list[int]:
    return list(_BOAT_COLOURS[i % len(_BOAT_COLOURS)]) + [255]


def _series_colour(boat_index: int, k: int, several: bool) -> list[int]:
    if not several:
        return list(_SERIES_COLOURS[k % len(_SERIES_COLOURS)]) + [255]
    c = _BOAT_COLOURS[boat_index % len(_BOAT_COLOURS)]
    return [min(255, int(x + (255 - x) * 0.45 * k)) for x in c] + [255]


def _name(label: str, boat: str, several: bool) -> str:
    return f"{boat} {label}" if several else label


def log_static(rec: Any, boat: str, meshes: Sequence[Mesh | Sequence] | None,
               colour_index: int = 0, force_names: Sequence[str] = (), *,
               several: bool = False) -> None:
    """Meshes and series styles of one boat (static). ``several``: more than one boat is
    shown, so series names carry the boat's name and colours tell the boats apart."""
    log_boat_static(rec, boat, meshes, _boat_colour(colour_index))
    log_marker_style(rec, boat, _boat_colour(colour_index))
    log_series_styles(rec, boat, colour_index, force_names, several=several)


def log_series_styles(rec: Any, boat: str, colour_index: int = 0,
                      force_names: Sequence[str] = (), *, several: bool = False) -> None:
    """Names, colours and widths of one boat's plot series (static)."""
    import rerun as rr

    for p in SAILING_PLOTS:
        for k, s in enumerate(p.series):
            rec.log(f"plots/{p.entity}/{boat}/{s.key}", rr.SeriesLines(
                colors=[_series_colour(colour_index, k, several)],
                names=[_name(s.label, boat, several)]), static=True)
    groups: dict[str, int] = {}
    for name in force_names:
        g, label, _f = force_group(name)
        k = groups[g] = groups.get(g, -1) + 1
        width = 2.5 if label == "total" else 1.5
        colour = _series_colour(colour_index, k, several)
        if not several and label in SOURCE_COLOURS:
            colour = [*SOURCE_COLOURS[label], 255]
        rec.log(f"plots/forces/{g}/{boat}/{name}", rr.SeriesLines(
            colors=[colour], widths=[width], names=[_name(label, boat, several)]), static=True)


def _times(rr: Any, t: np.ndarray, start_epoch_ns: int | None) -> list[Any]:
    idx = [rr.TimeColumn("sim_time", duration=np.asarray(t, float))]
    if start_epoch_ns is not None:
        ns = np.int64(start_epoch_ns) + np.round(np.asarray(t, float) * 1e9).astype(np.int64)
        idx.append(rr.TimeColumn("utc", timestamp=ns.astype("datetime64[ns]")))
    return idx


def _unwrap_deg(y: np.ndarray, last: float | None, near: float | None = None) -> np.ndarray:
    """Unwrapped angle (deg): continuing from ``last``, else starting in [0, 360) or, with
    ``near``, on the turn nearest to it."""
    y = np.asarray(y, float)
    ok = np.isfinite(y)
    out = np.full_like(y, np.nan)
    if not ok.any():
        return out
    v = y[ok]
    if last is not None and np.isfinite(last):
        u = np.unwrap(np.r_[last, v], period=360.0)[1:]
    else:
        u = np.unwrap(np.mod(v, 360.0), period=360.0)
        if near is not None and np.isfinite(near):
            u = u + 360.0 * np.round((near - u[0]) / 360.0)
    out[ok] = u
    return out


def log_columns(rec: Any, boat: str, track: Mapping[str, Any], *,
                origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                meshes: Sequence[Mesh | Sequence] | None = None,
                start_epoch_ns: int | None = None, sail_sets: Sequence[str] = (),
                colour_index: int = 0, carry: dict[str, Any] | None = None) -> None:
    """The time-varying part of one boat's track (docs/logs.md) as columns: pose, follow
    frame, parts and sails, wind arrows, trail, tactical marker, plots, forces, map points.

    Whole runs and live batches alike; ``carry`` (one dict per boat, kept by the caller)
    continues the unwrapped heading and the trail from one batch to the next.
    """
    import rerun as rr

    def times(t: np.ndarray) -> list[Any]:
        return _times(rr, t, start_epoch_ns)

    track = {k: np.asarray(v) for k, v in track.items()}
    carry = {} if carry is None else carry
    pose = log_boat_columns(rec, boat, track, times, origin=origin, meshes=meshes,
                            sail_sets=sail_sets, carry=carry)
    if pose is not None:
        log_tactical_columns(rec, boat, pose, times)
    for p in SAILING_PLOTS:
        for s in p.series:
            if s.field not in track:
                continue
            group = s.field.split(".", 1)[0] if "." in s.field else None
            t = group_time(track, group)
            y = np.asarray(track[s.field], float)
            if s.field in MAGNITUDE:
                y = np.abs(y)
            if s.field in UNWRAPPED:  # COG starts on the heading's turn
                near = None if s.field == "heading_deg" else carry.get("heading_deg_first")
                y = _unwrap_deg(y, carry.get(s.field), near)
                fin = y[np.isfinite(y)]
                if fin.size:
                    carry[s.field] = float(fin[-1])
                    if s.field == "heading_deg":
                        carry.setdefault("heading_deg_first", float(fin[0]))
            rec.send_columns(f"plots/{p.entity}/{boat}/{s.key}", indexes=times(t),
                             columns=rr.Scalars.columns(scalars=y))
    forces = group_fields(track, "forces")
    if forces:
        tf = group_time(track, "forces")
        for name, y in forces.items():
            g, _label, factor = force_group(name)
            rec.send_columns(f"plots/forces/{g}/{boat}/{name}", indexes=times(tf),
                             columns=rr.Scalars.columns(scalars=factor * np.asarray(y, float)))
    fix = fix_arrays(track, origin)
    if fix is not None and len(fix[0]):
        tfix, lat, lon, _alt = fix
        rec.send_columns(f"geo/{boat}", indexes=times(tfix),
                         columns=rr.GeoPoints.columns(positions=np.stack([lat, lon], -1)))


def log_track_line(rec: Any, boat: str, track: Mapping[str, Any], *,
                   origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                   colour_index: int = 0) -> None:
    """The whole track as a line on the map (the tactical view draws its own)."""
    import rerun as rr

    track = {k: np.asarray(v) for k, v in track.items()}
    fix = fix_arrays(track, origin)
    if fix is not None and len(fix[0]) > 1:
        rec.log(f"geo/track/{boat}", rr.GeoLineStrings(lat_lon=[np.stack([fix[1], fix[2]], -1)],
                                                       radii=rr.Radius.ui_points(2.0),
                                                       colors=[_boat_colour(colour_index)]),
                static=True)
    rec.log(f"geo/{boat}", rr.GeoPoints.from_fields(colors=[_boat_colour(colour_index)],
                                                    radii=rr.Radius.ui_points(6.0)), static=True)


def log_surroundings(rec: Any, tracks: Mapping[str, Mapping[str, Any]], *,
                     origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                     course: Mapping[str, Any] | None = None) -> None:
    """What does not move and depends on all the tracks: the sea and its grid under the
    area, the tactical view's grid, wind, ladder, tracks and course, the map's wind arrow."""
    import rerun as rr

    tracks = {b: {k: np.asarray(v) for k, v in tr.items()} for b, tr in tracks.items()}
    box = log_tactical_static(rec, tracks, origin=origin, course=course,
                              colours=[_boat_colour(i) for i in range(len(tracks))],
                              boat_labels=len(tracks) > 1)
    if box is None:
        return
    n0, n1, e0, e1 = box
    pad = 150.0
    log_water(rec, (n0 - pad, n1 + pad), (e0 - pad, e1 + pad))
    wind = true_wind(tracks)
    if wind is not None:  # an arrow on the map at the upwind-left corner, blowing downwind
        a = np.radians(wind[0])
        size = max(n1 - n0, e1 - e0)
        tail_n, tail_e = n1 - 0.05 * size, e0 + 0.08 * size
        tip = (tail_n - 0.2 * size * np.cos(a), tail_e - 0.2 * size * np.sin(a))
        side = 0.05 * size
        head = [(tip[0] + side * np.cos(a + s), tip[1] + side * np.sin(a + s))
                for s in (0.45, -0.45)]
        pts = np.array([(tail_n, tail_e), tip, head[0], tip, head[1]])
        lat, lon, _ = ned_to_geodetic(pts[:, 0], pts[:, 1], np.zeros(len(pts)), *origin)
        rec.log("geo/wind", rr.GeoLineStrings(lat_lon=[np.stack([lat, lon], -1)],
                                              radii=rr.Radius.ui_points(2.5),
                                              colors=[[80, 160, 255, 255]]), static=True)


def _time_range(tracks: Mapping[str, Mapping[str, Any]]) -> tuple[float, float] | None:
    ts = [np.asarray(tr["t_s"], float) for tr in tracks.values() if "t_s" in tr
          and len(tr["t_s"])]
    ts += [p[0] for p in (pose_arrays(tr) for tr in tracks.values()) if p is not None
           and len(p[0])]
    if not ts:
        return None
    return float(min(t.min() for t in ts)), float(max(t.max() for t in ts))


def log_run(rec: Any, tracks: Mapping[str, Mapping[str, Any]], *,
            meshes: Mapping[str, Sequence[Mesh | Sequence]] | None = None,
            origin_lat_deg: float = 0.0, origin_lon_deg: float = 0.0, origin_alt_m: float = 0.0,
            start_epoch_ns: int | None = None, sail_sets: Sequence[str] = (),
            course: Mapping[str, Any] | None = None,
            events: Sequence[tuple[str, float, str]] = ()) -> None:
    """Log whole runs ``{boat: track dict}`` (docs/logs.md) into a recording.

    ``sail_sets``: the names the ``controls.sail_set`` index refers to (``main+jib``...);
    ``course``: optional ``{"marks": {name: (north_m, east_m)}, "start_line": ((n, e), (n, e)),
    "layline_twa_deg": beat angle}`` for the tactical view; ``events`` (boat, t_s, message)
    become ``TextLog`` entries at ``events/<boat>`` on the timelines (replay's manoeuvres).
    """
    origin = (float(origin_lat_deg), float(origin_lon_deg), float(origin_alt_m))
    several = len(tracks) > 1
    for i, (boat, track) in enumerate(tracks.items()):
        ms = (meshes or {}).get(boat)
        log_static(rec, boat, ms, i, force_names=list(group_fields(track, "forces")),
                   several=several)
        log_columns(rec, boat, track, origin=origin, meshes=ms, start_epoch_ns=start_epoch_ns,
                    sail_sets=sail_sets, colour_index=i)
        log_track_line(rec, boat, track, origin=origin, colour_index=i)
    log_surroundings(rec, tracks, origin=origin, course=course)
    if events:
        import rerun as rr

        by_boat: dict[str, list[tuple[float, str]]] = {}
        for boat, t_s, msg in events:
            by_boat.setdefault(boat, []).append((float(t_s), str(msg)))
        for boat, evs in sorted(by_boat.items()):
            evs.sort()
            rec.send_columns(f"events/{boat}",
                             indexes=_times(rr, np.array([e[0] for e in evs]), start_epoch_ns),
                             columns=rr.TextLog.columns(text=[e[1] for e in evs],
                                                        level=["INFO"] * len(evs)))


def save_run_rrd(path: str | os.PathLike[str], tracks: Mapping[str, Mapping[str, Any]], *,
                 meshes: Mapping[str, Sequence[Mesh | Sequence]] | None = None,
                 origin_lat_deg: float = 0.0, origin_lon_deg: float = 0.0,
                 start_epoch_ns: int | None = None, recording_id: str = "yachtsim-run",
                 sail_sets: Sequence[str] = (), course: Mapping[str, Any] | None = None,
                 events: Sequence[tuple[str, float, str]] = ()) -> Path:
    """Write an .rrd of whole runs with the default blueprint; returns the path."""
    origin = (float(origin_lat_deg), float(origin_lon_deg), 0.0)
    rec = open_recording(path, blueprint=run_blueprint_for(tracks, origin=origin, course=course),
                         recording_id=recording_id)
    try:
        log_run(rec, tracks, meshes=meshes, origin_lat_deg=origin_lat_deg,
                origin_lon_deg=origin_lon_deg, start_epoch_ns=start_epoch_ns,
                sail_sets=sail_sets, course=course, events=events)
    finally:
        close_recording(rec)
    return Path(path)


def run_blueprint_for(tracks: Mapping[str, Mapping[str, Any]], *,
                      origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                      course: Mapping[str, Any] | None = None) -> Any:
    """`run_blueprint` for whole runs: their boats, time range, force names and area."""
    names: list[str] = []
    for tr in tracks.values():
        names += [n for n in group_fields(tr, "forces") if n not in names]
    tracks = {b: {k: np.asarray(v) for k, v in tr.items()} for b, tr in tracks.items()}
    box = tactical_box(tracks, origin=origin, course=course)
    zoom = 15.0 if box is None else map_zoom(box, origin[0])
    return run_blueprint(list(tracks), time_range_s=_time_range(tracks), force_names=names,
                         tactical_box_m=box, map_zoom_level=zoom)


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
                 threaded: bool = True, interval_s: float = 0.25,
                 sail_sets: Sequence[str] = (), course: Mapping[str, Any] | None = None) -> None:
        import threading

        self.rec = open_recording(path, spawn=spawn, blueprint=run_blueprint(list(boats)))
        self.sail_sets = tuple(sail_sets)
        self.course = course
        self._several = len(boats) > 1
        self._carry: dict[str, dict[str, Any]] = {}
        self._styled: dict[str, list[str]] = {}  # force names whose series styles are logged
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
        half = LIVE_SEA_HALF_M  # a sea around the start until the run's own area is known
        log_water(self.rec, (-half, half), (-half, half))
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
        """A boat's statics. A boat without meshes of its own is drawn with the first boat's;
        the second boat to come makes every series name carry its boat's name."""
        if boat in self._boats:
            return
        with self._lock:
            self._boats[boat] = len(self._boats)
            self._calls[boat] = 0
            self._buf[boat] = []
            self._all[boat] = []
            self._carry[boat] = {}
        if boat not in self.meshes and self.meshes:
            self.meshes[boat] = next(iter(self.meshes.values()))
        again = [] if self._several or len(self._boats) < 2 else list(self._boats)
        self._several = self._several or len(self._boats) > 1
        for b in again or [boat]:
            log_static(self.rec, b, self.meshes.get(b), self._boats[b],
                       self._styled.get(b, ()), several=self._several)

    def log_step(self, boat: str, t_s: float, state: Mapping[str, float], *,
                 pose: Sequence[float] | None = None, forces: Mapping[str, float] | None = None,
                 parts: Mapping[str, float] | None = None,
                 controls: Mapping[str, float] | None = None) -> None:
        """One step (decimated by ``every_n``); ``pose`` = (n, e, d, roll, pitch, yaw);
        ``controls`` (flat, reef, sheet, sail_set...) trim the sails."""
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
        for pre, d in (("forces.", forces), ("parts.", parts), ("controls.", controls)):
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
            forces = sorted({k[7:] for r in rows for k in r if k.startswith("forces.")})
            if forces and forces != self._styled.get(boat):
                self._styled[boat] = forces
                try:
                    log_series_styles(self.rec, boat, self._boats[boat], forces,
                                      several=self._several)
                except Exception:
                    pass
            try:
                log_columns(self.rec, boat, self._rows_to_track(rows), origin=self.origin,
                            meshes=self.meshes.get(boat), start_epoch_ns=self.start_epoch_ns,
                            sail_sets=self.sail_sets, colour_index=self._boats[boat],
                            carry=self._carry[boat])
            except Exception:  # a viewer problem must never stop the simulation
                pass

    def close(self, timeout_s: float = 2.0) -> None:
        """Send the rest, then the whole track line, the sea and the tactical view's grid;
        bounded wait for a viewer. Idempotent."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=timeout_s)
        tracks = {}
        for boat in list(self._boats):
            self._send(boat)
            if len(self._all[boat]) > 1:
                tracks[boat] = self._rows_to_track(self._all[boat])
        try:
            for boat, tr in tracks.items():
                log_track_line(self.rec, boat, tr, origin=self.origin,
                               colour_index=self._boats[boat])
            if tracks:
                log_surroundings(self.rec, tracks, origin=self.origin, course=self.course)
        except Exception:  # never let the view fail the run
            pass
        close_recording(self.rec, timeout_s=timeout_s)

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
