"""Variations of a sweep and the designs that combine them into variants.

A parameter is varied by

* a list of values, a single value (held in every variant), or ``{ values = [...] }``;
* a range ``{ from = A, to = B, step = S }`` (A, A + S, ... up to B inclusive, in exact
  decimal steps) or ``{ from = A, to = B, n = N }`` (N values evenly spaced, both ends in);
* a distribution, for the ``lhs`` and ``random`` designs: ``{ uniform = [lo, hi] }``,
  ``{ normal = [mean, sd] }``, ``{ integers = [lo, hi] }`` (both ends in),
  ``{ choice = [a, b, ...] }``.

Designs (``design`` in the sweep file):

* ``factorial`` (default): every combination of the lists, the first parameter varying
  slowest;
* ``zip``: the lists side by side (all of one length), one variant per position;
* ``lhs``: ``samples`` points of a Latin hypercube over the distributions
  (:class:`scipy.stats.qmc.LatinHypercube`, seeded with ``seed``), crossed with every
  combination of the lists;
* ``random``: ``samples`` independent draws of the distributions, crossed with the lists.
  Draw ``j`` uses its own generator ``numpy.random.default_rng([seed, j])``, so a draw does
  not depend on how many samples there are, on which worker runs it, or on the lists: every
  combination of the lists sees the same draws (common random numbers).

A distribution maps a uniform number ``u`` in [0, 1) to a value (its inverse CDF), so the
Latin hypercube and the random draws share one definition of each distribution.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal
from typing import Any

import numpy as np

DESIGNS = ("factorial", "zip", "lhs", "random")
SAMPLED = ("lhs", "random")
DISTRIBUTIONS = ("uniform", "normal", "integers", "choice")
RANGE_KEYS = ("from", "to", "step", "n")
SPEC_KEYS = frozenset(("values", *RANGE_KEYS, *DISTRIBUTIONS))
MAX_VARIANTS = 100_000  # every variant is built (and held) before the sweep runs


@dataclass(frozen=True)
class Axis:
    """A parameter with a list of values (a single value is held in every variant)."""

    name: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class Draw:
    """A parameter drawn from a distribution (``lhs`` and ``random`` designs)."""

    name: str
    kind: str  # one of DISTRIBUTIONS
    args: tuple[Any, ...]

    def value(self, u: float) -> Any:
        """The value at the uniform number ``u`` in [0, 1) (the inverse CDF)."""
        if self.kind == "uniform":
            lo, hi = self.args
            return float(lo + u * (hi - lo))
        if self.kind == "normal":
            from scipy.special import ndtri

            mean, sd = self.args
            return float(mean + sd * ndtri(min(max(u, 1e-12), 1.0 - 1e-12)))
        if self.kind == "integers":
            lo, hi = self.args
            return int(lo + min(int(u * (hi - lo + 1)), hi - lo))
        n = len(self.args)
        return self.args[min(int(u * n), n - 1)]


@dataclass(frozen=True)
class Point:
    """One variant's parameter values (in the sweep file's order) and its sample number."""

    params: dict[str, Any]
    sample: int | None = None


def parse_spec(name: str, spec: Any, where: str, err: Callable[[str, Any, str], None]
               ) -> Axis | Draw | None:
    """An :class:`Axis` or :class:`Draw` from a parameter's value in the sweep file.
    ``err(field, value, allowed)`` records a problem (then None is returned)."""
    field = f"{where}.{_quote(name)}"
    if isinstance(spec, list):
        if not spec:
            err(field, spec, "give at least one value")
            return None
        return Axis(name, tuple(spec))
    if not isinstance(spec, dict):
        return Axis(name, (spec,))
    keys = set(spec)
    unknown = keys - SPEC_KEYS
    if unknown:
        err(f"{field}.{sorted(unknown)[0]}", spec[sorted(unknown)[0]],
            "unknown key; a parameter is a list, { values = [...] }, { from, to, step }, "
            "{ from, to, n } or a distribution { " + " | ".join(f"{d} = [...]"
                                                            for d in DISTRIBUTIONS) + " }")
        return None
    if keys == {"values"}:
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            err(f"{field}.values", vals, "must be a list of at least one value")
            return None
        return Axis(name, tuple(vals))
    dist = keys & set(DISTRIBUTIONS)
    if dist:
        if len(keys) != 1:
            err(field, "{...}", "a distribution is one key: " + ", ".join(
                f"{d} = [...]" for d in DISTRIBUTIONS))
            return None
        return _parse_draw(name, dist.pop(), spec, field, err)
    if keys and keys <= set(RANGE_KEYS):
        return _parse_range(name, spec, field, err)
    err(field, "{...}", "give a list, { values = [...] }, { from, to, step }, "
        "{ from, to, n } or a distribution")
    return None


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _parse_range(name: str, spec: dict[str, Any], field: str,
                 err: Callable[[str, Any, str], None]) -> Axis | None:
    for k in ("from", "to"):
        if k not in spec:
            err(f"{field}.{k}", None, "missing: a range needs from, to and step (or n)")
            return None
        if not _num(spec[k]):
            err(f"{field}.{k}", spec[k], "must be a number")
            return None
    a, b = spec["from"], spec["to"]
    if ("step" in spec) == ("n" in spec):
        err(field, "{...}", "a range needs exactly one of step and n")
        return None
    if "n" in spec:
        n = spec["n"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            err(f"{field}.n", n, "must be an integer, at least 1")
            return None
        if n == 1:
            if a != b:
                err(f"{field}.n", n, "must be at least 2 when from and to differ")
                return None
            return Axis(name, (a,))
        return Axis(name, tuple(float(v) for v in np.linspace(a, b, n)))
    step = spec["step"]
    if not _num(step) or step == 0 or (b - a) * step < 0:
        err(f"{field}.step", step, f"must be a number that leads from {a!r} to {b!r}")
        return None
    da, db, ds = Decimal(repr(a)), Decimal(repr(b)), Decimal(repr(step))
    count = int((db - da) / ds) + 1
    if count > MAX_VARIANTS:
        err(f"{field}.step", step, f"gives {count} values; at most {MAX_VARIANTS}")
        return None
    as_int = all(isinstance(v, int) for v in (a, b, step))
    vals = tuple(int(da + i * ds) if as_int else float(da + i * ds) for i in range(count))
    return Axis(name, vals)


def _parse_draw(name: str, kind: str, spec: dict[str, Any], field: str,
                err: Callable[[str, Any, str], None]) -> Draw | None:
    args = spec[kind]
    f = f"{field}.{kind}"
    if kind == "choice":
        if not isinstance(args, list) or not args:
            err(f, args, "must be a list of at least one value")
            return None
        return Draw(name, kind, tuple(args))
    if not (isinstance(args, list) and len(args) == 2 and all(_num(v) for v in args)):
        what = {"uniform": "[lo, hi]", "normal": "[mean, sd]", "integers": "[lo, hi]"}[kind]
        err(f, args, f"must be a list of two numbers {what}")
        return None
    lo, hi = args
    if kind == "normal":
        if hi < 0:
            err(f, args, "the standard deviation (second number) must be at least 0")
            return None
    elif kind == "integers":
        if not all(isinstance(v, int) for v in args) or lo > hi:
            err(f, args, "must be two integers [lo, hi] with lo <= hi")
            return None
    elif lo > hi:
        err(f, args, "must be [lo, hi] with lo <= hi")
        return None
    return Draw(name, kind, (lo, hi))


def _quote(name: str) -> str:
    return name if all(c.isalnum() or c in "_-" for c in name) else f'"{name}"'


def count(axes: list[Axis], design: str, samples: int) -> int:
    """How many variants the design gives."""
    if design == "zip":
        return max((len(a.values) for a in axes), default=1)
    n = math.prod(len(a.values) for a in axes)
    return n * samples if design in SAMPLED else n


def points(axes: list[Axis], draws: list[Draw], design: str, samples: int = 1,
           seed: int = 0) -> list[Point]:
    """Every variant's parameter values, in variant order (see the module docstring)."""
    names = [a.name for a in axes]
    if design == "zip":
        n = count(axes, design, samples)
        combos = [tuple(a.values[i] if len(a.values) > 1 else a.values[0] for a in axes)
                  for i in range(n)]
        return [Point(dict(zip(names, c, strict=True))) for c in combos]
    combos = list(itertools.product(*(a.values for a in axes)))
    if design not in SAMPLED:
        return [Point(dict(zip(names, c, strict=True))) for c in combos]
    u = uniforms(len(draws), design, samples, seed)
    out = []
    for c in combos:
        base = dict(zip(names, c, strict=True))
        for j in range(samples):
            params = dict(base)
            for k, d in enumerate(draws):
                params[d.name] = d.value(float(u[j, k]))
            out.append(Point(params, sample=j))
    return out


def uniforms(d: int, design: str, samples: int, seed: int) -> np.ndarray:
    """(samples, d) uniform numbers: a Latin hypercube, or one generator per draw."""
    if d == 0:
        return np.zeros((samples, 0))
    if design == "lhs":
        from scipy.stats import qmc

        gen = np.random.default_rng(seed)
        try:
            lhs = qmc.LatinHypercube(d, rng=gen)
        except TypeError:  # scipy < 1.15 names it seed
            lhs = qmc.LatinHypercube(d, seed=gen)
        return lhs.random(samples)
    return np.stack([np.random.default_rng([seed, j]).random(d) for j in range(samples)])
