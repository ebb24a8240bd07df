# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The built-in demo: a 10 s command sequence, as a function of time since the demo started.

The same profile drives the node's demo mode (``node.demo: default``, applied from simulation
time inside the node) and ``uvms_demo_commander`` (published on the command topics).

``default`` (t in s since the start):

* 0 <= t < 4: surge force f_u = 20 N (the vehicle accelerates forward, +x of ``world``);
* 1 <= t < 7: motor torques tau_beta = (0.1, -0.1) sin(pi (t - 1)) N m (the arm swings);
* 5 <= t < 10: sea current (0, 0.3, 0) m/s (the vehicle drifts to +y, cross-flow VIV);
* t >= 10: everything zero (the current returns to ``model.current``); the demo is over.
"""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = ['DEMOS', 'DEMO_CHOICES', 'DemoCommand', 'demo_command', 'demo_duration']


class DemoCommand(NamedTuple):
    """Commands of a demo at one instant.

    ``wrench`` (f_u, f_v, f_w N, tau_p, tau_q, tau_r N m, body FLU), ``motor`` (tau_beta1,
    tau_beta2 N m), ``current`` (m/s, world ENU) or None for "leave it as it is".
    """

    wrench: tuple[float, float, float, float, float, float]
    motor: tuple[float, float]
    current: tuple[float, float, float] | None


_ZERO6 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def _default(t: float) -> DemoCommand:
    wrench = (20.0, 0.0, 0.0, 0.0, 0.0, 0.0) if 0.0 <= t < 4.0 else _ZERO6
    if 1.0 <= t < 7.0:
        s = math.sin(math.pi * (t - 1.0))
        motor = (0.1 * s, -0.1 * s)
    else:
        motor = (0.0, 0.0)
    current = (0.0, 0.3, 0.0) if 5.0 <= t < 10.0 else None
    return DemoCommand(wrench, motor, current)


#: name -> (profile function of time since start, duration in s)
DEMOS = {'default': (_default, 10.0)}
#: values of the ``node.demo`` switch: off, then every demo name (the first is 'on')
DEMO_CHOICES = ('', *DEMOS)


def demo_duration(name: str) -> float:
    """Duration (s) of demo ``name``."""
    return DEMOS[name][1]


def demo_command(name: str, t: float) -> DemoCommand | None:
    """Commands of demo ``name`` at ``t`` s after its start; None once the demo is over."""
    profile, duration = DEMOS[name]
    if t >= duration:
        return None
    return profile(max(t, 0.0))
