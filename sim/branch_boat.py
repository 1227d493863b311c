"""The boat a replay branch sails: a boat file, the default boat, or the default scaled to
the recorded boat's polar.

A what-if is only as good as the boat it simulates. The shipped default (YD-41) is 0.7 to
2.2 kn faster than a club cruiser-racer in the same wind, so without the recorded boat a
branch that keeps the heading already "gains" tens of metres a minute. Three cases:

* ``--boat FILE``: that boat (its own leeway model is also used by the estimator);
* ``--polar FILE`` and no boat file: the default boat with its rig scaled to the polar
  (`scale_rig`: every rig and sail length times f, areas times f^2, heights and heeling arms
  times f; hull, appendages and masses kept), f found by the secant method so that the
  simulator's steady speed at the branch's TWS and TWA (`sim.estimation.leeway.steady_points`,
  full power, crew to windward) matches the polar's within 0.05 kn (f between 0.3 and 2;
  outside that the closest f is used and a note says so);
* neither: the default boat, with a warning that every figure against the recording is
  the default boat's speed, not the recorded one's (the keep-heading baseline still gives
  what-if against what-if of the same boat).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

KN = 1852.0 / 3600.0
F_MIN, F_MAX = 0.3, 2.0


@dataclass
class BranchBoat:
    boat: Any
    name: str
    source: str  # "file", "default", "default scaled to polar"
    path: str
    loa_m: float
    rig_scale: float = 1.0
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"name": self.name, "source": self.source, "file": self.path,
                "loa_m": self.loa_m, "rig_scale": self.rig_scale, "notes": list(self.notes)}

    def describe(self) -> str:
        s = f"{self.name} ({self.source}"
        if self.source == "default scaled to polar":
            s += f", rig x{self.rig_scale:.3f}"
        return s + f", {self.path})"


def default_boat_path() -> Path:
    from yachtsim import scenarios

    return Path(scenarios.__file__).parent / "boats" / "yd41.toml"


def boat_length(boat: Any) -> float:
    hull = getattr(boat, "hull", None)
    for name in ("loa_m", "lwl_m"):
        v = getattr(hull, name, None)
        if v:
            return float(v)
    return 10.0


def _scaled(obj: Any, f: float, skip: tuple[str, ...] = ()) -> Any:
    if obj is None:
        return None
    kw = {}
    for fl in dataclasses.fields(obj):
        if fl.name in skip:
            continue
        v = getattr(obj, fl.name)
        if isinstance(v, float) and fl.name.endswith("_m"):
            kw[fl.name] = v * f
        elif isinstance(v, float) and fl.name.endswith("_m2"):
            kw[fl.name] = v * f * f
    return dataclasses.replace(obj, **kw)


def scale_rig(boat: Any, f: float) -> Any:
    """The boat with every rig and sail length times ``f`` (see the module text)."""
    rig = boat.rig
    if rig is None:
        return boat
    keep = ("bas_m", "hbi_m", "mdt1_m", "mdl1_m", "mdt2_m", "mdl2_m", "x_mast_m")
    return dataclasses.replace(
        boat, rig=_scaled(rig, f, keep),
        mainsail=_scaled(boat.mainsail, f, ("boom_depth_m",)),
        headsails=tuple(_scaled(h, f) for h in boat.headsails),
        spinnakers=tuple(_scaled(s, f) for s in boat.spinnakers),
        flying_headsails=tuple(_scaled(s, f) for s in boat.flying_headsails),
        mizzen=_scaled(boat.mizzen, f, ("bay_m", "x_mast_m")),
        name=f"{boat.name} (rig x{f:.3f})")


def _steady_kn(boat: Any, tws_kn: float, twa_deg: float) -> float:
    from yachtsim.sim.estimation.leeway import steady_points

    pts = steady_points(boat, (tws_kn,), (abs(twa_deg),))
    return pts[0][2] if pts else math.nan


def scale_to_polar(boat: Any, target_kn: float, tws_kn: float, twa_deg: float
                   ) -> tuple[Any, float, float, float, list[str]]:
    """(scaled boat, f, its steady speed, the unscaled speed, notes): the rig scale whose
    steady speed at (TWS, TWA) is the polar's ``target_kn``."""
    notes: list[str] = []
    v1 = _steady_kn(boat, tws_kn, twa_deg)
    if not math.isfinite(v1):
        return boat, 1.0, math.nan, math.nan, ["the default boat has no steady state there: "
                                               "not scaled"]
    f0, v0 = 1.0, v1
    f1 = min(max(target_kn / v1, F_MIN), F_MAX)  # speed ~ sqrt(drive) ~ f
    best = (abs(v0 - target_kn), f0, v0)
    for _ in range(10):
        v1 = _steady_kn(scale_rig(boat, f1), tws_kn, twa_deg)
        if not math.isfinite(v1):  # no steady state that far: half way back
            f1 = 0.5 * (f0 + f1)
            continue
        best = min(best, (abs(v1 - target_kn), f1, v1))
        if abs(v1 - target_kn) < 0.05 or abs(v1 - v0) < 1e-6:
            break
        f2 = f1 + (target_kn - v1) * (f1 - f0) / (v1 - v0)
        f0, v0, f1 = f1, v1, min(max(f2, F_MIN), F_MAX)
    _, f, v = best
    if abs(v - target_kn) > 0.1:
        notes.append(f"the closest rig scale {f:.2f} gives {v:.2f} kn against the polar's "
                     f"{target_kn:.2f} kn")
    return scale_rig(boat, f), f, v, _steady_kn(boat, tws_kn, twa_deg), notes


def branch_boat(boat_file: str | None, targets: Any = None, tws_kn: float = math.nan,
                twa_deg: float = math.nan, polar_file: str | None = None) -> BranchBoat:
    """The boat of a branch (see the module text); ``targets`` a `Targets` of the polar."""
    from yachtsim.forces.boat import load_boat

    if boat_file:
        b = load_boat(boat_file)
        return BranchBoat(b, b.name, "file", str(boat_file), boat_length(b))
    path = default_boat_path()
    b = load_boat(path)
    if targets is not None and math.isfinite(tws_kn) and math.isfinite(twa_deg):
        tgt = float(targets.speed(tws_kn, twa_deg)[0])
        if math.isfinite(tgt):
            sb, f, v, v_def, notes = scale_to_polar(b, tgt, tws_kn, twa_deg)
            notes.insert(0, f"default boat {b.name} with its rig scaled x{f:.3f} to the polar "
                         f"{polar_file or ''}: {v:.2f} kn at TWS {tws_kn:.1f} kn TWA "
                         f"{abs(twa_deg):.0f} deg (polar {tgt:.2f} kn, unscaled {v_def:.2f} kn)")
            return BranchBoat(sb, sb.name, "default scaled to polar", str(path),
                              boat_length(sb), f, notes)
        bb = BranchBoat(b, b.name, "default", str(path), boat_length(b))
        bb.notes.append(f"the polar has no speed at TWS {tws_kn:.1f} kn TWA {abs(twa_deg):.0f} "
                        "deg: the default boat is not scaled")
        return bb
    bb = BranchBoat(b, b.name, "default", str(path), boat_length(b))
    bb.notes.append(f"no --boat: the branch sails the default boat {b.name}, not the recorded "
                    "one; its speed differs from the recorded boat's (give --boat FILE, or "
                    "--polar FILE to scale the default to the recorded boat's polar)")
    return bb
