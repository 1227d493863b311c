"""Sweep files (TOML): what to vary, how to combine it, and which task to run per variant.

Top-level keys (``docs/sweep.md`` has the full format and examples):

``name``, ``description``; ``task`` (``polar``, ``certificate``, ``run``, ``manoeuvres``);
``base`` (the boat file of a boat task, the scenario of a ``run``), relative to the sweep
file (else to the current folder, else to the package's ``scenarios/``); ``fleet`` (a folder
of boat files, or a list of them: every variant is run for each boat); ``design``
(:data:`~yachtsim.sim.sweep.design.DESIGNS`), ``samples`` and ``seed`` (``lhs`` and
``random``); ``[parameters]`` (dotted name -> variation, :mod:`.design`); and the task's own
table (``[polar]``, ``[certificate]``, ``[run]``, ``[manoeuvres]``).

Every problem in the sweep file is one line naming the file, the field, the value and what is
allowed (:class:`~yachtsim.forces.errors.UserError`); the variants themselves are validated by
the boat and scenario loaders (:mod:`.variants`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError
from yachtsim.forces.files import parse_user_toml, read_user_text
from yachtsim.sim.sweep.design import (
    DESIGNS,
    MAX_VARIANTS,
    SAMPLED,
    SPEC_KEYS,
    Axis,
    Draw,
    count,
    parse_spec,
)
from yachtsim.sim.sweep.names import parse_name

TASKS = ("polar", "certificate", "run", "manoeuvres")
BOAT_TASKS = ("polar", "certificate", "manoeuvres")
TOP_KEYS = ("name", "description", "task", "base", "fleet", "design", "samples", "seed",
            "parameters", *TASKS)
MAX_DT_S = 0.2


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep file."""

    path: Path
    text: str  # the file as written (kept in the results' metadata)
    name: str
    description: str
    task: str
    base: Path | None  # boat file (boat tasks; None with a fleet) or scenario (run)
    fleet: tuple[tuple[str, Path], ...]  # (label, boat file); empty without a fleet
    design: str
    samples: int
    seed: int
    axes: tuple[Axis, ...]  # the fleet's boat axis first, then the lists in file order
    draws: tuple[Draw, ...]
    options: dict[str, Any] = field(default_factory=dict)  # the task's table, defaults filled
    parameter_names: tuple[str, ...] = ()  # every varied name, in file order (fleet: "boat")

    @property
    def n_variants(self) -> int:
        return count(list(self.axes), self.design, self.samples)


