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
from yachtsim.forces.jit import njit

V_MIN_MS = 0.3
"""Speed through the water below which the rudder loses its effect (m/s)."""

AUTHORITY_FRACTION = 1.0
"""Share of the rudder's largest yaw acceleration the reference may ask for."""

REF_LEAD_MAX_RAD = 5.0 * DEG
"""While turning, the reference leads the boat by at most this (rad)."""

TURN_ACCEL_MIN_DEG_S2 = 1.0
"""Floor of the scheduled turn acceleration (deg/s^2): the reference still moves near rest."""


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
    yaw_accel_per_v2: float = 0.0  # rad/s^2 per (m/s)^2: the rudder's authority (0: none)


def gain_factor(speed_ms: NDArray | float, u_ref_ms: float) -> NDArray:
    """``k(V)``: the gain scale for the signed speed through the water (see the module)."""
    v = np.maximum(np.abs(np.asarray(speed_ms, float)), V_MIN_MS)
    return np.clip((u_ref_ms / v) ** 2, 0.5, 3.0)


def turn_accel_rad_s2(speed_ms: NDArray | float, g: AutopilotGains) -> NDArray:
    """The reference's turn acceleration at the signed speed ``V``: at most
    ``turn_accel_deg_s2``, and at most what the rudder can give at that speed,
    ``yaw_accel_per_v2 V^2`` (the rudder's yaw moment grows with V^2; :func:`rudder_authority`),
    never below :data:`TURN_ACCEL_MIN_DEG_S2` (:func:`autopilot1` applies it)."""
    a = g.turn_accel_deg_s2 * DEG
    if g.yaw_accel_per_v2 <= 0.0:
        return np.full(np.shape(speed_ms), a)
    v2 = np.asarray(speed_ms, float) ** 2
    return np.clip(g.yaw_accel_per_v2 * v2, min(TURN_ACCEL_MIN_DEG_S2 * DEG, a), a)


def rudder_authority(dyn: object, fraction: float = AUTHORITY_FRACTION) -> float:
    """``yaw_accel_per_v2`` of a built model (``sim.dynamics.Dynamics``): ``fraction`` of the
    yaw acceleration the rudder(s) give at their largest lift coefficient, per (m/s)^2 of
    speed through the water: ``fraction sum(1/2 rho (k V)^2 A CL_max l) / (I_zz + N_rdot)``
    (``k`` the rudder's inflow factor, ``l`` its lever from the CG); 0 without a rudder."""
    from yachtsim.forces.hydro.lift import foil_coefficients

    hm = getattr(dyn, "hydro_model", None)
    if hm is None or not len(hm.foil_rudder_idx):
        return 0.0
    alpha = np.radians(np.linspace(0.0, 60.0, 601))
    total = 0.0
    for i in hm.foil_rudder_idx:
        cl, _, _ = foil_coefficients(alpha, hm.foil_slope[i], hm.foil_cd0[i], hm.foil_stall[i],
                                     hm.foil_width[i], hm.foil_cd90[i], hm.foil_induced_k[i])
        lever = abs(hm.foil_root_m[i, 0] + hm.foil_cp_x_m[i] - dyn.mass.x_cg_m)
        total += float(hm.foil_qcoef[i]) * float(np.max(cl)) * lever
    return float(fraction * total / float(dyn.mass.m_total[5, 5]))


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
        """Rudder command (rad); ``u`` the signed speed through the water (m/s):
        :func:`autopilot1` for every member (its state is updated)."""
        row = self.pack()
        out = np.empty(self.n)
        _command_batch(row, self.params(), float(dt), np.asarray(psi, float),
                       np.asarray(r, float), np.asarray(twd, float), np.asarray(u, float), out)
        self.unpack(row)
        return out

    def params(self) -> NDArray:
        """The law's constants for :func:`autopilot1` (:data:`AP_PARAMS`)."""
        g = self.g
        return np.array([g.turn_accel_deg_s2 * DEG, g.u_ref_ms, g.max_rudder_rad,
                         g.yaw_accel_per_v2])

    def pack(self) -> NDArray:
        """The per-member state as rows (n, :data:`AP_COLS`)."""
        g = self.g
        out = np.empty((self.n, len(AP_COLS)))
        for j, v in enumerate((self.mode, self.target, self.ref, self.ref_rate, self.bias,
                               self.handover, self.enabled, self.turn_rate, g.kp, g.ki, g.kd)):
            out[:, j] = v
        return out

    def unpack(self, row: NDArray) -> None:
        """Back from :meth:`pack` rows (the gains are constants)."""
        self.mode = row[:, 0].astype(int)
        self.target = row[:, 1].copy()
        self.ref = row[:, 2].copy()
        self.ref_rate = row[:, 3].copy()
        self.bias = row[:, 4].copy()
        self.handover = row[:, 5].copy()
        self.enabled = row[:, 6] > 0.5


