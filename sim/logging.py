"""Run logs through the logs package: MCAP streamed while the simulation runs (foxglove
channels, ``docs/logs.md``) and an optional rerun recording written at the end.

An ensemble logs its first :data:`MAX_LOGGED` members as boats ``m000``, ``m001`` ... (one
boat is called ``boat``). The MCAP and the rerun recording are written to temporary names next
to their targets (``yachtsim.files``: ``.NAME.PID.RANDOM.part``), checked to be complete and
renamed, so a failed or killed run never leaves a half file under the final name. ``close()``
after Ctrl-C or SIGTERM keeps what was simulated (a valid log, marked ``interrupted``);
``discard()`` after an error removes the temporary files. ``exclusive``: never replace an
existing file (default names: the next free name ``NAME-1`` ...). Write errors (a full disk)
are one-line :class:`~yachtsim.forces.errors.UserError`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.forces.constants import DEG

MAX_LOGGED = 10

DEFAULT_ORIGIN_DEG = (59.47, 24.80)
"""Geographic origin of the local NED frame when a scenario gives none ([outputs]
origin_lat_deg / origin_lon_deg): Tallinn Bay, where the shipped real race logs were sailed."""

STATE_KEYS = ("speed_kn", "sog_kn", "heel_deg", "pitch_deg", "heading_deg", "cog_deg",
              "leeway_deg", "twa_deg", "tws_kn", "awa_deg", "aws_kn", "vmg_kn", "rudder_deg",
              "yaw_rate_deg_s", "roll_rate_deg_s", "north_m", "east_m", "down_m", "u_ms",
              "v_ms", "w_ms")
CONTROL_KEYS = ("rudder_deg", "rudder_cmd_deg", "tab_deg", "flat", "reef", "crew", "sheet",
                "sail_set")


def boat_meshes(setup) -> list[Any]:
    """Meshes of the simulated boat in body axes (origin at the CG): hull (topsides, bottom
    below the waterline, deck), keel, bulb and rudder from :func:`forces.lines.hull_mesh`
    (the offsets file, or the parametric hull of the main dimensions), the rudder pivoting
    about its stock; mast, boom, main, headsails and spinnakers from the rig measurements
    (:func:`logs.meshes.rig_meshes`), the sails pivoting about their tacks."""
    from yachtsim.forces.lines import hull_mesh
    from yachtsim.logs.meshes import Mesh, boatfile_to_body, hull_parts, rig_meshes

    boat = setup.dyn.boat
    hp = setup.dyn.hp
    xg, zg = setup.dyn.mass.x_cg_m, setup.dyn.mass.z_cg_m
    colours = {"hull": (0.92, 0.92, 0.95, 1.0), "keel": (0.25, 0.25, 0.3, 1.0),
               "bulb": (0.2, 0.2, 0.25, 1.0), "rudder": (0.3, 0.3, 0.35, 1.0)}
    out: list[Any] = []
    for name, v, t in hull_mesh(boat):
        pivot = None
        if name == "rudder" and boat.rudder is not None:
            r = boat.rudder
            x_le = r.x_root_le_m if r.x_root_le_m is not None else 0.95 * hp.lwl_m
            pivot = (xg - (x_le + 0.25 * r.root_chord_m), 0.0, zg)
        m = Mesh(name, boatfile_to_body(v, xg, zg), np.asarray(t),
                 colours.get(name, (0.5, 0.5, 0.5, 1.0)), pivot)
        out.extend(hull_parts(m, z_waterline_m=zg) if name == "hull" else [m])
    rig = boat.rig
    if rig is not None:
        x_bow = -0.6 * max(hp.loa_m - hp.lwl_m, 0.0)
        x_mast = rig.x_mast_m if rig.x_mast_m is not None else x_bow + rig.j_m
        z_boom = rig.hbi_m + rig.bas_m

        def body(x: float, z: float) -> tuple[float, float, float]:
            return (xg - x, 0.0, zg - z)

        heads = {}
        if boat.headsails:
            lpg = max(h.hlp_m for h in boat.headsails)
            heads[boat.headsails[0].name] = (body(x_bow, rig.hbi_m),
                                             body(x_mast, rig.hbi_m + rig.i_m),
                                             body(x_bow + 1.1 * lpg, rig.hbi_m + 0.3))
        kites = {}
        for k in getattr(boat, "spinnakers", ()) or ():
            hoist = rig.isp_m if rig.isp_m is not None else rig.i_m
            tps = rig.tps_m if rig.tps_m is not None else rig.j_m
            area = k.area_m2 or 1.6 * rig.i_m * rig.j_m
            luff = float(np.hypot(hoist, tps))
            kites[k.name] = (body(x_mast - tps, rig.hbi_m + 0.3),
                             body(x_mast - 0.3, rig.hbi_m + hoist),
                             body(x_mast - tps + 1.2 * area / luff, rig.hbi_m + 1.5))
        top = rig.hbi_m + max(rig.bas_m + rig.p_m, rig.i_m) + 0.3
        out.extend(rig_meshes(body(x_mast, rig.hbi_m), body(x_mast, top),
                              (body(x_mast, z_boom), body(x_mast, z_boom + rig.p_m),
                               body(x_mast + rig.e_m, z_boom)), heads, kites))
    return out


def sail_sets(setup) -> tuple[str, ...]:
    """Names of the aero model's sail sets ("main+jib", ...): ``sail_set`` indexes them."""
    return tuple(getattr(setup.dyn.aero_model, "sail_sets", ()) or ())


