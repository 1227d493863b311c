"""Equations of motion (Fossen 2021, eq. 6.1 with current, ch. 10):

    M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau

about the centre of gravity, ``nu_r = nu - nu_c`` with a uniform, constant earth-fixed current
(``nu_c = (R^T V_c, 0)``, so ``nu_c_dot = (-omega x v_c, 0)``). Solved for ``nu_dot`` with the
constant ``(M_RB + M_A)^-1`` precomputed:

    nu_dot = M^-1 (tau - C_RB nu - C_A nu_r - D nu_r - g + M_A nu_c_dot)

* ``C_RB(nu) nu = (m omega x v, omega x I omega)`` (CG origin).
* ``C_A(nu_r) nu_r = (omega x p1, omega x p2 + v_r x p1)`` with ``(p1, p2) = M_A nu_r``
  (Kirchhoff's equations; the ``v_r x p1`` term is the Munk moment, which the hydro model
  deliberately leaves out, ``docs/hydro.md``).
* ``tau`` = aero (``forces.aero.aero_forces_body``: sails x sheet + windage, plus the drag of
  flogging sails ``1/2 rho_air C_flog A |v_a| v_a`` at the sail centre of effort x (1 - sheet))
  + hydro (``forces.hydro.hydro_forces_body`` on the water-relative ``nu_r``: resistance,
  hull and keel lift, rudder as its own lifting surface, trim tab).
* ``g(eta)`` and the crew moment: :mod:`sim.restoring`; ``D``: :mod:`sim.damping`.

State vector ``x = (eta, nu)`` of shape (n, 12) for n boats; actuator values are given per call
(held or interpolated over a step by the integrator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.aero.resolution import body1 as aero_body1
from yachtsim.forces.boat import Boat, HullParameters, hull_parameters
from yachtsim.forces.constants import RHO_AIR
from yachtsim.forces.hydro.body import body1 as hydro_body1
from yachtsim.forces.jit import njit
from yachtsim.forces.wind import WindField, relative_air1
from yachtsim.sim.damping import Damping, build_damping, damping1, damping_arrays
from yachtsim.sim.kinematics import eta_dot1
from yachtsim.sim.mass import MassModel, build_mass
from yachtsim.sim.restoring import (
    Restoring,
    build_restoring,
    gm_from_gz,
    restoring1,
    restoring_arrays,
)

ACTUATORS = ("rudder", "tab", "flat", "reef", "crew", "sheet", "cant")


@dataclass(frozen=True)
class DynOptions:
    """Switches of the force model (all on for a normal run)."""

    aero: bool = True
    hydro: bool = True
    restoring: bool = True
    damping: bool = True
    coriolis: bool = True
    munk: bool = False  # the v_r x p1 part of C_A in the moments (docs/sim.md: off)
    heave_pitch: bool = True  # False: w, q frozen at 0 (4-DOF)
    flog_cd: float = 0.1  # drag coefficient of flogging sails on their area (Hoerner: flags)


@dataclass
class Env:
    """Environment of an ensemble: a shared wind field with per-member scale/offset, current."""

    wind: WindField | None
    n: int = 1
    tws_scale: NDArray = field(default_factory=lambda: np.ones(1))
    twd_offset_rad: NDArray = field(default_factory=lambda: np.zeros(1))
    current_ned_ms: NDArray = field(default_factory=lambda: np.zeros((1, 3)))

    @property
    def has_current(self) -> bool:
        c = self.current_ned_ms
        memo = self.__dict__.get("_has_current")
        if memo is None or memo[0] is not c:  # re-evaluated when the array is replaced
            memo = (c, bool(np.any(c)))
            self.__dict__["_has_current"] = memo
        return memo[1]

    def wind_at(self, t: float) -> tuple[NDArray, NDArray]:
        if self.wind is None:
            return np.zeros(self.n), np.zeros(self.n)
        memo = self.__dict__.get("_memo")
        if memo is not None and memo[3] is self.wind and memo[6] and memo[4] is self.tws_scale \
                and memo[5] is self.twd_offset_rad:
            return memo[1], memo[2]  # a constant wind field
        if memo is not None and memo[0] == t and memo[3] is self.wind \
                and memo[4] is self.tws_scale and memo[5] is self.twd_offset_rad:
            return memo[1], memo[2]
        tws, twd = self.wind.at(t)
        out = (float(tws) * self.tws_scale * np.ones(self.n),
               (float(twd) + self.twd_offset_rad) * np.ones(self.n))
        w = self.wind
        const = (w.ramp_ms_per_s == 0.0 and w.ramp_rad_per_s == 0.0 and not w.shifts
                 and (w.osc_amplitude_rad == 0.0 or w.osc_period_s <= 0.0)
                 and w.gust_sigma_ms == 0.0 and w.gust_dir_sigma_rad == 0.0) \
            if isinstance(w, WindField) else False
        self.__dict__["_memo"] = (t, out[0], out[1], self.wind, self.tws_scale,
                                  self.twd_offset_rad, const)
        return out


ACT_ORDER = ("rudder", "tab", "flat", "reef", "crew", "sheet", "cant", "sail_set")
"""Columns of the kernel's actuator rows (sail_set as a float index, -1: no sails)."""

