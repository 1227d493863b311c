"""Public Python API of the simulator (see ``docs/sim.md``).

``Simulation.from_scenario(path)`` / ``Simulation.from_parts(boat, state, wind, ...)``, then
``step(controls)``, ``run(duration)``, ``state``, ``observe()``, ``set_state(state)``.
:func:`run_scenario` runs a scenario file end to end and returns records, summary and gates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, load_boat
from yachtsim.forces.constants import DEG, KNOT
from yachtsim.forces.errors import UserError
from yachtsim.forces.wind import WindField, WindShift, wrap_angle
from yachtsim.sim.autopilot import AutopilotGains
from yachtsim.sim.autotrim import (
    TrimTable,
    default_table,
    trim_row_from_points,
    trim_table_from_rows,
)
from yachtsim.sim.dynamics import Dynamics, DynOptions, Env, build_dynamics
from yachtsim.sim.manoeuvres import Event
from yachtsim.sim.scenario import Scenario, load_scenario
from yachtsim.sim.simulation import Controls, Recorder, Simulation
from yachtsim.sim.state import BoatState
from yachtsim.sim.steady import level_w, solve_steady

__all__ = ["BoatState", "Controls", "Simulation", "Recorder", "build_dynamics",
           "load_scenario", "run_scenario", "execute", "steady_state", "ScenarioRun"]


# ---------------------------------------------------------------------------- wind / env
def wind_from_section(sec: dict[str, Any], seed: int, horizon_s: float) -> WindField:
    shifts = tuple(WindShift(t_s=float(s.get("t_s", 0.0)),
                             dtwd_rad=float(s.get("dtwd_deg", 0.0)) * DEG,
                             dtws_ms=float(s.get("dtws_kn", 0.0)) * KNOT,
                             rise_s=float(s.get("rise_s", 10.0)))
                   for s in sec.get("shifts", []))
    return WindField(
        tws_ms=float(sec.get("tws_kn", 12.0)) * KNOT,
        twd_rad=float(sec.get("twd_deg", 0.0)) * DEG,
        ramp_ms_per_s=float(sec.get("ramp_kn_per_s", 0.0)) * KNOT,
        ramp_rad_per_s=float(sec.get("ramp_deg_per_s", 0.0)) * DEG,
        ramp_start_s=float(sec.get("ramp_start_s", 0.0)),
        ramp_end_s=float(sec.get("ramp_end_s", math.inf)),
        osc_amplitude_rad=float(sec.get("osc_amplitude_deg", 0.0)) * DEG,
        osc_period_s=float(sec.get("osc_period_s", 0.0)),
        osc_phase_rad=float(sec.get("osc_phase_deg", 0.0)) * DEG,
        shifts=shifts,
        gust_sigma_ms=float(sec.get("gust_sigma_kn", 0.0)) * KNOT,
        gust_dir_sigma_rad=float(sec.get("gust_dir_sigma_deg", 0.0)) * DEG,
        gust_tau_s=float(sec.get("gust_tau_s", 20.0)), seed=seed,
        horizon_s=max(horizon_s + 10.0, 60.0))


def make_env(wind: WindField | None, n: int = 1, current_kn: float = 0.0,
             current_toward_deg: float = 0.0, tws_scale=None, twd_offset_rad=None) -> Env:
    c = current_kn * KNOT
    cur = np.array([[c * math.cos(current_toward_deg * DEG), c * math.sin(current_toward_deg
                                                                        * DEG), 0.0]])
    return Env(wind=wind, n=n,
               tws_scale=np.ones(n) if tws_scale is None else np.asarray(tws_scale, float),
               twd_offset_rad=np.zeros(n) if twd_offset_rad is None
               else np.asarray(twd_offset_rad, float),
               current_ned_ms=np.repeat(cur, n, axis=0))


# ---------------------------------------------------------------------------- steady states
@dataclass
class SteadyInfo:
    """Where an initial steady state came from and how it compares with the VPP."""

    source: str  # "vpp+refined", "vpp", "sim"
    twa_rad: NDArray
    speed_ms: NDArray  # the state's speed through the water
    vpp_speed_ms: NDArray  # NaN without VPP
    vpp_heel_rad: NDArray
    heel_rad: NDArray
    rudder_rad: NDArray
    converged: NDArray
    notes: list[str] = field(default_factory=list)


_VPP_CACHE: dict[Any, Any] = {}


def vpp_forces(boat: Boat, sea: str = "orc") -> Any:
    """The VPP's force wrapper for ``boat`` in sea state ``sea`` (built once per boat, sea
    and process), or None. The sea reaches the force model here, through
    ``build_hydro(sea=...)``; the simulator's own forces have no added resistance in waves,
    so the sea changes the VPP steady states, trim tables and beat angles only."""
    key = (boat, sea)
    if key not in _VPP_CACHE:
        try:
            from yachtsim.vpp.model import BoatForces

            _VPP_CACHE[key] = BoatForces(boat, sea=sea)
        except ImportError:
            _VPP_CACHE[key] = None
    return _VPP_CACHE[key]


def _vpp_steady_one(boat: Boat, tws_ms: float, twa: float, sail_set: Any,
                    sea: str = "orc") -> Any:
    key = ("steady", boat, round(tws_ms, 9), round(twa, 9), sail_set, sea)
    if key not in _VPP_CACHE:
        bf = vpp_forces(boat, sea)
        res = None
        if bf is not None:
            try:
                from yachtsim.vpp.grids import steady_state as vpp_steady

                res = vpp_steady(bf, tws_ms, twa, mode="balanced", sail_set=sail_set)
            except (ImportError, UserError, ValueError):
                res = None
        _VPP_CACHE[key] = res
    return _VPP_CACHE[key]


@dataclass
class _VppBatch:
    converged: NDArray
    u_ms: NDArray
    v_ms: NDArray
    phi_rad: NDArray
    rudder_rad: NDArray
    flat: NDArray
    reef: NDArray
    crew: NDArray
    sail_set: NDArray
    speed_ms: NDArray
    heel_rad: NDArray
    awa_rad: NDArray


def _vpp_steady(boat: Boat, tws_ms: float, twa: NDArray, sail_set: Any,
                sea: str = "orc") -> _VppBatch | None:
    """VPP ``balanced`` steady states for each (unique) TWA of ``twa``."""
    twa = np.atleast_1d(np.asarray(twa, float))
    key = np.round(twa, 9)
    if np.unique(key).size > 8:  # an ensemble with spread TWAs: VPP guesses on a 2-deg grid
        key = np.round(twa / (2 * DEG)) * (2 * DEG)  # (the simulator's Newton solve refines)
    uniq, inv = np.unique(key, return_inverse=True)
    sols = [_vpp_steady_one(boat, tws_ms, float(a), sail_set, sea) for a in uniq]
    if any(s is None for s in sols):
        return None
    names = ("converged", "u_ms", "v_ms", "phi_rad", "rudder_rad", "flat", "reef", "crew",
             "sail_set", "speed_ms", "heel_rad", "awa_rad")
    cols = {k: np.array([getattr(s, k) for s in sols])[inv] for k in names}
    return _VppBatch(**cols)


def beat_angle(boat: Boat, tws_ms: float, downwind: bool = False,
               sail_set: int | None = None, sea: str = "orc") -> float:
    """Optimum VMG TWA (rad, positive, from the HEADING) of the model the simulator
    integrates: the VPP's ``balanced`` optimum (VMG along the water track, leeway counted) of
    ``sail_set`` (None: the best set) in sea state ``sea``; 42/150 deg without a VPP. The
    optimum's own steady state is kept for both tacks, so a scenario started at "beat" starts
    from it (a fixed-TWA solve of the same point may not converge when pinched)."""
    key = ("beat", boat, round(tws_ms, 9), downwind, sail_set, sea)
    if key not in _VPP_CACHE:
        ang = (150.0 if downwind else 42.0) * DEG
        bf = vpp_forces(boat, sea)
        if bf is not None:
            try:
                from yachtsim.vpp.grids import BEAT_START_DEG, RUN_START_DEG
                from yachtsim.vpp.grids import steady_state as vpp_steady

                start = (RUN_START_DEG if downwind else BEAT_START_DEG) * DEG
                ss = vpp_steady(bf, tws_ms, start, mode="balanced", sail_set=sail_set,
                                objective="vmg_down" if downwind else "vmg_up")
                if not (ss.converged and math.isfinite(ss.twa_rad)):
                    ang = _best_vmg_on_grid(bf, tws_ms, downwind, sail_set, ang)
                elif math.isfinite(ss.twa_rad):
                    ang = abs(ss.twa_rad)
                    for sg in (1.0, -1.0):
                        m = replace(ss, twa_rad=sg * ang, v_ms=sg * ss.v_ms,
                                    phi_rad=sg * ss.phi_rad, rudder_rad=sg * ss.rudder_rad,
                                    awa_rad=sg * abs(ss.awa_rad))
                        for sset in {sail_set, ss.sail_set}:
                            _VPP_CACHE[("steady", boat, round(tws_ms, 9), round(sg * ang, 9),
                                        sset, sea)] = m
            except (ImportError, KeyError, ValueError, IndexError, AttributeError, UserError):
                pass
        _VPP_CACHE[key] = ang
    return _VPP_CACHE[key]


def _best_vmg_on_grid(bf: Any, tws_ms: float, downwind: bool, sail_set: int | None,
                      default: float) -> float:
    """When the VPP's VMG optimisation does not converge (strong wind: the balanced optimum
    can need more rudder than the blade gives before it stalls), the best VMG among the
    fixed-TWA balanced solutions on a 2.5-deg grid (leeway counted)."""
    from yachtsim.vpp.grids import solve_points
    from yachtsim.vpp.optimise import OBJ_SPEED

    grid = np.arange(130.0, 180.1, 2.5) if downwind else np.arange(30.0, 60.1, 2.5)
    r = solve_points(bf, np.full(grid.size, tws_ms), grid * DEG,
                     np.full(grid.size, OBJ_SPEED), mode="balanced",
                     sail_sets=None if sail_set is None else [int(sail_set)])
    v = r.at_best("speed_ms")
    lee = r.at_best("leeway_rad")
    vmg = v * np.cos(grid * DEG + lee) * (-1.0 if downwind else 1.0)
    vmg = np.where(r.best >= 0, vmg, -np.inf)
    if not np.isfinite(vmg).any():
        return default
    return float(grid[int(np.argmax(vmg))] * DEG)


def steady_state(dyn: Dynamics, env: Env, twa_rad, *, sail_set: Any = 0, refine: bool = True,
                 heading_rad=None, trim: dict[str, float] | None = None
                 ) -> tuple[BoatState, SteadyInfo]:
    """Steady sailing at ``twa_rad`` (signed; broadcast to the ensemble): the VPP ``balanced``
    solution, refined (``refine``) to the simulator's own equilibrium (:mod:`sim.steady`)."""
    n = env.n
    twa = np.broadcast_to(np.asarray(twa_rad, float), (n,)).copy()
    tws, twd = env.wind_at(0.0)
    psi = np.mod(twd - twa, 2 * np.pi) if heading_rad is None else \
        np.broadcast_to(np.asarray(heading_rad, float), (n,)).copy()
    side = np.where(twa >= 0, 1.0, -1.0)
    notes: list[str] = []
    vs = _vpp_steady(dyn.boat, float(tws[0]), twa, sail_set, _sea(dyn)) \
        if dyn.aero_model is not None and float(tws[0]) > 0.1 else None
    nan = np.full(n, np.nan)
    if vs is not None:
        conv_v = np.broadcast_to(np.asarray(vs.converged, bool), (n,))
        u = np.broadcast_to(np.asarray(vs.u_ms, float), (n,)).copy()
        phi = np.broadcast_to(np.asarray(vs.phi_rad, float), (n,)).copy()
        # the VPP's v is the horizontal sway velocity: body v = cos(phi) v_h (level trim)
        v = np.cos(phi) * np.broadcast_to(np.asarray(vs.v_ms, float), (n,))
        rud = np.broadcast_to(np.asarray(vs.rudder_rad, float), (n,)).copy()
        flat = np.broadcast_to(np.asarray(vs.flat, float), (n,)).copy()
        reef = np.broadcast_to(np.asarray(vs.reef, float), (n,)).copy()
        crew = np.broadcast_to(np.asarray(vs.crew, float), (n,)).copy()
        sset = np.broadcast_to(np.asarray(vs.sail_set, int), (n,)).copy()
        vpp_speed = np.broadcast_to(np.asarray(vs.speed_ms, float), (n,)).copy()
        vpp_heel = np.broadcast_to(np.asarray(vs.heel_rad, float), (n,)).copy()
        bad = ~conv_v | ~np.isfinite(u)
        if bad.any():
            notes.append(f"VPP did not converge for {int(bad.sum())} member(s); simulator guess")
        source = "vpp"
    else:
        bad = np.ones(n, dtype=bool)
        u = v = phi = rud = flat = reef = crew = None
        sset = np.broadcast_to(np.asarray(sail_set if isinstance(sail_set, int) else 0), (n,))
        vpp_speed, vpp_heel = nan.copy(), nan.copy()
        source = "sim"
        notes.append("no VPP solution available: the simulator's own equilibrium is used")
    # guesses where the VPP gave nothing
    lwl = dyn.hp.lwl_m
    g_u = 0.28 * math.sqrt(9.81 * lwl) * np.ones(n)
    if u is None:
        u, v, phi, rud = g_u, -side * 0.05 * g_u, -side * 15 * DEG, side * 2 * DEG
        flat, reef, crew = np.ones(n), np.ones(n), np.ones(n)
    u = np.where(bad, g_u, u)
    v = np.where(bad, -side * 0.05 * g_u, v)
    phi = np.where(bad, -side * 15 * DEG, phi)
    rud = np.where(bad, side * 2 * DEG, np.nan_to_num(rud))
    trim = trim or {}
    flat = np.where(bad, 1.0, flat) if "flat" not in trim else np.full(n, trim["flat"])
    reef = np.where(bad, 1.0, reef) if "reef" not in trim else np.full(n, trim["reef"])
    crew = np.where(bad, 1.0, crew) if "crew" not in trim else np.full(n, trim["crew"])
    act = {"rudder": rud, "tab": np.full(n, trim.get("tab", 0.0)), "flat": flat, "reef": reef,
           "crew": crew * side, "sheet": np.ones(n), "cant": np.zeros(n),
           "sail_set": np.asarray(sset, int)}
    z0 = np.stack([u, v, np.full(n, dyn.restoring.down0_m), phi, np.zeros(n), rud], axis=1)
    conv = ~bad
    if refine or bad.any():
        res = solve_steady(dyn, env, psi, act, z0)
        z = np.where((refine | bad)[:, None] if np.ndim(refine) else
                     (np.full(n, refine) | bad)[:, None], res.x, z0)
        conv = res.converged | (~bad & ~refine)
        if refine and vs is not None:
            source = "vpp+refined"
        if not res.converged.all():
            notes.append(f"steady state: {int((~res.converged).sum())} member(s) did not "
                         "converge")
    else:
        z = z0
    act["rudder"] = z[:, 5]
    st = BoatState.from_nav(heading_rad=psi, heel_rad=z[:, 3], down_m=z[:, 2],
                            pitch_rad=z[:, 4], n=n)
    st.nu[:, 0] = z[:, 0]
    st.nu[:, 1] = z[:, 1]
    st.nu[:, 2] = level_w(z[:, 0], z[:, 1], z[:, 3], z[:, 4])
    st.act = act
    hspeed = np.hypot(z[:, 0], z[:, 1] / np.cos(z[:, 3]))  # horizontal (small pitch)
    info = SteadyInfo(source=source, twa_rad=twa, speed_ms=hspeed,
                      vpp_speed_ms=vpp_speed, vpp_heel_rad=vpp_heel, heel_rad=z[:, 3],
                      rudder_rad=z[:, 5], converged=conv, notes=notes)
    return st, info


