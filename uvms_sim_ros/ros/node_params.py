# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The ``node.*`` parameters of the simulation node: schema, defaults and validation.

The schema :data:`NODE_SCHEMA` declares each node parameter once (kind, unit, description,
range, whether it may change while running); the default VALUES live in the ``node`` group of
``msg_configs/uvms_sim.params.yaml`` beside the ``model`` group, so running the node with
``--params-file`` on that file and without it gives the same values. This module does not
import rclpy (the bench, the docs and the tests use it without ROS).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
import math
from pathlib import Path
from typing import Any

from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model.params import check_number, interval_text

__all__ = ['DEMO_CHOICES', 'NODE_SCHEMA', 'NODE_SCHEMA_BY_NAME', 'NodeConfig', 'NodeParamSpec',
           'control_steps', 'load_node_defaults', 'normalize_demo']

#: names accepted by ``node.demo`` besides the booleans (see :mod:`uvms_sim_ros.ros.demo`)
DEMO_CHOICES = ('', 'default')


@dataclass(frozen=True)
class NodeParamSpec:
    """Declaration of one ``node.<name>`` parameter.

    kind: 'float' | 'int' | 'str' | 'bool' | 'demo' (a string or a boolean, see
    :func:`normalize_demo`). ``low``/``high`` bound a number (inclusive unless ``low_open``);
    ``choices`` restrict a string; ``live`` parameters may be changed while the node runs.
    """

    name: str
    kind: str
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    live: bool = False
    nonempty: bool = False

    def range_text(self) -> str:
        """Human-readable allowed values, for error messages and docs."""
        if self.kind == 'bool':
            return 'true or false'
        if self.kind == 'demo':
            return 'false/true or one of ' + ', '.join(repr(c) for c in DEMO_CHOICES)
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.kind == 'str':
            return 'a non-empty string' if self.nonempty else 'a string'
        return interval_text(self.low, self.high, self.low_open)

    def check(self, value: Any, origin: str = '') -> Any:
        """Return ``value`` in canonical form, or raise ConfigError naming what is wrong."""
        at = f'{origin}: ' if origin else ''
        unit = f' {self.unit}' if self.unit else ''
        bad = (f"{at}parameter 'node.{self.name}' = {value!r}{unit}: expected "
               f'{self.range_text()} ({self.description})')
        if self.kind == 'bool':
            if not isinstance(value, bool):
                raise ConfigError(bad)
            return value
        if self.kind == 'demo':
            try:
                return normalize_demo(value)
            except ValueError:
                raise ConfigError(bad) from None
        if self.kind == 'str':
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise ConfigError(bad)
            if self.nonempty and not value:
                raise ConfigError(bad)
            return value
        if self.kind == 'int':
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(bad)
            if (self.low is not None and value < self.low) or (
                    self.high is not None and value > self.high):
                raise ConfigError(bad)
            return value
        return check_number(value, self.low, self.high, self.low_open, bad)


def normalize_demo(value: Any) -> str:
    """Map a ``node.demo`` value to a demo name ('' = off).

    ``False``, ``''``, ``'none'``, ``'off'``, ``'false'`` -> ``''``; ``True``, ``'true'``,
    ``'on'`` -> ``'default'``; a name of :data:`DEMO_CHOICES` is kept. Raises ValueError
    otherwise.
    """
    if isinstance(value, bool):
        return 'default' if value else ''
    if isinstance(value, str):
        v = value.strip().lower()
        if v in ('', 'none', 'off', 'false'):
            return ''
        if v in ('true', 'on'):
            return 'default'
        if v in DEMO_CHOICES:
            return v
    raise ValueError(f'node.demo = {value!r}: expected a boolean or one of {DEMO_CHOICES}')


NODE_SCHEMA: tuple[NodeParamSpec, ...] = (
    NodeParamSpec('publish_rate', 'float', 'Hz',
                  'rate of the control loop: commands are sampled, the model advanced by one '
                  'control period (1/publish_rate, a whole multiple of model.dt) and every '
                  'output published once per period', 0.0, 10000.0, low_open=True),
    NodeParamSpec('real_time_factor', 'float', '1',
                  'simulation time per wall-clock time; 0 runs as fast as possible',
                  0.0, 1000.0, live=True),
    NodeParamSpec('command_timeout', 'float', 's',
                  'simulation time after the last cmd/wrench or cmd/motor_torque message at '
                  'which that command is zeroed; 0 holds commands forever (cmd/current and '
                  'model.current never time out)', 0.0, 1.0e6, live=True),
    NodeParamSpec('frame_prefix', 'str', '',
                  'prefix of the vehicle frame ids (base_frame, ee_frame), e.g. "uvms1/"'),
    NodeParamSpec('world_frame', 'str', '', 'world frame id (ENU), not prefixed',
                  nonempty=True),
    NodeParamSpec('base_frame', 'str', '', 'vehicle body frame id (FLU), after frame_prefix',
                  nonempty=True),
    NodeParamSpec('ee_frame', 'str', '', 'end-effector frame id, after frame_prefix',
                  nonempty=True),
    NodeParamSpec('record_path', 'str', '',
                  'bag directory to record into (must not exist); empty: no recording'),
    NodeParamSpec('record_storage', 'str', '', 'bag storage format', choices=('mcap', 'sqlite3')),
    NodeParamSpec('demo', 'demo', '',
                  "built-in demo command sequence driven from simulation time ('default': "
                  'surge, motor torques, current over 10 s); false or empty: off'),
    NodeParamSpec('duration', 'float', 's',
                  'stop the node cleanly at this simulation time; 0 runs until shut down',
                  0.0, 1.0e9),
    NodeParamSpec('thread_priority', 'int', '',
                  'SCHED_FIFO priority of the simulation thread while real_time_factor > 0 '
                  '(as ros2_control does; needs root or an rtprio limit, else a warning and '
                  'normal scheduling); 0: normal scheduling. Dropped to normal scheduling '
                  'when the loop cannot keep up', 0, 99),
    NodeParamSpec('status_rate', 'float', 'Hz', 'rate of ~/status (wall clock)',
                  0.0, 100.0, low_open=True),
    NodeParamSpec('max_force', 'float', 'N',
                  'largest accepted |force component| on cmd/wrench', 0.0, 1.0e9,
                  low_open=True, live=True),
    NodeParamSpec('max_torque', 'float', 'N m',
                  'largest accepted |torque component| on cmd/wrench', 0.0, 1.0e9,
                  low_open=True, live=True),
    NodeParamSpec('max_motor_torque', 'float', 'N m',
                  'largest accepted |motor torque| on cmd/motor_torque', 0.0, 1.0e9,
                  low_open=True, live=True),
    NodeParamSpec('max_current', 'float', 'm/s',
                  'largest accepted |current component| on cmd/current (the model allows 5)',
                  0.0, 5.0, low_open=True, live=True),
)