AP_COLS = ("mode", "target", "ref", "ref_rate", "bias", "handover", "enabled", "turn_rate",
           "kp", "ki", "kd")
AP_PARAMS = ("turn_accel_rad_s2", "u_ref_ms", "max_rudder_rad", "yaw_accel_per_v2")


@njit
def autopilot1(st: NDArray, prm: NDArray, dt: float, psi: float, r: float, twd: float,
               u: float) -> float:
    """One step of the law (module docstring) for one member: updates its state row ``st``
    (:data:`AP_COLS`) and returns the rudder command (rad); ``u`` the signed speed through
    the water. Compiled (``forces.jit``): the simulator's step calls it."""
    a_max, u_ref, lim = prm[0], prm[1], prm[2]
    if prm[3] > 0.0:  # turn acceleration scheduled on the rudder's authority (turn_accel_rad_s2)
        a_max = min(max(prm[3] * u * u, min(TURN_ACCEL_MIN_DEG_S2 * DEG, a_max)), a_max)
    # trapezoidal reference: accelerate at a_max up to the turn rate, brake to stop on target
    tgt, ref, rr, tr = st[1], st[2], st[3], st[7]
    d = tgt - ref
    want = math.copysign(min(math.sqrt(2.0 * a_max * abs(d)), tr), d) if d != 0.0 else 0.0
    rate = rr + min(max(want - rr, -a_max * dt), a_max * dt)
    step = rate * dt
    if abs(step) >= abs(d):
        ref, rate = tgt, 0.0
    else:
        ref = ref + step
    if REF_LEAD_MAX_RAD > 0.0 and rate != 0.0:
        # reference governor: while turning the reference leads the boat by at most
        # REF_LEAD_MAX_RAD, so it brakes on the target from where the boat is
        cur = (twd - psi) if st[0] == 0.0 else psi
        now = ref + (math.pi - (math.pi - (cur - ref)) % (2.0 * math.pi))
        sg = 1.0 if rate > 0.0 else -1.0
        if (ref - now) * sg > REF_LEAD_MAX_RAD:
            ref = now + sg * REF_LEAD_MAX_RAD
    st[2] = ref
    st[3] = rate
    # hand-over of the steady helm when the TWA changes sign in a tack / gybe
    bias = st[4]
    ho = st[5]
    if ho != 0.0:
        twa = math.pi - (math.pi - (twd - psi)) % (2.0 * math.pi)
        if (1.0 if twa >= 0.0 else -1.0) != ho:
            bias = -bias
            st[5] = 0.0
    # heading reference; TWA = TWD - psi, so psi_ref = TWD - TWA_ref and r_ref = -TWA_ref'
    twa_mode = st[0] == 0.0
    psi_ref = twd - ref if twa_mode else ref
    r_ref = -rate if twa_mode else rate
    e = math.pi - (math.pi - (psi_ref - psi)) % (2.0 * math.pi)
    k = min(max((u_ref / max(abs(u), V_MIN_MS)) ** 2, 0.5), 3.0)
    s = min(max(u / V_MIN_MS, -1.0), 1.0)
    raw = s * k * (st[8] * e + st[10] * (r_ref - r) + bias)
    sat = abs(raw) >= lim
    es = e * s
    sge = (es > 0) - (es < 0)
    sgr = (raw > 0) - (raw < 0)
    if (not sat or sge != sgr) and st[6] > 0.5 and abs(s) >= 1.0:
        bias += st[9] * e * dt
    st[4] = min(max(bias, -lim), lim)
    return min(max(raw, -lim), lim)


@njit
def _command_batch(row, prm, dt, psi, r, twd, u, out):
    for i in range(row.shape[0]):
        out[i] = autopilot1(row[i], prm, dt, psi[i], r[i], twd[i], u[i])
