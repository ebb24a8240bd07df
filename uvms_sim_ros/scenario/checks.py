# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Figure checks (docs/MODEL.md §8): each claim of the paper as a property of the variant results.

A check is ``fn(run, **params) -> CheckResult(passed, numbers, text)`` registered in
:data:`CHECKS` under its name; a scenario's ``check:`` entry names it and gives its keyword
parameters. Parameters whose value names variants are verified when the YAML is loaded.
Every metric is computed on the sampled outputs (output_rate), with x(0) subtracted where a
change is meant.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
import inspect
import math
from typing import Any

import numpy as np
from uvms_sim_ros.errors import ConfigError

# Vehicle pose and twist columns (the "all vehicle states" of Figs 7a and 9).
VEHICLE_STATES = ('x', 'y', 'z', 'phi', 'theta', 'psi', 'u', 'v', 'w', 'p', 'q', 'r')
EE = ('x_e', 'y_e', 'z_e')


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check: pass/fail, the measured numbers behind it and a sentence."""

    name: str
    passed: bool
    numbers: Mapping = field(default_factory=dict)
    text: str = ''


@dataclass(frozen=True)
class CheckDef:
    """A registered check: the function and which parameters name variants."""

    name: str
    fn: Callable
    variant_params: tuple = ()

    def validate(self, params: Mapping, variant_names: Sequence[str]) -> None:
        """Raise ConfigError (with ``.key``) for unknown/missing parameters or variants."""
        sig = inspect.signature(self.fn)
        accepted = list(sig.parameters)[1:]
        for key in params:
            if key not in accepted:
                exc = ConfigError(f'unknown parameter {key!r}; expected {accepted}')
                exc.key = key
                raise exc
        for pname, p in list(sig.parameters.items())[1:]:
            if p.default is inspect.Parameter.empty and pname not in params:
                raise ConfigError(f'missing parameter {pname!r} (needs {accepted})')
        for pname in self.variant_params:
            if pname not in params:
                continue
            value = params[pname]
            names = value if isinstance(value, list) else [value]
            for n in names:
                if n not in variant_names:
                    exc = ConfigError(f'{pname} names variant {n!r}, but the variants are '
                                      f'{list(variant_names)}')
                    exc.key = pname
                    raise exc


CHECKS: dict = {}


def register(*variant_params: str) -> Callable:
    """Register the decorated function in CHECKS under its name."""
    def deco(fn: Callable) -> Callable:
        CHECKS[fn.__name__] = CheckDef(fn.__name__, fn, tuple(variant_params))
        return fn
    return deco


def _as_list(value: Any) -> list:
    return list(value) if isinstance(value, (list, tuple)) else [value]


def _fmt(x: float) -> str:
    return f'{x:.4g}'


def _matrix(res, quantities: Sequence[str]) -> np.ndarray:
    return np.stack([res[q] for q in quantities], axis=1)


def rms_deviation(res, ref, quantities: Sequence[str]) -> float:
    """RMS over time of the Euclidean distance between two runs' ``quantities``."""
    d = _matrix(res, quantities) - _matrix(ref, quantities)
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def _tail(res, fraction: float) -> np.ndarray:
    t = res.t
    return t >= t[0] + (1.0 - fraction) * (t[-1] - t[0])


def statistic(res, stat: str, quantity: str) -> float:
    """Scalar statistic of one quantity of one run.

    stat: rms | max_abs | max | min | ptp | final | change (final - initial) | mean_tail
    (mean over the last quarter) | max_change (max |q - q(0)|).
    """
    y = res[quantity]
    if stat == 'rms':
        return float(np.sqrt(np.mean(y * y)))
    if stat == 'max_abs':
        return float(np.max(np.abs(y)))
    if stat == 'max':
        return float(np.max(y))
    if stat == 'min':
        return float(np.min(y))
    if stat == 'ptp':
        return float(np.ptp(y))
    if stat == 'final':
        return float(y[-1])
    if stat == 'change':
        return float(y[-1] - y[0])
    if stat == 'mean_tail':
        return float(np.mean(y[_tail(res, 0.25)]))
    if stat == 'max_change':
        return float(np.max(np.abs(y - y[0])))
    raise ConfigError(f'statistic {stat!r} unknown; expected rms, max_abs, max, min, ptp, '
                      f'final, change, mean_tail, max_change')


STATS = ('rms', 'max_abs', 'max', 'min', 'ptp', 'final', 'change', 'mean_tail', 'max_change')