def _sea(dyn: Any) -> str:
    """The sea state of a built simulator: its hydro model's (``build_hydro(sea=...)``)."""
    return str(getattr(getattr(dyn, "hydro_model", None), "sea", "orc"))


TRIM_TWS_KN = (4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0, 25.0, 30.0)
TRIM_TWA_DEG = tuple(float(a) for a in range(30, 181, 10))


def _trim_rows(boat: Boat, tws_list: list[float], sail_set: int, sea: str = "orc"
               ) -> dict[float, Any]:
    """Balanced-mode optimum trim rows of one sail set at each TWS (m/s), one batched solve
    for the rows not yet cached: the optimum beat (upwind sets) and the TWA grid."""
    from yachtsim.vpp.grids import solve_points
    from yachtsim.vpp.model import KIND_UPWIND
    from yachtsim.vpp.optimise import OBJ_SPEED, OBJ_VMG_UP

    bf = vpp_forces(boat, sea)
    out: dict[float, Any] = {}
    todo = []
    for t in tws_list:
        key = ("trimrow", boat, round(t, 9), sail_set, sea)
        if key in _VPP_CACHE:
            out[t] = _VPP_CACHE[key]
        else:
            todo.append(t)
    if not todo or bf is None:
        return out
    upwind = bf.kinds[sail_set] == KIND_UPWIND
    grid = np.asarray(TRIM_TWA_DEG) * DEG
    per_row = grid.size + (1 if upwind else 0)
    tws = np.repeat(np.asarray(todo, float), per_row)
    twa = np.tile(np.concatenate([[42.0 * DEG], grid]) if upwind else grid, len(todo))
    kind = np.tile(np.concatenate([[OBJ_VMG_UP], np.full(grid.size, OBJ_SPEED)]) if upwind
                   else np.full(grid.size, OBJ_SPEED), len(todo))
    try:
        r = solve_points(bf, tws, twa, kind, mode="balanced", sail_sets=[sail_set])
    except (KeyError, ValueError, UserError):
        return out
    ok = r.best >= 0
    g = {k: np.where(ok, r.per_set[k][:, 0], np.nan).reshape(len(todo), per_row)
         for k in ("twa_rad", "awa_rad", "flat", "reef", "crew")}
    for i, t in enumerate(todo):
        twa_i = g["twa_rad"][i]
        if upwind and np.isfinite(twa_i[0]):  # closer to the wind than the beat: held
            use = np.concatenate([[True], twa_i[1:] > twa_i[0] + 2.0 * DEG])
        else:
            use = np.ones(per_row, bool)
        row = trim_row_from_points(np.where(use, g["awa_rad"][i], np.nan), g["flat"][i],
                                   g["reef"][i], g["crew"][i])
        _VPP_CACHE[("trimrow", boat, round(t, 9), sail_set, sea)] = row
        out[t] = row
    return out


