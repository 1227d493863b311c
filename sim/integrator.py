"""Fixed-step classical Runge-Kutta (RK4), batched over a leading ensemble axis.

Actuator values are linear in time over a step (from their value at the start of the step to
the value the actuator model reaches at its end), so the rigid-body equations see a continuous
input and RK4 keeps its fourth order for smooth commands. Deterministic: no adaptive logic, no
wall clock, the same floating-point operations in the same order for the same inputs.

The simulator's step is compiled (:func:`rk4_member`, the right-hand side
:func:`sim.dynamics.rhs1`), looped over the members of an ensemble (:func:`step_members`;
``prange`` across the cores for large ensembles, the kernel's own threads, never BLAS's).
:func:`rk4_step` is the same scheme for any Python right-hand side (tests, tools).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.jit import njit, prange
from yachtsim.sim.dynamics import N_WORK, DynKernel, rhs1, unpack

Rhs = Callable[[float, NDArray, dict[str, NDArray]], NDArray]

PARALLEL_MIN_MEMBERS = 64
"""Ensembles of at least this many members step in parallel (``prange``); smaller batches
stay on one thread (the threads' start-up costs more than they save)."""


def _mix(a0: dict[str, NDArray], a1: dict[str, NDArray], s: float) -> dict[str, NDArray]:
    if s == 0.0:
        return a0
    if s == 1.0:
        return a1
    return {k: (a0[k] + (a1[k] - a0[k]) * s) if k != "sail_set" else a1[k] for k in a0}


def rk4_step(f: Rhs, t: float, x: NDArray, dt: float, act0: dict[str, NDArray],
             act1: dict[str, NDArray] | None = None) -> NDArray:
    """One RK4 step of ``x' = f(t, x, act(t))``; returns x(t + dt)."""
    if act1 is None:
        act1 = act0
    am = _mix(act0, act1, 0.5)
    k1 = f(t, x, act0)
    k2 = f(t + 0.5 * dt, x + (0.5 * dt) * k1, am)
    k3 = f(t + 0.5 * dt, x + (0.5 * dt) * k2, am)
    k4 = f(t + dt, x + dt * k3, act1)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def integrate(f: Rhs, x0: NDArray, dt: float, n_steps: int, act: dict[str, NDArray],
              t0: float = 0.0) -> NDArray:
    """Integrate with constant actuators; returns the final state (for tests/benchmarks)."""
    x = np.array(x0, dtype=float)
    t = t0
    for i in range(n_steps):
        x = rk4_step(f, t, x, dt, act)
        t = t0 + (i + 1) * dt
    return x


@njit
def rk4_member(K: DynKernel, x: NDArray, dt: float, a0: NDArray, a1: NDArray, wind: NDArray,
               cur: NDArray, x1: NDArray, wk: NDArray) -> None:
    """One RK4 step of one boat into ``x1``: actuators ``a0`` at the start, ``a1`` at the end
    (linear between; the sail set of the end), ``wind`` (3, 2) the (TWS, TWD) at t, t + dt/2,
    t + dt; ``wk`` receives the first stage's forces (the state at t: what the log records).
    Compiled."""
    buf = np.empty(68 + N_WORK)  # one allocation: the stages, the stage state, actuators
    k1 = buf[0:12]
    k2 = buf[12:24]
    k3 = buf[24:36]
    k4 = buf[36:48]
    xs = buf[48:60]
    am = buf[60:68]
    scratch = buf[68:]
    for j in range(7):
        am[j] = a0[j] + (a1[j] - a0[j]) * 0.5
    am[7] = a1[7]
    rhs1(K, x, a0, wind[0, 0], wind[0, 1], cur, k1, wk)
    h = 0.5 * dt
    for j in range(12):
        xs[j] = x[j] + h * k1[j]
    rhs1(K, xs, am, wind[1, 0], wind[1, 1], cur, k2, scratch)
    for j in range(12):
        xs[j] = x[j] + h * k2[j]
    rhs1(K, xs, am, wind[1, 0], wind[1, 1], cur, k3, scratch)
    for j in range(12):
        xs[j] = x[j] + dt * k3[j]
    rhs1(K, xs, a1, wind[2, 0], wind[2, 1], cur, k4, scratch)
    c = dt / 6.0
    for j in range(12):
        x1[j] = x[j] + c * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@njit
def _step_serial(buf, ix, x, dt, a0, a1, wind, cur, x1, wk):
    K = unpack(buf, ix)
    for i in range(x.shape[0]):
        rk4_member(K, x[i], dt, a0[i], a1[i], wind[:, i], cur[i], x1[i], wk[i])


@njit
def _step_one(buf, ix, x, dt, a0, a1, wind, cur, x1, wk):
    rk4_member(unpack(buf, ix), x, dt, a0, a1, wind, cur, x1, wk)


@njit(parallel=True)
def _step_parallel(buf, ix, x, dt, a0, a1, wind, cur, x1, wk):
    # the kernel tuple is unpacked per member (parfors cannot carry the named tuple)
    for i in prange(x.shape[0]):
        _step_one(buf, ix, x[i], dt, a0[i], a1[i], wind[:, i], cur[i], x1[i], wk[i])


def step_members(kernel: tuple[NDArray, NDArray], x: NDArray, dt: float, a0: NDArray, a1: NDArray,
                 wind: NDArray, cur: NDArray) -> tuple[NDArray, NDArray]:
    """One RK4 step of every member (``kernel``: ``Dynamics.kernel``): ``x`` (n, 12), actuator
    rows ``a0``/``a1`` (n, 8),
    ``wind`` (3, n, 2), ``cur`` (n, 3). Returns (x(t + dt) (n, 12), the first stage's work
    rows (n, N_WORK))."""
    n = x.shape[0]
    x1 = np.empty((n, 12))
    wk = np.empty((n, N_WORK))
    f = _step_parallel if n >= PARALLEL_MIN_MEMBERS else _step_serial
    f(kernel[0], kernel[1], np.ascontiguousarray(x, dtype=float), float(dt), a0, a1, wind, cur,
      x1, wk)
    return x1, wk