def _ordered(values: Sequence[float], min_ratio: float) -> bool:
    """Return True if values strictly increase, each >= min_ratio x the previous."""
    ok = True
    for a, b in zip(values[:-1], values[1:]):
        ok = ok and b > a and (a <= 0.0 or b >= min_ratio * a)
    return ok


@register('reference', 'order')
def deviation_order(run, reference: str, order: list, quantities: list = ('x_e', 'z_e'),
                    min_ratio: float = 1.0) -> CheckResult:
    """RMS_t of ||q^v - q^reference|| is > 0 and strictly increases along ``order``."""
    ref = run[reference]
    vals = [rms_deviation(run[v], ref, quantities) for v in order]
    numbers = {f'rms_dev[{v}]': x for v, x in zip(order, vals)}
    passed = vals[0] > 0.0 and _ordered(vals, min_ratio)
    ratio = '' if min_ratio == 1.0 else f' (each step at least x{min_ratio:g})'
    text = (f'RMS deviation of ({", ".join(quantities)}) from {reference}: '
            + ' < '.join(f'{v} {_fmt(x)} m' for v, x in zip(order, vals)) + ratio)
    return CheckResult('deviation_order', passed, numbers, text)


@register('order')
def stat_order(run, stat: str, quantities: list, order: list, min_ratio: float = 1.0,
               absolute: bool = False) -> CheckResult:
    """``stat`` of each quantity strictly increases along ``order`` (|stat| if absolute)."""
    numbers = {}
    passed = True
    parts = []
    for q in _as_list(quantities):
        vals = [statistic(run[v], stat, q) for v in order]
        if absolute:
            vals = [abs(x) for x in vals]
        for v, x in zip(order, vals):
            numbers[f'{stat}({q})[{v}]'] = x
        passed = passed and _ordered(vals, min_ratio)
        parts.append(f'{stat}({q}): ' + ' < '.join(f'{v} {_fmt(x)}' for v, x in zip(order, vals)))
    return CheckResult('stat_order', passed, numbers, '; '.join(parts))


def loop_area(res, joint: int, omega: float, periods: float) -> float:
    """Area of the Gamma-delta loop over the last ``periods`` periods 2 pi/omega (N m rad).

    The area enclosed by the closed curve, |∮ Gamma d delta| / periods, by the trapezoid rule
    (the hysteretic energy dissipated per cycle).
    """
    t = res.t
    mask = t >= t[-1] - periods * 2.0 * math.pi / omega - 1e-9
    d = res[f'delta{joint}'][mask]
    g = res[f'gamma{joint}'][mask]
    work = np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(d))
    return float(abs(work) / periods)


@register('order')
def loop_area_order(run, order: list, omega: float, joint: int = 1,
                    periods: float = 2.0) -> CheckResult:
    """Gamma-delta loop area per cycle over the last periods strictly increases along order."""
    vals = [loop_area(run[v], joint, omega, periods) for v in order]
    numbers = {f'loop_area[{v}]': x for v, x in zip(order, vals)}
    passed = vals[0] > 0.0 and _ordered(vals, 1.0)
    text = (f'Gamma-delta loop area of joint {joint} per cycle (last {periods:g} periods): '
            + ' < '.join(f'{v} {_fmt(x)} N m rad' for v, x in zip(order, vals)))
    return CheckResult('loop_area_order', passed, numbers, text)


@register('variants')
def stays(run, variants: list, quantities: list, tol: float = 0.0,
          relative: list = ()) -> CheckResult:
    """max_t |q(t) - q(0)| <= tol for every quantity of every variant.

    ``relative``: quantities whose change may be at most tol x max |change| of these.
    """
    numbers = {}
    worst = 0.0
    scale = 1.0
    for v in _as_list(variants):
        res = run[v]
        if relative:
            scale = max(statistic(res, 'max_change', q) for q in _as_list(relative))
        for q in _as_list(quantities):
            dev = statistic(res, 'max_change', q)
            numbers[f'max|d{q}|[{v}]'] = dev
            worst = max(worst, dev / scale if scale > 0 else dev)
    rel = f' x max change of {list(relative)}' if relative else ''
    passed = worst <= tol
    text = (f'max change of {list(_as_list(quantities))} in {list(_as_list(variants))}: '
            f'{_fmt(worst)} (limit {_fmt(tol)}{rel})')
    return CheckResult('stays', passed, numbers, text)


