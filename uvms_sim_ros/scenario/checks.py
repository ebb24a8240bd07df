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
from dataclasses import dataclass, field, replace
import inspect
import math
from typing import Any

import numpy as np
from uvms_sim_ros.config.spec import suggest
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import UVMSModel
from uvms_sim_ros.model.rotations import quat_xyzw_to_rot as _quat_to_rot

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
    #: the scenario file's ``expect``: False for a claim the model is known not to reproduce
    expected: bool = True
    because: str = ''

    @property
    def as_expected(self) -> bool:
        """Return whether the outcome is the one the scenario file declares."""
        return self.passed == self.expected

    @property
    def verdict(self) -> str:
        """Return 'reproduces', 'does not reproduce' or a FAIL naming the surprise."""
        if self.passed and self.expected:
            return 'reproduces'
        if not self.passed and not self.expected:
            return 'does not reproduce'
        return 'FAIL' if self.expected else 'FAIL (expected not to reproduce, but passes)'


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
                exc = ConfigError(f'unknown parameter {key!r}{suggest(str(key), accepted)}; '
                                  f'expected {accepted}')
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
    (mean over the last quarter) | max_change (max |q - q(0)|) | ptp_detrended (peak-to-peak
    after removing a cubic trend, the oscillation about a drift).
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
    if stat == 'ptp_detrended':
        return float(np.ptp(_detrend(res.t, y)))
    raise ConfigError(f'statistic {stat!r} unknown; expected one of {list(STATS)}')


STATS = ('rms', 'max_abs', 'max', 'min', 'ptp', 'final', 'change', 'mean_tail', 'max_change',
         'ptp_detrended')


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
    VIV phase (phi_vs(T) - phi_vs(0)) / pi within rtol. A self-consistency check only (it
    reads the model's own phase and has no amplitude floor): the shipped figures use
    :func:`viv_frequency`, which compares with St, the measured speed and an amplitude.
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
    out = []
    for spec in run.scenario.checks:
        res = CHECKS[spec.name].fn(run, **dict(spec.params))
        out.append(replace(res, expected=spec.expect == 'pass', because=spec.because))
    return out


# -- checks against independent references (closed forms, estimates, paper constants) -------

def _lstsq_gain(x: np.ndarray, y: np.ndarray) -> float:
    """Least-squares gain g of y ~ g x through the origin (0 if x is identically 0)."""
    den = float(np.dot(x, x))
    return float(np.dot(x, y) / den) if den > 0.0 else 0.0


def _within(value: float, target: float, rtol: float) -> bool:
    """Return True if value is finite and |value - target| <= rtol |target|."""
    return math.isfinite(value) and abs(value - target) <= rtol * abs(target)


@register('variants')
def amplification(run, variants: list, quantities: list, channels: list,
                  rtol: float = 0.15, window: float = 0.5) -> CheckResult:
    """Check the transmitted torque = N x motor torque (docs/MODEL.md §4, consistent gearing).

    With the link at rest or at a steady rate, the drive transmits tau_n = N (tau_beta,n -
    c_beta beta_dot_n) ~ N tau_beta,n. The mean of each quantity over the last ``window``
    fraction of the run is within rtol of N x the mean of its input channel.
    """
    numbers = {}
    parts = []
    passed = True
    for v in _as_list(variants):
        res = run[v]
        tail = _tail(res, window)
        for q, ch in zip(_as_list(quantities), _as_list(channels)):
            u = run.scenario.variant(v).inputs[ch].value(res.t[tail])
            target = res.params.N * float(np.mean(u))
            meas = float(np.mean(res[q][tail]))
            ratio = meas / target if target else math.inf
            numbers[f'mean({q})/(N {ch})[{v}]'] = ratio
            parts.append(f'{q} {v} {_fmt(ratio)}')
            passed = passed and _within(meas, target, rtol)
    return CheckResult('amplification', passed, numbers,
                       'transmitted torque / (N x motor torque), mean over the last '
                       f'{window:g} of the run: ' + ', '.join(parts) + f' (1 within {rtol:g})')


def signed_loop_work(res, joint: int, omega: float, periods: float) -> tuple:
    """Return (W, W / (ptp delta x ptp Gamma)) over the last ``periods`` periods 2 pi/omega.

    W = ∮ Gamma d delta / periods (N m rad) is the work done on the spring element per cycle:
    positive for a dissipating (passive) hysteresis, about 0 for an elastic spring, negative
    for an energy-generating element. The second number is W relative to the bounding box of
    the loop (a rectangle gives 1, an ellipse pi/4, a line 0).
    """
    t = res.t
    mask = t >= t[-1] - periods * 2.0 * math.pi / omega - 1e-9
    d = res[f'delta{joint}'][mask]
    g = res[f'gamma{joint}'][mask]
    work = float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(d))) / periods
    box = float(np.ptp(d) * np.ptp(g))
    return work, (work / box if box > 0.0 else 0.0)


