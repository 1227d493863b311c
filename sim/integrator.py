"""Fixed-step classical Runge-Kutta (RK4), batched over a leading ensemble axis.

Actuator values are linear in time over a step (from their value at the start of the step to
the value the actuator model reaches at its end), so the rigid-body equations see a continuous
input and RK4 keeps its fourth order for smooth commands. Deterministic: no adaptive logic, no
wall clock, the same floating-point operations in the same order for the same inputs.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Rhs = Callable[[float, NDArray, dict[str, NDArray]], NDArray]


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