@register('variants')
def changes(run, variants: list, quantities: list, min_change: float) -> CheckResult:
    """max_t |q(t) - q(0)| >= min_change for every quantity of every variant."""
    numbers = {}
    least = math.inf
    for v in _as_list(variants):
        for q in _as_list(quantities):
            dev = statistic(run[v], 'max_change', q)
            numbers[f'max|d{q}|[{v}]'] = dev
            least = min(least, dev)
    text = (f'smallest max change of {list(_as_list(quantities))}: {_fmt(least)} '
            f'(at least {_fmt(min_change)})')
    return CheckResult('changes', least >= min_change, numbers, text)


@register('variants')
def monotonic(run, variants: list, quantity: str, increasing: bool = True,
              skip: float = 0.0) -> CheckResult:
    """q(t) is non-decreasing (or non-increasing) for t >= skip, and not constant."""
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        y = res[quantity][res.t >= skip]
        d = np.diff(y) if increasing else -np.diff(y)
        numbers[f'min step d{quantity}[{v}]'] = float(np.min(d))
        numbers[f'total d{quantity}[{v}]'] = float(abs(y[-1] - y[0]))
        passed = passed and bool(np.all(d >= 0.0)) and y[-1] != y[0]
    word = 'increases' if increasing else 'decreases'
    return CheckResult('monotonic', passed, numbers,
                       f'{quantity} {word} monotonically in {list(_as_list(variants))}')


@register('variants')
def approaches(run, variants: list, quantity: str, channel: str,
               min_fraction: float = 0.5, overshoot: float = 1e-3) -> CheckResult:
    """Check that q rises monotonically towards the input ``channel`` value V (>= fraction V)."""
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        target = float(run.scenario.variant(v).inputs[channel].value(res.t[-1]))
        y = res[quantity]
        frac = float(y[-1] / target)
        numbers[f'{quantity}(T)/{channel}[{v}]'] = frac
        passed = (passed and bool(np.all(np.diff(y) >= -1e-12)) and frac >= min_fraction
                  and float(np.max(y)) <= target * (1.0 + overshoot))
    return CheckResult('approaches', passed, numbers,
                       f'{quantity} rises towards the current {channel}; final fraction '
                       + ', '.join(f'{_fmt(x)}' for x in numbers.values()))


def terminal_speed_value(params, axis: str, force: float) -> float:
    """Speed (m/s) where linear and quadratic hull drag balance ``force`` (docs/MODEL.md §5.3-4).

    surge: c_u U + 1/2 rho C_d,ax (pi D^2/4) U^2 = F; sway/heave: c U + 1/2 rho C_d D L U^2 = F.
    """
    i = {'u': 0, 'v': 1, 'w': 2}[axis]
    c = params.hull_damping[i]
    if axis == 'u':
        k = 0.5 * params.rho * params.C_d_axial * math.pi * params.d_v ** 2 / 4.0
    else:
        k = 0.5 * params.rho * params.C_d * params.d_v * params.l_v
    if not params.quadratic_drag:
        k = 0.0
    if k == 0.0:
        return force / c if c > 0 else math.inf
    return (-c + math.sqrt(c * c + 4.0 * k * force)) / (2.0 * k)


@register('variant')
def terminal_speed(run, variant: str, axis: str, force: float, rtol: float = 0.02,
                   window: float = 5.0) -> CheckResult:
    """Check the terminal speed: hull drag balances ``force``.

    The body speed ``axis`` (u, v or w) averaged over the last ``window`` s is within rtol of
    :func:`terminal_speed_value`.
    """
    res = run[variant]
    pred = terminal_speed_value(res.params, axis, force)
    y = res[axis][res.t >= res.t[-1] - window]
    meas = float(np.mean(y))
    err = abs(meas - pred) / pred
    numbers = {f'{axis}_end[{variant}]': meas, 'terminal_speed': pred, 'rel_error': err}
    return CheckResult('terminal_speed', err <= rtol, numbers,
                       f'{axis} at the end {_fmt(meas)} m/s vs drag-balance terminal speed '
                       f'{_fmt(pred)} m/s (rel. error {_fmt(err)}, limit {rtol:g})')