def trim_table_for(boat: Boat, tws_ms: float, sea: str = "orc", sail_set: int = 0
                   ) -> TrimTable:
    """Auto-trim table of ``sail_set`` (:mod:`sim.autotrim`): the VPP's balanced optimum FLAT
    / REEF / crew against AWA on rows of TWS (``TRIM_TWS_KN`` and the scenario's ``tws_ms``),
    the default full-power table without a VPP."""
    bf = vpp_forces(boat, sea)
    if bf is None or not 0 <= sail_set < len(bf.sail_sets):
        return default_table()
    tws_list = sorted({round(k * KNOT, 9) for k in TRIM_TWS_KN} | {round(float(tws_ms), 9)})
    rows = _trim_rows(boat, tws_list, sail_set, sea)
    return trim_table_from_rows(list(rows), list(rows.values()), "vpp balanced",
                                tws_ref_ms=float(tws_ms))


# ---------------------------------------------------------------------------- scenarios
@dataclass
class ScenarioSetup:
    scenario: Scenario
    boat: Boat
    dyn: Dynamics
    sim: Simulation
    info: SteadyInfo | None
    polar_speed_ms: NDArray
    twa0_rad: NDArray
    manoeuvre_t_s: NDArray  # first event time per member (NaN: none)


def _rudder_table_from_log(path: str, scn: Scenario) -> list[list[float]]:
    """[[t_s, rudder_deg], ...] from a prescribed-rudder log: one of our MCAP run logs, or a
    CSV with the columns t_s and rudder_deg. Every problem is one line naming the file."""
    import math
    from pathlib import Path

    from yachtsim.forces.files import check_user_input, read_user_text
    from yachtsim.logs.errors import LogFormatError

    p = Path(path)
    if not p.is_absolute():
        p = scn.path.parent / p
    where = f"{scn.path}: prescribed.log = {path!r}"
    try:
        check_user_input(p, "prescribed rudder log", ".mcap or .csv")
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None
    if p.suffix.lower() == ".mcap":
        from yachtsim.logs.mcap_reader import read_track

        try:
            tracks = read_track(p)
        except LogFormatError as exc:
            raise UserError(f"{where}: {exc}") from None
        tr = next(iter(tracks.values()))
        key = "controls.rudder_deg" if "controls.rudder_deg" in tr else "rudder_deg"
        tkey = "controls.t_s" if key.startswith("controls.") and "controls.t_s" in tr else "t_s"
        if key not in tr or tkey not in tr:
            raise UserError(f"{where}: no rudder_deg channel")
        rows = [[float(a), float(b)] for a, b in zip(tr[tkey], tr[key], strict=False)]
    else:
        import csv

        text = read_user_text(p, "prescribed rudder log", ".mcap or .csv",
                              max_bytes=64 << 20)  # an hour at 100 Hz is about 10 MB
        table = list(csv.DictReader(text.splitlines()))
        if not table or "t_s" not in table[0] or "rudder_deg" not in table[0]:
            raise UserError(f"{where}: a CSV needs the columns t_s and rudder_deg")
        rows = []
        for i, r in enumerate(table):
            try:
                rows.append([float(r["t_s"]), float(r["rudder_deg"])])
            except (TypeError, ValueError):
                raise UserError(f"{where}: line {i + 2}: t_s and rudder_deg must be numbers, "
                                f"got {r.get('t_s')!r}, {r.get('rudder_deg')!r}") from None
    if not rows:
        raise UserError(f"{where}: no rudder samples")
    for i, (t, a) in enumerate(rows):
        if not (math.isfinite(t) and math.isfinite(a)) or abs(a) > 90.0:
            raise UserError(f"{where}: sample {i + 1} (t_s = {t!r}, rudder_deg = {a!r}): "
                            "times and angles must be finite numbers, angles within "
                            "-90..90 deg")
    ts = [r[0] for r in rows]
    if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise UserError(f"{where}: the times (t_s) must increase")
    return rows