class _Problems:
    def __init__(self, file: str) -> None:
        self.file = file
        self.lines: list[str] = []

    def __call__(self, field: str, value: Any, allowed: str) -> None:
        shown = "{...}" if isinstance(value, dict) else repr(value)
        if len(shown) > 60:
            shown = shown[:57] + "..."
        self.lines.append(f"{self.file}: {field} = {shown}: {allowed}")

    def missing(self, field: str, what: str) -> None:
        self.lines.append(f"{self.file}: {field} is missing: {what}")


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (raises :class:`UserError`, one line per problem)."""
    p = Path(path)
    text = read_user_text(p, "sweep file", ".toml", content="UTF-8 TOML")
    return sweep_from_dict(parse_user_toml(text, str(p)), p, text)


def sweep_from_dict(data: dict[str, Any], path: Path, text: str = "") -> SweepSpec:
    """Validate a parsed sweep file (``path`` names it in messages and anchors its paths)."""
    import difflib

    err = _Problems(str(path))
    for key, value in data.items():
        if key not in TOP_KEYS:
            close = difflib.get_close_matches(key, TOP_KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            err(key, value, f"unknown key{hint}; allowed at the top level: "
                + ", ".join(TOP_KEYS))
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            err(key, data[key], "must be a string")
    task = data.get("task")
    if task is None:
        err.missing("task", "required, one of " + ", ".join(repr(t) for t in TASKS))
    elif task not in TASKS:
        err("task", task, "allowed: " + ", ".join(repr(t) for t in TASKS))
        task = None
    for t in TASKS:
        if t in data and task is not None and t != task:
            err(t, data[t], f"options for task {t!r}, but task = {task!r}; give [{task}]")
    design = data.get("design", "factorial")
    if design not in DESIGNS:
        err("design", design, "allowed: " + ", ".join(repr(d) for d in DESIGNS))
        design = "factorial"
    samples, seed = 1, 0
    if design in SAMPLED:
        if "samples" not in data:
            err.missing("samples", f"design = {design!r} needs the number of samples")
        else:
            samples = _int(err, "samples", data["samples"], 1, MAX_VARIANTS) or 1
    elif "samples" in data:
        err("samples", data["samples"], "only with design = 'lhs' or 'random'")
    if "seed" in data:
        seed = _int(err, "seed", data["seed"], 0, 2**63 - 1) or 0
        if design not in SAMPLED:
            err("seed", data["seed"], "only with design = 'lhs' or 'random'")

    base = _resolve(err, data, "base", path) if "base" in data else None
    fleet = _fleet(err, data.get("fleet"), path) if "fleet" in data else ()
    if task is not None:
        if task == "run" and base is None and "base" not in data:
            err.missing("base", "task 'run' needs the scenario file to vary")
        if task in BOAT_TASKS and "base" not in data and "fleet" not in data:
            err.missing("base", f"task {task!r} needs a boat file (base = ...) or a fleet")
        if task in BOAT_TASKS and "base" in data and "fleet" in data:
            err("fleet", data["fleet"], f"task {task!r} takes a base boat file or a fleet, "
                "not both")

    axes: list[Axis] = []
    draws: list[Draw] = []
    names: list[str] = []
    params = data.get("parameters", {})
    if not isinstance(params, dict):
        err("parameters", params, "must be a table [parameters] of dotted names")
        params = {}
    flat = _flatten(params, "", err)
    if fleet:
        if "boat" in flat:
            err('parameters.boat', flat["boat"], "give the boats as fleet = ... or as "
                "parameters.boat, not both")
        axes.append(Axis("boat", tuple(label for label, _ in fleet)))
        names.append("boat")
    for name, spec in flat.items():
        if parse_name(name) is None:
            err(f'parameters."{name}"', spec, "not a dotted name such as rig.p_m, "
                "headsails[0].hlp_m or manoeuvres[0].t_s")
            continue
        if task in BOAT_TASKS and name == "boat":
            err("parameters.boat", spec, f"task {task!r} varies boats with fleet = ...")
            continue
        if task in BOAT_TASKS and name.startswith("boat."):
            err(f'parameters."{name}"', spec, f"task {task!r} varies the boat file itself: "
                f"name the field without 'boat.' ({name[5:]})")
            continue
        got = parse_spec(name, spec, "parameters", err)
        if got is None:
            continue
        names.append(name)
        (draws if isinstance(got, Draw) else axes).append(got)
    if draws and design not in SAMPLED:
        err(f'parameters."{draws[0].name}"', {}, "a distribution needs design = 'lhs' or "
            "'random' (with samples = N)")
    if design in SAMPLED and not draws:
        err("design", design, "needs at least one parameter drawn from a distribution "
            "({ uniform = [lo, hi] }, { normal = [mean, sd] }, ...)")
    if design == "zip":
        lens = {len(a.values) for a in axes if len(a.values) > 1}
        if len(lens) > 1:
            err("design", design, "'zip' puts the lists side by side: give them one length "
                "(here " + ", ".join(f"{a.name}: {len(a.values)}" for a in axes
                                     if len(a.values) > 1) + ")")
    if not names and task is not None and not err.lines:
        err.missing("parameters", "give at least one parameter to vary (or a fleet)")
    options = _options(err, task, data.get(task, {}) if task else {})
    if not err.lines:
        n = count(axes, design, samples)
        if n > MAX_VARIANTS:
            err("parameters", {}, f"gives {n} variants; at most {MAX_VARIANTS} (split the "
                "sweep)")
    if err.lines:
        raise UserError(*err.lines)
    assert task is not None
    return SweepSpec(path=path, text=text, name=str(data.get("name", path.stem)),
                     description=str(data.get("description", "")), task=task, base=base,
                     fleet=fleet, design=design, samples=samples, seed=seed, axes=tuple(axes),
                     draws=tuple(draws), options=options, parameter_names=tuple(names))


def _flatten(params: dict[str, Any], prefix: str, err: _Problems) -> dict[str, Any]:
    """``rig.p_m = [...]`` (TOML's nested tables) and ``"rig.p_m" = [...]`` alike."""
    out: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict) and value and not (set(value) & SPEC_KEYS):
            out.update(_flatten(value, name, err))
        else:
            out[name] = value
    return out


def _int(err: _Problems, field: str, value: Any, lo: int, hi: int) -> int | None:
    if isinstance(value, bool) or not isinstance(value, int):
        err(field, value, "must be an integer")
        return None
    if not lo <= value <= hi:
        err(field, value, f"must be between {lo} and {hi}")
        return None
    return value


def _resolve(err: _Problems, data: dict[str, Any], key: str, path: Path) -> Path | None:
    from yachtsim.sim.scenario import resolve_boat_path

    value = data[key]
    if not isinstance(value, str):
        err(key, value, "must be a file name (a string)")
        return None
    p = resolve_boat_path(value, path)
    if not p.is_file():
        err(key, value, "no such file (looked next to the sweep file, in the current folder "
            "and in the package's scenarios/)")
        return None
    return p