# the kernel's work row per boat (rhs1 fills it; the log reads the first stage's)
W_AERO_RAW_F, W_AERO_RAW_M, W_AERO_PARTS = 0, 3, 6  # sails + windage, body1's parts (24)
W_HYDRO_F, W_HYDRO_M, W_HYDRO_PARTS = 30, 33, 36  # body1's F, M, parts (8)
W_RESTORING, W_DAMPING = 44, 50
W_AERO_F, W_AERO_M = 56, 59  # aero after the sheets (flogging included)
W_TAU = 62  # the generalised force without inertia terms
W_SCRATCH = 68  # 12 floats of scratch for the right-hand side
N_WORK = 80


class DynKernel(NamedTuple):
    """Everything boat-dependent the compiled right-hand side needs, as arrays
    (:func:`kernel_arrays`): the aero model's ``AeroArrays``, the hydro model's
    ``HydroArrays``, the stability model's GZ cubic and constants, the restoring, damping
    and mass constants, and the option switches ``opts`` (:data:`OPT_COLS`)."""

    tabc: np.ndarray
    slot: np.ndarray
    sets: np.ndarray
    aglob: np.ndarray
    kheff_c: np.ndarray
    fcd_knots: np.ndarray
    fcd_coef: np.ndarray
    windage: np.ndarray
    foils: np.ndarray
    hglob: np.ndarray
    htable: np.ndarray
    gz_knots: np.ndarray
    gz_coef: np.ndarray
    stab: np.ndarray
    rest: np.ndarray
    damp: np.ndarray
    m_inv: np.ndarray
    m_a: np.ndarray
    body: np.ndarray  # mass, Ixx, Iyy, Izz (CG), origin x aft of FP, origin z above WL
    opts: np.ndarray


OPT_COLS = ("aero", "hydro", "restoring", "damping", "coriolis", "munk", "heave_pitch",
            "flog_cd", "sail_area_m2")