def setup_scenario(scn: Scenario | str, *, dt_s: float | None = None,
                   controller: str | None = None, n: int | None = None,
                   ensemble: bool = True, boat: Boat | None = None,
                   sea: str | None = None) -> ScenarioSetup:
    """Build boat, dynamics, environment, initial state and controllers from a scenario
    (``boat``: an already built boat instead of the scenario's boat file, as a sweep does;
    ``sea`` ("orc" | "flat") overrides the scenario's ``sea`` key)."""
    if not isinstance(scn, Scenario):
        scn = load_scenario(scn)
    if (controller or scn.controller) == "prescribed":
        pr = scn.section("prescribed")
        if "rudder_deg" not in pr and "log" not in pr:
            raise UserError(f"{scn.path}: prescribed is missing: controller 'prescribed' needs "
                            "[prescribed] rudder_deg = [[t_s, deg], ...] or log = FILE "
                            "(this scenario has none; use --controller autopilot)")
    presc_table = None  # a prescribed log is read (and refused) before any solving
    if (controller or scn.controller) == "prescribed" and not pr.get("rudder_deg"):
        presc_table = _rudder_table_from_log(pr["log"], scn)
    boat = load_boat(scn.boat_path) if boat is None else boat
    dsec = scn.section("dynamics")
    opts = DynOptions(munk=bool(dsec.get("munk", False)),
                      heave_pitch=bool(dsec.get("heave_pitch", True)),
                      flog_cd=float(dsec.get("flog_cd", DynOptions.flog_cd)))
    bf = vpp_forces(boat, sea or scn.sea)
    dyn = build_dynamics(boat, opts, aero=bf.aero if bf is not None else "build",
                         hydro=bf.hydro if bf is not None else "build")
    dt = float(dt_s if dt_s is not None else scn.dt_s)
    ens = scn.section("ensemble") if ensemble else {}
    members = int(n if n is not None else ens.get("members", 1)) or 1
    rng = np.random.default_rng(int(ens.get("seed", scn.seed)))
    tws_scale = np.ones(members)
    twd_off = np.zeros(members)
    twa_off = np.zeros(members)
    t_off = np.zeros(members)
    turn_rate = None
    if members > 1:
        if ens.get("tws_sd_pct"):
            tws_scale = 1.0 + rng.standard_normal(members) * float(ens["tws_sd_pct"]) / 100
        if ens.get("twd_sd_deg"):
            twd_off = rng.standard_normal(members) * float(ens["twd_sd_deg"]) * DEG
        if ens.get("twa_sd_deg"):
            twa_off = rng.standard_normal(members) * float(ens["twa_sd_deg"]) * DEG
        if ens.get("time_spread_s"):
            lo, hi = ens["time_spread_s"]
            t_off = rng.uniform(lo, hi, members)
        if ens.get("turn_rate_deg_s"):
            lo, hi = ens["turn_rate_deg_s"]
            turn_rate = rng.uniform(lo, hi, members) * DEG
    member_gains: dict[str, NDArray] = {}  # autopilot gains and rudder rate per member
    if members > 1:
        for key in ("kp", "ki", "kd", "rudder_rate_deg_s"):
            if ens.get(key):
                lo, hi = ens[key]
                member_gains[key] = rng.uniform(lo, hi, members)
    wsec = scn.section("wind")
    wind = wind_from_section(wsec, scn.seed, scn.duration_s)
    csec = scn.section("current")
    env = make_env(wind, members, float(csec.get("speed_kn", 0.0)),
                   float(csec.get("toward_deg", 0.0)), tws_scale, twd_off)
    ini = scn.section("initial")
    mode = ini.get("mode", "steady")
    tsec = scn.section("trim")
    trim_fixed = {k: float(tsec[k]) for k in ("flat", "reef", "crew") if k in tsec}
    if "tab_deg" in tsec:
        trim_fixed["tab"] = float(tsec["tab_deg"]) * DEG
    sail = ini.get("sail_set", 0)
    am = dyn.aero_model
    if isinstance(sail, str):
        if sail == "none":
            sail_idx = -1
        else:
            sets = tuple(getattr(am, "sail_sets", ()))
            if am is not None and sail not in sets:
                raise UserError(f"{scn.path}: initial.sail_set = {sail!r}: allowed: "
                                + ", ".join(repr(s) for s in sets + ("none",)))
            sail_idx = sets.index(sail) if sail in sets else 0
    else:
        sets = tuple(getattr(am, "sail_sets", ()))
        if isinstance(sail, bool) or float(sail) != int(sail) or \
                (am is not None and not 0 <= int(sail) < len(sets)):
            names = ", ".join(f"{i} ({s})" for i, s in enumerate(sets))
            raise UserError(f"{scn.path}: initial.sail_set = {sail!r}: allowed: {names}, or "
                            "a sail-set name, or 'none'")
        sail_idx = int(sail)
    tws0 = float(wind.at(0.0)[0])
    twa_spec = ini.get("twa_deg", "beat")
    if isinstance(twa_spec, str) and (mode != "steady" and "heading_deg" in ini
                                      or tws0 < 0.1):
        twa_spec = 0.0 if "heading_deg" in ini else 45.0
    if isinstance(twa_spec, str):
        sgn = -1.0 if twa_spec.startswith("-") else 1.0
        twa_mag = beat_angle(boat, tws0, downwind=twa_spec.endswith("run"),
                             sail_set=max(sail_idx, 0), sea=_sea(dyn))
        twa0 = sgn * twa_mag
    else:
        twa0 = float(twa_spec) * DEG
    twa0 = twa0 + twa_off
    info = None
    twd0 = env.wind_at(0.0)[1]
    if mode == "steady":
        st, info = steady_state(dyn, env, twa0, sail_set=max(sail_idx, 0),
                                refine=bool(ini.get("refine", True)), trim=trim_fixed or None)
        polar = info.speed_ms
        if sail_idx < 0:
            st.act["sail_set"][:] = -1
        st.eta[:, 0] += float(ini.get("north_m", 0.0))  # where the file puts the boat
        st.eta[:, 1] += float(ini.get("east_m", 0.0))
    else:
        heading = ini.get("heading_deg")
        psi = np.mod(twd0 - twa0, 2 * np.pi) if heading is None else \
            np.full(members, float(heading) * DEG)
        twa0 = np.asarray(np.broadcast_to(wrap_angle(twd0 - psi), (members,)))
        side = np.where(twa0 >= 0, 1.0, -1.0)
        spd = float(ini.get("speed_kn", 0.0)) * KNOT if mode == "explicit" else 0.0
        st = BoatState.from_nav(
            speed_ms=spd, heading_rad=psi, heel_rad=float(ini.get("heel_deg", 0.0)) * DEG,
            drift_rad=float(ini.get("drift_deg", 0.0)) * DEG,
            yaw_rate_rad_s=float(ini.get("yaw_rate_deg_s", 0.0)) * DEG,
            rudder_rad=float(ini.get("rudder_deg", 0.0)) * DEG,
            flat=float(ini.get("flat", trim_fixed.get("flat", 1.0))),
            reef=float(ini.get("reef", trim_fixed.get("reef", 1.0))),
            crew=side * float(ini.get("crew", trim_fixed.get("crew", 0.0))),
            sheet=float(ini.get("sheet", 1.0)), tab_rad=float(ini.get("tab_deg", 0.0)) * DEG,
            north_m=float(ini.get("north_m", 0.0)), east_m=float(ini.get("east_m", 0.0)),
            sail_set=sail_idx, n=members)
        if env.has_current:  # the given speed is through the water: add the current
            from yachtsim.forces.wind import rotation_body_to_ned

            rot = rotation_body_to_ned(st.eta[:, 3:6])
            st.nu[:, 0:3] += np.einsum("nji,nj->ni", rot, env.current_ned_ms)
        polar = np.full(members, spd)
        if (mode == "rest" or spd == 0.0) and tws0 > 0.1:
            try:
                _, pinfo = steady_state(dyn, env, twa0, sail_set=max(sail_idx, 0))
                polar = pinfo.speed_ms
            except (UserError, ValueError, np.linalg.LinAlgError):
                polar = np.full(members, np.nan)
    # controller
    asec = scn.section("autopilot")
    gains = AutopilotGains(kp=member_gains.get("kp", float(asec.get("kp", AutopilotGains.kp))),
                           ki=member_gains.get("ki", float(asec.get("ki", AutopilotGains.ki))),
                           kd=member_gains.get("kd", float(asec.get("kd", AutopilotGains.kd))),
                           turn_rate_deg_s=float(asec.get("turn_rate_deg_s", 10.0)),
                           turn_accel_deg_s2=float(asec.get("turn_accel_deg_s2", 6.0)),
                           u_ref_ms=float(np.nanmean(polar)) if np.any(np.isfinite(polar))
                           and np.nanmean(polar) > 0.5 else 3.0,
                           max_rudder_rad=min(30.0 * DEG, (boat.rudder.max_angle_deg if
                                                           boat.rudder else 35.0) * DEG))
    ctl = controller or scn.controller
    acts = scn.section("actuators")
    over: dict[str, dict[str, float]] = {}
    for key, val in acts.items():
        name, _, prop = key.partition("_")
        prop = "rate" if prop == "rate" else "lag_s"
        v = float(val) * (DEG if name in ("rudder", "tab") and prop == "rate" else 1.0)
        over.setdefault(name, {})[prop] = v
    if "rudder_rate_deg_s" in member_gains:
        over.setdefault("rudder", {})["rate"] = member_gains["rudder_rate_deg_s"] * DEG
    auto = bool(tsec.get("auto", True))
    table = trim_table_for(boat, tws0, _sea(dyn), sail_set=max(sail_idx, 0)) \
        if auto and am is not None and tws0 > 0.1 else (default_table() if auto else None)
    if table is not None and mode == "steady" and table.source != "default":
        tmp = Simulation(dyn, st.select(slice(0, 1)), make_env(wind, 1), dt_s=dt,
                         autotrim=False, controller="none")
        awa0 = float(tmp._quick_obs()["awa"][0])
        crew_w = float(st.act["crew"][0]) * (1.0 if awa0 >= 0 else -1.0)
        table = table.with_point(tws0, awa0, float(st.act["flat"][0]),
                                 float(st.act["reef"][0]), crew_w)
    events: list[Event] = []
    for m in scn.manoeuvres:
        params = {k: v for k, v in m.items() if k not in ("type", "t_s")}
        events.append(Event(type=m["type"], t_s=float(m["t_s"]) + t_off, params=params))
    if ctl == "prescribed":
        pr = scn.section("prescribed")
        tab = pr.get("rudder_deg") or presc_table or _rudder_table_from_log(pr["log"], scn)
        events = [e for e in events if e.type not in ("tack", "gybe", "bear_away", "luff_up",
                                                      "course", "heading", "head_to_wind",
                                                      "zigzag", "rudder", "rudder_table",
                                                      "autopilot")] + \
            [Event(type="rudder_table", t_s=float(pr.get("start_s", 0.0)) + t_off * 0,
                   params={"table": tab})]
        # head-to-wind sheet release still follows the TWA schedule of the autopilot version
        for m in scn.manoeuvres:
            if m["type"] == "head_to_wind":
                events.append(Event(type="release_sheets", t_s=float(m["t_s"]) + t_off + 4.0))
    rate_hz = float(scn.section("outputs").get("rate_hz", 10.0))
    sim = Simulation(dyn, st, env, dt_s=dt, gains=gains,
                     autopilot_mode=asec.get("mode", "twa"),
                     controller="none" if ctl == "none" else "autopilot",
                     autotrim=table, events=events, trim=trim_fixed or None,
                     actuator_overrides=over,
                     record_every=min(log_every(rate_hz, dt), max(1, int(round(0.1 / dt)))),
                     name=scn.name)
    if turn_rate is not None:
        sim.autopilot.turn_rate = turn_rate
    if "twa_deg" in asec or "heading_deg" in asec:
        sim.events.insert(0, Event(type="autopilot", t_s=np.zeros(members),
                                   params={k: asec[k] for k in ("twa_deg", "heading_deg")
                                           if k in asec}))
    t_m = np.full(members, np.nan)
    if events:
        t_m = np.min(np.stack([e.t_s for e in events]), axis=0)
    return ScenarioSetup(scenario=scn, boat=boat, dyn=dyn, sim=sim, info=info,
                         polar_speed_ms=np.asarray(polar, float),
                         twa0_rad=np.broadcast_to(np.asarray(twa0, float), (members,)).copy(),
                         manoeuvre_t_s=t_m)


