"""What a sweep computes for one variant: the figures of its task, as one flat row.

* ``polar``: :func:`yachtsim.vpp.grids.solve_polar` on the sweep's grid; per TWS the beat and
  run angle, VMG, speed, heel and sail, and the speed at every TWA; with the seven standard
  wind speeds also the handicap figures (:func:`yachtsim.vpp.handicap.compute_handicaps`).
* ``certificate``: the ORC certificate grid, every handicap figure, and the certificate text
  (:func:`yachtsim.vpp.exports.certificate_text`) as a file of the variant.
* ``run``: :func:`yachtsim.sim.api.execute` of the variant's scenario (one boat): the run's
  summary, every gate (``gate_<name>``, its measured ``gate_<name>_value``) and ``passed``;
  with a ``[start]`` line in the scenario the start figures (:func:`start_figures`).
* ``manoeuvres``: the simulator's manoeuvre table
  (:func:`yachtsim.sim.manoeuvre_table.manoeuvre_table`) of the variant's boat: per kind and
  TWS (``tack_distance_lost_m@12``) every figure of :data:`MANOEUVRE_FIGURES`.

Column names put the TWS and TWA after an ``@``: ``beat_vmg_kn@12`` is the beat VMG at
12 kn, ``speed_kn@12/52`` the speed at 12 kn and 52 deg. A point that did not converge is
null, never a number. :func:`compute_chunk` is what a worker runs: every variant's failure is
caught and recorded (``status = "error"`` and the message), so one bad variant never stops
the others.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from yachtsim.sim.sweep.variants import Variant

STATUS_OK = "ok"
STATUS_ERROR = "error"


@dataclass
class Outcome:
    """One variant's result: figures (column -> scalar), or the error that stopped it."""

    index: int
    status: str
    error: str | None = None
    figures: dict[str, Any] = field(default_factory=dict)
    files: dict[str, str] = field(default_factory=dict)  # e.g. the certificate text
    warnings: list[str] = field(default_factory=list)  # raised while it ran

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "status": self.status, "error": self.error,
                "figures": self.figures, "files": self.files, "warnings": self.warnings}


def _scalar(v: Any) -> Any:
    """A plain Python scalar (None for NaN / missing); one-element arrays unwrapped."""
    if isinstance(v, np.ndarray):
        if v.size != 1:
            return None
        v = v.reshape(-1)[0]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if v is None or isinstance(v, bool | int | float | str):
        return v
    return None


def _label(x: float) -> str:
    return f"{float(x):g}"


def polar_figures(p: Any) -> dict[str, Any]:
    """Per-TWS beat / run figures and per-(TWS, TWA) speeds of a :class:`Polar`."""
    row: dict[str, Any] = {}
    for i, t in enumerate(p.tws_kn):
        tl = _label(t)
        for name, d, conv, sails in (("beat", p.beat, p.beat_converged, p.beat_sail),
                                     ("run", p.run, p.run_converged, p.run_sail)):
            ok = bool(conv[i])
            for key in ("angle_deg", "vmg_kn", "speed_kn", "heel_deg"):
                row[f"{name}_{key}@{tl}"] = _scalar(d[key][i]) if ok and key in d else None
            row[f"{name}_sail@{tl}"] = sails[i] if ok else None
        for j, a in enumerate(p.twa_deg):
            row[f"speed_kn@{tl}/{_label(a)}"] = (_scalar(p.speed_kn[i, j])
                                                 if p.converged[i, j] else None)
    row["n_not_converged"] = int(p.n_not_converged)
    return row


