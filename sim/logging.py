"""Run logs through the logs package: MCAP streamed while the simulation runs (foxglove
channels, ``docs/logs.md``) and an optional rerun recording written at the end.

An ensemble logs its first :data:`MAX_LOGGED` members as boats ``m000``, ``m001`` ... (one
boat is called ``boat``). The MCAP is written to a temporary name next to the target and
renamed when complete, so an interrupted run never leaves a half file under the final name.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from forces.constants import DEG

MAX_LOGGED = 10

STATE_KEYS = ("speed_kn", "sog_kn", "heel_deg", "pitch_deg", "heading_deg", "cog_deg",
              "leeway_deg", "twa_deg", "tws_kn", "awa_deg", "aws_kn", "vmg_kn", "rudder_deg",
              "yaw_rate_deg_s", "roll_rate_deg_s", "north_m", "east_m", "down_m", "u_ms",
              "v_ms", "w_ms")
CONTROL_KEYS = ("rudder_deg", "rudder_cmd_deg", "tab_deg", "flat", "reef", "crew", "sheet",
                "sail_set")


class RunLog:
    def __init__(self, setup, mcap_path: Path | None, rrd_path: Path | None,
                 forces: bool | None = None) -> None:
        self.setup = setup
        self.mcap_path = Path(mcap_path) if mcap_path else None
        self.rrd_path = Path(rrd_path) if rrd_path else None
        n = setup.sim.n
        self.names = ["boat"] if n == 1 else [f"m{i:03d}" for i in range(min(n, MAX_LOGGED))]
        out = setup.scenario.section("outputs")
        self.forces = bool(out.get("forces", True)) if forces is None else forces
        self.writer = None
        self.tmp = None
        self.rows: list[dict[str, Any]] = []
        if self.mcap_path is not None:
            from logs.mcap_writer import RunWriter
            from yachtsim import __version__

            self.tmp = self.mcap_path.with_name(f".{self.mcap_path.name}.{os.getpid()}.part")
            scn = setup.scenario
            self.writer = RunWriter(self.tmp, metadata={"run": {
                "scenario_file": str(scn.path), "boat_file": str(scn.boat_path),
                "seed": str(scn.seed), "dt_s": repr(setup.sim.dt_s),
                "members": str(n), "yachtsim_version": __version__}}, overwrite=True)
            try:
                from logs.meshes import demo_boat_meshes

                hp = setup.dyn.hp
                meshes = demo_boat_meshes(hp.lwl_m, hp.bwl_m, hp.draft_max_m)
                for name in self.names:
                    self.writer.write_scene(name, 0.0, meshes)
            except (ImportError, TypeError, ValueError):
                pass

    def sample(self, sim) -> None:
        obs = sim.observe()
        frc = sim.forces() if self.forces else {}
        t = float(sim.t_s)
        for i, name in enumerate(self.names):
            state = {k: float(obs[k][i]) for k in STATE_KEYS}
            controls = {k: float(obs[k][i]) for k in CONTROL_KEYS}
            forces = {k: float(v[i]) for k, v in frc.items()}
            wind = {"tws_kn": state["tws_kn"], "twd_deg": float(obs["twd_deg"][i]),
                    "aws_kn": state["aws_kn"], "awa_deg": state["awa_deg"]}
            pose = (state["north_m"], state["east_m"], state["down_m"],
                    state["heel_deg"] * DEG, state["pitch_deg"] * DEG,
                    state["heading_deg"] * DEG)
            if self.writer is not None:
                self.writer.write_step(name, t, state=state, controls=controls, forces=forces,
                                       wind=wind, pose=pose,
                                       parts={"rudder": -controls["rudder_deg"] * DEG})
            if self.rrd_path is not None:
                row = {"t_s": t, "boat": name, **state}
                row.update({f"controls.{k}": v for k, v in controls.items()})
                row.update({f"forces.{k}": v for k, v in forces.items()})
                row.update({"pose.north_m": pose[0], "pose.east_m": pose[1],
                            "pose.down_m": pose[2], "pose.roll_rad": pose[3],
                            "pose.pitch_rad": pose[4], "pose.yaw_rad": pose[5],
                            "parts.rudder": -controls["rudder_deg"] * DEG})
                self.rows.append(row)

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.writer = None
            if self.tmp is not None and self.tmp.exists():
                os.replace(self.tmp, self.mcap_path)
        if self.rrd_path is not None and self.rows:
            from logs.rerun_view import save_run_rrd

            tracks: dict[str, dict[str, np.ndarray]] = {}
            for name in self.names:
                rows = [r for r in self.rows if r["boat"] == name]
                keys = [k for k in rows[0] if k != "boat"]
                tracks[name] = {k: np.array([r[k] for r in rows], float) for k in keys}
            tmp = self.rrd_path.with_name(f".{self.rrd_path.name}.{os.getpid()}.part")
            save_run_rrd(tmp, tracks)
            os.replace(tmp, self.rrd_path)
            self.rows = []
