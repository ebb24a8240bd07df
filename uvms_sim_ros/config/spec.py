# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The one parameter-spec mechanism: declare a parameter once, check every value against it.

A :class:`ParamSpec` declares one parameter: kind, unit, description, allowed range or
choices, array length, and whether it may change while the node runs (``live``). The model
parameters (:data:`uvms_sim_ros.model.params.PARAM_SCHEMA`) and the node parameters
(:data:`uvms_sim_ros.sim.config.NODE_SCHEMA`) are tuples of them. From the same declaration
come the validation of a parameter file, a scenario override and ``ros2 param set``
(:meth:`ParamSpec.check`), the ROS parameter descriptors (:mod:`uvms_sim_ros.ros.parameters`)
and the parameter reference docs/PARAMETERS.md (scripts/gen_parameter_docs.py).

:func:`load_group` reads one group (``model`` or ``node``) of a ROS 2 parameter file
(``<node>: ros__parameters: <group>: {...}``) against a schema, naming ``file:line`` of a bad
key or value. No ROS import here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import difflib
import math
from pathlib import Path
from typing import Any

import numpy as np
from uvms_sim_ros.config.yaml_io import load_yaml, where
from uvms_sim_ros.errors import ConfigError

__all__ = ['KINDS', 'ParamSpec', 'check_number', 'interval_text', 'load_group',
           'parameter_group', 'suggest']

#: kinds of parameter: 'switch' is a string of ``choices`` that also takes a boolean
#: (false: the first choice, "off"; true: the second, "on"), as ``node.demo``
KINDS = ('float', 'int', 'bool', 'str', 'float_array', 'switch')

#: strings a 'switch' reads as off / on besides its choices
_OFF = ('', 'none', 'off', 'false')
_ON = ('true', 'on')


def interval_text(low: float | None, high: float | None, low_open: bool = False) -> str:
    """Return '[low, high]' ('(low, high]' if low_open; -inf/inf when unbounded)."""
    lo = '(' if low_open else '['
    a = '-inf' if low is None else f'{low:g}'
    b = 'inf' if high is None else f'{high:g}'
    return f'{lo}{a}, {b}]'