def _from_scenario(cls, path, dt_s: float | None = None, controller: str | None = None,
                   n: int | None = None, sea: str | None = None) -> Simulation:
    return setup_scenario(path, dt_s=dt_s, controller=controller, n=n, sea=sea).sim


def _from_parts(cls, boat: Boat | str, state: BoatState, wind: WindField | Env | float,
                controller: str = "autopilot-twa", target_deg: float | None = None,
                autotrim: bool = True, dt_s: float = 0.02, current_kn: float = 0.0,
                current_toward_deg: float = 0.0, gains: AutopilotGains | None = None,
                sea: str = "orc") -> Simulation:
    if not isinstance(boat, Boat):
        boat = load_boat(boat)
    bf = vpp_forces(boat, sea)
    dyn = build_dynamics(boat, aero=bf.aero if bf is not None else "build",
                         hydro=bf.hydro if bf is not None else "build")
    if isinstance(wind, Env):
        env = wind
    else:
        wf = wind if isinstance(wind, WindField) else WindField(tws_ms=float(wind))
        env = make_env(wf, state.n, current_kn, current_toward_deg)
    mode = "heading" if controller == "autopilot-heading" else "twa"
    table = None
    if autotrim:
        tws0 = float(env.wind_at(0.0)[0][0])
        sset = int(state.act["sail_set"][0]) if "sail_set" in state.act else 0
        table = trim_table_for(boat, tws0, _sea(dyn), sail_set=max(sset, 0)) \
            if dyn.aero_model is not None else default_table()
    sim = cls(dyn, state, env, dt_s=dt_s, gains=gains, autopilot_mode=mode,
              controller="none" if controller == "none" else "autopilot", autotrim=table)
    if target_deg is not None:
        key = "heading_deg" if mode == "heading" else "twa_deg"
        sim.events.append(Event(type="autopilot", t_s=np.zeros(state.n),
                                params={key: target_deg}))
    return sim