@dataclass(frozen=True)
class Dynamics:
    boat: Boat
    hp: HullParameters
    mass: MassModel
    restoring: Restoring
    damping: Damping
    aero_model: Any
    hydro_model: Any
    options: DynOptions
    sail_area_m2: float
    sail_ce_file: tuple[float, float]  # (x aft of FP, z above WL) default CE for flogging drag
    notes: tuple[str, ...] = ()

    @cached_property
    def kernel(self) -> tuple[NDArray, NDArray]:
        """The compiled right-hand side's arrays (:class:`DynKernel`) packed into one float
        buffer and its index (:func:`pack`; one argument to unbox per call instead of twenty),
        built once. The body origin is the centre of gravity of :attr:`mass` (a movable
        ballast moves it: build the kernel again with the new mass model)."""
        return pack(kernel_arrays(self))

    # ------------------------------------------------------------------ forces
    def work(self, t: float, x: NDArray, act: dict[str, NDArray], env: Env
             ) -> tuple[NDArray, NDArray]:
        """(x_dot (n, 12), work rows (n, :data:`N_WORK`)) at time ``t``: :func:`rhs1` over the
        batch."""
        x = np.ascontiguousarray(x, dtype=float)
        n = x.shape[0]
        tws, twd = env.wind_at(t)
        out = np.empty((n, 12))
        wk = np.empty((n, N_WORK))
        _rhs_batch(*self.kernel, x, act_rows(act, n), np.ascontiguousarray(tws, dtype=float),
                   np.ascontiguousarray(twd, dtype=float), current_rows(env, n), out, wk)
        return out, wk

    def tau(self, t: float, x: NDArray, act: dict[str, NDArray], env: Env,
            want_parts: bool = False) -> tuple[NDArray, dict[str, NDArray]]:
        """Right-hand-side generalised force without inertia terms: tau - D nu_r - g(eta),
        and (``want_parts``) its parts by name (the log's force breakdown)."""
        _, wk = self.work(t, x, act, env)
        return wk[:, W_TAU:W_TAU + 6].copy(), (self.parts_from_work(wk) if want_parts else {})

    def parts_from_work(self, wk: NDArray) -> dict[str, NDArray]:
        """The named force parts of work rows (n, :data:`N_WORK`): aero_F/M (after the
        sheets), aws_ms, awa_rad, hydro_F/M, hydro_<part>, restoring, damping (n, 6)."""
        from yachtsim.forces.hydro.body import PART_NAMES

        o = self.options
        parts: dict[str, NDArray] = {}
        if o.aero and self.aero_model is not None:
            parts["aero_F"] = wk[:, W_AERO_F:W_AERO_F + 3]
            parts["aero_M"] = wk[:, W_AERO_M:W_AERO_M + 3]
            parts["aws_ms"] = wk[:, W_AERO_PARTS + 12]
            parts["awa_rad"] = wk[:, W_AERO_PARTS + 13]
        if o.hydro and self.hydro_model is not None:
            parts["hydro_F"] = wk[:, W_HYDRO_F:W_HYDRO_F + 3]
            parts["hydro_M"] = wk[:, W_HYDRO_M:W_HYDRO_M + 3]
            for i, name in enumerate(PART_NAMES):
                parts["hydro_" + name] = wk[:, W_HYDRO_PARTS + i]
        if o.restoring:
            parts["restoring"] = wk[:, W_RESTORING:W_RESTORING + 6]
        if o.damping:
            parts["damping"] = wk[:, W_DAMPING:W_DAMPING + 6]
        return parts

    # ------------------------------------------------------------------ derivative
    def rhs(self, t: float, x: NDArray, act: dict[str, NDArray], env: Env) -> NDArray:
        """x_dot (n, 12) of the equations of motion (module docstring), compiled
        (:func:`rhs1` per boat)."""
        return self.work(t, x, act, env)[0]

    def with_options(self, **kw) -> Dynamics:
        return replace(self, options=replace(self.options, **kw))


def act_rows(act: dict[str, NDArray], n: int) -> NDArray:
    """The actuator dict as the kernel's (n, 8) rows (:data:`ACT_ORDER`)."""
    out = np.empty((n, 8))
    for j, key in enumerate(ACT_ORDER):
        out[:, j] = act[key]
    return out


def current_rows(env: Env, n: int) -> NDArray:
    """The earth-fixed current (NED, m/s) of every member, (n, 3)."""
    return np.ascontiguousarray(np.broadcast_to(np.asarray(env.current_ned_ms, dtype=float),
                                                (n, 3)))