def check_number(value: Any, low: float | None, high: float | None, low_open: bool,
                 bad: str) -> float:
    """Return ``value`` as a finite float within [low, high], else raise ConfigError(bad).

    Accepted: Python and numpy ints and floats, not bools (the model and the node share this
    check, so a parameter file, a scenario and ``ros2 param set`` agree on what is valid).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(bad)
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(bad)
    if low is not None and (v < low or (low_open and v == low)):
        raise ConfigError(bad)
    if high is not None and v > high:
        raise ConfigError(bad)
    return v


@dataclass(frozen=True)
class ParamSpec:
    """Declaration of one parameter (kind in :data:`KINDS`).

    ``low``/``high`` bound a number or every array element (inclusive unless ``low_open``);
    ``length`` is an array's length; ``choices`` restrict a string or name a switch's values;
    ``nonempty`` refuses an empty string; ``live`` parameters may change while the node runs;
    ``prefix`` is the group prefix used in messages (``'node.'``; model parameters have none
    in files and scenarios, the ROS layer passes ``'model.'``).
    """

    name: str
    kind: str
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    length: int = 0
    live: bool = False
    nonempty: bool = False
    prefix: str = ''

    def __post_init__(self) -> None:
        """Refuse a declaration that cannot work (a bug in a schema, named)."""
        if self.kind not in KINDS:
            raise ValueError(f'ParamSpec {self.name!r}: kind {self.kind!r} not in {KINDS}')
        if self.kind == 'float_array' and self.length < 1:
            raise ValueError(f'ParamSpec {self.name!r}: an array needs length >= 1')
        if self.kind == 'switch' and len(self.choices) < 2:
            raise ValueError(f'ParamSpec {self.name!r}: a switch needs (off, on, ...) choices')

    @property
    def full_name(self) -> str:
        """Return the name with its group prefix (``node.publish_rate``)."""
        return self.prefix + self.name

    def range_text(self) -> str:
        """Human-readable allowed values, for error messages, descriptors and docs."""
        if self.kind == 'bool':
            return 'true or false'
        if self.kind == 'switch':
            return 'false/true or one of ' + ', '.join(repr(c) for c in self.choices)
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.kind == 'str':
            return 'a non-empty string' if self.nonempty else 'a string'
        span = interval_text(self.low, self.high, self.low_open)
        if self.kind == 'float_array':
            return f'{self.length} numbers in {span}'
        if self.kind == 'int':
            return f'an integer in {span}'
        return span

    def check(self, value: Any, origin: str = '', prefix: str | None = None) -> Any:
        """Return ``value`` in canonical form, or raise ConfigError naming what is wrong.

        Canonical forms: float for 'float', int, bool, str, a tuple of floats for
        'float_array', the choice for a 'switch'. ``origin`` (``file:line``) and ``prefix``
        (default :attr:`prefix`) only shape the message.
        """
        at = f'{origin}: ' if origin else ''
        unit = f' {self.unit}' if self.unit else ''
        name = (self.prefix if prefix is None else prefix) + self.name
        bad = (f"{at}parameter '{name}' = {value!r}{unit}: expected {self.range_text()}"
               f' ({self.description})')
        kind = self.kind
        if kind == 'bool':
            if not isinstance(value, bool):
                raise ConfigError(bad)
            return value
        if kind == 'switch':
            return self._switch(value, bad)
        if kind == 'str':
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise ConfigError(bad)
            if self.nonempty and not value:
                raise ConfigError(bad)
            return value
        if kind == 'int':
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ConfigError(bad)
            check_number(value, self.low, self.high, self.low_open, bad)
            return int(value)
        if kind == 'float':
            return check_number(value, self.low, self.high, self.low_open, bad)
        if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, '__len__'):
            raise ConfigError(bad)
        if len(value) != self.length:
            raise ConfigError(f'{bad}; got {len(value)} numbers')
        return tuple(check_number(v, self.low, self.high, self.low_open, bad) for v in value)

    def _switch(self, value: Any, bad: str) -> str:
        off, on = self.choices[0], self.choices[1]
        if isinstance(value, bool):
            return on if value else off
        if isinstance(value, str):
            v = value.strip().lower()
            if v in self.choices:
                return v
            if v in _OFF:
                return off
            if v in _ON:
                return on
        raise ConfigError(bad)


def suggest(name: str, known: Sequence[str]) -> str:
    """Return " (did you mean 'x'?)" for the closest of ``known`` to ``name``, or ''."""
    close = [k for k in known if k.lower() == name.lower()] or \
        difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ''


def parameter_group(data: Any, path: Path | str, group: str) -> Mapping[str, Any] | None:
    """Return the ``group`` mapping of a ROS 2 parameter file, or None if the file is not one.

    A parameter file has ``<node name>: ros__parameters: {...}`` at its top. Raises
    ConfigError when it is one but has no such group.
    """
    if not isinstance(data, Mapping):
        return None
    for node_name, body in data.items():
        if isinstance(body, Mapping) and 'ros__parameters' in body:
            rp = body['ros__parameters']
            if isinstance(rp, Mapping) and isinstance(rp.get(group), Mapping):
                return rp[group]  # type: ignore[no-any-return]
            raise ConfigError(f"{path}: node '{node_name}' has no '{group}' parameter group "
                              f"under 'ros__parameters:'")
    return None


def load_group(path: str | Path, group: str, schema: Sequence[ParamSpec],
               require_all: bool = True) -> dict[str, Any]:
    """Read and check the ``group`` of the ROS 2 parameter file ``path`` against ``schema``.

    Returns ``{name: canonical value}``. Unknown keys, bad values and (with ``require_all``)
    missing keys raise ConfigError naming the key, the value, what is expected and
    ``file:line``.
    """
    p = Path(path)
    section = parameter_group(load_yaml(p), p, group)
    if section is None:
        raise ConfigError(f"{p}: no '<node>: ros__parameters:' section found")
    return check_mapping(section, schema, str(p), require_all=require_all, what=group)


def check_mapping(section: Mapping[str, Any], schema: Sequence[ParamSpec], origin: str,
                  require_all: bool = False, what: str = 'model') -> dict[str, Any]:
    """Check a mapping ``{name: value}`` against ``schema``; return canonical values.

    ``origin`` names the source when the mapping does not know its lines (a plain dict).
    """
    by_name = {s.name: s for s in schema}
    values: dict[str, Any] = {}
    for key, value in section.items():
        spec = by_name.get(key)
        loc = where(section, key) or origin
        if spec is None:
            prefix = schema[0].prefix if schema else ''
            raise ConfigError(f"{loc}: unknown {what} parameter '{prefix}{key}'"
                              + suggest(str(key), list(by_name)))
        values[key] = spec.check(value, loc)
    if require_all:
        missing = [s.name for s in schema if s.name not in values]
        if missing:
            raise ConfigError(f'{origin}: {what} parameters missing: {missing}')
    return values
