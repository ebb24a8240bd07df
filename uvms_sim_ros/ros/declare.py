# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Declare ``model.*`` and ``node.*`` ROS parameters from the schemas; validate live changes.

Every model parameter of :data:`uvms_sim_ros.model.params.PARAM_SCHEMA` becomes the ROS
parameter ``model.<name>`` with a :class:`ParameterDescriptor` carrying the description with its
unit and allowed range, a :class:`FloatingPointRange` for floats, and ``read_only`` unless the
spec is ``live``. The node parameters of :data:`uvms_sim_ros.ros.node_params.NODE_SCHEMA` become
``node.<name>`` the same way. Defaults come from ``msg_configs/uvms_sim.params.yaml`` (through
:func:`~uvms_sim_ros.model.params.load_params` and
:func:`~uvms_sim_ros.ros.node_params.load_node_defaults`), so ``--params-file`` on that file
changes nothing.
"""

from __future__ import annotations

import difflib
import math
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model.params import PARAM_SCHEMA, ParamSpec, SCHEMA_BY_NAME, UVMSParams
from uvms_sim_ros.ros.node_params import (
    NODE_SCHEMA,
    NODE_SCHEMA_BY_NAME,
    NodeConfig,
    NodeParamSpec,
)

__all__ = ['MODEL_PREFIX', 'NODE_PREFIX', 'check_live_parameter', 'declare_all',
           'model_descriptor', 'node_descriptor', 'read_model_params', 'read_node_config']

MODEL_PREFIX = 'model.'
NODE_PREFIX = 'node.'

_TYPES = {'float': ParameterType.PARAMETER_DOUBLE,
          'float_array': ParameterType.PARAMETER_DOUBLE_ARRAY,
          'int': ParameterType.PARAMETER_INTEGER,
          'bool': ParameterType.PARAMETER_BOOL,
          'str': ParameterType.PARAMETER_STRING}


def _description(description: str, unit: str, allowed: str, live: bool) -> str:
    unit_text = f' [{unit}]' if unit else ''
    when = 'settable while running' if live else 'read-only (set at start-up)'
    return f'{description}{unit_text}; allowed: {allowed}; {when}'


def model_descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Return the ROS parameter descriptor of model parameter ``spec``."""
    d = ParameterDescriptor(
        name=MODEL_PREFIX + spec.name, type=_TYPES[spec.kind],
        description=_description(spec.description, spec.unit, spec.range_text(), spec.live),
        read_only=not spec.live)
    if spec.choices:
        d.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    if spec.kind == 'float_array':
        d.additional_constraints = f'{spec.length} numbers, each in {spec.range_text()}'
    if spec.kind == 'float' and spec.low is not None and spec.high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                     to_value=float(spec.high), step=0.0)]
    return d


def node_descriptor(spec: NodeParamSpec) -> ParameterDescriptor:
    """Return the ROS parameter descriptor of node parameter ``spec``."""
    d = ParameterDescriptor(
        name=NODE_PREFIX + spec.name,
        description=_description(spec.description, spec.unit, spec.range_text(), spec.live),
        read_only=not spec.live)
    if spec.kind == 'demo':
        d.dynamic_typing = True  # a boolean or a demo name
    else:
        d.type = _TYPES[spec.kind]
    if spec.choices:
        d.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    if spec.kind == 'float' and spec.low is not None and spec.high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                     to_value=float(spec.high), step=0.0)]
    if spec.kind == 'int' and spec.low is not None and spec.high is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                        step=1)]
    return d


def _ros_value(value: Any) -> Any:
    """Return ``value`` in the form rclpy infers the right parameter type from."""
    if isinstance(value, tuple):
        return [float(v) for v in value]
    return value


def _unknown_overrides(node: Node) -> list[str]:
    """``model.*`` / ``node.*`` parameter overrides that no schema declares (typos)."""
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    bad = []
    for name in overrides:
        if name.startswith(MODEL_PREFIX) and name[len(MODEL_PREFIX):] not in SCHEMA_BY_NAME:
            known = [MODEL_PREFIX + k for k in SCHEMA_BY_NAME]
        elif name.startswith(NODE_PREFIX) and name[len(NODE_PREFIX):] not in NODE_SCHEMA_BY_NAME:
            known = [NODE_PREFIX + k for k in NODE_SCHEMA_BY_NAME]
        else:
            continue
        close = [k for k in known if k.lower() == name.lower()] or \
            difflib.get_close_matches(name, known, n=1)
        bad.append(f"'{name}'" + (f" (did you mean '{close[0]}'?)" if close else ''))
    return bad