Simulation.from_scenario = classmethod(_from_scenario)  # type: ignore[attr-defined]
Simulation.from_parts = classmethod(_from_parts)  # type: ignore[attr-defined]


def _steady(self, twa_deg: float, refine: bool = True) -> BoatState:
    st, _ = steady_state(self.dyn, self.env, twa_deg * DEG, refine=refine)
    return st


Simulation.steady_state = _steady  # type: ignore[attr-defined]


# ---------------------------------------------------------------------------- running
@dataclass
class ScenarioRun:
    setup: ScenarioSetup
    records: dict[str, NDArray]
    summary: dict[str, Any]
    gates: dict[str, Any]  # name -> per-member bool arrays
    pacing: dict[str, Any]
    gate_values: dict[str, dict[str, Any]] = field(default_factory=dict)
    """name -> {"value", "limit", "passed", "kind"} (:func:`sim.gates.gate_results`)."""


def run_scenario(scn: Scenario | str, *, dt_s: float | None = None,
                 controller: str | None = None, realtime: float | None = None,
                 on_sample=None, progress=None, n: int | None = None) -> ScenarioRun:
    """Run a scenario to its end; ``on_sample(sim)`` is called at every recorded sample."""
    setup = setup_scenario(scn, dt_s=dt_s, controller=controller, n=n)
    return execute(setup, realtime=realtime, on_sample=on_sample, progress=progress)