def kernel_arrays(dyn: Dynamics) -> DynKernel:
    """:class:`DynKernel` of a :class:`Dynamics` (dummy arrays for a missing force model)."""
    o = dyn.options
    am, hm = dyn.aero_model, dyn.hydro_model
    if am is not None:
        a = am.arrays
    else:
        from yachtsim.forces.aero.model import AeroArrays

        a = AeroArrays(np.zeros((1, 1, 180, 5, 4)), np.zeros((1, 1, 9)), np.ones((1, 16)),
                       np.zeros(8), np.zeros((180, 4)), np.array([0.0, 1.0]),
                       np.zeros((1, 4)), np.zeros((0, 11)))
    if hm is not None:
        h = hm.arrays
    else:
        from yachtsim.forces.hydro.body import GLOB_COLS, HydroArrays

        h = HydroArrays(np.zeros((0, 19)), np.ones(len(GLOB_COLS)), np.zeros((2, 2)))
    kn, co, sc = dyn.restoring.stability.arrays
    m = dyn.mass
    body = np.array([m.mass_kg, *m.inertia_kgm2, m.x_cg_m, m.z_cg_m], dtype=float)
    opts = np.array([float(o.aero and am is not None), float(o.hydro and hm is not None),
                     float(o.restoring), float(o.damping), float(o.coriolis), float(o.munk),
                     float(o.heave_pitch), o.flog_cd, dyn.sail_area_m2], dtype=float)

    def c(x: NDArray) -> NDArray:
        return np.ascontiguousarray(x, dtype=float)

    return DynKernel(a.tabc, a.slot, a.sets, a.glob, a.kheff_c, a.fcd_knots, a.fcd_coef,
                     a.windage, h.foils, h.glob, h.table, kn, co, sc,
                     restoring_arrays(dyn.restoring), damping_arrays(dyn.damping), c(m.m_inv),
                     c(m.m_a), body, opts)


def pack(k: DynKernel) -> tuple[NDArray, NDArray]:
    """(buffer, index): every array of ``k`` raveled into one float64 buffer; index rows
    (offset, ndim, shape...) for :func:`unpack`."""
    ix = np.zeros((len(k), 7), dtype=np.int64)
    parts = []
    off = 0
    for i, a in enumerate(k):
        a = np.ascontiguousarray(a, dtype=float)
        ix[i, 0], ix[i, 1] = off, a.ndim
        ix[i, 2:2 + a.ndim] = a.shape
        parts.append(a.reshape(-1))
        off += a.size
    return np.concatenate(parts), ix


@njit
def _v1(buf, ix, i):
    o = ix[i, 0]
    return buf[o:o + ix[i, 2]]


@njit
def _v2(buf, ix, i):
    o = ix[i, 0]
    return buf[o:o + ix[i, 2] * ix[i, 3]].reshape((ix[i, 2], ix[i, 3]))


@njit
def _v3(buf, ix, i):
    o = ix[i, 0]
    n = ix[i, 2] * ix[i, 3] * ix[i, 4]
    return buf[o:o + n].reshape((ix[i, 2], ix[i, 3], ix[i, 4]))


@njit
def _v5(buf, ix, i):
    o = ix[i, 0]
    n = ix[i, 2] * ix[i, 3] * ix[i, 4] * ix[i, 5] * ix[i, 6]
    return buf[o:o + n].reshape((ix[i, 2], ix[i, 3], ix[i, 4], ix[i, 5], ix[i, 6]))


@njit
def unpack(buf: NDArray, ix: NDArray) -> DynKernel:
    """The :class:`DynKernel` views of a :func:`pack` buffer (no copies)."""
    return DynKernel(_v5(buf, ix, 0), _v3(buf, ix, 1), _v2(buf, ix, 2), _v1(buf, ix, 3),
                     _v2(buf, ix, 4), _v1(buf, ix, 5), _v2(buf, ix, 6), _v2(buf, ix, 7),
                     _v2(buf, ix, 8), _v1(buf, ix, 9), _v2(buf, ix, 10), _v1(buf, ix, 11),
                     _v2(buf, ix, 12), _v1(buf, ix, 13), _v1(buf, ix, 14), _v1(buf, ix, 15),
                     _v2(buf, ix, 16), _v2(buf, ix, 17), _v1(buf, ix, 18), _v1(buf, ix, 19))


