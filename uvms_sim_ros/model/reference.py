# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Adaptive reference integration of the same right-hand side (docs/MODEL.md §9).

Used to validate the fixed-step RK4 and in the invariant tests.  Default method and
tolerances are docs/MODEL.md's: LSODA, rtol 1e-8, atol 1e-10, max_step 0.02 s.
The quaternion is kept on the unit sphere as the RK4 keeps it (docs/MODEL.md §9): the
right-hand side is evaluated at the normalised quaternion, a stabilising term
-QUAT_GAIN (|q|^2 - 1) q pulls the integrated one back, and the returned states are normalised.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp
from uvms_sim_ros.errors import DivergenceError
from uvms_sim_ros.model import layout as L
from uvms_sim_ros.model.drive import advance, HeldInput
from uvms_sim_ros.model.model import UVMSModel

InputFn = Callable[[float], np.ndarray]

#: gain (1/s) of the quaternion-norm stabilisation d|q|^2/dt = -2 QUAT_GAIN (|q|^2 - 1) |q|^2
QUAT_GAIN = 10.0


def _unit_quaternion(x: np.ndarray) -> tuple[np.ndarray, float]:
    """Return x with its quaternion normalised, and |q|^2 of the given x."""
    n2 = float(x[L.Q] @ x[L.Q])
    xn = np.array(x, dtype=float)
    if n2 > 0.0:
        xn[L.Q] /= np.sqrt(n2)
    return xn, n2


def integrate_reference(model: UVMSModel, x0: np.ndarray, t_eval: np.ndarray,
                        u: np.ndarray | InputFn, method: str = 'LSODA', rtol: float = 1e-8,
                        atol: float = 1e-10, max_step: float = 0.02) -> np.ndarray:
    """States at ``t_eval`` (shape (len(t_eval), NX)) from ``x0`` at ``t_eval[0]``.

    u: constant input vector or a function of time.  The quaternion is renormalised (module
    docstring): without it, its norm drifts with the error control's tolerance and so do the
    attitude and the energy (2.5e-5 J over 300 s at the default tolerances).
    Raises DivergenceError if the solver fails or the state leaves the finite range.
    """
    t_eval = np.asarray(t_eval, dtype=float)
    if callable(u):
        ufun: InputFn = u
    else:
        u_const = np.asarray(u, float)

        def ufun(_t: float) -> np.ndarray:
            return u_const

    def f(t: float, x: np.ndarray) -> np.ndarray:
        xn, n2 = _unit_quaternion(x)
        xd = model.rhs(t, xn, ufun(t))
        xd[L.Q] -= QUAT_GAIN * (n2 - 1.0) * x[L.Q]
        return xd

    sol = solve_ivp(f, (float(t_eval[0]), float(t_eval[-1])), np.asarray(x0, float),
                    method=method, t_eval=t_eval, rtol=rtol, atol=atol, max_step=max_step)
    if sol.status != 0 or not np.all(np.isfinite(sol.y)):
        bad = np.argwhere(~np.isfinite(sol.y))
        name = L.STATE_NAMES[int(bad[0, 0])] if bad.size else ''
        t_bad = float(sol.t[-1]) if sol.t.size else float(t_eval[0])
        raise DivergenceError(state_name=name, time=t_bad,
                              message=f'reference integration failed at t = {t_bad:g} s: '
                                      f'{sol.message}')
    return np.ascontiguousarray([_unit_quaternion(xk)[0] for xk in sol.y.T])


def integrate_rk4(model: UVMSModel, x0: np.ndarray, t_end: float, dt: float,
                  u: np.ndarray | InputFn, every: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Fixed-step RK4 from t = 0 to ``t_end``; returns (times, states) every ``every`` steps.

    With a function input, u is evaluated at the start of each step (zero-order hold).
    """
    n = int(round(t_end / dt))
    times = [0.0]
    states = [np.asarray(x0, float)]
    x = states[0]
    k = 0
    while k < n:
        m = min(every, n - k)
        if callable(u):
            held = HeldInput.from_block(k, np.array([u((k + j) * dt) for j in range(m)]))
        else:
            held = HeldInput([k], np.asarray(u, dtype=float).reshape(1, -1))
        x = advance(model, x, held, k, k + m, 0.0, dt)
        k += m
        times.append(k * dt)
        states.append(x)
    return np.array(times), np.array(states)
