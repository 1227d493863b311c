"""PID autopilot holding a heading or a true wind angle, batched.

The reference (heading, or TWA turned into a heading ``psi_ref = TWD - TWA_ref``) moves
towards its target with a trapezoidal profile (acceleration ``turn_accel_deg_s2``, at most
``turn_rate_deg_s``, braking to stop on the target), so a tack is a rate-limited
swing of the reference through head to wind; the reference is kept unwrapped so a tack
(TWA +40 -> -40) goes through 0 and a gybe (+150 -> -150, i.e. target +210) through 180.

    e = wrap(psi_ref - psi)
    delta_cmd = k (Kp e + Ki int e dt + Kd (r_ref - r))

with the gain factor ``k = clip((u_ref / u)^2, 0.5, 3)`` (rudder force scales with speed
squared) and conditional-integration anti-windup: the integral only accumulates while the
command is inside the rudder range or the error drives it back, and is clamped to
``|Ki int e| <= max_rudder``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.sim.kinematics import wrap_pi


@dataclass(frozen=True)
class AutopilotGains:
    kp: float = 1.0  # rad rudder per rad of heading error
    ki: float = 0.05  # 1/s
    kd: float = 2.0  # s
    turn_rate_deg_s: float = 10.0
    turn_accel_deg_s2: float = 6.0
    u_ref_ms: float = 3.0
    max_rudder_rad: float = 30.0 * DEG


class Autopilot:
    MODES = ("twa", "heading")

    def __init__(self, n: int, gains: AutopilotGains, mode: str = "twa") -> None:
        self.n = n
        self.g = gains
        self.mode = np.full(n, 0 if mode == "twa" else 1)
        self.target = np.zeros(n)  # unwrapped TWA or heading target, rad
        self.ref = np.zeros(n)
        self.ref_rate = np.zeros(n)
        self.integ = np.zeros(n)
        self.enabled = np.ones(n, dtype=bool)
        self.turn_rate = np.full(n, gains.turn_rate_deg_s * DEG)

    def reset(self, twa: NDArray, psi: NDArray, rudder: NDArray | None = None,
              u: NDArray | None = None) -> None:
        """Hold the present TWA (mode twa) or heading; bumpless: the integral starts at the
        value that reproduces the present rudder angle (a steady state stays steady)."""
        cur = np.where(self.mode == 0, twa, psi)
        self.target = cur.copy()
        self.ref = cur.copy()
        self.integ[:] = 0.0
        self.ref_rate = np.zeros(self.n)
        if rudder is not None and self.g.ki > 0:
            k = self.gain_factor(u if u is not None else np.full(self.n, self.g.u_ref_ms))
            self.integ = np.asarray(rudder, float) / (k * self.g.ki)

    def gain_factor(self, u: NDArray) -> NDArray:
        return np.clip((self.g.u_ref_ms / np.maximum(u, 0.3)) ** 2, 0.5, 3.0)

    def set_target(self, mask: NDArray, target: NDArray, mode: int | None = None,
                   turn_rate: NDArray | float | None = None) -> None:
        if mode is not None:
            self.mode = np.where(mask, mode, self.mode)
        self.target = np.where(mask, target, self.target)
        if turn_rate is not None:
            self.turn_rate = np.where(mask, turn_rate, self.turn_rate)

    def command(self, dt: float, psi: NDArray, r: NDArray, twd: NDArray, u: NDArray
                ) -> NDArray:
        if self.n == 1:
            return self._command1(dt, float(psi[0]), float(r[0]), float(twd[0]), float(u[0]))
        # trapezoidal reference: accelerate at a_max up to the turn rate, brake to stop on target
        a_max = self.g.turn_accel_deg_s2 * DEG
        d = self.target - self.ref
        want = np.sign(d) * np.minimum(np.sqrt(2.0 * a_max * np.abs(d)), self.turn_rate)
        rate = self.ref_rate + np.clip(want - self.ref_rate, -a_max * dt, a_max * dt)
        step = rate * dt
        arrive = np.abs(step) >= np.abs(d)
        self.ref = np.where(arrive, self.target, self.ref + step)
        self.ref_rate = np.where(arrive, 0.0, rate)
        ref_rate = self.ref_rate
        # heading reference; TWA = TWD - psi, so psi_ref = TWD - TWA_ref and r_ref = -TWA_ref'
        psi_ref = np.where(self.mode == 0, twd - self.ref, self.ref)
        r_ref = np.where(self.mode == 0, -ref_rate, ref_rate)
        e = wrap_pi(psi_ref - psi)
        g = self.g
        k = self.gain_factor(u)
        raw = k * (g.kp * e + g.ki * self.integ + g.kd * (r_ref - r))
        sat = np.abs(raw) >= g.max_rudder_rad
        grow = ~sat | (np.sign(e) != np.sign(raw))
        self.integ = np.where(grow & self.enabled, self.integ + e * dt, self.integ)
        lim = g.max_rudder_rad / max(g.ki, 1e-9)
        self.integ = np.clip(self.integ, -lim, lim)
        return np.clip(raw, -g.max_rudder_rad, g.max_rudder_rad)

    def _command1(self, dt: float, psi: float, r: float, twd: float, u: float) -> NDArray:
        """The same law in Python floats for one boat (tested equal to the batched one)."""
        g = self.g
        a_max = g.turn_accel_deg_s2 * DEG
        tgt, ref, rr = float(self.target[0]), float(self.ref[0]), float(self.ref_rate[0])
        tr = float(self.turn_rate[0])
        d = tgt - ref
        want = math.copysign(min(math.sqrt(2.0 * a_max * abs(d)), tr), d) if d else 0.0
        rate = rr + min(max(want - rr, -a_max * dt), a_max * dt)
        step = rate * dt
        if abs(step) >= abs(d):
            ref, rate = tgt, 0.0
        else:
            ref = ref + step
        self.ref = np.array([ref])
        self.ref_rate = np.array([rate])
        twa_mode = int(self.mode[0]) == 0
        psi_ref = twd - ref if twa_mode else ref
        r_ref = -rate if twa_mode else rate
        e = math.pi - (math.pi - (psi_ref - psi)) % (2.0 * math.pi)
        k = min(max((g.u_ref_ms / max(u, 0.3)) ** 2, 0.5), 3.0)
        integ = float(self.integ[0])
        raw = k * (g.kp * e + g.ki * integ + g.kd * (r_ref - r))
        sat = abs(raw) >= g.max_rudder_rad
        sgn = (e > 0) - (e < 0)
        sgr = (raw > 0) - (raw < 0)
        if (not sat or sgn != sgr) and bool(self.enabled[0]):
            integ += e * dt
        lim = g.max_rudder_rad / max(g.ki, 1e-9)
        self.integ = np.array([min(max(integ, -lim), lim)])
        return np.array([min(max(raw, -g.max_rudder_rad), g.max_rudder_rad)])