@njit
def coriolis1(m_a: NDArray, body: NDArray, munk: bool, u: float, v: float, w: float,
              p: float, q: float, r: float, ur: float, vr: float, wr: float,
              out: NDArray) -> None:
    """``C_RB(nu) nu + C_A(nu_r) nu_r`` into ``out`` (6), CG origin, Kirchhoff form (module
    docstring): ``(m omega x v + omega x p1, omega x I omega + omega x p2 [+ v_r x p1])``
    with ``(p1, p2) = M_A nu_r``, written out (no 12 x 12 quadratic form). Compiled."""
    mass, ix, iy, iz = body[0], body[1], body[2], body[3]
    for i in range(6):  # (p1, p2) = M_A nu_r, into out first
        out[i] = (m_a[i, 0] * ur + m_a[i, 1] * vr + m_a[i, 2] * wr + m_a[i, 3] * p
                  + m_a[i, 4] * q + m_a[i, 5] * r)
    pa0, pa1, pa2, pa3, pa4, pa5 = out[0], out[1], out[2], out[3], out[4], out[5]
    out[0] = mass * (q * w - r * v) + (q * pa2 - r * pa1)
    out[1] = mass * (r * u - p * w) + (r * pa0 - p * pa2)
    out[2] = mass * (p * v - q * u) + (p * pa1 - q * pa0)
    out[3] = (q * iz * r - r * iy * q) + (q * pa5 - r * pa4)
    out[4] = (r * ix * p - p * iz * r) + (r * pa3 - p * pa5)
    out[5] = (p * iy * q - q * ix * p) + (p * pa4 - q * pa3)
    if munk:
        out[3] += vr * pa2 - wr * pa1
        out[4] += wr * pa0 - ur * pa2
        out[5] += ur * pa1 - vr * pa0