def _fleet(err: _Problems, value: Any, path: Path) -> tuple[tuple[str, Path], ...]:
    from yachtsim.sim.scenario import resolve_boat_path

    if isinstance(value, str):
        folder = resolve_boat_path(value, path)
        if not folder.is_dir():
            err("fleet", value, "no such folder (a folder of boat files, or a list of them)")
            return ()
        files = sorted(folder.glob("*.toml"))
        if not files:
            err("fleet", value, f"no boat files (*.toml) in {folder}")
            return ()
        return tuple((f.name, f) for f in files)
    if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
        out = []
        for v in value:
            f = resolve_boat_path(v, path)
            if not f.is_file():
                err("fleet", v, "no such boat file")
            else:
                out.append((v, f))
        if len({label for label, _ in out}) != len(out):
            err("fleet", value, "names a boat file twice")
        return tuple(out)
    err("fleet", value, "must be a folder of boat files, or a list of boat files")
    return ()


# -------------------------------------------------------------------------- task options
def _options(err: _Problems, task: str | None, opts: Any) -> dict[str, Any]:
    if task is None:
        return {}
    if not isinstance(opts, dict):
        err(task, opts, f"must be a table [{task}]")
        return {}
    allowed = {"polar": ("tws_kn", "twa_deg", "mode"), "certificate": ("mode",),
               "run": ("dt_s",),
               "manoeuvres": ("tws_kn", "kinds", "dt_s", "after_s")}[task]
    for k, v in opts.items():
        if k not in allowed:
            err(f"{task}.{k}", v, f"unknown key; allowed in [{task}]: " + ", ".join(allowed))
    if task in ("polar", "certificate"):
        return _polar_options(err, task, opts)
    if task == "run":
        return _run_options(err, opts)
    return _manoeuvre_options(err, opts)


def _polar_options(err: _Problems, task: str, opts: dict[str, Any]) -> dict[str, Any]:
    import numpy as np
    from yachtsim.vpp.grids import DEFAULT_TWA_DEG, DEFAULT_TWS_KN, _check_grid

    out: dict[str, Any] = {"mode": opts.get("mode", "orc")}
    if out["mode"] not in ("orc", "balanced"):
        err(f"{task}.mode", out["mode"], "allowed: 'orc', 'balanced'")
    if task == "certificate":
        return out
    grid = {}
    for key, default in (("tws_kn", DEFAULT_TWS_KN), ("twa_deg", DEFAULT_TWA_DEG)):
        v = opts.get(key, list(default))
        if not (isinstance(v, list) and v and all(
                isinstance(x, int | float) and not isinstance(x, bool) for x in v)):
            err(f"polar.{key}", v, "must be a list of numbers")
            return out
        grid[key] = [float(x) for x in v]
    try:  # the polar command's own grid check
        _check_grid(np.array(grid["tws_kn"]), np.array(grid["twa_deg"]))
    except UserError as exc:
        for line in exc.problems:
            opt, _, rest = line.partition(" = ")
            key = {"--tws-kn": "tws_kn", "--twa-deg": "twa_deg"}.get(opt, opt)
            err.lines.append(f"{err.file}: polar.{key} = {rest}")
    out.update(grid)
    return out


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _dt(err: _Problems, field: str, opts: dict[str, Any], out: dict[str, Any]) -> None:
    if "dt_s" in opts:
        dt = opts["dt_s"]
        if not _num(dt) or not 0 < dt <= MAX_DT_S:
            err(field, dt, f"must be a number greater than 0 and at most {MAX_DT_S} s")
        else:
            out["dt_s"] = float(dt)


def _run_options(err: _Problems, opts: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    _dt(err, "run.dt_s", opts, out)
    return out


def _manoeuvre_options(err: _Problems, opts: dict[str, Any]) -> dict[str, Any]:
    from yachtsim.sim.manoeuvre_table import DEFAULT_TWS_KN, KINDS

    out: dict[str, Any] = {"tws_kn": list(DEFAULT_TWS_KN), "kinds": list(KINDS),
                           "dt_s": 0.05, "after_s": 60.0}
    tws = opts.get("tws_kn", out["tws_kn"])
    if not (isinstance(tws, list) and tws and all(_num(x) and 0 < x <= 40 for x in tws)):
        err("manoeuvres.tws_kn", tws, "must be a list of wind speeds in (0, 40] kn")
    else:
        out["tws_kn"] = [float(x) for x in tws]
    kinds = opts.get("kinds", out["kinds"])
    if not (isinstance(kinds, list) and kinds and all(k in KINDS for k in kinds)
            and len(set(kinds)) == len(kinds)):
        err("manoeuvres.kinds", kinds, "must be a list of " + ", ".join(repr(k) for k in KINDS))
    else:
        out["kinds"] = list(kinds)
    _dt(err, "manoeuvres.dt_s", opts, out)
    if "after_s" in opts:
        a = opts["after_s"]
        if not _num(a) or not 10 <= a <= 600:
            err("manoeuvres.after_s", a, "must be a number of seconds between 10 and 600 (the "
                "time simulated after the manoeuvre)")
        else:
            out["after_s"] = float(a)
    return out