def scene_meshes(meshes: list[Any], sets: tuple[str, ...], sim: Any) -> list[Any]:
    """The meshes for the MCAP scene: without the sails the initial sail set leaves down
    (Foxglove draws every scene entity; the rerun view hides sails by ``sail_set`` itself)."""
    from yachtsim.logs.meshes import sails_up

    try:
        obs = getattr(sim, "observe_arrays", sim.observe)()
        index = int(np.asarray(obs["sail_set"]).reshape(-1)[0])
    except (KeyError, IndexError, TypeError, ValueError):
        return meshes
    sails = [m.name for m in meshes if m.extra.get("kind") == "sail"]
    up = sails_up(sails, sets, index)
    return [m for m in meshes if m.extra.get("kind") != "sail" or m.name in up]


def scenario_course(setup, origin_deg: tuple[float, float]) -> dict[str, Any] | None:
    """The scenario's start line (``[start]`` pin / committee ends, in metres or degrees) as
    a ``course`` for the tactical view; None without one."""
    from yachtsim.logs.rerun_tactical import start_line_course

    st = setup.scenario.section("start")
    if all(f"{e}_m" in st for e in ("pin", "committee")):
        return start_line_course(st["pin_m"], st["committee_m"])
    if all(f"{e}_deg" in st for e in ("pin", "committee")):
        return start_line_course(st["pin_deg"], st["committee_deg"], latlon_origin=origin_deg)
    return None


def sheet_angles_rad(awa_deg: float, sheet: float = 1.0) -> tuple[float, float, float]:
    """(boom, headsail, spinnaker) angles for the views: sheeted to leeward at about half the
    apparent wind angle less 15 deg when trimmed (``sheet`` 1), weathervaning along the
    apparent wind when released (``sheet`` 0); + = to port. A display convention, not a
    force-model input."""
    side = 1.0 if awa_deg >= 0.0 else -1.0
    a = abs(awa_deg)
    boom = min(max(0.5 * (a - 15.0), 0.0), 85.0)
    kite = min(max(0.6 * a - 10.0, 0.0), 80.0)
    free = (1.0 - min(max(sheet, 0.0), 1.0))
    boom += free * (min(a, 85.0) - boom)
    kite += free * (min(a, 80.0) - kite)
    return side * boom * DEG, side * 0.7 * boom * DEG, side * kite * DEG