@njit
def rhs1(K: DynKernel, x: NDArray, a: NDArray, tws: float, twd: float, cur: NDArray,
         xdot: NDArray, wk: NDArray) -> None:
    """x_dot (12) of one boat (module docstring) into ``xdot``; ``a`` its actuator row
    (:data:`ACT_ORDER`), ``tws``/``twd`` the true wind at 10 m it sees, ``cur`` the current
    (NED); ``wk`` (:data:`N_WORK`) receives the forces by part. Compiled: the one
    implementation of the simulator's right-hand side (one boat, ensembles, the VPP's
    steady checks)."""
    o = K.opts
    phi, th, psi = x[3], x[4], x[5]
    u, v, w, p, q, r = x[6], x[7], x[8], x[9], x[10], x[11]
    cf, sf, ct, st_ = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    cp, sp = math.cos(psi), math.sin(psi)
    # water-relative velocity: nu_r = nu - (R^T v_c, 0)
    vcx = cp * ct * cur[0] + sp * ct * cur[1] - st_ * cur[2]
    vcy = (-sp * cf + cp * st_ * sf) * cur[0] + (cp * cf + sf * st_ * sp) * cur[1] \
        + ct * sf * cur[2]
    vcz = (sp * sf + cp * cf * st_) * cur[0] + (-cp * sf + st_ * sp * cf) * cur[1] \
        + ct * cf * cur[2]
    ur, vr, wr = u - vcx, v - vcy, w - vcz
    ox, oz = K.body[4], -x[2]
    for i in range(N_WORK):
        wk[i] = 0.0
    if o[0] > 0.0:
        sset = int(a[7])
        aero_body1(K.tabc, K.slot, K.sets, K.aglob, K.kheff_c, K.fcd_knots, K.fcd_coef,
                   K.windage, max(sset, 0), a[2], a[3], tws, twd, phi, th, psi, u, v, w, p, q,
                   r, ox, oz, wk[W_AERO_RAW_F:W_AERO_RAW_F + 3],
                   wk[W_AERO_RAW_M:W_AERO_RAW_M + 3], wk[W_AERO_PARTS:W_AERO_PARTS + 24])
        sh = a[5]
        if sh >= 1.0 and sset >= 0:
            for i in range(3):
                wk[W_AERO_F + i] = wk[W_AERO_RAW_F + i]
                wk[W_AERO_M + i] = wk[W_AERO_RAW_M + i]
        else:
            # the sheets eased: the sails draw in proportion, windage stays, the rest flogs
            has = sset >= 0
            sheet = min(max(sh, 0.0), 1.0) if has else 0.0
            for i in range(3):
                wfi = wk[W_AERO_PARTS + 6 + i]
                wmi = wk[W_AERO_PARTS + 9 + i]
                wk[W_AERO_F + i] = wfi + sheet * (wk[W_AERO_RAW_F + i] - wfi)
                wk[W_AERO_M + i] = wmi + sheet * (wk[W_AERO_RAW_M + i] - wmi)
            if has and sh < 1.0:
                # flogging: 1/2 rho_air C_flog A |v_a| v_a at the sail set's centre of effort
                cx, cy, cz = (wk[W_AERO_PARTS + 17], wk[W_AERO_PARTS + 18],
                              wk[W_AERO_PARTS + 19])
                vx, vy, vz, _h = relative_air1(tws, twd, phi, th, psi, u, v, w, p, q, r, cx, cy,
                                               cz, oz)
                s = (1.0 - sheet) * 0.5 * RHO_AIR * o[7] * o[8] * math.sqrt(
                    vx * vx + vy * vy + vz * vz)
                gx, gy, gz = s * vx, s * vy, s * vz
                wk[W_AERO_F] += gx
                wk[W_AERO_F + 1] += gy
                wk[W_AERO_F + 2] += gz
                wk[W_AERO_M] += cy * gz - cz * gy
                wk[W_AERO_M + 1] += cz * gx - cx * gz
                wk[W_AERO_M + 2] += cx * gy - cy * gx
    if o[1] > 0.0:
        hydro_body1(K.foils, K.hglob, K.htable, ur, vr, wr, p, q, r, phi, th, a[0], a[1], ox,
                    oz, wk[W_HYDRO_F:W_HYDRO_F + 3], wk[W_HYDRO_M:W_HYDRO_M + 3],
                    wk[W_HYDRO_PARTS:W_HYDRO_PARTS + 8])
    if o[2] > 0.0:
        speed = math.hypot(ct * ur + st_ * (sf * vr + cf * wr), cf * vr - sf * wr)
        restoring1(K.rest, K.gz_knots, K.gz_coef, K.stab, x[2], phi, th, a[4], a[6], speed,
                   wk[W_RESTORING:W_RESTORING + 6])
    if o[3] > 0.0:
        damping1(K.damp, phi, th, ur, vr, wr, p, q, r, wk[W_DAMPING:W_DAMPING + 6])
    for i in range(3):
        wk[W_TAU + i] = wk[W_AERO_F + i] + wk[W_HYDRO_F + i]
        wk[W_TAU + 3 + i] = wk[W_AERO_M + i] + wk[W_HYDRO_M + i]
    for i in range(6):
        wk[W_TAU + i] += wk[W_RESTORING + i] + wk[W_DAMPING + i]
    rhs = wk[W_SCRATCH:W_SCRATCH + 6]
    for i in range(6):
        rhs[i] = wk[W_TAU + i]
    if o[4] > 0.0:
        cor = wk[W_SCRATCH + 6:W_SCRATCH + 12]
        coriolis1(K.m_a, K.body, o[5] > 0.0, u, v, w, p, q, r, ur, vr, wr, cor)
        # the current's frame rotation: M_A nu_c_dot with nu_c_dot = (-omega x v_c, 0)
        ncx = -(q * vcz - r * vcy)
        ncy = -(r * vcx - p * vcz)
        ncz = -(p * vcy - q * vcx)
        for i in range(6):
            rhs[i] += -cor[i] + K.m_a[i, 0] * ncx + K.m_a[i, 1] * ncy + K.m_a[i, 2] * ncz
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += K.m_inv[i, j] * rhs[j]
        xdot[6 + i] = acc
    if o[6] == 0.0:
        xdot[8] = 0.0
        xdot[10] = 0.0
    eta_dot1(phi, th, psi, u, v, w, p, q, r, xdot[0:6])


@njit
def _rhs_batch(buf, ix, x, act, tws, twd, cur, out, wk):
    K = unpack(buf, ix)
    for i in range(x.shape[0]):
        rhs1(K, x[i], act[i], tws[i], twd[i], cur[i], out[i], wk[i])


