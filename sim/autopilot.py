"""PID autopilot holding a heading or a true wind angle, batched.

The reference (heading, or TWA turned into a heading ``psi_ref = TWD - TWA_ref``) moves
towards its target with a trapezoidal profile (acceleration ``turn_accel_deg_s2``, at most
``turn_rate_deg_s``, braking to stop on the target), so a tack is a rate-limited swing of the
reference through head to wind; the reference is kept unwrapped so a tack (TWA +40 -> -40)
goes through 0 and a gybe (+150 -> -150, i.e. target +210) through 180.

The law, with ``V`` the signed speed through the water (negative astern,
``docs/conventions.md``), ``e = wrap(psi_ref - psi)``:

    delta_cmd = s(V) k(V) (Kp e + Kd (r_ref - r) + b),      b' = Ki e

* ``k(V) = clip((V_ref / max(|V|, V_min))^2, 0.5, 3)``: the rudder's yaw moment grows with
  the square of the speed, so the gains fall with it (``V_ref`` the scenario's steady speed,
  ``V_min`` = 0.3 m/s);
* ``s(V) = clip(V / V_min, -1, 1)``: going astern the rudder turns the bow the other way, so
  the command changes sign; at rest the rudder has no effect and is centred;
* ``b`` is the integral term kept as a rudder angle at the reference speed: the steady helm
  (the rudder a moment needs falls with V^2, so ``k(V) b`` is the helm at speed V: after a
  tack the slower boat gets the larger helm it needs at once). It starts at the present
  rudder (bumpless: a steady state stays steady). In a tack or a gybe the helm of the old tack
  is handed over to the new one: ``b`` is mirrored (``b -> -b``, the steady helm of the
  mirror-image state) when the TWA changes sign, so the new tack does not start with the old
  tack's correction (that made every tack overshoot by 9-26 deg);
* anti-windup: ``b`` only integrates while the command is inside the rudder range, or when
  integrating moves the command back inside, and while the boat moves (``|V| >= V_min``);
  ``|b|`` is at most the rudder range.

Defaults: ``Kp`` 1.3 rad/rad, ``Ki`` 0.15 1/s, ``Kd`` 2.5 s: tuned on the YD-41's tacks at
6, 12 and 20 kn for an overshoot below 3 deg and settling within 10 s
(``benchmarks/manoeuvres.py``; ``docs/sim.md`` has the figures).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import DEG
from yachtsim.sim.kinematics import wrap_pi

V_MIN_MS = 0.3
"""Speed through the water below which the rudder loses its effect (m/s)."""


@dataclass(frozen=True)
class AutopilotGains:
    # (floats, or (n,) arrays: one per ensemble member, [ensemble] kp / ki / kd)
    kp: float | NDArray = 1.3  # rad rudder per rad of heading error
    ki: float | NDArray = 0.15  # 1/s
    kd: float | NDArray = 2.5  # s
    turn_rate_deg_s: float = 10.0
    turn_accel_deg_s2: float = 6.0
    u_ref_ms: float = 3.0
    max_rudder_rad: float = 30.0 * DEG


def gain_factor(speed_ms: NDArray | float, u_ref_ms: float) -> NDArray:
    """``k(V)``: the gain scale for the signed speed through the water (see the module)."""
    v = np.maximum(np.abs(np.asarray(speed_ms, float)), V_MIN_MS)
    return np.clip((u_ref_ms / v) ** 2, 0.5, 3.0)


def rudder_sign(speed_ms: NDArray | float) -> NDArray:
    """``s(V)``: +1 ahead, -1 astern, linear through rest (see the module)."""
    return np.clip(np.asarray(speed_ms, float) / V_MIN_MS, -1.0, 1.0)


class Autopilot:
    MODES = ("twa", "heading")

    def __init__(self, n: int, gains: AutopilotGains, mode: str = "twa") -> None:
        self.n = n
        self.g = gains
        self.mode = np.full(n, 0 if mode == "twa" else 1)
        self.target = np.zeros(n)  # unwrapped TWA or heading target, rad
        self.ref = np.zeros(n)
        self.ref_rate = np.zeros(n)
        self.bias = np.zeros(n)  # integral term as a rudder angle (the steady helm), rad
        self.handover = np.zeros(n)  # TWA side (+-1) at a tack/gybe; 0: nothing pending
        self.enabled = np.ones(n, dtype=bool)
        self.turn_rate = np.full(n, gains.turn_rate_deg_s * DEG)

    def reset(self, twa: NDArray, psi: NDArray, rudder: NDArray | None = None,
              u: NDArray | None = None) -> None:
        """Hold the present TWA (mode twa) or heading; bumpless: the integral starts at the
        present rudder angle (a steady state stays steady). ``u`` the signed speed."""
        cur = np.where(self.mode == 0, twa, psi)
        self.target = cur.copy()
        self.ref = cur.copy()
        self.ref_rate = np.zeros(self.n)
        self.handover = np.zeros(self.n)
        self.bias = np.zeros(self.n)
        if rudder is not None:
            v = u if u is not None else np.full(self.n, self.g.u_ref_ms)
            sk = rudder_sign(v) * self.gain_factor(v)
            ok = np.abs(rudder_sign(v)) > 0.5
            self.bias = np.where(ok, np.asarray(rudder, float) / np.where(ok, sk, 1.0), 0.0)

    def gain_factor(self, u: NDArray) -> NDArray:
        return gain_factor(u, self.g.u_ref_ms)

    def set_target(self, mask: NDArray, target: NDArray, mode: int | None = None,
                   turn_rate: NDArray | float | None = None) -> None:
        if mode is not None:
            self.mode = np.where(mask, mode, self.mode)
        self.target = np.where(mask, target, self.target)
        if turn_rate is not None:
            self.turn_rate = np.where(mask, turn_rate, self.turn_rate)

    def start_turn(self, mask: NDArray, twa: NDArray) -> None:
        """A tack or a gybe starts on ``mask``: hand the steady helm over to the new tack
        when the TWA changes sign (see the module)."""
        self.handover = np.where(mask, np.where(twa >= 0.0, 1.0, -1.0), self.handover)

    def command(self, dt: float, psi: NDArray, r: NDArray, twd: NDArray, u: NDArray
                ) -> NDArray:
        """Rudder command (rad); ``u`` the signed speed through the water (m/s)."""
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
        # hand-over of the steady helm when the TWA changes sign in a tack / gybe
        twa = wrap_pi(twd - psi)
        cross = (self.handover != 0.0) & (np.where(twa >= 0.0, 1.0, -1.0) != self.handover)
        self.bias = np.where(cross, -self.bias, self.bias)
        self.handover = np.where(cross, 0.0, self.handover)
        # heading reference; TWA = TWD - psi, so psi_ref = TWD - TWA_ref and r_ref = -TWA_ref'
        psi_ref = np.where(self.mode == 0, twd - self.ref, self.ref)
        r_ref = np.where(self.mode == 0, -ref_rate, ref_rate)
        e = wrap_pi(psi_ref - psi)
        g = self.g
        k = self.gain_factor(u)
        s = rudder_sign(u)
        raw = s * k * (g.kp * e + g.kd * (r_ref - r) + self.bias)
        sat = np.abs(raw) >= g.max_rudder_rad
        grow = (~sat | (np.sign(e * s) != np.sign(raw))) & self.enabled & (np.abs(s) >= 1.0)
        self.bias = np.clip(np.where(grow, self.bias + g.ki * e * dt, self.bias),
                            -g.max_rudder_rad, g.max_rudder_rad)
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
        bias = float(self.bias[0])
        ho = float(self.handover[0])
        if ho != 0.0:
            twa = math.pi - (math.pi - (twd - psi)) % (2.0 * math.pi)
            if (1.0 if twa >= 0.0 else -1.0) != ho:
                bias = -bias
                self.handover = np.array([0.0])
        twa_mode = int(self.mode[0]) == 0
        psi_ref = twd - ref if twa_mode else ref
        r_ref = -rate if twa_mode else rate
        e = math.pi - (math.pi - (psi_ref - psi)) % (2.0 * math.pi)
        k = min(max((g.u_ref_ms / max(abs(u), V_MIN_MS)) ** 2, 0.5), 3.0)
        s = min(max(u / V_MIN_MS, -1.0), 1.0)
        raw = s * k * (g.kp * e + g.kd * (r_ref - r) + bias)
        sat = abs(raw) >= g.max_rudder_rad
        es = e * s
        sge = (es > 0) - (es < 0)
        sgr = (raw > 0) - (raw < 0)
        if (not sat or sge != sgr) and bool(self.enabled[0]) and abs(s) >= 1.0:
            bias += g.ki * e * dt
        lim = g.max_rudder_rad
        self.bias = np.array([min(max(bias, -lim), lim)])
        return np.array([min(max(raw, -lim), lim)])
