"""The polar data type and its JSON form (the contract of ``yachtsim polar --json``).

Layout: every per-point table is a list per TWS of a list per TWA (``speed_kn[i][j]`` is TWS
``tws_kn[i]``, TWA ``twa_deg[j]``); beat / run figures are a list per TWS. A point that did
not converge has ``converged = false`` and ``null`` speed (never a guessed number).
Units are in the key names; internally the arrays are NumPy with NaN for "no value".
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.errors import UserError

Arr = NDArray[np.float64]

FORMAT = "yachtsim-polar"
FORMAT_VERSION = 1

# per-point tables (n_tws, n_twa) of floats
GRID_KEYS = ("speed_kn", "heel_deg", "leeway_deg", "rudder_deg", "flat", "reef", "crew",
             "aws_kn", "awa_deg", "residual_rel", "optimality_gain")
# per-TWS lists for the beat (VMG upwind) and the run (VMG downwind)
VMG_KEYS = ("angle_deg", "vmg_kn", "speed_kn", "heel_deg", "leeway_deg", "rudder_deg", "flat",
            "reef", "crew", "aws_kn", "awa_deg", "residual_rel")


@dataclass
class Polar:
    """A solved (or loaded) polar. Arrays use NaN for missing values."""

    tws_kn: Arr
    twa_deg: Arr
    grid: dict[str, Arr]  # GRID_KEYS -> (n_tws, n_twa)
    converged: NDArray[np.bool_]  # (n_tws, n_twa)
    sail: list[list[str | None]]
    status: list[list[str]]
    iterations: NDArray[np.int64]  # (n_tws, n_twa)
    beat: dict[str, Arr]  # VMG_KEYS -> (n_tws,)
    run: dict[str, Arr]
    beat_converged: NDArray[np.bool_]
    run_converged: NDArray[np.bool_]
    beat_sail: list[str | None]
    run_sail: list[str | None]
    sail_sets: list[str] = field(default_factory=list)
    speed_by_sail_kn: Arr | None = None  # (n_sets, n_tws, n_twa), NaN = not converged
    beat_vmg_by_sail_kn: Arr | None = None  # (n_sets, n_tws)
    run_vmg_by_sail_kn: Arr | None = None
    boat: str = ""
    mode: str = "orc"
    compute_s: float = float("nan")
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def speed_kn(self) -> Arr:
        return self.grid["speed_kn"]

    @property
    def n_not_converged(self) -> int:
        return int((~self.converged).sum() + (~self.beat_converged).sum()
                   + (~self.run_converged).sum())

    # -- JSON --------------------------------------------------------------------------------
    def to_json_dict(self, timings: bool = False) -> dict[str, Any]:
        """The JSON form. ``timings``: include ``compute_s`` (a wall-clock figure; without it
        identical solves give identical bytes)."""
        def grid_list(a: Arr) -> list[list[float | None]]:
            return [[_f(v) for v in row] for row in np.asarray(a)]

        d: dict[str, Any] = {
            "format": FORMAT, "format_version": FORMAT_VERSION, "boat": self.boat,
            "mode": self.mode,
            # orc: the angle between the true wind and the course through the water (ORC 7.1);
            # balanced: the angle to the heading, as the boat's instruments show it
            "twa_reference": "heading" if self.mode == "balanced" else "course",
            "tws_kn": [float(v) for v in self.tws_kn], "twa_deg": [float(v) for v in self.twa_deg],
        }
        sp = np.where(self.converged, self.grid["speed_kn"], np.nan)
        d["speed_kn"] = grid_list(sp)
        for k in GRID_KEYS:
            if k == "speed_kn" or k not in self.grid:
                continue
            d[k] = grid_list(np.where(self.converged, self.grid[k], np.nan))
        d["sail"] = [list(r) for r in self.sail]
        d["converged"] = [[bool(v) for v in row] for row in self.converged]
        d["status"] = [list(r) for r in self.status]
        d["iterations"] = [[int(v) for v in row] for row in self.iterations]
        for name, data, conv, sails in (("beat", self.beat, self.beat_converged, self.beat_sail),
                                        ("run", self.run, self.run_converged, self.run_sail)):
            for k in VMG_KEYS:
                if k in data:
                    d[f"{name}_{k}"] = [_f(v) if c else None for v, c in zip(data[k], conv,
                                                                          strict=True)]
            d[f"{name}_converged"] = [bool(v) for v in conv]
            d[f"{name}_sail"] = list(sails)
        d["sail_sets"] = list(self.sail_sets)
        if self.speed_by_sail_kn is not None:
            d["speed_by_sail_kn"] = {n: grid_list(self.speed_by_sail_kn[i])
                                     for i, n in enumerate(self.sail_sets)}
        if self.beat_vmg_by_sail_kn is not None and self.run_vmg_by_sail_kn is not None:
            d["beat_vmg_by_sail_kn"] = {n: [_f(v) for v in self.beat_vmg_by_sail_kn[i]]
                                        for i, n in enumerate(self.sail_sets)}
            d["run_vmg_by_sail_kn"] = {n: [_f(v) for v in self.run_vmg_by_sail_kn[i]]
                                       for i, n in enumerate(self.sail_sets)}
        d["n_not_converged"] = self.n_not_converged
        if timings:
            d["compute_s"] = _f(self.compute_s)
        d.update({k: v for k, v in self.meta.items() if k not in d})
        return d

    def to_json_text(self) -> str:
        from yachtsim.forces.files import to_json_text

        return to_json_text(self.to_json_dict())

    @classmethod
    def from_json_dict(cls, d: dict[str, Any], source: str = "polar") -> Polar:
        """Read our JSON (only ``tws_kn``, ``twa_deg``, ``speed_kn`` and the beat / run
        figures are required; everything else is optional)."""
        problems: list[str] = []
        for k in ("tws_kn", "twa_deg", "speed_kn", "beat_angle_deg", "beat_vmg_kn",
                  "run_angle_deg", "run_vmg_kn"):
            if k not in d:
                problems.append(f"{source}: {k}: missing (a yachtsim polar JSON needs it)")
        if problems:
            raise UserError(*problems)
        def arr(key: str) -> Arr:
            try:
                return np.array(_nan(d[key]), dtype=float)
            except (TypeError, ValueError) as exc:
                raise UserError(f"{source}: {key}: not a list of numbers ({exc})") from None

        tws = arr("tws_kn")
        twa = arr("twa_deg")
        if tws.ndim != 1 or tws.size == 0 or not np.all(np.isfinite(tws) & (tws > 0)) \
                or np.any(np.diff(tws) <= 0):
            raise UserError(f"{source}: tws_kn = {d['tws_kn']}: expected a list of increasing "
                            "wind speeds > 0 kn")
        if twa.ndim != 1 or twa.size == 0 or not np.all(np.isfinite(twa) & (twa > 0)
                                                        & (twa <= 180)) \
                or np.any(np.diff(twa) <= 0):
            raise UserError(f"{source}: twa_deg = {d['twa_deg']}: expected a list of increasing "
                            "angles in (0, 180] deg")
        nt, na = tws.size, twa.size

        def g(key: str) -> Arr:
            a = arr(key)
            if a.shape != (nt, na):
                raise UserError(f"{source}: {key}: shape {a.shape}, expected a list of "
                                f"{nt} lists (one per TWS) of {na} values (one per TWA)")
            return a

        def v(key: str) -> Arr:
            a = arr(key)
            if a.shape != (nt,):
                raise UserError(f"{source}: {key}: expected a list of {nt} values (one "
                                "per TWS)")
            return a

        grid = {k: g(k) for k in GRID_KEYS if k in d}
        for key in ("speed_kn", "beat_vmg_kn", "run_vmg_kn", "beat_speed_kn", "run_speed_kn"):
            if key in d:
                a = grid[key] if key in grid else v(key)
                bad = a[np.isinf(a) | (a < 0)]
                if bad.size:
                    raise UserError(f"{source}: {key}: {bad[0]:g}: speeds must be finite and "
                                    ">= 0 kn (null for not converged)")
        conv = np.array(d["converged"], dtype=bool) if "converged" in d \
            else np.isfinite(grid["speed_kn"])
        conv &= np.isfinite(grid["speed_kn"])
        beat = {k: v(f"beat_{k}") for k in VMG_KEYS if f"beat_{k}" in d}
        run = {k: v(f"run_{k}") for k in VMG_KEYS if f"run_{k}" in d}
        bc = np.array(d.get("beat_converged", np.isfinite(beat["vmg_kn"])), dtype=bool) \
            & np.isfinite(beat["vmg_kn"]) & np.isfinite(beat["angle_deg"])
        rc = np.array(d.get("run_converged", np.isfinite(run["vmg_kn"])), dtype=bool) \
            & np.isfinite(run["vmg_kn"]) & np.isfinite(run["angle_deg"])
        sail = d.get("sail") or [[None] * na for _ in range(nt)]
        status = d.get("status") or [["converged" if c else "not_converged" for c in row]
                                     for row in conv]
        it = np.array(d.get("iterations", np.zeros((nt, na))), dtype=np.int64)
        meta = {k: d[k] for k in ("handicap_inputs", "vmc", "sea", "rr_method", "particulars")
                if k in d}
        return cls(tws_kn=tws, twa_deg=twa, grid=grid, converged=conv, sail=sail, status=status,
                   iterations=it, beat=beat, run=run, beat_converged=bc, run_converged=rc,
                   beat_sail=d.get("beat_sail") or [None] * nt,
                   run_sail=d.get("run_sail") or [None] * nt,
                   sail_sets=list(d.get("sail_sets", [])), boat=str(d.get("boat", "")),
                   mode=str(d.get("mode", "orc")),
                   compute_s=float(d["compute_s"]) if d.get("compute_s") is not None
                   else float("nan"), meta=meta)

    @classmethod
    def load(cls, path: str | Path) -> Polar:
        from yachtsim.forces.files import read_user_text

        p = Path(path)
        text = read_user_text(p, "polar file", ".json")  # a regular file within its cap
        try:
            d = json.loads(text)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise UserError(f"{p}: not a JSON file: {exc}") from None
        if not isinstance(d, dict):
            raise UserError(f"{p}: not a yachtsim polar (expected a JSON object)")
        if isinstance(d.get("polar"), dict) and "tws_kn" not in d:  # `certificate --json`
            d = d["polar"]
        return cls.from_json_dict(d, str(p))


def _f(v: Any) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _nan(obj: Any) -> Any:
    if obj is None:
        return float("nan")
    if isinstance(obj, list):
        return [_nan(v) for v in obj]
    return obj
