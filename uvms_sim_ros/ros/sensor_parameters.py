# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Declare the ``sensors.*`` ROS parameters from their schema and read them back.

The blocks of :data:`uvms_sim_ros.model.sensor_params.SENSOR_SCHEMAS` become
``sensors.<sensor>.<name>`` (plus ``sensors.seed``), read-only, with the descriptors of
:func:`uvms_sim_ros.ros.parameters.declare_items`; the values are checked again by
:class:`~uvms_sim_ros.model.sensor_params.SensorParams`.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model.sensor_params import SEED_SPEC, SENSOR_SCHEMAS, SensorParams
from uvms_sim_ros.ros.parameters import declare_items, spec_item, unknown_overrides

__all__ = ['SENSOR_PREFIX', 'declare_sensors', 'read_sensor_params']

SENSOR_PREFIX = 'sensors.'


def _specs() -> list[tuple[str, Any, str]]:
    """(full name without 'sensors.', spec, flat key) of every sensor parameter."""
    out = [('seed', SEED_SPEC, 'seed')]
    for sensor, schema in SENSOR_SCHEMAS.items():
        out.extend((f'{sensor}.{s.name}', s, f'{sensor}.{s.name}') for s in schema)
    return out


def declare_sensors(node: Node, defaults: SensorParams) -> None:
    """Declare every ``sensors.*`` parameter (ConfigError on a bad or unknown override)."""
    bad = unknown_overrides(node, SENSOR_PREFIX, [name for name, _, _ in _specs()])
    if bad:
        raise ConfigError('unknown parameter(s) in the overrides: ' + ', '.join(bad))
    flat = defaults.flat()
    declare_items(node, [spec_item(spec, SENSOR_PREFIX + name[:-len(spec.name)], flat[key])
                         for name, spec, key in _specs()])


def read_sensor_params(node: Node) -> SensorParams:
    """Build the validated :class:`SensorParams` from the node's ``sensors.*`` parameters."""
    flat = {}
    for name, spec, key in _specs():
        value = node.get_parameter(SENSOR_PREFIX + name).value
        if spec.kind == 'float_array':
            value = tuple(float(v) for v in value)
        flat[key] = value
    return SensorParams.from_flat(flat)
