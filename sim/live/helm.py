"""The helm of a live session: commands (:mod:`sim.live.commands`) acting on one boat's
:class:`~yachtsim.sim.simulation.Simulation` through its public event hook
(``Simulation.trigger``) and ``Controls``.

* A rudder command (or a nudge or centring at the helm) takes the helm: the autopilot
  disengages and the commanded rudder is held until the next command.
* A heading or TWA command engages the autopilot there (a TWA on the other tack goes through
  head to wind when both angles are upwind, through the gybe when both are downwind, else the
  shorter way); ``autopilot on`` holds the present TWA, ``off`` holds the present rudder.
* Manoeuvres (tack, gybe, bear away, luff up, head to wind) are the simulator's manoeuvre
  programmes fired now; they end with the autopilot engaged.
* The sheet command is held (0 released .. 1 trimmed); auto-trim keeps following the
  apparent wind for flattening, reefing and the crew.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from yachtsim.sim.live.commands import MIN_LUFF_TWA_DEG, TURN_STEP_DEG, Command


def _f(v: Any) -> float:
    return float(np.asarray(v, dtype=float).reshape(-1)[0])


class Helm:
    def __init__(self, sim: Any, max_rudder_deg: float = 30.0, nudge_deg: float = 2.0) -> None:
        self.sim = sim
        self.max_rudder_deg = float(max_rudder_deg)
        self.nudge_deg = float(nudge_deg)
        self.sheet: float | None = None
        self.rudder_deg = 0.0  # the held rudder at the helm
        self.applied = 0
        self.last: Command | None = None

    # -------------------------------------------------------------- state
    @property
    def engaged(self) -> bool:
        return bool(np.asarray(self.sim.autopilot_engaged).reshape(-1)[0])

    def _obs(self) -> dict[str, float]:
        o = self.sim.observe()
        return {k: _f(o[k]) for k in ("twa_deg", "heading_deg", "rudder_deg")}

    def target(self) -> tuple[str, float] | None:
        """("twa", signed deg) or ("heading", deg) of the engaged autopilot, else None."""
        if not self.engaged:
            return None
        ap = self.sim.autopilot
        tgt = math.degrees(_f(ap.target))
        if int(np.asarray(ap.mode).reshape(-1)[0]) == 0:
            return "twa", (tgt + 180.0) % 360.0 - 180.0
        return "heading", tgt % 360.0

    def describe(self) -> str:
        t = self.target()
        if t is None:
            return f"HELM {self.rudder_deg:+.0f}"
        if t[0] == "twa":
            return f"AP TWA {t[1]:+.0f}"
        return f"AP HDG {t[1]:03.0f}"

    # -------------------------------------------------------------- commands
    def apply(self, cmd: Command) -> None:
        k = cmd.kind
        if k == "rudder":
            self._hold(cmd.value)
        elif k == "centre":
            self._hold(0.0)
        elif k == "heading":
            self.sim.trigger("heading", heading_deg=cmd.value % 360.0,
                             **_rate(cmd.params))
        elif k == "twa":
            self._twa(cmd.value, cmd.params)
        elif k == "manoeuvre":
            self._manoeuvre(cmd.params)
        elif k == "sheet":
            self.sheet = min(max(float(cmd.value), 0.0), 1.0)
        elif k == "autopilot":
            self._autopilot(bool(cmd.value) if cmd.value in (0.0, 1.0) else not self.engaged)
        elif k == "toggle_autopilot":
            self._autopilot(not self.engaged)
        elif k == "nudge":
            self._nudge(cmd.value)
        elif k == "twa_step":
            self._twa_step(cmd.value)
        elif k == "sheet_toggle":
            self.sheet = 1.0 if (self.sheet is not None and self.sheet < 0.5) else 0.0
        else:
            raise ValueError(f"unknown command kind {k!r}")
        self.applied += 1
        self.last = cmd

    def controls(self) -> Any:
        """The ``Controls`` for the next step (the held sheet; None when nothing is held)."""
        if self.sheet is None:
            return None
        from yachtsim.sim.simulation import Controls

        return Controls(sheet=self.sheet)

    def _hold(self, rudder_deg: float) -> None:
        r = max(-self.max_rudder_deg, min(self.max_rudder_deg, float(rudder_deg)))
        self.rudder_deg = r
        self.sim.trigger("rudder", rudder_deg=r)

    def _autopilot(self, on: bool) -> None:
        if on:
            self.sim.trigger("autopilot")
        else:
            self._hold(self._obs()["rudder_deg"])

    def _twa(self, twa_deg: float, params: dict[str, Any]) -> None:
        cur = self._obs()["twa_deg"]
        tgt = float(twa_deg)
        if not self.engaged:
            self.sim.trigger("autopilot")  # reference from the present TWA, same step
        rate = _rate(params)
        if (cur >= 0) == (tgt >= 0):
            self.sim.trigger("course", twa_deg=abs(tgt), **rate)
            return
        if abs(cur) < 90 and abs(tgt) < 90:
            path = "tack"
        elif abs(cur) >= 90 and abs(tgt) >= 90:
            path = "gybe"
        else:
            through0 = abs(cur) + abs(tgt)
            path = "tack" if through0 <= 360.0 - through0 else "gybe"
        self.sim.trigger(path, twa_deg=abs(tgt), **rate)

    def _manoeuvre(self, params: dict[str, Any]) -> None:
        name = params["name"]
        cur = abs(self._obs()["twa_deg"])
        if not self.engaged:
            self.sim.trigger("autopilot")
        if name == "head_to_wind":
            self.sim.trigger("head_to_wind")
            return
        twa = params.get("twa_deg")
        if name == "bear_away" and twa is None:
            twa = min(cur + TURN_STEP_DEG, 180.0)
        elif name == "luff_up" and twa is None:
            twa = max(cur - TURN_STEP_DEG, MIN_LUFF_TWA_DEG)
        self.sim.trigger(name, **({} if twa is None else {"twa_deg": float(twa)}))

    def _twa_step(self, delta_deg: float) -> None:
        """Change |TWA| by ``delta_deg`` (+ = bear away) on the present tack, autopilot on."""
        t = self.target()
        cur = t[1] if t is not None and t[0] == "twa" else self._obs()["twa_deg"]
        if t is None or t[0] != "twa":
            self.sim.trigger("autopilot")
        self.sim.trigger("course", twa_deg=min(max(abs(cur) + delta_deg, 1.0), 180.0))

    def _nudge(self, delta_deg: float) -> None:
        """+ = the bow to starboard: the rudder at the helm, the target with the autopilot."""
        t = self.target()
        if t is None:
            self._hold(self.rudder_deg + delta_deg)
        elif t[0] == "heading":
            self.sim.trigger("heading", heading_deg=(t[1] + delta_deg) % 360.0)
        else:
            # TWA = TWD - heading: turning to starboard lowers the signed TWA
            new = t[1] - delta_deg
            side = 1.0 if t[1] >= 0 else -1.0
            mag = abs(new) if (new >= 0) == (side > 0) else 1.0  # never across the wind
            self.sim.trigger("course", twa_deg=min(max(mag, 1.0), 180.0))


def _rate(params: dict[str, Any]) -> dict[str, float]:
    r = params.get("turn_rate_deg_s")
    return {} if r is None else {"turn_rate_deg_s": float(r)}