def horizontal_speed(eta: NDArray, nu_r: NDArray) -> NDArray:
    """Horizontal speed through the water (n,), m/s (magnitude): the water-relative body
    velocity turned into the level frame (``R_y(theta) R_x(phi)``)."""
    phi, th = eta[:, 3], eta[:, 4]
    cf, sf, ct, st_ = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th)
    u, v, w = nu_r[:, 0], nu_r[:, 1], nu_r[:, 2]
    return np.hypot(ct * u + st_ * (sf * v + cf * w), cf * v - sf * w)


def coriolis_exact(dyn: Dynamics, nu: NDArray, nu_r: NDArray) -> NDArray:
    """C_RB(nu) nu + C_A(nu_r) nu_r (CG origin, Kirchhoff form; Munk term per options):
    :func:`coriolis1` over a batch (n, 6)."""
    nu = np.asarray(nu, dtype=float).reshape(-1, 6)
    nu_r = np.asarray(nu_r, dtype=float).reshape(-1, 6)
    out = np.empty((nu.shape[0], 6))
    k = kernel_arrays(dyn)
    for i in range(nu.shape[0]):
        n, nr = nu[i], nu_r[i]
        coriolis1(k.m_a, k.body, bool(dyn.options.munk), n[0], n[1], n[2], n[3], n[4], n[5],
                  nr[0], nr[1], nr[2], out[i])
    return out


def _try_build(name: str, boat: Boat) -> tuple[Any, str | None]:
    try:
        if name == "aero":
            from yachtsim.forces.aero import build_aero

            return build_aero(boat), None
        from yachtsim.forces.hydro import build_hydro

        return build_hydro(boat), None
    except ImportError as exc:
        return None, f"{name} force model not available ({exc}); its forces are zero"


def build_dynamics(boat: Boat, options: DynOptions | None = None, *, aero: Any = "build",
                   hydro: Any = "build") -> Dynamics:
    """Everything boat-dependent for the simulator, computed once."""
    options = options or DynOptions()
    notes: list[str] = []
    hp = hull_parameters(boat)
    if aero == "build":
        aero, note = _try_build("aero", boat)
        if note:
            notes.append(note)
    if hydro == "build":
        hydro, note = _try_build("hydro", boat)
        if note:
            notes.append(note)
    if hydro is not None and getattr(hydro, "stability", None) is not None:
        stab = hydro.stability  # the VPP's righting-moment model (ORC 4.28)
    else:
        from yachtsim.forces.stability import build_stability

        stab = build_stability(boat, hp)
    notes.append("roll restoring: ORC 4.28 (GZ through the VPP's C1 interpolant, crew "
                 "4.30/4.31, RMV 4.32, DSS) of forces.stability")
    from yachtsim.forces.stability import righting_arm_m

    gm = gm_from_gz(lambda h: righting_arm_m(stab, h))
    mm = build_mass(boat, hp, gm)
    rs = build_restoring(boat, hp, mm.mass_kg, mm.x_cg_m, mm.z_cg_m, stab)
    k = boat.keel
    if k is not None and k.max_cant_deg > 0 and k.ballast_kg:
        depth = 0.85 * k.span_m  # as the ORC stability model (forces/stability/righting.py)
        rs = replace(rs, ballast_weight_N=k.ballast_kg * 9.80665, ballast_depth_m=depth)
        notes.append(f"canting keel: {k.ballast_kg:g} kg at {depth:.2f} m below the axis")
    dp = build_damping(boat, hp, mm, rs)
    rig = boat.rig
    if rig is not None:
        area = 0.5 * rig.p_m * rig.e_m * 1.15
        if boat.headsails:
            area += 0.5 * boat.headsails[0].hlu_m * boat.headsails[0].hlp_m
        else:
            area += 0.5 * rig.i_m * rig.j_m
        x_mast = rig.x_mast_m if rig.x_mast_m is not None else rig.j_m
        ce = (x_mast + 0.2 * rig.e_m, rig.hbi_m + rig.bas_m + 0.39 * rig.p_m)
    else:
        area, ce = 0.0, (hp.lcb_m, 2.0)
    return Dynamics(boat=boat, hp=hp, mass=mm, restoring=rs, damping=dp, aero_model=aero,
                    hydro_model=hydro, options=options, sail_area_m2=area, sail_ce_file=ce,
                    notes=tuple(notes) + mm.notes)