NODE_SCHEMA_BY_NAME: dict[str, NodeParamSpec] = {s.name: s for s in NODE_SCHEMA}


@dataclass(frozen=True)
class NodeConfig:
    """Validated ``node.*`` parameter values (see :data:`NODE_SCHEMA` for units and ranges)."""

    publish_rate: float
    real_time_factor: float
    command_timeout: float
    frame_prefix: str
    world_frame: str
    base_frame: str
    ee_frame: str
    record_path: str
    record_storage: str
    demo: str
    duration: float
    thread_priority: int
    status_rate: float
    max_force: float
    max_torque: float
    max_motor_torque: float
    max_current: float

    def __post_init__(self) -> None:
        """Validate every field against :data:`NODE_SCHEMA`."""
        for spec in NODE_SCHEMA:
            object.__setattr__(self, spec.name, spec.check(getattr(self, spec.name)))

    @property
    def base_frame_id(self) -> str:
        """Return the body frame id with the prefix."""
        return self.frame_prefix + self.base_frame

    @property
    def ee_frame_id(self) -> str:
        """Return the end-effector frame id with the prefix."""
        return self.frame_prefix + self.ee_frame

    def to_dict(self) -> dict[str, Any]:
        """Plain ``{name: value}``."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _node_section(data: Any, path: Path) -> Mapping[str, Any]:
    """Return the ``node`` mapping of a ROS 2 parameter file (``<node>: ros__parameters:``)."""
    if isinstance(data, Mapping):
        for body in data.values():
            if isinstance(body, Mapping) and isinstance(body.get('ros__parameters'), Mapping):
                group = body['ros__parameters'].get('node')
                if isinstance(group, Mapping):
                    return group
    raise ConfigError(f"{path}: no 'node' group under '<node>: ros__parameters:'")


def load_node_defaults(path: str | Path | None = None) -> NodeConfig:
    """Read the ``node`` group of a ROS 2 parameter file (default: ``uvms_sim.params.yaml``).

    Unknown keys, missing keys and bad values raise ConfigError naming key, value and file.
    """
    from uvms_sim_ros.model.yaml_io import load_yaml, where

    if path is None:
        from uvms_sim_ros.paths import config_file
        path = config_file('uvms_sim.params.yaml')
    p = Path(path)
    section = _node_section(load_yaml(p), p)
    values: dict[str, Any] = {}
    for key, value in section.items():
        spec = NODE_SCHEMA_BY_NAME.get(key)
        origin = where(section, key) or str(p)
        if spec is None:
            raise ConfigError(f"{origin}: unknown node parameter 'node.{key}'; known: "
                              + ', '.join(NODE_SCHEMA_BY_NAME))
        values[key] = spec.check(value, origin)
    missing = [s.name for s in NODE_SCHEMA if s.name not in values]
    if missing:
        raise ConfigError(f'{p}: node parameters missing: {missing}')
    return NodeConfig(**values)


def control_steps(dt: float, publish_rate: float) -> int:
    """Physics steps per control period, n = (1/publish_rate)/dt, which must be an integer.

    Raises ConfigError naming both parameters and suggesting valid rates otherwise.
    """
    period = 1.0 / publish_rate
    ratio = period / dt
    n = round(ratio)
    if n >= 1 and abs(ratio - n) <= 1e-6 * ratio:
        return int(n)
    lo = max(1, math.floor(ratio))
    suggestions = ', '.join(f'{1.0 / (k * dt):g}' for k in (lo, lo + 1) if k >= 1)
    raise ConfigError(
        f"parameter 'node.publish_rate' = {publish_rate:g} Hz gives a control period of "
        f"{period * 1e3:g} ms, which is not a whole multiple of the physics step 'model.dt' = "
        f'{dt * 1e3:g} ms ({ratio:.6g} steps); use publish_rate = 1/(n dt) Hz, for example '
        f'{suggestions}')
