"""The force interface the VPP solves, and its implementation on the real force models.

The solver only needs two batched functions of a :class:`VPPModel`:

* ``orc(...)`` the ORC two-equation view (ORC 3.3): driving force FRA (eq. 3.3), total
  resistance FRW (eq. 3.2), total heeling moment HM = HMA + RM4 FHA (eqs. 3.5-3.7) and the
  total righting moment RM (eq. 3.8) at a given speed, heel and trim;
* ``body(...)`` the net body-axis force and moment (X, Y, K, N) on a boat moving straight
  at steady speed with a drift, heel and rudder angle (the simulator's forces), used by the
  ``balanced`` mode.

:class:`BoatForces` wraps ``forces.aero`` / ``forces.hydro`` / ``forces.stability`` (the API
in ``docs/HELPERS.md``, ``docs/aero.md``, ``docs/hydro.md``). Tests use small analytic
stand-ins with the same attributes and methods. Everything is SI, radians, and broadcast over
a leading batch dimension; nothing here loops over points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.constants import G

Arr = NDArray[np.float64]

KIND_UPWIND = "upwind"
KIND_SPINNAKER = "spinnaker"
KIND_FLYING = "flying"
KIND_JIB_DOWNWIND = "jib_downwind"

# Default trim bounds per sail-set kind (ORC 5.1.3 and 5.2.3/5.2.5) when the aero model does
# not publish its own: FLAT_MIN 0.42 (2023), jib RED/2 down to 0.25 (main heavily reefed),
# spinnaker REEF >= 0.85 (5.2.3, default spinnaker area), flying headsail REEF >= 0.91 (5.2.5).
DEFAULT_FLAT_MIN = {KIND_UPWIND: 0.42, KIND_SPINNAKER: 0.42, KIND_FLYING: 0.42,
                    KIND_JIB_DOWNWIND: 0.42}
DEFAULT_REEF_MIN = {KIND_UPWIND: 0.25, KIND_SPINNAKER: 0.85, KIND_FLYING: 0.91,
                    KIND_JIB_DOWNWIND: 0.5}


@dataclass(frozen=True)
class OrcTerms:
    """The four numbers of ORC 3.2 (plus what the outputs report), each an array."""

    drive_N: Arr  # FRA, eq. 3.3 (windage included)
    drag_N: Arr  # FRW, eq. 3.2
    heeling_moment_Nm: Arr  # HM_total = HMA + RM4 FHA, eqs. 3.5-3.6
    righting_moment_Nm: Arr  # RM_total, eq. 3.8 (crew included)
    heeling_force_N: Arr  # FHA, eq. 3.7
    leeway_rad: Arr
    aws_ms: Arr
    awa_rad: Arr


@dataclass(frozen=True)
class BodyTerms:
    """Net force and moment on the heeled boat about the body origin, each an array: X along
    the body x axis (horizontal, no pitch), Y horizontal and normal to x, K about x (righting
    moment included), N about the earth vertical (see :meth:`BoatForces.body`)."""

    X_N: Arr
    Y_N: Arr
    K_Nm: Arr  # hydrostatic + crew righting moment included
    N_Nm: Arr
    aws_ms: Arr
    awa_rad: Arr


class VPPModel(Protocol):
    """What the solver needs from a boat. ``sail_set`` is an integer index array."""

    sail_sets: tuple[str, ...]
    kinds: tuple[str, ...]
    flat_min: Arr  # (n_sets,)
    reef_min: Arr  # (n_sets,)
    displacement_kg: float
    lwl_m: float

    def orc(self, sail_set: Any, tws_ms: Arr, twa_rad: Arr, vs_ms: Arr, heel_rad: Arr,
            flat: Arr, reef: Arr, crew: Arr) -> OrcTerms: ...

    def body(self, sail_set: Any, tws_ms: Arr, twa_rad: Arr, u_ms: Arr, v_ms: Arr,
             phi_rad: Arr, rudder_rad: Arr, flat: Arr, reef: Arr, crew: Arr) -> BodyTerms: ...


def sail_set_kind(name: str, spinnaker_names: set[str], flying_names: set[str]) -> str:
    """Kind of a sail set from its name ("main+<sail>", "jib downwind")."""
    low = name.lower()
    if "downwind" in low:
        return KIND_JIB_DOWNWIND
    sail = name.split("+", 1)[1] if "+" in name else name
    if sail in spinnaker_names:
        return KIND_SPINNAKER
    if sail in flying_names:
        return KIND_FLYING
    return KIND_UPWIND


def _arr(x: Any) -> Arr:
    return np.asarray(x, dtype=float)


class BoatForces:
    """:class:`VPPModel` on the project's force models (aero, hydro, stability).

    Built once per boat. ``orc`` calls ``aero_orc``, ``resistance_orc`` (with the side force
    equal to the aerodynamic heeling force FHA, ORC 3.3.2) and ``righting_moment``; the total
    heeling moment adds RM4 FHA with RM4 = 0.43 Tmax (ORC eq. 4.29) unless the hydro model
    publishes its own ``rm4_m``. ``body`` calls ``aero_forces_body`` and ``hydro_forces_body``
    about the origin (x = LCB, z = waterline), exactly the simulator's forces (so no added
    resistance in waves and no rail-under drag, which only ``resistance_orc`` has), and adds
    the hydrostatic + crew righting moment as a roll couple. Already built ``aero`` /
    ``hydro`` models may be passed in. ``sea`` ("orc" | "flat") and ``rr_method`` (None: the
    boat file's ``hull.rr_method``) go to ``build_hydro``: the one place they enter the
    force model.
    """

    yaw_axis = "vertical"
    """Balanced-mode sway / yaw equations: "vertical" (horizontal sway force, yaw about the
    earth vertical: pitch trim takes the rest) or "body" (body-axis Y and N)."""

    def __init__(self, boat: Any, aero: Any = None, hydro: Any = None, sea: str = "orc",
                 rr_method: str | None = None) -> None:
        from yachtsim.forces.aero import build_aero
        from yachtsim.forces.boat import hull_parameters
        from yachtsim.forces.hydro import build_hydro

        self.boat = boat
        self.hp = hull_parameters(boat)
        self.aero = build_aero(boat) if aero is None else aero
        self.hydro = build_hydro(boat, rr_method=rr_method, sea=sea) if hydro is None else hydro
        self.sea = str(getattr(self.hydro, "sea", sea))
        self.rr_method = str(getattr(self.hydro, "rr_method", rr_method or "orc"))
        self.sail_sets = tuple(self.aero.sail_sets)
        spin = {s.name for s in boat.spinnakers}
        fly = {s.name for s in boat.flying_headsails}
        kinds = getattr(self.aero, "set_kind", None)
        if kinds is None or len(kinds) != len(self.sail_sets):
            kinds = tuple(sail_set_kind(n, spin, fly) for n in self.sail_sets)
        self.kinds = tuple(_normal_kind(k) for k in kinds)
        tmin = getattr(self.aero, "twa_min_rad", None)
        tmin = np.zeros(len(self.sail_sets)) if tmin is None else np.asarray(tmin, float)
        self.twa_min_rad = tmin.reshape(-1) if tmin.size == len(self.sail_sets) \
            else np.zeros(len(self.sail_sets))
        self.flat_min = self._bound("flat_min", DEFAULT_FLAT_MIN)
        self.reef_min = self._bound("reef_min", DEFAULT_REEF_MIN)
        self.displacement_kg = float(self.hp.displacement_kg)
        self.lwl_m = float(self.hp.lwl_m)
        rm4 = getattr(self.hydro, "rm4_m", None)
        self.rm4_m = float(rm4) if rm4 is not None else 0.43 * float(self.hp.draft_max_m)
        self.origin_x_m = float(self.hp.lcb_m)
        self.origin_z_m = 0.0

    def _bound(self, name: str, default: dict[str, float]) -> Arr:
        val = getattr(self.aero, name, None)
        if val is not None and not callable(val):
            v = np.asarray(val, dtype=float).reshape(-1)
            if v.size == len(self.sail_sets):
                return v
            if v.size == 1:
                return np.full(len(self.sail_sets), float(v[0]))
        return np.array([default[k] for k in self.kinds], dtype=float)

    # -- ORC two-equation view ------------------------------------------------------------
    def orc(self, sail_set: Any, tws_ms: Arr, twa_rad: Arr, vs_ms: Arr, heel_rad: Arr,
            flat: Arr, reef: Arr, crew: Arr) -> OrcTerms:
        from yachtsim.forces.aero import aero_orc
        from yachtsim.forces.hydro import resistance_orc
        from yachtsim.forces.stability import righting_moment

        twa = np.abs(_arr(twa_rad))
        a = aero_orc(self.aero, sail_set, tws_ms, twa, vs_ms, heel_rad, flat, reef)
        fha = _arr(a.heeling_force_N)
        h = resistance_orc(self.hydro, vs_ms, heel_rad, fha, tws_ms, twa_rad=twa,
                           drive_N=a.drive_N)
        rm = righting_moment(self.hydro, heel_rad, vs_ms, crew)
        hm = _arr(a.heeling_moment_Nm) + self.rm4_m * fha
        return OrcTerms(
            drive_N=_arr(a.drive_N), drag_N=_arr(h.total_N), heeling_moment_Nm=hm,
            righting_moment_Nm=_arr(rm.total_Nm), heeling_force_N=fha,
            leeway_rad=_arr(h.leeway_rad), aws_ms=_arr(a.aws_ms), awa_rad=_arr(a.awa_rad))

    # -- body axes (balanced mode) --------------------------------------------------------
    def body(self, sail_set: Any, tws_ms: Arr, twa_rad: Arr, u_ms: Arr, v_ms: Arr,
             phi_rad: Arr, rudder_rad: Arr, flat: Arr, reef: Arr, crew: Arr) -> BodyTerms:
        from yachtsim.forces.aero import aero_forces_body
        from yachtsim.forces.hydro import hydro_forces_body
        from yachtsim.forces.stability import righting_moment

        twa = _arr(twa_rad)
        u, v, phi = _arr(u_ms), _arr(v_ms), _arr(phi_rad)
        shape = np.broadcast_shapes(twa.shape, u.shape, v.shape, phi.shape)
        z = np.zeros(shape)
        sp, cp = np.sin(phi), np.cos(phi)
        euler = np.stack([phi + z, z, z], axis=-1)  # heading 0: TWD = TWA
        # horizontal motion: ``v`` is the horizontal sway velocity; in the heeled body axes it
        # is (0, cos(phi) v, -sin(phi) v). (Body (u, v, 0) at heel moved the boat vertically at
        # v sin(phi), 0.15 m/s on the YD-41 beat, and the keel saw the wrong drift.)
        nu = np.stack([u + z, cp * v + z, -sp * v + z, z, z, z], axis=-1)
        fa, ma, parts = aero_forces_body(self.aero, sail_set, flat, reef, tws_ms, twa + z,
                                         euler, nu, self.origin_x_m, self.origin_z_m)
        fh, mh, _ = hydro_forces_body(self.hydro, nu, euler, rudder_rad, 0.0,
                                      self.origin_x_m, self.origin_z_m)
        tack = np.where(twa >= 0.0, 1.0, -1.0)
        heel_lee = -tack * phi
        # heel to windward (heel_lee < 0) with the crew still on the windward rail:
        # RM(h, crew) = sign(h) RM(|h|, sign(h) crew), continuous through h = 0 (the crew
        # moment keeps its sign, the hull's changes)
        sg = np.where(heel_lee >= 0.0, 1.0, -1.0)
        rm = sg * _arr(righting_moment(self.hydro, np.abs(heel_lee), np.hypot(u, v),
                                       sg * _arr(crew)).total_Nm)
        k_rm = tack * rm  # starboard tack heels to port (phi < 0); RM pushes phi back up
        aws = _arr(parts.get("aws_ms", np.full(shape, np.nan))) if isinstance(parts, dict) \
            else np.full(shape, np.nan)
        awa = _arr(parts.get("awa_rad", np.full(shape, np.nan))) if isinstance(parts, dict) \
            else np.full(shape, np.nan)
        f = fa + fh
        mm = ma + mh
        # Heave and pitch are not solved: the sinkage and trim adjust so that the hydrostatic
        # force (earth vertical) and trim couple (about the earth-horizontal transverse axis)
        # balance whatever is left in those directions. The remaining equations are the
        # horizontal sway force and the yaw moment about the EARTH VERTICAL, whose direction
        # in body axes is (0, sin phi, cos phi): at heel the sails' pitch moment M_y has a
        # yaw component (the heeled drive's weather helm).
        if self.yaw_axis == "body":  # the plain body-axis equations (no trim couple)
            return BodyTerms(X_N=f[..., 0], Y_N=f[..., 1], K_Nm=mm[..., 0] + k_rm,
                             N_Nm=mm[..., 2], aws_ms=aws, awa_rad=awa)
        return BodyTerms(X_N=f[..., 0], Y_N=cp * f[..., 1] - sp * f[..., 2],
                         K_Nm=mm[..., 0] + k_rm, N_Nm=sp * mm[..., 1] + cp * mm[..., 2],
                         aws_ms=aws, awa_rad=awa)


def _normal_kind(k: str) -> str:
    k = str(k).lower()
    if "spin" in k or "asym" in k or "sym" in k:
        return KIND_SPINNAKER
    if "fly" in k or "code" in k:
        return KIND_FLYING
    if "down" in k:
        return KIND_JIB_DOWNWIND
    return KIND_UPWIND


def hull_speed_ms(lwl_m: float) -> float:
    """Froude number 0.4 speed, the scale used for initial guesses."""
    return 0.4 * math.sqrt(G * lwl_m)