@register('variants')
def follows(run, variants: list, quantity: str, leader: str, rtol: float = 0.05) -> CheckResult:
    """Check that the change of ``quantity`` tracks the change of ``leader``.

    max_t |(q - q0) - (l - l0)| <= rtol x max_t |l - l0|, and the leader moves at all.
    """
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        q = res[quantity] - res[quantity][0]
        lead = res[leader] - res[leader][0]
        scale = float(np.max(np.abs(lead)))
        err = float(np.max(np.abs(q - lead)))
        rel = err / scale if scale > 0 else math.inf
        numbers[f'rel_mismatch[{v}]'] = rel
        numbers[f'max|d{leader}|[{v}]'] = scale
        passed = passed and rel <= rtol
    return CheckResult('follows', passed, numbers,
                       f'{quantity} follows {leader}: relative mismatch '
                       + ', '.join(_fmt(numbers[f'rel_mismatch[{v}]'])
                                   for v in _as_list(variants)) + f' (limit {rtol:g})')


def _detrend(t: np.ndarray, y: np.ndarray, deg: int = 3) -> np.ndarray:
    """Remove a low-order polynomial trend (the drift) to expose the oscillation."""
    tn = (t - t[0]) / max(t[-1] - t[0], 1e-12)
    return y - np.polyval(np.polyfit(tn, y, deg), tn)


def oscillation_half_cycles(t: np.ndarray, y: np.ndarray) -> int:
    """Count the sign changes of the velocity of detrended ``y`` (its extrema)."""
    yd = _detrend(t, y)
    dy = np.diff(yd)
    s = np.sign(dy[np.abs(dy) > 1e-15 * max(1.0, float(np.max(np.abs(yd))))])
    return int(np.sum(s[1:] != s[:-1]))


@register('variants')
def viv_oscillation(run, variants: list, quantity: str, rtol: float = 0.15) -> CheckResult:
    """``quantity`` oscillates at the VIV frequency 2 pi St U_perp / D (docs/MODEL.md §5.6).

    The number of extrema of the detrended signal equals the phase advance of the integrated
    VIV phase (phi_vs(T) - phi_vs(0)) / pi within rtol.
    """
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        measured = oscillation_half_cycles(res.t, res[quantity])
        predicted = float((res['phi_vs'][-1] - res['phi_vs'][0]) / math.pi)
        err = abs(measured - predicted) / max(predicted, 1e-12)
        numbers[f'extrema[{v}]'] = measured
        numbers[f'phase/pi[{v}]'] = predicted
        numbers[f'ptp_detrended({quantity})[{v}]'] = float(np.ptp(_detrend(res.t, res[quantity])))
        passed = passed and predicted >= 4.0 and err <= rtol
    return CheckResult('viv_oscillation', passed, numbers,
                       f'{quantity} extrema vs VIV phase advance/pi: '
                       + ', '.join(f'{v} {numbers[f"extrema[{v}]"]} vs '
                                   f'{_fmt(numbers[f"phase/pi[{v}]"])}'
                                   for v in _as_list(variants)))


@register('variants')
def transmitted(run, variants: list, quantity: str, leader: str,
                min_ratio: float = 0.5) -> CheckResult:
    """Check that the oscillation of ``leader`` reaches ``quantity``.

    Detrended peak-to-peak of quantity >= min_ratio x that of leader, and the leader
    oscillates at all (> 1e-6).
    """
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        a = float(np.ptp(_detrend(res.t, res[leader])))
        b = float(np.ptp(_detrend(res.t, res[quantity])))
        numbers[f'ptp_detrended({leader})[{v}]'] = a
        numbers[f'ptp_detrended({quantity})[{v}]'] = b
        passed = passed and a > 1e-6 and b >= min_ratio * a
    return CheckResult('transmitted', passed, numbers,
                       f'oscillation of {leader} transmitted to {quantity} (detrended '
                       f'peak-to-peak): ' + ', '.join(
                           f'{v} {_fmt(numbers[f"ptp_detrended({leader})[{v}]"])} -> '
                           f'{_fmt(numbers[f"ptp_detrended({quantity})[{v}]"])} m'
                           for v in _as_list(variants)))