@register('variants')
def hysteresis_loop(run, variants: list, omega: float, joint: int = 1, periods: float = 2.0,
                    min_fill: float = 0.05) -> CheckResult:
    """Check the Γ–δ curve is a dissipating loop, not a line (docs/MODEL.md §4.3, §9.4).

    For every variant the work per cycle ∮ Γ dδ is positive and at least ``min_fill`` of the
    loop's bounding box ptp δ x ptp Γ: an elastic spring (sigma = 1) encloses only
    integration residue, an energy-generating element (the |z| form of eq 19) a negative area.
    """
    numbers = {}
    passed = True
    for v in _as_list(variants):
        work, fill = signed_loop_work(run[v], joint, omega, periods)
        numbers[f'work_per_cycle[{v}]'] = work
        numbers[f'fill[{v}]'] = fill
        passed = passed and fill >= min_fill
    return CheckResult('hysteresis_loop', passed, numbers,
                       f'joint {joint} ∮Γdδ per cycle / bounding box: ' + ', '.join(
                           f'{v} {_fmt(numbers[f"fill[{v}]"])}' for v in _as_list(variants))
                       + f' (at least {min_fill:g}; elastic 0, energy-generating < 0)')


@register('a', 'b', 'reference')
def deviation_ratio(run, a: str, b: str, reference: str, quantities: list = ('x_e', 'z_e'),
                    min_ratio: float = 0.05) -> CheckResult:
    """RMS ||q^a - q^b|| >= min_ratio x RMS ||q^b - q^reference||.

    Fig 6 at equal everything else: a = hysteretic, b = torsional with the same K, c_j and
    friction, reference = rigid. The hysteresis must change the response by at least
    min_ratio of the flexible joint's own deviation from rigid.
    """
    d_ab = rms_deviation(run[a], run[b], quantities)
    d_b = rms_deviation(run[b], run[reference], quantities)
    ratio = d_ab / d_b if d_b > 0 else 0.0
    numbers = {f'rms_dev[{a} vs {b}]': d_ab, f'rms_dev[{b} vs {reference}]': d_b,
               'ratio': ratio}
    return CheckResult('deviation_ratio', ratio >= min_ratio, numbers,
                       f'RMS ({", ".join(quantities)}) {a} vs {b} {_fmt(d_ab)} m = '
                       f'{_fmt(ratio)} x {b} vs {reference} {_fmt(d_b)} m '
                       f'(at least {min_ratio:g})')


def _current_body(run, variant: str, res) -> np.ndarray:
    """Sea current (n, 3) in body coordinates at the sample times (inputs + parameter)."""
    inputs = run.scenario.variant(variant).inputs
    world = np.stack([np.broadcast_to(
        np.asarray(inputs[ch].value(res.t), dtype=float) if ch in inputs else 0.0,
        res.t.shape) + res.params.current[i]
        for i, ch in enumerate(('current_x', 'current_y', 'current_z'))], axis=1)
    q = np.stack([res[c] for c in ('qx', 'qy', 'qz', 'qw')], axis=1)
    from_body = _rotations(q)
    return np.einsum('nji,nj->ni', from_body, world)


