"""The one C1 interpolation of the project: piecewise cubics with continuous first derivative.

Every table a solver interpolates (GZ, the induced-drag heel factor, the sail coefficient
tables, f_cdmult, the RR surfaces and the per-boat resistance curves) goes through this
module, so that no optimum can stick to a breakpoint of a piecewise-linear table and the
Newton solvers see continuous Jacobians.

* **Shape-preserving** interpolation (PCHIP, Fritsch & Carlson 1980, with the end conditions
  of scipy's ``PchipInterpolator``): :func:`pchip_slopes`. It never overshoots the data
  (a monotone table stays monotone, a maximum of the data stays the maximum), which is what
  a table of measured coefficients needs.
* **Hermite** cubics from values and slopes at the knots: :func:`hermite`. Built from PCHIP
  slopes this is the PCHIP interpolant; built from the values and derivatives of a C1
  function at finer knots it reproduces that function exactly where it is a cubic (a PCHIP
  table resampled on a grid that contains its breakpoints), see :func:`resample`.

The coefficients are computed ONCE, when a model is built (:class:`Cubic`: knots and the
power-form coefficients of ``c0 + c1 t + c2 t^2 + c3 t^3`` with ``t = (x - x_i) / h_i`` in
[0, 1] on interval i). Evaluation is plain array code (:func:`cubic_eval`, :func:`locate`,
:func:`hermite_eval`): a search or an index computation, a gather and a Horner polynomial,
with no scipy and no Python objects, so that numba can compile it unchanged (issue 19).
:meth:`Cubic.scalar` evaluates the same polynomial with Python floats for the batch-of-one
fast paths.

Beyond the end knots a :class:`Cubic` either holds the end value (``"hold"``, as
``np.interp`` does) or continues along the end tangent (``"linear"``, C1 at the end).
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.jit import njit

Arr = NDArray[np.float64]

EXTRAPOLATION = ("hold", "linear")


def pchip_slopes(x: Arr, y: Arr) -> Arr:
    """Fritsch-Carlson slopes dy/dx at the knots ``x`` (n,) of data ``y`` (n, ...), vectorised
    over trailing axes: weighted harmonic mean of the neighbouring secants where they have
    the same sign, 0 at a local extremum or a flat; the non-centred three-point end formula
    (shape preserving) at both ends. Identical to scipy's ``PchipInterpolator``."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n < 2:
        raise ValueError("pchip needs at least two knots")
    ex = (slice(None),) + (None,) * (y.ndim - 1)
    h = np.diff(x)[ex]
    m = np.diff(y, axis=0) / h
    if n == 2:
        return np.repeat(m, 2, axis=0)
    d = np.zeros_like(y)
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    m0, m1 = m[:-1], m[1:]
    same = (np.sign(m0) * np.sign(m1) > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        hm = (w1 + w2) / (w1 / m0 + w2 / m1)
    d[1:-1] = np.where(same, hm, 0.0)
    d[0] = _end_slope(h[0], h[1], m[0], m[1])
    d[-1] = _end_slope(h[-1], h[-2], m[-1], m[-2])
    return d


def _end_slope(h0: Arr, h1: Arr, m0: Arr, m1: Arr) -> Arr:
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    d = np.where(np.sign(d) != np.sign(m0), 0.0, d)
    return np.where((np.sign(m0) != np.sign(m1)) & (np.abs(d) > 3.0 * np.abs(m0)), 3.0 * m0, d)


def hermite_coefficients(x: Arr, y: Arr, dydx: Arr) -> Arr:
    """Power-form coefficients (n-1, ..., 4) on the normalised interval variable t in [0, 1]
    of the cubic Hermite interpolant through values ``y`` and slopes ``dydx`` (n, ...)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    d = np.asarray(dydx, dtype=float)
    ex = (slice(None),) + (None,) * (y.ndim - 1)
    h = np.diff(x)[ex]
    y0, y1 = y[:-1], y[1:]
    d0, d1 = d[:-1] * h, d[1:] * h
    c = np.empty(y0.shape + (4,))
    c[..., 0] = y0
    c[..., 1] = d0
    c[..., 2] = 3.0 * (y1 - y0) - 2.0 * d0 - d1
    c[..., 3] = 2.0 * (y0 - y1) + d0 + d1
    return c


@dataclass(frozen=True, eq=False)
class Cubic:
    """A C1 piecewise cubic on ``knots`` (n,), possibly with trailing channel axes.

    ``coef`` (n-1, *channels, 4): ``c0 + c1 t + c2 t^2 + c3 t^3`` on interval i with
    ``t = (x - knots[i]) / (knots[i+1] - knots[i])``. ``slope_lo`` / ``slope_hi`` (*channels):
    the slope used beyond the first / last knot (0: the end value is held)."""

    knots: Arr
    coef: Arr
    slope_lo: Arr
    slope_hi: Arr
    step: float = 0.0  # the knot spacing when uniform (no search), else 0
    linear: bool = False  # any end slope non-zero (extrapolation along the tangent)
    _lists: tuple = field(default=(), repr=False)

    @property
    def channels(self) -> tuple[int, ...]:
        return tuple(self.coef.shape[1:-1])

    def __call__(self, x: Arr | float) -> Arr:
        """Values at ``x`` (any shape): shape ``x.shape + channels``."""
        return cubic_eval(self.knots, self.coef, self.slope_lo, self.slope_hi, x, 0,
                          self.step, self.linear)

    def derivative(self, x: Arr | float) -> Arr:
        """First derivative d/dx at ``x`` (shape ``x.shape + channels``)."""
        return cubic_eval(self.knots, self.coef, self.slope_lo, self.slope_hi, x, 1,
                          self.step, True)

    def scalar(self, x: float) -> float:
        """The same value for a single-channel cubic and a Python float (fast paths)."""
        if not self._lists:
            lists = (self.knots.tolist(), self.coef.reshape(-1, 4).tolist(),
                     float(np.reshape(self.slope_lo, -1)[0]),
                     float(np.reshape(self.slope_hi, -1)[0]))
            object.__setattr__(self, "_lists", lists)
        kn, cf, slo, shi = self._lists
        if x <= kn[0]:
            return cf[0][0] + slo * (x - kn[0])
        if x >= kn[-1]:
            c = cf[-1]
            return c[0] + c[1] + c[2] + c[3] + shi * (x - kn[-1])
        i = bisect_right(kn, x) - 1
        t = (x - kn[i]) / (kn[i + 1] - kn[i])
        c = cf[i]
        return c[0] + t * (c[1] + t * (c[2] + t * c[3]))


def locate(knots: Arr, x: Arr) -> tuple[NDArray[np.intp], Arr]:
    """Interval index i (clipped to 0 .. n-2) and normalised position t of ``x`` on
    ``knots``; ``x`` is clipped to the knot range first (t in [0, 1])."""
    kn = np.asarray(knots, dtype=float)
    xc = np.minimum(np.maximum(np.asarray(x, dtype=float), kn[0]), kn[-1])
    i = np.minimum(np.searchsorted(kn, xc, side="right") - 1, kn.size - 2)
    i = np.maximum(i, 0)
    t = (xc - kn[i]) / (kn[i + 1] - kn[i])
    return i, t


def locate_uniform(x0: float, step: float, n: int, x: Arr) -> tuple[NDArray[np.intp], Arr]:
    """:func:`locate` on the uniform knots ``x0 + k step`` (k = 0 .. n-1): no search."""
    f = np.minimum(np.maximum((np.asarray(x, dtype=float) - x0) * (1.0 / step), 0.0), n - 1.0)
    i = np.minimum(f.astype(np.intp), n - 2)
    return i, f - i


def horner(c: Arr, t: Arr) -> Arr:
    """``c[..., 0] + t (c[..., 1] + t (c[..., 2] + t c[..., 3]))``."""
    return c[..., 0] + t * (c[..., 1] + t * (c[..., 2] + t * c[..., 3]))


def horner_deriv(c: Arr, t: Arr) -> Arr:
    """d/dt of :func:`horner`."""
    return c[..., 1] + t * (2.0 * c[..., 2] + 3.0 * t * c[..., 3])


def cubic_eval(knots: Arr, coef: Arr, slope_lo: Arr, slope_hi: Arr, x: Arr | float,
               deriv: int = 0, step: float = 0.0, linear: bool = True) -> Arr:
    """Evaluate a :class:`Cubic`'s arrays at ``x`` (value, or derivative with ``deriv=1``);
    ``step`` > 0: uniform knots (index arithmetic instead of a search); ``linear`` False:
    both end slopes are 0 (no extrapolation terms)."""
    x = np.asarray(x, dtype=float)
    if step > 0.0:
        i, t = locate_uniform(float(knots[0]), step, knots.size, x)
    else:
        i, t = locate(knots, x)
    ch = coef.ndim - 2
    c = coef[i]  # x.shape + channels + (4,)
    tt = t.reshape(t.shape + (1,) * ch) if ch else t
    if deriv == 0 and not linear:
        return horner(c, tt)
    xx = x.reshape(x.shape + (1,) * ch)
    lo = np.minimum(xx - knots[0], 0.0)
    hi = np.maximum(xx - knots[-1], 0.0)
    if deriv == 0:
        return horner(c, tt) + slope_lo * lo + slope_hi * hi
    h = (knots[i + 1] - knots[i]).reshape(tt.shape)
    inside = (lo == 0.0) & (hi == 0.0)
    return np.where(inside, horner_deriv(c, tt) / h,
                    np.where(lo < 0.0, slope_lo, slope_hi) + 0.0 * tt)


def hermite_eval(y0: Arr, y1: Arr, d0: Arr, d1: Arr, t: Arr) -> Arr:
    """Cubic Hermite between two knots from their values and their slopes per unit ``t``
    (slopes already multiplied by the interval length); ``t`` in [0, 1]."""
    t2 = t * t
    t3 = t2 * t
    return (y0 + t * d0 + t2 * (3.0 * (y1 - y0) - 2.0 * d0 - d1)
            + t3 * (2.0 * (y0 - y1) + d0 + d1))


def _end_slopes(knots: Arr, coef: Arr, extrapolate: tuple[str, str]) -> tuple[Arr, Arr]:
    for e in extrapolate:
        if e not in EXTRAPOLATION:
            raise ValueError(f"extrapolate {e!r}: use one of {EXTRAPOLATION}")
    zero = np.zeros(coef.shape[1:-1])
    lo = coef[0, ..., 1] / (knots[1] - knots[0]) if extrapolate[0] == "linear" else zero
    c = coef[-1]
    hi = ((c[..., 1] + 2.0 * c[..., 2] + 3.0 * c[..., 3]) / (knots[-1] - knots[-2])
          if extrapolate[1] == "linear" else zero)
    return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)


def _ext(extrapolate: str | tuple[str, str]) -> tuple[str, str]:
    return (extrapolate, extrapolate) if isinstance(extrapolate, str) else tuple(extrapolate)


def hermite(x: Arr, y: Arr, dydx: Arr, extrapolate: str | tuple[str, str] = "hold") -> Cubic:
    """The C1 cubic through values ``y`` with slopes ``dydx`` at knots ``x`` (increasing)."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0):
        raise ValueError("knots must be one increasing array of at least two values")
    coef = hermite_coefficients(x, y, dydx)
    lo, hi = _end_slopes(x, coef, _ext(extrapolate))
    h = np.diff(x)
    step = float(h[0]) if np.all(np.abs(h - h[0]) <= 1e-12 * max(abs(h[0]), 1.0)) else 0.0
    return Cubic(knots=x, coef=coef, slope_lo=lo, slope_hi=hi, step=step,
                 linear=bool(np.any(lo != 0.0) or np.any(hi != 0.0)))


def pchip(x: Arr, y: Arr, extrapolate: str | tuple[str, str] = "hold") -> Cubic:
    """The shape-preserving C1 interpolant (PCHIP) of a table; ``y`` (n, ...) may carry
    channels on its trailing axes (one cubic per channel, evaluated together)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    return hermite(x, y, pchip_slopes(x, y), extrapolate)


def resample(c: Cubic, knots: Arr, extrapolate: str | tuple[str, str] = "hold") -> Cubic:
    """The same C1 function on other knots (Hermite from its values and slopes there): exact
    where ``knots`` contain the original ones (a cubic restricted to a sub-interval)."""
    knots = np.asarray(knots, dtype=float)
    return hermite(knots, c(knots), c.derivative(knots), extrapolate)


def on_uniform_grid(x: Arr, y: Arr, grid: Arr) -> tuple[Arr, Arr]:
    """(values, slopes) on ``grid`` of the PCHIP through the table (x, y), the end values held
    outside the table (slope 0 there): the form of the uniform-grid tables (sail
    coefficients) evaluated with :func:`hermite_eval`."""
    c = pchip(x, y, "hold")
    g = np.asarray(grid, dtype=float)
    return c(g), c.derivative(g)


@njit
def cubic1(knots: Arr, coef: Arr, slope_lo: float, slope_hi: float, x: float) -> float:
    """One value of a single-channel :class:`Cubic` (``coef`` (n-1, 4)) at a float ``x``: the
    compiled kernel's lookup (the same polynomial as :func:`cubic_eval`, with the end slopes
    beyond the knots)."""
    n = knots.shape[0]
    if x <= knots[0]:
        return coef[0, 0] + slope_lo * (x - knots[0])
    if x >= knots[n - 1]:
        return coef[n - 2, 0] + coef[n - 2, 1] + coef[n - 2, 2] + coef[n - 2, 3] \
            + slope_hi * (x - knots[n - 1])
    i = min(np.searchsorted(knots, x, side="right") - 1, n - 2)  # NaN: the last interval
    t = (x - knots[i]) / (knots[i + 1] - knots[i])
    return coef[i, 0] + t * (coef[i, 1] + t * (coef[i, 2] + t * coef[i, 3]))


def cubic_arrays(c: Cubic) -> tuple[Arr, Arr, float, float]:
    """(knots, coef (n-1, 4), slope_lo, slope_hi) of a single-channel cubic: the arguments of
    :func:`cubic1` (the model's flattened form for the kernel)."""
    return (np.ascontiguousarray(c.knots, dtype=float),
            np.ascontiguousarray(c.coef.reshape(-1, 4), dtype=float),
            float(np.reshape(c.slope_lo, -1)[0]), float(np.reshape(c.slope_hi, -1)[0]))


def smoothstep(x: Arr) -> Arr:
    """C1 ramp: 0 for x <= 0, ``3 x^2 - 2 x^3`` between, 1 for x >= 1."""
    s = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def smoothstep_scalar(x: float) -> float:
    s = min(max(x, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def slopes_central(grid: Arr, y: Arr) -> Arr:
    """Slopes of sampled values by central differences (one-sided at the ends), axis 0: with
    :func:`hermite` this turns a function sampled on a grid (with kinks of an analytic
    formula) into a C1 cubic whose kinks are rounded within one grid step."""
    return np.gradient(np.asarray(y, dtype=float), np.asarray(grid, dtype=float), axis=0,
                       edge_order=1)


__all__ = ["Cubic", "cubic1", "cubic_arrays", "cubic_eval", "hermite", "hermite_coefficients",
           "hermite_eval", "horner", "horner_deriv", "locate", "locate_uniform", "on_uniform_grid",
           "pchip", "pchip_slopes", "resample", "slopes_central", "smoothstep", "smoothstep_scalar"]