def handicap_figures(h: dict[str, Any]) -> dict[str, Any]:
    """GPH, CDL, ToD / ToT and the triple numbers of a ``compute_handicaps`` result."""
    row: dict[str, Any] = {"gph_s_per_nm": _scalar(h.get("gph_s_per_nm")),
                           "up12_s_per_nm": _scalar(h.get("up12_s_per_nm")),
                           "cdl_m": _scalar(h.get("cdl_m"))}
    for course, v in h.get("tod_s_per_nm", {}).items():
        row[f"tod_{course}_s_per_nm"] = _scalar(v)
    for course, v in h.get("tot", {}).items():
        row[f"tot_{course}"] = _scalar(v)
    for course, ranges in h.get("triple_number", {}).items():
        for rng, v in ranges.items():
            row[f"triple_{course}_{rng}"] = _scalar(v)
    return row


def _polar_task(v: Variant, options: dict[str, Any], certificate: bool) -> Outcome:
    from yachtsim.vpp.grids import solve_polar
    from yachtsim.vpp.handicap import STANDARD_TWS_KN, compute_handicaps

    if certificate:
        p = solve_polar(v.boat, mode=options.get("mode", "orc"))
    else:
        p = solve_polar(v.boat, options["tws_kn"], options["twa_deg"],
                        mode=options.get("mode", "orc"))
    row: dict[str, Any] = {"boat_name": v.boat.name}
    row.update(polar_figures(p))
    files: dict[str, str] = {}
    if certificate or all(t in set(p.tws_kn.tolist()) for t in STANDARD_TWS_KN):
        h = compute_handicaps(p)
        row.update(handicap_figures(h))
        if certificate:
            from yachtsim.vpp.exports import certificate_text

            files["certificate"] = certificate_text(p, h)
    return Outcome(v.index, STATUS_OK, figures=row, files=files)


_CACHE_LIMIT = 64  # steady states / force models the simulator caches per boat and process


def _run_task(v: Variant, options: dict[str, Any]) -> Outcome:
    from yachtsim.sim import api

    assert v.scenario is not None
    if len(api._VPP_CACHE) > _CACHE_LIMIT:  # a sweep over many boats: keep a worker's
        api._VPP_CACHE.clear()  # memory bounded (each boat's force model is about 0.5 MB)
    setup = api.setup_scenario(v.scenario, dt_s=options.get("dt_s"), n=1, boat=v.boat)
    result = api.execute(setup)
    row: dict[str, Any] = {"boat_name": v.boat.name}
    for k, val in result.summary.items():
        row[k] = _scalar(val)
    gates = {k: bool(np.all(g)) for k, g in result.gates.items()}
    for k, ok in gates.items():
        row[f"gate_{k}"] = ok
    row["passed"] = all(gates.values())
    for k, gv in result.gate_values.items():
        vals = np.asarray(gv.get("value"), dtype=float).reshape(-1)
        if vals.size == 1:
            row[f"gate_{k}_value"] = _scalar(vals[0])
        else:  # two-valued gates (speed recovered: percent and seconds)
            for j, x in enumerate(vals):
                row[f"gate_{k}_value_{j}"] = _scalar(x)
    from yachtsim.sim.live.start import start_line_from_scenario

    line = start_line_from_scenario(v.scenario)
    if line is not None:
        row.update(start_figures(result.records, line))
    return Outcome(v.index, STATUS_OK, figures=row)