def viv_reference_amplitude(res, strouhal: float) -> float:
    """Inertia-limited VIV amplitude A = rho C_l D^3 L / (8 pi^2 St^2 m_eff) (m).

    docs/MODEL.md §5.6: the lift 1/2 rho C_l D L U^2 cos(omega t) at omega = 2 pi St U / D
    on the free, neutral hull of cross-flow mass m_eff (the model's sway mass at t = 0: hull,
    added mass, arm payload) gives A = F / (m_eff omega^2), whatever U is.
    """
    p = res.params
    m_eff = _sway_mass(p)
    return p.rho * p.C_l * p.d_v ** 3 * p.l_v / (8.0 * math.pi ** 2 * strouhal ** 2 * m_eff)


@register('variants')
def viv_frequency(run, variants: list, quantity: str, strouhal: float, rtol: float = 0.15,
                  amplitude_range: list = (0.5, 2.0)) -> CheckResult:
    """Check ``quantity`` vibrates at f = St U_perp / D with the inertia-limited amplitude.

    Independent of the model's VIV phase state: U_perp(t) is the cross-flow speed of the
    hull relative to the current, from the sampled body velocities; the predicted number of
    extrema is ∫ 2 St U_perp / D dt with the paper's ``strouhal`` (Table I), not the model's
    parameter. The detrended half peak-to-peak must lie within ``amplitude_range`` x
    :func:`viv_reference_amplitude` (an amplitude floor: round-off never counts as VIV).
    """
    numbers = {}
    passed = True
    lo, hi = (float(x) for x in amplitude_range)
    for v in _as_list(variants):
        res = run[v]
        cur = _current_body(run, v, res)
        u_perp = np.hypot(res['v'] - cur[:, 1], res['w'] - cur[:, 2])
        pred = float(np.trapezoid(2.0 * strouhal * u_perp / res.params.d_v, res.t))
        meas = oscillation_half_cycles(res.t, res[quantity])
        amp = 0.5 * float(np.ptp(_detrend(res.t, res[quantity])))
        ref = viv_reference_amplitude(res, strouhal)
        err = abs(meas - pred) / max(pred, 1e-12)
        numbers[f'extrema[{v}]'] = meas
        numbers[f'predicted[{v}]'] = pred
        numbers[f'amplitude[{v}]'] = amp
        numbers[f'amplitude/estimate[{v}]'] = amp / ref
        passed = passed and pred >= 4.0 and err <= rtol and lo <= amp / ref <= hi
    return CheckResult('viv_frequency', passed, numbers,
                       f'{quantity}: extrema vs 2 St U_perp/D integrated (St = {strouhal:g}), '
                       f'amplitude vs the inertia-limited estimate: ' + ', '.join(
                           f'{v} {numbers[f"extrema[{v}]"]} vs '
                           f'{_fmt(numbers[f"predicted[{v}]"])}, '
                           f'{_fmt(1e3 * numbers[f"amplitude[{v}]"])} mm = '
                           f'{_fmt(numbers[f"amplitude/estimate[{v}]"])} x estimate'
                           for v in _as_list(variants))
                       + f' (within {rtol:g}; amplitude {lo:g}-{hi:g} x)')


def surge_closed_form(params, mass: float, current: float, t: np.ndarray) -> np.ndarray:
    """Surge speed u(t) of a vehicle released at rest in a current U (m/s).

    M du/dt = c s + k s^2 with the slip s = U - u (linear hull damping c, quadratic axial drag
    k = 1/2 rho C_d,ax pi D^2/4, docs/MODEL.md §5.3-4), s(0) = U:
    s(t) = c U e^(-c t/M) / (c + k U (1 - e^(-c t/M))).
    """
    c = params.hull_damping[0]
    k = 0.5 * params.rho * params.C_d_axial * math.pi * params.d_v ** 2 / 4.0
    if not params.quadratic_drag:
        k = 0.0
    if c == 0.0:
        s = current / (1.0 + k * current * t / mass)
    else:
        e = np.exp(-c * t / mass)
        s = c * current * e / (c + k * current * (1.0 - e))
    return current - s