def log_every(rate_hz: float, dt_s: float) -> int:
    """Steps between two logged samples at ``rate_hz`` ([outputs] rate_hz)."""
    return max(1, int(round(1.0 / (rate_hz * dt_s)))) if rate_hz * dt_s > 1e-12 else 1 << 62


def execute(setup: ScenarioSetup, *, realtime: float | None = None, on_sample=None,
            progress=None) -> ScenarioRun:
    """Step a prepared scenario to its duration, then evaluate gates and the summary."""
    from yachtsim.sim.gates import evaluate_gates, gate_results, summarise
    from yachtsim.sim.realtime import Pacer

    sim = setup.sim
    steps = int(round(setup.scenario.duration_s / sim.dt_s))
    pacer = Pacer(sim.dt_s, realtime) if realtime else None
    sim.record()
    # the log follows [outputs] rate_hz; the summary and gates come from the simulation's own
    # recorder (at least 10 Hz), whatever the log rate
    every = log_every(float(setup.scenario.section("outputs").get("rate_hz", 10.0)), sim.dt_s)
    for i in range(steps):
        if on_sample is not None and i % every == 0:
            on_sample(sim)
        try:
            sim.step()
            ok = bool(np.isfinite(sim.state.nu).all())
        except (OverflowError, FloatingPointError, ValueError):
            ok = False
        if not ok:
            raise UserError(f"{setup.scenario.path}: dt_s = {sim.dt_s:g}: the simulation "
                            f"diverged at t = {sim.t_s:.2f} s; use a smaller step (default "
                            "0.02 s) or check the scenario's boat and manoeuvres")
        if pacer is not None:
            pacer.wait(i + 1)
        if progress is not None and i % 50 == 0:
            progress(i, steps)
    sim.record(False)
    sim.recorder.rows.append(sim.observe_arrays())
    if on_sample is not None:
        on_sample(sim)
    rec = sim.recorder.arrays()
    values = gate_results(setup, rec)
    gates = evaluate_gates(setup, rec, values)
    summary = summarise(setup, rec)
    pacing = pacer.report() if pacer is not None else {"realtime_target": None}
    return ScenarioRun(setup=setup, records=rec, summary=summary, gates=gates, pacing=pacing,
                       gate_values=values)
