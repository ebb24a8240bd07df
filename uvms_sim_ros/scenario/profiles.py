# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Input profiles u_k(t) for one input channel of a scenario.

Every profile is a frozen dataclass validated on construction. ``value(t)`` accepts a
scalar time (s) or a numpy array of times and returns a float or an array of the same
shape, in the channel's unit (N, N m or m/s; see ``INPUT_NAMES``).

``constant_over(t_a, t_b)`` tells the offline runner whether the profile is constant on the
closed interval [t_a, t_b]; when all channels are, the runner can hand a whole output
interval to ``UVMSModel.step_n`` (zero-order hold) instead of stepping one physics step at a
time.

YAML forms (see ``profile_from_mapping``)::

    0.1                                            # constant shorthand
    {type: constant, value: 0.1}
    {type: step, t0: 1.0, before: 0.0, after: 1.0}
    {type: ramp, t0: 0.0, t1: 5.0, from: 0.0, to: 1.0}
    {type: sine, amplitude: 0.01, omega: 0.5, phase: 0.0, offset: 0.0}
    {type: table, points: [[0, 0], [1, 1], [3, 1], [4, 0]]}
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import math
from typing import Any

import numpy as np
from uvms_sim_ros.errors import ConfigError

TimeLike = float | np.ndarray