@register('variants')
def current_closed_form(run, variants: list, channel: str, rtol: float = 0.02) -> CheckResult:
    """Surge speed u(t) follows :func:`surge_closed_form` within rtol x U at every sample.

    M is the vehicle's surge mass at t = 0 (hull, added mass, frozen arm payload). The
    current speed U is the variant's ``channel`` input.
    """
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        target = float(run.scenario.variant(v).inputs[channel].value(res.t[-1]))
        pred = surge_closed_form(res.params, _surge_mass(res.params), target, res.t)
        err = float(np.max(np.abs(res['u'] - pred))) / target
        numbers[f'u(T)/U[{v}]'] = float(res['u'][-1] / target)
        numbers[f'closed_form(T)/U[{v}]'] = float(pred[-1] / target)
        numbers[f'max|u - closed form|/U[{v}]'] = err
        passed = passed and err <= rtol
    return CheckResult('current_closed_form', passed, numbers,
                       'surge speed vs the closed form of drag-limited acceleration in the '
                       'current: ' + ', '.join(
                           f'{v} u(T)/U {_fmt(numbers[f"u(T)/U[{v}]"])} vs '
                           f'{_fmt(numbers[f"closed_form(T)/U[{v}]"])}, max error '
                           f'{_fmt(numbers[f"max|u - closed form|/U[{v}]"])} U'
                           for v in _as_list(variants)) + f' (limit {rtol:g} U)')


@register('variant', 'reference')
def pitch_coupling(run, variant: str, reference: str, stiffness: float, omega: float = 0.0,
                   rtol: float = 0.3) -> CheckResult:
    """Check the k_m spring pitches the vehicle towards link 1 as a driven pitch mode would.

    docs/MODEL.md §6 (mode km): the body moment k_m ((alpha1 - alpha1(0)) - theta) on a
    vehicle of hydrostatic pitch stiffness ``stiffness`` = K_theta = W (z_b - z_g) (N m/rad,
    the paper's Table I value, given in the file) and pitch inertia I_theta (the model's
    M_qq at t = 0: hull, added mass, frozen payload) gives at the drive frequency ``omega``
    (rad/s) theta = g d alpha1 with g = k_m / |K_theta + k_m - I_theta omega^2|. The
    least-squares gain of theta on d alpha1 must be within rtol of g: a reversed reaction
    torque gives a negative gain, a stiffer pitch a smaller one. Also reported: the part of
    the EE deviation from ``reference`` due to the vehicle's own motion.
    """
    res, ref = run[variant], run[reference]
    k_m = res.params.k_m
    gain = _lstsq_gain(res['alpha1'] - res['alpha1'][0], res['theta'] - res['theta'][0])
    inertia = float(_vehicle_mass_matrix(res.params)[4, 4])
    target = k_m / abs(stiffness + k_m - inertia * omega ** 2)
    total = rms_deviation(res, ref, EE)
    via_vehicle = _ee_via_vehicle(res, ref)
    numbers = {'gain': gain, 'predicted_gain': target, 'pitch_inertia': inertia,
               'gain/predicted': gain / target if target else math.inf,
               'rms_ee_dev': total, 'rms_ee_dev_via_vehicle': via_vehicle}
    return CheckResult('pitch_coupling', target > 0 and _within(gain, target, rtol), numbers,
                       f'{variant}: theta / d alpha1 gain {_fmt(gain)} vs k_m/|K_theta + k_m - '
                       f'I_theta omega^2| = {_fmt(target)} (K_theta {stiffness:g} N m/rad, '
                       f'I_theta {_fmt(inertia)} kg m^2, omega {omega:g} rad/s; ratio '
                       f'{_fmt(numbers["gain/predicted"])}, 1 within {rtol:g}); EE deviation '
                       f'{_fmt(total)} m, of which {_fmt(via_vehicle)} m through the vehicle')