def start_figures(rec: dict[str, Any], line: Any) -> dict[str, Any]:
    """The start of a run against the scenario's ``[start]`` line
    (:class:`yachtsim.sim.live.start.StartLine`): the distance to the line at the gun
    (:func:`~yachtsim.sim.live.start.line_status`, positive behind it; interpolated to the gun
    time), the speed at the gun, over the line at the gun and the time of the start (both
    from :class:`~yachtsim.sim.live.start.StartWatch`: a boat over at the gun starts only
    after dipping back), and how late the start was."""
    from yachtsim.forces.constants import DEG
    from yachtsim.sim.live.start import StartWatch, line_status

    def col(key: str) -> np.ndarray:
        a = np.asarray(rec[key], float)
        return a.reshape(a.shape[0], -1)[:, 0]

    t, north, east, vn, ve = (col(k) for k in ("t_s", "north_m", "east_m", "vn_ms", "ve_ms"))
    speed = col("speed_kn")
    twd0 = float(col("twd_deg")[0]) * DEG  # the line is laid for the wind at the start
    gun = line.gun_s
    out: dict[str, Any] = {"to_line_at_gun_m": None, "speed_at_gun_kn": None,
                           "over_at_gun": None, "started_s": None, "start_late_s": None}
    if t[0] <= gun <= t[-1]:
        at = {k: float(np.interp(gun, t, a)) for k, a in
              (("n", north), ("e", east), ("vn", vn), ("ve", ve))}
        out["to_line_at_gun_m"] = line_status(line, gun, at["n"], at["e"], at["vn"], at["ve"],
                                              twd0)["to_line_m"]
        out["speed_at_gun_kn"] = float(np.interp(gun, t, speed))
    watch = StartWatch(line)
    state: dict[str, Any] = {}
    for i in range(t.size):
        d = line_status(line, float(t[i]), float(north[i]), float(east[i]), float(vn[i]),
                        float(ve[i]), twd0)["to_line_m"]
        state = watch.update(float(t[i]), d)
        if state["gun_fired"] and out["over_at_gun"] is None:
            out["over_at_gun"] = bool(state["ocs"])  # judged at the first sample of the gun
    if state.get("started_s") is not None:
        out["started_s"] = float(state["started_s"])
        out["start_late_s"] = float(state["started_s"] - gun)
    return out


def _manoeuvre_task(v: Variant, options: dict[str, Any]) -> Outcome:
    from yachtsim.sim.manoeuvre_table import manoeuvre_table

    recs = manoeuvre_table(v.boat, options["tws_kn"], options["kinds"],
                           dt_s=options["dt_s"], after_s=options["after_s"])
    row: dict[str, Any] = {"boat_name": v.boat.name}
    failed = 0
    for r in recs:
        cell = f"@{_label(r['tws_kn'])}"
        kind = r["kind"]
        row[f"{kind}_sail_set{cell}"] = r.get("sail_set")
        for key in MANOEUVRE_FIGURES:
            row[f"{kind}_{key}{cell}"] = _scalar(r.get(key))
        row[f"{kind}_error{cell}"] = r.get("error")
        failed += "error" in r
    row["n_failed_manoeuvres"] = failed
    return Outcome(v.index, STATUS_OK, figures=row)


MANOEUVRE_FIGURES = ("entry_speed_kn", "entry_twa_deg", "heading_change_s", "min_speed_pct",
                     "distance_lost_m", "distance_lost_boat_lengths", "time_lost_s",
                     "peak_heel_above_steady_deg", "peak_rudder_deg", "overshoot_deg",
                     "settle_s", "final_speed_pct")


def run_variant(task: str, options: dict[str, Any], v: Variant) -> Outcome:
    """The variant's outcome; any failure becomes ``status = "error"`` with its message, and
    the warnings raised on the way go with it (a worker prints nothing)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = _run_variant(task, options, v)
    out.warnings = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    return out


def _run_variant(task: str, options: dict[str, Any], v: Variant) -> Outcome:
    from yachtsim.forces.errors import UserError

    try:
        if task in ("polar", "certificate"):
            return _polar_task(v, options, certificate=task == "certificate")
        if task == "run":
            return _run_task(v, options)
        if task == "manoeuvres":
            return _manoeuvre_task(v, options)
        raise ValueError(f"task {task!r} is not available")
    except UserError as exc:
        return Outcome(v.index, STATUS_ERROR, error=" ".join(exc.problems))
    except Exception as exc:  # noqa: BLE001 - a failing variant must not stop the sweep
        return Outcome(v.index, STATUS_ERROR, error=f"{type(exc).__name__}: {exc}")


def compute_chunk(task: str, options: dict[str, Any], variants: list[Variant]
                  ) -> list[dict[str, Any]]:
    """A chunk of variants, run one after the other (what a Dask task runs)."""
    with np.errstate(all="ignore"):
        return [run_variant(task, options, v).to_json() for v in variants]
