"""The live session's log and views: the MCAP run log of ``yachtsim run`` (sim/logging.py's
RunLog: same channels, so ``yachtsim replay`` and ``yachtsim view`` read it), the rerun live
view (``--rerun``: logs/rerun_view.LiveView, spawned or an already running viewer), and the
Foxglove WebSocket server (``--foxglove PORT``: foxglove-sdk's server started on the MCAP
writer's context, so it serves exactly the MCAP's channels).

Added for a live session: the other boat (peer or recorded opponent) as a second boat named
``peer`` / ``opponent`` (state, pose, scene with the own boat's meshes as a stand-in),
``/boat/race`` (start-line and boat-on-boat numbers), and MCAP metadata ``live`` (start line
ends, gun, MMSI, peer role). A Foxglove client that subscribes to a ``/<boat>/scene`` topic
after the start gets the scene again at the next sample.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from yachtsim.forces.constants import DEG

STATE_OTHER = ("speed_kn", "sog_kn", "heading_deg", "cog_deg", "heel_deg", "twa_deg",
               "rudder_deg", "north_m", "east_m")


class LiveLog:
    def __init__(self, setup: Any, mcap_path: Path | None, *, rerun: bool = False,
                 foxglove: tuple[str, int] | None = None, origin_deg: tuple[float, float],
                 start_epoch_ns: int, metadata: dict[str, dict[str, str]] | None = None,
                 flush_every: int = 40, course: dict[str, Any] | None = None,
                 exclusive: bool = False) -> None:
        from yachtsim.sim.logging import RunLog

        self.runlog = RunLog(setup, mcap_path, None, spawn=rerun, origin_deg=origin_deg,
                             start_epoch_ns=start_epoch_ns, metadata=metadata, course=course,
                             exclusive=exclusive)
        self.scene = getattr(self.runlog, "scene", self.runlog.meshes)  # what the MCAP shows
        self.writer = self.runlog.writer
        if self.writer is not None:
            self.writer.flush_every = flush_every  # live viewers get data within ~0.5 s
        self.server = None
        self.race_view = None
        self._line_logged = False
        self._resend_scene = False
        self._others: set[str] = set()
        if foxglove is not None:
            if self.writer is None:
                raise ValueError("--foxglove serves the MCAP log's channels: it needs the log "
                                 "(drop --no-log)")
            import foxglove as fg

            log = self

            class _Listener(fg.ServerListener):  # type: ignore[misc]
                def on_subscribe(self, client: Any, channel: Any) -> None:
                    if str(getattr(channel, "topic", "")).endswith("/scene"):
                        log._resend_scene = True

            try:
                self.server = fg.start_server(name="yachtsim live", host=foxglove[0],
                                              port=foxglove[1], context=self.writer.context,
                                              server_listener=_Listener())
            except RuntimeError:  # the port is taken: leave no log file behind
                self._discard()
                raise
            self._port = int(self.server.port)

    _port: int | None = None

    def _discard(self) -> None:
        self.runlog.discard()
        self.writer = None

    @property
    def foxglove_port(self) -> int | None:
        """The port the Foxglove server listens (listened) on."""
        return self._port

    @property
    def rerun_viewer(self) -> bool:
        live = self.runlog.live
        return bool(live is not None and live.viewer)

    def start_line(self, pin_ne: tuple[float, float], committee_ne: tuple[float, float],
                   origin: tuple[float, float]) -> None:
        """Show the start line in the rerun view (the MCAP has its ends in metadata ``live``)."""
        live = self.runlog.live
        if live is not None:
            from yachtsim.logs.race_view import log_start_line

            try:
                log_start_line(live.rec, pin_ne, committee_ne, origin)
            except Exception:  # a viewer problem must never stop the session
                pass

    def sample(self, sim: Any, race: dict[str, float] | None,
               others: dict[str, dict[str, float]]) -> None:
        """Log the own boat (RunLog), the race numbers and the other boats at ``sim.t_s``."""
        t = float(sim.t_s)
        if race and self.runlog.live is not None:
            from yachtsim.logs.race_view import RaceLog

            if self.race_view is None:
                self.race_view = RaceLog(self.runlog.live.rec)
            try:
                self.race_view.log(t, race)
            except Exception:
                pass
        if self._resend_scene and self.writer is not None:
            self._resend_scene = False
            for name in [*self.runlog.names, *sorted(self._others)]:
                self.writer.write_scene(name, t, self.runlog.scene)
        self.runlog.sample(sim)
        if race and self.writer is not None:
            self.runlog._guarded(self.writer.write_race, "boat", t, race)
        for name, st in others.items():
            state = {k: float(st[k]) for k in STATE_OTHER if k in st}
            pose = (state["north_m"], state["east_m"], 0.0, state.get("heel_deg", 0.0) * DEG,
                    0.0, state["heading_deg"] * DEG)
            if self.writer is not None:
                if name not in self._others:
                    self.writer.write_scene(name, t, self.runlog.scene)
                self.writer.write_step(name, t, state=state, pose=pose)
            if self.runlog.live is not None:
                self.runlog.live.log_step(name, t, state, pose=pose)
            self._others.add(name)

    @property
    def path(self) -> Path | None:
        """Where the log is (after :meth:`close`: the name it was placed under)."""
        return self.runlog.mcap_path

    def close(self, interrupted: bool = False) -> None:
        try:
            self.runlog.close(interrupted=interrupted)
        finally:
            if self.server is not None:
                try:
                    self.server.stop()
                except Exception:
                    pass
                self.server = None


def numbers(d: dict[str, Any]) -> dict[str, float]:
    """The numeric entries of ``d`` for a JSON channel: booleans as 0/1, None as NaN (written
    as null, so every record has the same fields); strings are left out."""
    out: dict[str, float] = {}
    for k, v in d.items():
        if isinstance(v, bool):
            out[k] = 1.0 if v else 0.0
        elif v is None:
            out[k] = math.nan
        elif isinstance(v, int | float):
            out[k] = float(v)
    return out
