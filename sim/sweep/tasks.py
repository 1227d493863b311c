"""What a sweep computes for one variant: the figures of its task, as one flat row.

* ``polar``: :func:`yachtsim.vpp.grids.solve_polar` on the sweep's grid; per TWS the beat and
  run angle, VMG, speed, heel and sail, and the speed at every TWA; with the seven standard
  wind speeds also the handicap figures (:func:`yachtsim.vpp.handicap.compute_handicaps`).
* ``certificate``: the ORC certificate grid, every handicap figure, and the certificate text
  (:func:`yachtsim.vpp.exports.certificate_text`) as a file of the variant.
* ``run``: :func:`yachtsim.sim.api.execute` of the variant's scenario (one boat): the run's
  summary, every gate and ``passed``; with ``start_line_m`` and ``gun_s`` the start figures
  (distance to the line at the gun, positive behind it; speed at the gun; over the line at
  the gun; when the line was crossed).

Column names put the TWS and TWA after an ``@``: ``beat_vmg_kn@12`` is the beat VMG at
12 kn, ``speed_kn@12/52`` the speed at 12 kn and 52 deg. A point that did not converge is
null, never a number. :func:`compute_chunk` is what a worker runs: every variant's failure is
caught and recorded (``status = "error"`` and the message), so one bad variant never stops
the others.
"""

from __future__ import annotations

import math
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

    def to_json(self) -> dict[str, Any]:
        return {"index": self.index, "status": self.status, "error": self.error,
                "figures": self.figures, "files": self.files}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Outcome:
        return cls(index=int(d["index"]), status=str(d["status"]), error=d.get("error"),
                   figures=dict(d.get("figures") or {}), files=dict(d.get("files") or {}))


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
    for k, gv in (getattr(result, "gate_values", None) or {}).items():
        if isinstance(gv, dict) and "value" in gv:
            row[f"gate_{k}_value"] = _scalar(gv["value"])
    if "start_line_m" in options:
        row.update(start_figures(result.records, options["start_line_m"], options["gun_s"]))
    return Outcome(v.index, STATUS_OK, figures=row)


def start_figures(rec: dict[str, Any], line: list[list[float]], gun_s: float
                  ) -> dict[str, Any]:
    """Distance to the start line at the gun (m, positive behind it), speed at the gun,
    over the line at the gun, and the first time the boat was on the course side."""
    from yachtsim.forces.constants import DEG
    from yachtsim.sim.losses import distance_to_line

    t = np.asarray(rec["t_s"], float).reshape(len(rec["t_s"]), -1)[:, 0]
    north = np.asarray(rec["north_m"], float).reshape(t.size, -1)[:, 0]
    east = np.asarray(rec["east_m"], float).reshape(t.size, -1)[:, 0]
    speed = np.asarray(rec["speed_kn"], float).reshape(t.size, -1)[:, 0]
    twd0 = float(np.asarray(rec["twd_deg"], float).reshape(t.size, -1)[0, 0]) * DEG
    dist = distance_to_line(north, east, line[0], line[1], twd0)
    out: dict[str, Any] = {"to_line_at_gun_m": None, "speed_at_gun_kn": None,
                           "over_at_gun": None}
    if t[0] <= gun_s <= t[-1]:
        d_gun = float(np.interp(gun_s, t, dist))
        out["to_line_at_gun_m"] = d_gun
        out["speed_at_gun_kn"] = float(np.interp(gun_s, t, speed))
        out["over_at_gun"] = d_gun < 0.0
    over = np.flatnonzero(dist <= 0.0)
    if over.size == 0:
        out["line_crossed_s"] = None
    elif over[0] == 0:
        out["line_crossed_s"] = float(t[0])
    else:
        k = int(over[0])
        frac = dist[k - 1] / (dist[k - 1] - dist[k])
        out["line_crossed_s"] = float(t[k - 1] + frac * (t[k] - t[k - 1]))
    return out


def run_variant(task: str, options: dict[str, Any], v: Variant) -> Outcome:
    """The variant's outcome; any failure becomes ``status = "error"`` with its message."""
    from yachtsim.forces.errors import UserError

    try:
        if task in ("polar", "certificate"):
            return _polar_task(v, options, certificate=task == "certificate")
        if task == "run":
            return _run_task(v, options)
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
