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
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, HullParameters, hull_parameters
from yachtsim.forces.constants import RHO_AIR
from yachtsim.forces.wind import WindField, apparent_wind_body, rotation_body_to_ned
from yachtsim.sim.damping import Damping, build_damping, damping_tau
from yachtsim.sim.kinematics import eta_dot
from yachtsim.sim.mass import MassModel, build_mass
from yachtsim.sim.restoring import (
    Restoring,
    build_restoring,
    gm_from_gz,
    restoring_body,
    restoring_tau,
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
    aero_scalar: Any = None  # the aero model's float fast path, when verified (see _scalar_aero)
    notes: tuple[str, ...] = ()

    # ------------------------------------------------------------------ forces
    def tau(self, t: float, x: NDArray, act: dict[str, NDArray], env: Env,
            want_parts: bool = False) -> tuple[NDArray, dict[str, NDArray]]:
        """Right-hand-side generalised force without inertia terms: tau - D nu_r - g(eta)."""
        eta = x[:, 0:6]
        nu = x[:, 6:12]
        o = self.options
        rot = None
        if env.has_current:
            rot = rotation_body_to_ned(eta[:, 3:6])
            v_c = np.einsum("nji,nj->ni", rot,
                            np.broadcast_to(env.current_ned_ms, (x.shape[0], 3)))
            nu_r = nu.copy()
            nu_r[:, 0:3] -= v_c
        else:
            v_c = None
            nu_r = nu
        n = x.shape[0]
        parts: dict[str, NDArray] = {}
        euler = eta[:, 3:6]
        origin_z = -eta[:, 2]
        if n == 1:  # the force models' scalar fast paths want plain floats
            origin_z = float(origin_z[0])
        f_sum = None
        m_sum = None
        if o.aero and self.aero_model is not None:
            aero_forces_body = _aero_fn()
            tws, twd = env.wind_at(t)
            sset = act["sail_set"]
            fa, ma, pa = aero_forces_body(self.aero_model, np.maximum(sset, 0), act["flat"],
                                          act["reef"], tws, twd, euler, nu, self.mass.x_cg_m,
                                          origin_z)
            sh = act["sheet"]
            if n == 1:
                trimmed = float(sh[0]) >= 1.0 and int(sset[0]) >= 0
            else:
                trimmed = bool((sh >= 1.0).all()) and bool((sset >= 0).all())
            if trimmed:
                f_sum, m_sum = fa, ma
            else:
                has = sset >= 0
                sheet = np.where(has, np.clip(sh, 0.0, 1.0), 0.0)[:, None]
                wf, wm = pa.get("windage_F", 0.0 * fa), pa.get("windage_M", 0.0 * ma)
                f_sum = wf + sheet * (fa - wf)
                m_sum = wm + sheet * (ma - wm)
                if np.any(has & (sh < 1.0)):
                    ff, fm = self._flog(tws, twd, euler, nu, origin_z, pa)
                    k = np.where(has[:, None], 1.0 - sheet, 0.0)
                    f_sum = f_sum + k * ff
                    m_sum = m_sum + k * fm
            if want_parts:
                parts["aero_F"] = np.array(f_sum, dtype=float).reshape(n, 3)
                parts["aero_M"] = np.array(m_sum, dtype=float).reshape(n, 3)
                for key in ("aws_ms", "awa_rad"):
                    if key in pa:
                        parts[key] = np.broadcast_to(pa[key], (n,))
        if o.hydro and self.hydro_model is not None:
            hydro_forces_body = _hydro_fn()
            fh, mh, ph = hydro_forces_body(self.hydro_model, nu_r, euler, act["rudder"],
                                           act["tab"], self.mass.x_cg_m, origin_z)
            f_sum = fh if f_sum is None else f_sum + fh
            m_sum = mh if m_sum is None else m_sum + mh
            if want_parts:
                parts["hydro_F"] = np.array(fh, dtype=float).reshape(n, 3)
                parts["hydro_M"] = np.array(mh, dtype=float).reshape(n, 3)
                for key, val in ph.items():
                    if np.ndim(val) <= 1:
                        parts["hydro_" + key] = np.broadcast_to(val, (n,))
        out = np.zeros((n, 6)) if f_sum is None else \
            np.concatenate([np.reshape(f_sum, (n, 3)), np.reshape(m_sum, (n, 3))], axis=1)
        if o.restoring:
            g = restoring_tau(self.restoring, eta, act["crew"], act["cant"],
                              horizontal_speed(eta, nu_r))
            out += g
            if want_parts:
                parts["restoring"] = g
        if o.damping:
            d = damping_tau(self.damping, nu_r, eta)
            out += d
            if want_parts:
                parts["damping"] = d
        parts["_nu_r"] = nu_r
        parts["_v_c"] = v_c
        parts["_rot"] = rot
        return out, parts

    def _flog(self, tws, twd, euler, nu, origin_z, pa) -> tuple[NDArray, NDArray]:
        ce = pa.get("ce_body_m") if isinstance(pa, dict) else None
        if ce is None:
            xb = self.mass.x_cg_m - self.sail_ce_file[0]
            zb = self.mass.z_cg_m - self.sail_ce_file[1]
            ce = np.array([xb, 0.0, zb])
        ce = np.broadcast_to(np.asarray(ce, dtype=float), nu.shape[:-1] + (3,))
        va, _ = apparent_wind_body(tws, twd, euler, nu, ce, origin_z)
        speed = np.linalg.norm(va, axis=-1, keepdims=True)
        f = 0.5 * RHO_AIR * self.options.flog_cd * self.sail_area_m2 * speed * va
        return f, np.cross(ce, f)

    # ------------------------------------------------------------------ derivative
    def rhs(self, t: float, x: NDArray, act: dict[str, NDArray], env: Env) -> NDArray:
        if x.shape[0] == 1 and not env.has_current and act["sheet"][0] >= 1.0 \
                and act["sail_set"][0] >= 0:
            return self._rhs1(t, x, act, env)
        tau, parts = self.tau(t, x, act, env)
        return self.xdot_from_tau(x, tau, parts["_nu_r"], parts["_v_c"], parts["_rot"])

    def _rhs1(self, t: float, x: NDArray, act: dict[str, NDArray], env: Env) -> NDArray:
        """One boat, no current, sails trimmed: the same equations as :meth:`tau` +
        :meth:`xdot_from_tau` with Python floats around the force-model calls (the numpy
        overhead of tiny arrays dominated the single-boat step). Tested equal to the batched
        path (``tests/test_sim_dynamics.py``)."""
        o = self.options
        xe = x[0]
        _, _, down, phi, th, psi, u, v, w, p, q, r = xe.tolist()
        cf, sf, ct, st_ = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
        fx = fy = fz = mx = my = mz = 0.0
        euler = xe[3:6]
        nu = xe[6:12]
        if o.aero and self.aero_model is not None and self.aero_scalar is not None:
            tws, twd = env.wind_at(t)
            fa, ma = self.aero_scalar(int(act["sail_set"][0]), float(act["flat"][0]),
                                      float(act["reef"][0]), float(tws[0]), float(twd[0]),
                                      phi, th, psi, (u, v, w, p, q, r), self.mass.x_cg_m, -down)
            fx, fy, fz = fa
            mx, my, mz = ma
        elif o.aero and self.aero_model is not None:
            tws, twd = env.wind_at(t)
            fa, ma, _ = _aero_fn()(self.aero_model, int(act["sail_set"][0]),
                                   float(act["flat"][0]), float(act["reef"][0]),
                                   float(tws[0]), float(twd[0]), euler, nu, self.mass.x_cg_m,
                                   -down)
            fa = np.reshape(fa, 3)
            ma = np.reshape(ma, 3)
            fx, fy, fz = float(fa[0]), float(fa[1]), float(fa[2])
            mx, my, mz = float(ma[0]), float(ma[1]), float(ma[2])
        if o.hydro and self.hydro_model is not None:
            fh, mh, _ = _hydro_fn()(self.hydro_model, nu, euler, float(act["rudder"][0]),
                                    float(act["tab"][0]), self.mass.x_cg_m, -down)
            fh = np.reshape(fh, 3)
            mh = np.reshape(mh, 3)
            fx += float(fh[0])
            fy += float(fh[1])
            fz += float(fh[2])
            mx += float(mh[0])
            my += float(mh[1])
            mz += float(mh[2])
        if o.restoring:
            g = restoring_body(self.restoring, down, phi, th, float(act["crew"][0]),
                               float(act["cant"][0]),
                               math.hypot(ct * u + st_ * (sf * v + cf * w), cf * v - sf * w))
            fx += float(g[0])
            fy += float(g[1])
            fz += float(g[2])
            mx += float(g[3])
            my += float(g[4])
            mz += float(g[5])
        if o.damping:
            dp = self.damping
            lin = dp.linear
            fzd = -lin[2] * (-st_ * u + ct * sf * v + ct * cf * w)  # earth-vertical
            fx += -st_ * fzd
            fy += ct * sf * fzd
            fz += ct * cf * fzd
            mx -= lin[3] * p + dp.k_pp * p * abs(p)
            my -= lin[4] * q
            mz -= dp.n_rr * r * abs(r)
            fx -= lin[0] * u
            fy -= lin[1] * v
        rhs = np.array([fx, fy, fz, mx, my, mz])
        if o.coriolis:
            z = np.concatenate([nu, nu])
            rhs -= np.outer(z, z).reshape(144) @ self._coriolis_q
        nud = self.mass.m_inv @ rhs
        if not o.heave_pitch:
            nud[2] = 0.0
            nud[4] = 0.0
        cp_, sp_ = math.cos(psi), math.sin(psi)
        aa = ct * u + st_ * (sf * v + cf * w)
        bb = cf * v - sf * w
        sq = sf * q + cf * r
        out = np.empty((1, 12))
        out[0, 0] = cp_ * aa - sp_ * bb
        out[0, 1] = sp_ * aa + cp_ * bb
        out[0, 2] = -st_ * u + ct * (sf * v + cf * w)
        out[0, 3] = p + sq * (st_ / ct)
        out[0, 4] = cf * q - sf * r
        out[0, 5] = sq / ct
        out[0, 6:12] = nud
        return out

    def xdot_from_tau(self, x: NDArray, tau: NDArray, nu_r: NDArray, v_c: NDArray | None,
                      rot: NDArray | None = None) -> NDArray:
        eta = x[:, 0:6]
        nu = x[:, 6:12]
        m = self.mass
        rhs = tau
        if self.options.coriolis:
            z = np.concatenate([nu, nu_r], axis=1)
            outer = (z[:, :, None] * z[:, None, :]).reshape(nu.shape[0], 144)
            rhs = rhs - outer @ self._coriolis_q
            if v_c is not None:
                w = nu[:, 3:6]
                nucd = np.zeros_like(nu)
                nucd[:, 0:3] = -cross(w, v_c)
                rhs = rhs + nucd @ m.m_a.T
        nud = rhs @ m.m_inv.T
        if not self.options.heave_pitch:
            nud[:, 2] = 0.0
            nud[:, 4] = 0.0
        out = np.empty_like(x)
        out[:, 0:6] = eta_dot(eta, nu, rot)
        out[:, 6:12] = nud
        return out

    @cached_property
    def _coriolis_q(self) -> NDArray:
        """The Coriolis terms as a quadratic form in z = (nu, nu_r): shape (144, 6)."""
        def f(z: NDArray) -> NDArray:
            return coriolis_exact(self, z[None, 0:6], z[None, 6:12])[0]

        eye = np.eye(12)
        q = np.zeros((12, 12, 6))
        for j in range(12):
            q[j, j] = f(eye[j])
        for j in range(12):
            for k in range(j + 1, 12):
                q[j, k] = q[k, j] = 0.5 * (f(eye[j] + eye[k]) - q[j, j] - q[k, k])
        return q.reshape(144, 6)

    def with_options(self, **kw) -> Dynamics:
        return replace(self, options=replace(self.options, **kw))


_FN: dict[str, Any] = {}


def _aero_fn():
    f = _FN.get("aero")
    if f is None:
        from yachtsim.forces.aero import aero_forces_body as f

        _FN["aero"] = f
    return f


def _hydro_fn():
    f = _FN.get("hydro")
    if f is None:
        from yachtsim.forces.hydro import hydro_forces_body as f

        _FN["hydro"] = f
    return f


def horizontal_speed(eta: NDArray, nu_r: NDArray) -> NDArray:
    """Horizontal speed through the water (n,), m/s (magnitude): the water-relative body
    velocity turned into the level frame (``R_y(theta) R_x(phi)``)."""
    phi, th = eta[:, 3], eta[:, 4]
    cf, sf, ct, st_ = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th)
    u, v, w = nu_r[:, 0], nu_r[:, 1], nu_r[:, 2]
    return np.hypot(ct * u + st_ * (sf * v + cf * w), cf * v - sf * w)


