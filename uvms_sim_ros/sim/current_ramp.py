# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The node's current: a change on ``cmd/current`` or ``model.current`` ramps (docs/MODEL.md §3.4).

A step of the current would be an infinite water acceleration: the fluid-acceleration force
of docs/MODEL.md §3.4 would be an impulse. The node instead moves the current linearly from
its present value to the new one over ``node.current_ramp_time`` seconds of simulation time
(at least one control period). Each control period's input row carries the current at the
period's start and its rate (``current_rate_*``), so the kernels see a continuous, piecewise
linear current; the rows are recorded as ``applied_input`` and re-simulate exactly. A ramp
time of 0 applies a change at once, as a current held from the next period on, without the
fluid-acceleration force of the change. With a ``current_model`` that changes by itself
(Gauss-Markov, table) the loop adds the model's deviation from the ``current`` parameter to
the ramped command current (docs/MODEL.md §3.5).
"""

from __future__ import annotations

import numpy as np
from uvms_sim_ros.model.layout import U_CURRENT, U_CURRENT_RATE

__all__ = ['CurrentRamp']


class CurrentRamp:
    """The ramped current of the node's input rows (module docstring).

    Args:
        ramp_time: ``node.current_ramp_time`` (s), >= 0; live (:attr:`ramp_time`).
        period: the control period (s), P = n dt.
        current: the current at the start (m/s, world ENU).

    """

    def __init__(self, ramp_time: float, period: float, current: np.ndarray) -> None:
        """Start at rest at ``current``."""
        self.ramp_time = float(ramp_time)
        self.period = float(period)
        self.reset(current)

    def reset(self, current: np.ndarray) -> None:
        """Jump to ``current`` without a ramp (the node's ``~/reset``)."""
        self.value = np.array(current, dtype=float).reshape(3)
        self.target = self.value.copy()
        self.slope = np.zeros(3)
        self.rate = np.zeros(3)
        self._moving = False

    @property
    def idle(self) -> bool:
        """Tell whether the current rests at its target: the last period had no rate.

        (:meth:`fill` gives a rate whenever the current is not at its target.) A flag kept
        by :meth:`fill`, not a look at the rate: the loop asks every control period.
        """
        return not self._moving

    def fill(self, u: np.ndarray) -> None:
        """Turn the target current in ``u[U_CURRENT]`` into this period's current and rate.

        Call once per control period with the commanded input (its current is the target),
        before stepping; :meth:`advance` after the period.
        """
        target = np.array(u[U_CURRENT], dtype=float)
        if not np.array_equal(target, self.target):
            self.target = target
            self.slope = (target - self.value) / max(self.ramp_time, self.period)
        if self.ramp_time <= 0.0:
            self.value = self.target.copy()
            self.slope[:] = 0.0
        remaining = self.target - self.value
        last = np.abs(remaining) <= np.abs(self.slope) * self.period * (1.0 + 1e-12)
        self.rate = np.where(last, remaining / self.period, self.slope)
        self._moving = bool(self.rate.any())
        u[U_CURRENT] = self.value
        u[U_CURRENT_RATE] = self.rate

    def advance(self) -> None:
        """Move the current to the end of the period just stepped."""
        rate = self.rate
        if not self._moving:
            return
        end = self.value + rate * self.period
        done = np.abs(self.target - end) <= 1e-12 * np.maximum(1.0, np.abs(self.target))
        self.value = np.where(done, self.target, end)
        self.slope = np.where(done, 0.0, self.slope)
