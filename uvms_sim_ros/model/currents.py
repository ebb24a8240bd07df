# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The sea current of a model as a function of time (docs/MODEL.md §3.3).

A :class:`CurrentSource` gives the uniform current V_c(t) (m/s, world ENU) that fills the
current columns of the input rows when a caller gives only the actuator inputs
(``UVMSModel.step_n(x, u[:8], ...)``, the scenario runner): the ``current`` model parameter
is honoured everywhere the model is driven, not only by the node.
"""

from __future__ import annotations

import numpy as np
from uvms_sim_ros.model.layout import NU_ACTUATOR, NU_INPUT, U_CURRENT
from uvms_sim_ros.model.params import UVMSParams

__all__ = ['ConstantCurrent', 'CurrentSource', 'current_source']


class CurrentSource:
    """A current V_c(t) (m/s, world ENU); subclasses give :meth:`values`."""

    #: True when V_c does not depend on time (one input row serves every step)
    constant = True

    def values(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """Return V_c at the times ``t`` (s), shape (len(t), 3)."""
        raise NotImplementedError

    def rows(self, actuators: np.ndarray, t0: float, dt: float) -> np.ndarray:
        """Return full inputs: the (n, 8) actuator inputs and the current at each step.

        Row k holds from t0 + k dt and carries V_c(t0 + k dt).
        """
        act = np.atleast_2d(np.asarray(actuators, dtype=float))
        out = np.zeros((act.shape[0], NU_INPUT))
        out[:, :NU_ACTUATOR] = act
        out[:, U_CURRENT] = self.values(t0 + dt * np.arange(act.shape[0]))
        return out


class ConstantCurrent(CurrentSource):
    """V_c(t) = the ``current`` parameter."""

    def __init__(self, current: tuple[float, ...]) -> None:
        """Hold ``current`` (3 values, m/s, world ENU)."""
        self.current = np.array(current, dtype=float).reshape(3)

    def values(self, t: np.ndarray) -> np.ndarray:
        """Return the constant current at every time in ``t``."""
        return np.broadcast_to(self.current, (np.size(t), 3)).copy()


def current_source(params: UVMSParams) -> CurrentSource:
    """Return the current of ``params``."""
    return ConstantCurrent(params.current)
