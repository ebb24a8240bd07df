# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Checks of the current models (docs/MODEL.md §3.4-§3.6): registered in ``checks.CHECKS``.

The water a variant ran in is rebuilt from its parameters (the model's own current and, for
a depth profile, P at the hull's depth), so the checks compare the vehicle and arm with the
water they were in, whatever the model.
"""

from __future__ import annotations

import numpy as np
from uvms_sim_ros.model import UVMSModel
from uvms_sim_ros.model.currents import load_current_profile
from uvms_sim_ros.scenario.checks import _as_list, _fmt, _tail, CheckResult, register

__all__ = ['arm_trails_in_shear', 'drifts_with_water', 'water_at_hull']


def water_at_hull(res) -> np.ndarray:
    """Return (len(t), 3): the water velocity at the hull's origin over the run (m/s, world)."""
    p = res.params
    v = UVMSModel(p).current.values(res.t)
    if p.current_model == 'profile':
        knots = load_current_profile(p.current_profile)
        for k in range(3):
            v[:, k] += np.interp(res['z'], knots[:, 0], knots[:, 1 + k])
    return v


@register('variants')
def drifts_with_water(run, variants: list, rtol: float = 0.1,
                      fraction: float = 0.5) -> CheckResult:
    """Check that the vehicle's mean world velocity over the tail is the water's at the hull.

    Over the last ``fraction`` of the run: |mean(dp/dt) - mean(V_w)| <= rtol |mean(V_w)|,
    with dp/dt the displacement over the window divided by its length.
    """
    numbers = {}
    worst = 0.0
    for v in _as_list(variants):
        res = run[v]
        tail = _tail(res, fraction)
        t = res.t[tail]
        span = t[-1] - t[0]
        drift = np.array([res[q][tail][-1] - res[q][tail][0] for q in ('x', 'y', 'z')]) / span
        water = water_at_hull(res)[tail].mean(axis=0)
        err = float(np.linalg.norm(drift - water) / np.linalg.norm(water))
        numbers[f'|v - V_w|/|V_w|[{v}]'] = err
        worst = max(worst, err)
    return CheckResult('drifts_with_water', worst <= rtol, numbers,
                       f'vehicle drift against the water at the hull over the last '
                       f'{fraction:g} of the run: worst relative error {_fmt(worst)} '
                       f'(limit {_fmt(rtol)})')


@register('variant', 'reference')
def arm_trails_in_shear(run, variant: str, reference: str, quantity: str = 'alpha1',
                        min_change: float = 1e-3) -> CheckResult:
    """Check that in a sheared current the arm, in slower water below the hull, trails.

    ``quantity`` exceeds that of the ``reference`` run (the same water at the hull, uniform)
    by at least ``min_change`` (rad) on average over the last half, towards the slower water.
    """
    res, ref = run[variant], run[reference]
    tail = _tail(res, 0.5)
    diff = float(np.mean(res[quantity][tail] - ref[quantity][tail]))
    # alpha1 about +j: a link hanging down (pi/2) pushed back (-x) turns to larger alpha1
    passed = diff >= min_change
    return CheckResult('arm_trails_in_shear', passed, {f'mean d{quantity}': diff},
                       f'mean {quantity} over the last half, {variant} - {reference}: '
                       f'{_fmt(diff)} rad (at least {_fmt(min_change)})')