@register('variant')
def static_angle(run, variant: str, quantity: str, torque: float, rtol: float = 0.1,
                 decay: bool = True) -> CheckResult:
    """Check the angle oscillates about asin(torque / (B z_b)) (docs/MODEL.md §5.1).

    The mean over the last quarter is within rtol of it; if ``decay``, the peak-to-peak of
    the last quarter is smaller than that of the first quarter.
    """
    res = run[variant]
    p = res.params
    weight = p.m_v * p.g  # trim buoyancy: B = W
    zb = p.r_b[2] - p.r_g[2]
    target = math.asin(torque / (weight * zb))
    y = res[quantity]
    mean = float(np.mean(y[_tail(res, 0.25)]))
    first = res.t <= res.t[0] + 0.25 * (res.t[-1] - res.t[0])
    ptp_first = float(np.ptp(y[first]))
    ptp_last = float(np.ptp(y[_tail(res, 0.25)]))
    err = abs(mean - target) / abs(target)
    passed = err <= rtol and (not decay or ptp_last < ptp_first)
    numbers = {'static_angle': target, f'mean_tail({quantity})': mean, 'rel_error': err,
               'ptp_first_quarter': ptp_first, 'ptp_last_quarter': ptp_last}
    return CheckResult('static_angle', passed, numbers,
                       f'{quantity} mean over the last quarter {_fmt(mean)} rad vs static '
                       f'asin(tau/(W z_b)) = {_fmt(target)} rad (rel. error {_fmt(err)}); '
                       f'peak-to-peak {_fmt(ptp_first)} -> {_fmt(ptp_last)} rad')


@register('variant')
def circle(run, variant: str, rtol: float = 0.02, min_turns: float = 1.0) -> CheckResult:
    """(x_e, y_e) traces a circle of radius s_u about the vehicle centre as psi grows.

    Radius: sqrt((x_e - x)^2 + (y_e - y)^2) stays within rtol of s_u; the unwrapped yaw turns
    at least ``min_turns`` full turns; x_e and y_e each sweep about 2 s_u.
    """
    res = run[variant]
    s_u = res.params.s_u
    radius = np.hypot(res['x_e'] - res['x'], res['y_e'] - res['y'])
    err = float(np.max(np.abs(radius - s_u)) / s_u)
    turns = float(np.abs(np.unwrap(res['psi'])[-1] - res['psi'][0]) / (2.0 * math.pi))
    ptp_x = float(np.ptp(res['x_e']))
    ptp_y = float(np.ptp(res['y_e']))
    passed = (err <= rtol and turns >= min_turns
              and min(ptp_x, ptp_y) >= 2.0 * s_u * (1.0 - rtol) - 1e-9)
    numbers = {'s_u': s_u, 'max_rel_radius_error': err, 'yaw_turns': turns,
               'ptp(x_e)': ptp_x, 'ptp(y_e)': ptp_y}
    return CheckResult('circle', passed, numbers,
                       f'EE radius about the vehicle centre = s_u = {s_u:g} m within '
                       f'{_fmt(err)}; yaw turns {_fmt(turns)}; ptp x_e {_fmt(ptp_x)} m, '
                       f'y_e {_fmt(ptp_y)} m')


@register('variant')
def no_decay(run, variant: str, quantity: str, min_ratio: float = 0.9) -> CheckResult:
    """Peak-to-peak of the last quarter >= min_ratio x that of the first quarter."""
    res = run[variant]
    y = res[quantity]
    first = res.t <= res.t[0] + 0.25 * (res.t[-1] - res.t[0])
    a, b = float(np.ptp(y[first])), float(np.ptp(y[_tail(res, 0.25)]))
    ratio = b / a if a > 0 else 0.0
    return CheckResult('no_decay', ratio >= min_ratio,
                       {'ptp_first_quarter': a, 'ptp_last_quarter': b, 'ratio': ratio},
                       f'{quantity} peak-to-peak first/last quarter {_fmt(a)} / {_fmt(b)} '
                       f'(ratio {_fmt(ratio)} >= {min_ratio:g})')


@register('a', 'b')
def differ_mainly_in(run, a: str, b: str, main: list, others: list,
                     min_rms: float = 1e-4) -> CheckResult:
    """Check the runs differ (RMS > min_rms), each ``main`` quantity more than any other."""
    ra, rb = run[a], run[b]
    rms = {q: rms_deviation(ra, rb, [q]) for q in list(main) + list(others)}
    numbers = {f'rms_diff({q})': x for q, x in rms.items()}
    lo = min(rms[q] for q in main)
    hi = max(rms[q] for q in others) if others else 0.0
    passed = lo > min_rms and lo > hi
    return CheckResult('differ_mainly_in', passed, numbers,
                       f'{a} vs {b}: RMS difference ' + ', '.join(
                           f'{q} {_fmt(x)} m' for q, x in rms.items()))


def run_checks(run) -> list:
    """Evaluate every check of ``run.scenario`` on ``run``; return the CheckResults."""
    return [CHECKS[spec.name].fn(run, **dict(spec.params)) for spec in run.scenario.checks]