@register('variants')
def link_follows_pitch(run, variants: list, window: float = 0.25,
                       rtol: float = 0.2) -> CheckResult:
    """Check link 1 is pulled along with the vehicle pitch: d alpha1 -> d theta (mode km).

    The k_m spring's equilibrium is epsilon = d alpha1 - d theta = 0 and nothing else holds
    the unactuated link statically, so the mean over the last ``window`` of d alpha1 / d theta
    is within rtol of 1.
    """
    numbers = {}
    passed = True
    for v in _as_list(variants):
        res = run[v]
        tail = _tail(res, window)
        da = float(np.mean(res['alpha1'][tail] - res['alpha1'][0]))
        dth = float(np.mean(res['theta'][tail] - res['theta'][0]))
        ratio = da / dth if dth else 0.0
        numbers[f'mean d alpha1 / mean d theta[{v}]'] = ratio
        passed = passed and _within(ratio, 1.0, rtol)
    return CheckResult('link_follows_pitch', passed, numbers,
                       f'd alpha1 / d theta over the last {window:g}: ' + ', '.join(
                           _fmt(x) for x in numbers.values()) + f' (1 within {rtol:g})')


@register('variants')
def bounded(run, variants: list, quantities: list, limit: float) -> CheckResult:
    """max_t |q(t) - q(0)| <= limit (absolute, in the quantity's unit) for every quantity."""
    numbers = {}
    worst, which = 0.0, ''
    for v in _as_list(variants):
        for q in _as_list(quantities):
            dev = statistic(run[v], 'max_change', q)
            numbers[f'max|d{q}|[{v}]'] = dev
            if dev >= worst:
                worst, which = dev, f'{q} in {v}'
    return CheckResult('bounded', worst <= limit, numbers,
                       f'largest change of {list(_as_list(quantities))}: {_fmt(worst)} '
                       f'({which}; limit {_fmt(limit)})')


def _rotations(q: np.ndarray) -> np.ndarray:
    """World<-body rotation matrices (n, 3, 3) of x y z w quaternions (n, 4)."""
    return _quat_to_rot(q)


def _ee_via_vehicle(res, ref) -> float:
    """RMS of the EE deviation caused by the vehicle pose alone (m).

    p_e = p + R r_eb: the part (p + R r_eb) - (p_ref + R_ref r_eb) with the variant's own
    body-frame EE r_eb.
    """
    r_eb = res.ee_body()
    q = np.stack([res[c] for c in ('qx', 'qy', 'qz', 'qw')], axis=1)
    q0 = np.stack([ref[c] for c in ('qx', 'qy', 'qz', 'qw')], axis=1)
    p = np.stack([res[c] for c in ('x', 'y', 'z')], axis=1)
    p0 = np.stack([ref[c] for c in ('x', 'y', 'z')], axis=1)
    d = (p + np.einsum('nij,nj->ni', _rotations(q), r_eb)
         - p0 - np.einsum('nij,nj->ni', _rotations(q0), r_eb))
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def _vehicle_mass_matrix(params) -> np.ndarray:
    """Return the 6x6 vehicle block of the model's mass matrix at the initial state."""
    model = UVMSModel(params)
    return model.mass_matrix(model.initial_state())[:6, :6]


def _surge_mass(params) -> float:
    """Surge mass M_uu (kg) at t = 0."""
    return float(_vehicle_mass_matrix(params)[0, 0])


def _sway_mass(params) -> float:
    """Cross-flow (sway) mass M_vv (kg) at t = 0."""
    return float(_vehicle_mass_matrix(params)[1, 1])
