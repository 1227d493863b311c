"""Manoeuvre figures of a track, and the manoeuvre table of a boat (tacks and gybes by TWS).

:func:`manoeuvre_metrics` (:mod:`yachtsim.sim.manoeuvre_metrics`, which states the
definitions) measures one manoeuvre on plain arrays; :func:`manoeuvre_table` runs the
simulator for a boat, a list of wind speeds and manoeuvre kinds and returns one plain record
per run
(``benchmarks/manoeuvres.py`` prints it, ``docs/sim.md`` shows it).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from yachtsim.sim.manoeuvre_metrics import manoeuvre_metrics

__all__ = ["DEFAULT_TWS_KN", "KINDS", "manoeuvre_metrics", "manoeuvre_scenario", "manoeuvre_table"]

KINDS = ("tack", "gybe")
DEFAULT_TWS_KN = (4.0, 8.0, 12.0, 16.0, 20.0, 25.0)


def _sail_set_for(boat: Any, kind: str) -> str | None:
    """Upwind: the first upwind set; a gybe: the first spinnaker set, else the first set."""
    from yachtsim.sim.api import vpp_forces

    bf = vpp_forces(boat)
    if bf is None:
        return None
    want = "upwind" if kind == "tack" else "spinnaker"
    for name, k in zip(bf.sail_sets, bf.kinds, strict=False):
        if k == want:
            return name
    return bf.sail_sets[0]


def manoeuvre_scenario(boat_path: str | Path, kind: str, tws_kn: float, *,
                       t_manoeuvre_s: float = 5.0, after_s: float = 60.0,
                       dt_s: float = 0.05, sail_set: str | None = None,
                       extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """The scenario (as a dict for :func:`sim.scenario.scenario_from_dict`) of one table cell:
    steady at the beat (tack) or run (gybe) angle of the simulated model, the manoeuvre at
    ``t_manoeuvre_s``, ``after_s`` seconds after it."""
    if kind not in KINDS:
        raise ValueError(f"kind {kind!r}: allowed {KINDS}")
    data: dict[str, Any] = {
        "name": f"{kind}-{tws_kn:g}kn", "boat": str(boat_path),
        "duration_s": t_manoeuvre_s + after_s, "dt_s": dt_s, "seed": 1,
        "wind": {"tws_kn": float(tws_kn)},
        "initial": {"mode": "steady", "twa_deg": "beat" if kind == "tack" else "run"},
        "manoeuvres": [{"type": kind, "t_s": t_manoeuvre_s}],
    }
    if sail_set is not None:
        data["initial"]["sail_set"] = sail_set
    for key, val in (extra or {}).items():
        if isinstance(val, dict):
            data.setdefault(key, {}).update(val)
        else:
            data[key] = val
    return data


def manoeuvre_table(boat: Any, tws_kn: Sequence[float] = DEFAULT_TWS_KN,
                    kinds: Sequence[str] = KINDS, *, dt_s: float = 0.05,
                    after_s: float = 60.0, extra: dict[str, Any] | None = None
                    ) -> list[dict[str, Any]]:
    """Simulate every (kind, TWS) of ``boat`` (a ``Boat`` or a boat-file path) and return one
    plain record per run: ``boat``, ``kind``, ``tws_kn``, ``sail_set``, ``loa_m`` and the
    figures of :func:`manoeuvre_metrics` (a run that fails gives ``error``)."""
    from yachtsim.forces.boat import Boat, load_boat
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.api import execute, setup_scenario
    from yachtsim.sim.scenario import scenario_from_dict

    if isinstance(boat, Boat):
        path = Path(boat.source_file)
        b = boat
    else:
        path = Path(boat).resolve()
        b = load_boat(path)
    out: list[dict[str, Any]] = []
    t_m = 5.0
    for kind in kinds:
        sset = _sail_set_for(b, kind)
        for tws in tws_kn:
            rec: dict[str, Any] = {"boat": b.name, "kind": kind, "tws_kn": float(tws),
                                   "sail_set": sset, "loa_m": float(b.hull.loa_m)}
            data = manoeuvre_scenario(path.resolve(), kind, tws, t_manoeuvre_s=t_m,
                                      after_s=after_s, dt_s=dt_s, sail_set=sset, extra=extra)
            try:
                run = execute(setup_scenario(scenario_from_dict(data, path.parent / "m.toml"),
                                             boat=b))
            except UserError as exc:
                rec["error"] = str(exc)
                out.append(rec)
                continue
            r = {k: v[:, 0] for k, v in run.records.items()}
            rec.update(manoeuvre_metrics(
                r["t_s"], r["heading_deg"], r["twa_deg"], r["speed_kn"], r["heel_deg"],
                r["rudder_deg"], r["north_m"], r["east_m"], r["vn_ms"], r["ve_ms"],
                r["twd_deg"], t_m, float(run.setup.dyn.hp.loa_m)))
            rec["entry_heel_deg"] = float(abs(r["heel_deg"][0]))
            rec["entry_rudder_deg"] = float(r["rudder_deg"][0])
            rec["min_speed_kn"] = float(np.min(r["speed_kn"]))
            rec["vpp_speed_kn"] = float(run.summary.get("vpp_speed_kn", np.nan)) \
                if np.ndim(run.summary.get("vpp_speed_kn", np.nan)) == 0 else \
                float(np.asarray(run.summary["vpp_speed_kn"]).reshape(-1)[0])
            out.append(rec)
    return out


__all__ = ["KINDS", "DEFAULT_TWS_KN", "manoeuvre_metrics", "manoeuvre_scenario",
           "manoeuvre_table"]