class RunLog:
    def __init__(self, setup, mcap_path: Path | None, rrd_path: Path | None,
                 forces: bool | None = None, spawn: bool = False,
                 origin_deg: tuple[float, float] | None = None,
                 start_epoch_ns: int | None = None,
                 metadata: dict[str, dict[str, str]] | None = None,
                 exclusive: bool = False,
                 course: dict[str, Any] | None = None) -> None:
        """``origin_deg`` / ``start_epoch_ns`` override the scenario's geographic origin and the
        default epoch of sim time 0 (a live session: the real UTC time, a followed master's
        origin); ``metadata`` adds MCAP metadata records; ``course`` replaces the scenario's
        start line in the live view (a follower shows its master's)."""
        self.setup = setup
        self.mcap_path = Path(mcap_path) if mcap_path else None
        self.rrd_path = Path(rrd_path) if rrd_path else None
        n = setup.sim.n
        self.names = ["boat"] if n == 1 else [f"m{i:03d}" for i in range(min(n, MAX_LOGGED))]
        out = setup.scenario.section("outputs")
        self.forces = bool(out.get("forces", True)) if forces is None else forces
        self.writer = None
        self.live = None
        self.tmp = None
        self.exclusive = exclusive
        self.last_t_s: float | None = None
        self.rows: list[dict[str, Any]] = []
        lat = float(out.get("origin_lat_deg", DEFAULT_ORIGIN_DEG[0]))
        lon = float(out.get("origin_lon_deg", DEFAULT_ORIGIN_DEG[1]))
        if origin_deg is not None:
            lat, lon = float(origin_deg[0]), float(origin_deg[1])
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            from yachtsim.forces.errors import UserError

            raise UserError(f"{setup.scenario.path}: outputs.origin_lat_deg/origin_lon_deg = "
                            f"{lat:g}, {lon:g}: latitude must lie in -90..90 deg and longitude "
                            "in -180..180 deg")
        self.origin = (lat, lon)
        if self.mcap_path is not None:
            from yachtsim.forces.files import create_temp_output, output_error
            from yachtsim.logs.mcap_writer import RunWriter

            from yachtsim import __version__

            self.tmp = create_temp_output(self.mcap_path)
            scn = setup.scenario
            extra = {} if start_epoch_ns is None else {"start_epoch_ns": int(start_epoch_ns)}
            try:
                self.writer = RunWriter(self.tmp, origin_lat_deg=lat, origin_lon_deg=lon,
                                        **extra, metadata={**(metadata or {}), "run": {
                    "scenario_file": str(scn.path), "boat_file": str(scn.boat_path),
                    "seed": str(scn.seed), "dt_s": repr(setup.sim.dt_s),
                    "members": str(n), "sail_sets": ",".join(sail_sets(setup)),
                    "sea": str(getattr(setup.sim.dyn.hydro_model, "sea", "orc")),
                    "yachtsim_version": __version__}}, overwrite=True)
            except OSError as exc:
                self.tmp.unlink(missing_ok=True)
                raise output_error(self.mcap_path, exc) from None
            except BaseException:  # Ctrl-C / SIGTERM while opening: nothing to keep
                self.tmp.unlink(missing_ok=True)
                raise
        try:
            self.meshes = boat_meshes(setup)
            self.scene = scene_meshes(self.meshes, sail_sets(setup), setup.sim)  # for the MCAP
            if self.writer is not None:
                for name in self.names:
                    self._guarded(self.writer.write_scene, name, 0.0, self.scene)
            self.live = None
            if spawn:
                from yachtsim.logs.rerun_view import LiveView

                self.live = LiveView(tuple(self.names),
                                     meshes={n: self.meshes for n in self.names},
                                     spawn=True, origin_lat_deg=lat, origin_lon_deg=lon,
                                     start_epoch_ns=start_epoch_ns, sail_sets=sail_sets(setup),
                                     course=course if course is not None
                                     else scenario_course(setup, self.origin))
        except BaseException:  # an error, Ctrl-C or SIGTERM before the run: nothing to keep
            self.discard()
            raise

    def _guarded(self, fn, *args, **kwargs) -> None:
        """Call a writer method; a write error (a full disk) ends the run with one line."""
        try:
            fn(*args, **kwargs)
        except OSError as exc:
            from yachtsim.forces.files import output_error

            self.discard()
            raise output_error(self.mcap_path, exc) from None

    def sample(self, sim) -> None:
        obs = sim.observe_arrays()
        frc = sim.forces() if self.forces else {}
        t = float(sim.t_s)
        self.last_t_s = t
        for i, name in enumerate(self.names):
            state = {k: float(obs[k][i]) for k in STATE_KEYS}
            controls = {k: float(obs[k][i]) for k in CONTROL_KEYS}
            forces = {k: float(v[i]) for k, v in frc.items()}
            wind = {"tws_kn": state["tws_kn"], "twd_deg": float(obs["twd_deg"][i]),
                    "aws_kn": state["aws_kn"], "awa_deg": state["awa_deg"]}
            pose = (state["north_m"], state["east_m"], state["down_m"],
                    state["heel_deg"] * DEG, state["pitch_deg"] * DEG,
                    state["heading_deg"] * DEG)
            boom, jib, kite = sheet_angles_rad(state["awa_deg"], controls["sheet"])
            parts = {"rudder": -controls["rudder_deg"] * DEG, "main": boom, "boom": boom}
            parts.update((m.name, kite if m.extra.get("role") == "spinnaker" else jib)
                         for m in self.meshes if m.extra.get("role") in ("headsail", "spinnaker"))
            if self.writer is not None:
                self._guarded(self.writer.write_step, name, t, state=state, controls=controls,
                              forces=forces, wind=wind, pose=pose, parts=parts)
            if self.live is not None:
                self.live.log_step(name, t, state, pose=pose, forces=forces, parts=parts,
                                   controls=controls)
            if self.rrd_path is not None:
                row = {"t_s": t, "boat": name, **state}
                row.update({f"controls.{k}": v for k, v in controls.items()})
                row.update({f"forces.{k}": v for k, v in forces.items()})
                row.update({"pose.north_m": pose[0], "pose.east_m": pose[1],
                            "pose.down_m": pose[2], "pose.roll_rad": pose[3],
                            "pose.pitch_rad": pose[4], "pose.yaw_rad": pose[5]})
                row.update({f"parts.{k}": v for k, v in parts.items()})
                self.rows.append(row)

    def discard(self) -> None:
        """After an error: stop writing and remove the temporary files (nothing is placed)."""
        if self.live is not None:
            self.live.close()
            self.live = None
        if self.writer is not None:
            try:
                self.writer.close()
            except OSError:
                pass
            self.writer = None
        if self.tmp is not None:
            self.tmp.unlink(missing_ok=True)
            self.tmp = None
        self.rows = []

    def close(self, interrupted: bool = False) -> None:
        """Finish the outputs and rename them onto their names (``self.mcap_path`` is then the
        name the log was given). ``interrupted``: the run was stopped (Ctrl-C, SIGTERM); the
        log holds what was simulated and says so in its ``interrupted`` metadata record."""
        from yachtsim.forces.files import create_temp_output, output_error, place_output
        from yachtsim.logs.outputs import check_mcap, check_rrd

        if self.live is not None:
            self.live.close()
            self.live = None
        if self.writer is not None:
            writer, self.writer = self.writer, None
            try:
                if interrupted:
                    writer.add_metadata("interrupted", {"at_t_s": repr(self.last_t_s)})
                writer.close()
            except OSError as exc:
                if self.tmp is not None:
                    self.tmp.unlink(missing_ok=True)
                raise output_error(self.mcap_path, exc) from None
            if self.tmp is not None and self.tmp.exists():
                self.mcap_path = place_output(self.tmp, self.mcap_path, verify=check_mcap,
                                              exclusive=self.exclusive)
            self.tmp = None
        if self.rrd_path is not None and self.rows:
            from yachtsim.logs.rerun_view import save_run_rrd

            tracks: dict[str, dict[str, np.ndarray]] = {}
            for name in self.names:
                rows = [r for r in self.rows if r["boat"] == name]
                keys = [k for k in rows[0] if k != "boat"]
                tracks[name] = {k: np.array([r[k] for r in rows], float) for k in keys}
            self.rows = []
            from yachtsim.logs.outputs import oserror_writes

            tmp = create_temp_output(self.rrd_path)
            try:
                oserror_writes(lambda p: save_run_rrd(
                    p, tracks, meshes={n: self.meshes for n in self.names},
                    origin_lat_deg=self.origin[0], origin_lon_deg=self.origin[1],
                    sail_sets=sail_sets(self.setup),
                    course=scenario_course(self.setup, self.origin)))(tmp)
            except OSError as exc:
                tmp.unlink(missing_ok=True)
                raise output_error(self.rrd_path, exc) from None
            self.rrd_path = place_output(tmp, self.rrd_path, verify=check_rrd,
                                         exclusive=self.exclusive)