def declare_all(node: Node, model_defaults: UVMSParams, node_defaults: NodeConfig) -> None:
    """Declare every ``model.*`` and ``node.*`` parameter on ``node``.

    Raises ConfigError (naming the parameter, the value, and what is expected) when an override
    (``--params-file``, ``-p``) has the wrong type, is out of range, or names no parameter.
    """
    unknown = _unknown_overrides(node)
    if unknown:
        raise ConfigError('unknown parameter(s) in the overrides: ' + ', '.join(unknown))
    items: list[tuple[str, Any, ParameterDescriptor, str]] = []
    for spec in PARAM_SCHEMA:
        items.append((MODEL_PREFIX + spec.name, _ros_value(getattr(model_defaults, spec.name)),
                      model_descriptor(spec), spec.range_text() + (
                          f' {spec.unit}' if spec.unit else '')))
    for nspec in NODE_SCHEMA:
        items.append((NODE_PREFIX + nspec.name, getattr(node_defaults, nspec.name),
                      node_descriptor(nspec), nspec.range_text() + (
                          f' {nspec.unit}' if nspec.unit else '')))
    for name, default, descriptor, allowed in items:
        try:
            node.declare_parameter(name, default, descriptor)
        except InvalidParameterTypeException as exc:
            kind = type(default).__name__
            if isinstance(default, list):
                kind = 'list of floats (write 0.0, not 0)'
            elif isinstance(default, float):
                kind = 'float (write 1.0, not 1)'
            elif isinstance(default, int):
                kind = 'integer (write 50, not 50.0)'
            raise ConfigError(f"parameter '{name}': wrong type in the overrides ({exc}); "
                              f'expected a {kind}, {allowed}') from exc
        except (InvalidParameterValueException, ParameterException) as exc:
            raise ConfigError(f"parameter '{name}': {exc}; expected {allowed}") from exc


def read_model_params(node: Node) -> UVMSParams:
    """Build the validated :class:`UVMSParams` from the node's ``model.*`` parameters."""
    values = {s.name: _from_ros(node.get_parameter(MODEL_PREFIX + s.name).value)
              for s in PARAM_SCHEMA}
    try:
        return UVMSParams(**values)
    except ConfigError as exc:
        raise ConfigError(f'model parameters of node {node.get_fully_qualified_name()}: '
                          f'{exc}') from exc


def read_node_config(node: Node) -> NodeConfig:
    """Build the validated :class:`NodeConfig` from the node's ``node.*`` parameters."""
    values = {s.name: node.get_parameter(NODE_PREFIX + s.name).value for s in NODE_SCHEMA}
    return NodeConfig(**values)


def _from_ros(value: Any) -> Any:
    """Return rclpy array values (array.array, list) as tuples; scalars unchanged."""
    if isinstance(value, (str, bytes, bool, int, float)) or value is None:
        return value
    return tuple(float(v) for v in value)


def check_model_value(spec: ParamSpec, value: Any) -> str:
    """Return '' if ``value`` is valid for model parameter ``spec``, else the reason."""
    unit = f' {spec.unit}' if spec.unit else ''
    reason = (f'model.{spec.name} = {value!r}{unit} refused: expected {spec.range_text()} '
              f'({spec.description})')
    if spec.kind == 'float_array':
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
            return reason
        if len(value) != spec.length:
            return f'{reason}; got {len(value)} numbers'
        numbers = list(value)
    elif spec.kind == 'float':
        numbers = [value]
    else:
        return ''
    for v in numbers:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return reason
        if spec.low is not None and (v < spec.low or (spec.low_open and v == spec.low)):
            return reason
        if spec.high is not None and v > spec.high:
            return reason
    return ''


def check_live_parameter(name: str, value: Any) -> str:
    """Return '' if the live change ``name := value`` is acceptable, else the reason."""
    if name.startswith(MODEL_PREFIX):
        spec = SCHEMA_BY_NAME.get(name[len(MODEL_PREFIX):])
        if spec is None:
            return f'{name}: no such model parameter'
        return check_model_value(spec, _from_ros(value))
    if name.startswith(NODE_PREFIX):
        nspec = NODE_SCHEMA_BY_NAME.get(name[len(NODE_PREFIX):])
        if nspec is None:
            return f'{name}: no such node parameter'
        try:
            nspec.check(value)
        except ConfigError as exc:
            return f'{name} refused: {exc}'
        return ''
    return ''