def cross(a: NDArray, b: NDArray) -> NDArray:
    """Cross product of (..., 3) arrays (faster than np.cross for small batches)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def coriolis_exact(dyn: Dynamics, nu: NDArray, nu_r: NDArray) -> NDArray:
    """C_RB(nu) nu + C_A(nu_r) nu_r (CG origin, Kirchhoff form; Munk term per options)."""
    m = dyn.mass
    w = nu[:, 3:6]
    out = np.zeros((nu.shape[0], 6))
    out[:, 0:3] = m.mass_kg * cross(w, nu[:, 0:3])
    out[:, 3:6] = cross(w, nu[:, 3:6] * np.array(m.inertia_kgm2))
    pa = nu_r @ m.m_a.T
    p1, p2 = pa[:, 0:3], pa[:, 3:6]
    out[:, 0:3] += cross(w, p1)
    out[:, 3:6] += cross(w, p2)
    if dyn.options.munk:
        out[:, 3:6] += cross(nu_r[:, 0:3], p1)
    return out


def _scalar_aero(model: Any) -> Any:
    """The aero model's float fast path ``forces.aero.fast.body_scalar`` (about 4 x cheaper
    than the public wrapper for one boat, which also converts the parts dict), wrapped to
    return (F, M) float triples; used only if it reproduces ``aero_forces_body`` on test
    states, else None (the public function is used)."""
    try:
        from yachtsim.forces.aero import aero_forces_body
        from yachtsim.forces.aero.fast import body_scalar

        sets = model.fast.sets

        def f(k, flat, reef, tws, twd, phi, th, psi, nu, ox, oz):
            F, M, _ = body_scalar(model, sets[k], flat, reef, tws, twd, phi, th, psi, nu, ox,
                                  oz)
            return (float(F[0]), float(F[1]), float(F[2])), (float(M[0]), float(M[1]),
                                                             float(M[2]))

        for k in range(len(model.sail_sets)):
            for st in ((-0.3, 0.01, 5.6, (3.5, -0.3, 0.02, 0.01, -0.01, 0.02)),
                       (0.1, -0.02, 2.0, (1.0, 0.4, 0.0, -0.05, 0.0, -0.1))):
                phi, th, psi, nu = st
                F, M = f(k, 0.9, 0.95, 6.0, 0.3, phi, th, psi, nu, 6.0, 0.2)
                F2, M2, _ = aero_forces_body(model, np.array([k]), np.array([0.9]),
                                             np.array([0.95]), np.array([6.0]),
                                             np.array([0.3]), np.array([[phi, th, psi]]),
                                             np.array([nu, nu]), 6.0, np.array([0.2, 0.2]))
                if not (np.allclose(F, F2[0], rtol=1e-9, atol=1e-9)
                        and np.allclose(M, M2[0], rtol=1e-9, atol=1e-9)):
                    return None
        return f
    except Exception:  # noqa: BLE001 - any change of the private fast path: not used
        return None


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
                    aero_scalar=_scalar_aero(aero) if aero is not None else None,
                    notes=tuple(notes) + mm.notes)