def _finite(name: str, value: Any, kind: str) -> float:
    """Return ``value`` as a finite float or raise ConfigError naming ``kind.name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(
            f"{kind} profile: '{name}' must be a number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ConfigError(f"{kind} profile: '{name}' must be finite, got {value!r}")
    return out


def _shape_like(t: TimeLike, values: np.ndarray) -> TimeLike:
    """Return a python float for scalar ``t``, otherwise the array ``values``."""
    if np.ndim(t) == 0:
        return float(values)
    return values


class Profile:
    """Base class: a scalar input signal of time."""

    kind = 'profile'

    def value(self, t: TimeLike) -> TimeLike:  # pragma: no cover - abstract
        """Return the input value at time(s) ``t`` (s)."""
        raise NotImplementedError

    def constant_over(self, t_a: float, t_b: float) -> bool:  # pragma: no cover - abstract
        """Return True if ``value`` is the same for every t in [t_a, t_b]."""
        raise NotImplementedError

    def to_mapping(self) -> dict:  # pragma: no cover - abstract
        """Return the YAML mapping form of this profile."""
        raise NotImplementedError


@dataclass(frozen=True)
class Constant(Profile):
    """u(t) = level (YAML key ``value``)."""

    level: float = 0.0
    kind = 'constant'

    def __post_init__(self) -> None:
        """Validate the field."""
        object.__setattr__(self, 'level', _finite('value', self.level, self.kind))

    def value(self, t: TimeLike) -> TimeLike:
        """Return ``value`` at every time in ``t``."""
        return _shape_like(t, np.full(np.shape(t), self.level))

    def constant_over(self, t_a: float, t_b: float) -> bool:
        """Return True: a constant is constant everywhere."""
        return True

    def to_mapping(self) -> dict:
        """Return ``{type: constant, value: ...}``."""
        return {'type': self.kind, 'value': self.level}


@dataclass(frozen=True)
class Step(Profile):
    """u(t) = before for t < t0, after for t >= t0 (t0 in s)."""

    t0: float
    before: float
    after: float
    kind = 'step'

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in ('t0', 'before', 'after'):
            object.__setattr__(self, name, _finite(name, getattr(self, name), self.kind))

    def value(self, t: TimeLike) -> TimeLike:
        """Return the step value at ``t``."""
        t_arr = np.asarray(t, dtype=float)
        return _shape_like(t, np.where(t_arr < self.t0, self.before, self.after))

    def constant_over(self, t_a: float, t_b: float) -> bool:
        """Return True unless the switch time t0 lies in (t_a, t_b]."""
        return self.before == self.after or not (t_a < self.t0 <= t_b)

    def to_mapping(self) -> dict:
        """Return the YAML mapping form."""
        return {'type': self.kind, 't0': self.t0, 'before': self.before, 'after': self.after}


@dataclass(frozen=True)
class Ramp(Profile):
    """u = v_from for t <= t0, linear to v_to at t1, v_to after (YAML keys ``from``/``to``)."""

    t0: float
    t1: float
    v_from: float
    v_to: float
    kind = 'ramp'

    def __post_init__(self) -> None:
        """Validate the fields: finite numbers and t1 > t0."""
        for name, key in (('t0', 't0'), ('t1', 't1'), ('v_from', 'from'), ('v_to', 'to')):
            object.__setattr__(self, name, _finite(key, getattr(self, name), self.kind))
        if not self.t1 > self.t0:
            raise ConfigError(
                f"ramp profile: 't1' ({self.t1} s) must be greater than 't0' ({self.t0} s)")

    def value(self, t: TimeLike) -> TimeLike:
        """Return the ramp value at ``t``."""
        t_arr = np.asarray(t, dtype=float)
        vals = np.interp(t_arr, [self.t0, self.t1], [self.v_from, self.v_to])
        return _shape_like(t, vals)

    def constant_over(self, t_a: float, t_b: float) -> bool:
        """Return True if [t_a, t_b] lies outside the open ramp interval (t0, t1)."""
        return self.v_from == self.v_to or t_b <= self.t0 or t_a >= self.t1

    def to_mapping(self) -> dict:
        """Return the YAML mapping form."""
        return {'type': self.kind, 't0': self.t0, 't1': self.t1,
                'from': self.v_from, 'to': self.v_to}


@dataclass(frozen=True)
class Sine(Profile):
    """u(t) = offset + amplitude * sin(omega * t + phase); omega in rad/s, phase in rad."""

    amplitude: float
    omega: float
    phase: float = 0.0
    offset: float = 0.0
    kind = 'sine'

    def __post_init__(self) -> None:
        """Validate the fields: finite numbers, omega >= 0."""
        for name in ('amplitude', 'omega', 'phase', 'offset'):
            object.__setattr__(self, name, _finite(name, getattr(self, name), self.kind))
        if self.omega < 0.0:
            raise ConfigError(
                f"sine profile: 'omega' must be >= 0 rad/s, got {self.omega}")

    def value(self, t: TimeLike) -> TimeLike:
        """Return the sine value at ``t``."""
        t_arr = np.asarray(t, dtype=float)
        vals = self.offset + self.amplitude * np.sin(self.omega * t_arr + self.phase)
        return _shape_like(t, vals)

    def constant_over(self, t_a: float, t_b: float) -> bool:
        """Return True only for a degenerate sine (zero amplitude or zero frequency)."""
        return self.amplitude == 0.0 or self.omega == 0.0 or t_a == t_b

    def to_mapping(self) -> dict:
        """Return the YAML mapping form."""
        return {'type': self.kind, 'amplitude': self.amplitude, 'omega': self.omega,
                'phase': self.phase, 'offset': self.offset}


@dataclass(frozen=True)
class Table(Profile):
    """Piecewise-linear u(t) through points (t_i, u_i); held constant outside the table."""

    points: tuple
    kind = 'table'

    def __post_init__(self) -> None:
        """Validate: at least one [t, value] pair, finite, times strictly increasing."""
        pts = self.points
        if isinstance(pts, (str, bytes)) or not hasattr(pts, '__len__') or len(pts) == 0:
            raise ConfigError(
                f"table profile: 'points' must be a non-empty list of [t, value] pairs, "
                f'got {pts!r}')
        clean = []
        for i, pair in enumerate(pts):
            if isinstance(pair, (str, bytes)) or not hasattr(pair, '__len__') or len(pair) != 2:
                raise ConfigError(
                    f'table profile: points[{i}] must be a [t, value] pair, got {pair!r}')
            clean.append((_finite(f'points[{i}][0]', pair[0], self.kind),
                          _finite(f'points[{i}][1]', pair[1], self.kind)))
        for i in range(1, len(clean)):
            if not clean[i][0] > clean[i - 1][0]:
                raise ConfigError(
                    f'table profile: times must be strictly increasing, points[{i}] has '
                    f't = {clean[i][0]} s after t = {clean[i - 1][0]} s')
        object.__setattr__(self, 'points', tuple(clean))

    @property
    def times(self) -> np.ndarray:
        """Return the knot times, in s."""
        return np.array([p[0] for p in self.points])

    @property
    def values(self) -> np.ndarray:
        """Return the knot values."""
        return np.array([p[1] for p in self.points])

    def value(self, t: TimeLike) -> TimeLike:
        """Return the linearly interpolated value at ``t``."""
        t_arr = np.asarray(t, dtype=float)
        return _shape_like(t, np.interp(t_arr, self.times, self.values))

    def constant_over(self, t_a: float, t_b: float) -> bool:
        """Return True if the values at t_a, t_b and all knots between them are equal."""
        times = self.times
        inside = self.values[(times > t_a) & (times < t_b)]
        ends = np.interp([t_a, t_b], times, self.values)
        vals = np.concatenate([inside, ends])
        return bool(np.all(vals == vals[0]))

    def to_mapping(self) -> dict:
        """Return the YAML mapping form."""
        return {'type': self.kind, 'points': [list(p) for p in self.points]}


ZERO = Constant(0.0)

#: YAML ``type`` -> (class, {yaml key: dataclass field}, required yaml keys)
PROFILE_TYPES = {
    'constant': (Constant, {'value': 'level'}, ('value',)),
    'step': (Step, {'t0': 't0', 'before': 'before', 'after': 'after'},
             ('t0', 'before', 'after')),
    'ramp': (Ramp, {'t0': 't0', 't1': 't1', 'from': 'v_from', 'to': 'v_to'},
             ('t0', 't1', 'from', 'to')),
    'sine': (Sine, {'amplitude': 'amplitude', 'omega': 'omega', 'phase': 'phase',
                    'offset': 'offset'}, ('amplitude', 'omega')),
    'table': (Table, {'points': 'points'}, ('points',)),
}


def profile_from_mapping(spec: Any) -> Profile:
    """Build a Profile from its YAML form (a number or a mapping with ``type``).

    Raises ConfigError naming the bad key or value (without file/line; the scenario loader
    adds those).
    """
    if isinstance(spec, Profile):
        return spec
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return Constant(float(spec))
    if not isinstance(spec, Mapping):
        raise ConfigError(
            f"input profile must be a number or a mapping with 'type' in "
            f'{sorted(PROFILE_TYPES)}, got {spec!r}')
    if 'type' not in spec:
        raise ConfigError(
            f"input profile mapping needs 'type', one of {sorted(PROFILE_TYPES)}; got keys "
            f'{sorted(map(str, spec))}')
    kind = spec['type']
    if kind not in PROFILE_TYPES:
        raise ConfigError(
            f'input profile type {kind!r} unknown; expected one of {sorted(PROFILE_TYPES)}')
    cls, keys, required = PROFILE_TYPES[kind]
    unknown = [k for k in spec if k != 'type' and k not in keys]
    if unknown:
        raise ConfigError(
            f'{kind} profile: unknown key {unknown[0]!r}; expected keys {sorted(keys)}')
    missing = [k for k in required if k not in spec]
    if missing:
        raise ConfigError(f'{kind} profile: missing key {missing[0]!r} (needs {list(required)})')
    kwargs = {keys[k]: v for k, v in spec.items() if k != 'type'}
    return cls(**kwargs)
