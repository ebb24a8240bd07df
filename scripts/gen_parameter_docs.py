#!/usr/bin/env python3
# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Write docs/PARAMETERS.md, the parameter reference, from the schemas and the defaults file.

Every ``model.*`` parameter (``uvms_sim_ros.model.params.PARAM_SCHEMA``) and ``node.*``
parameter (``uvms_sim_ros.sim.config.NODE_SCHEMA``) and ``sensors.*`` parameter
(``uvms_sim_ros.model.sensor_params.SENSOR_SCHEMAS``) is declared once, with kind, unit, range
and description; the defaults come from ``msg_configs/uvms_sim.params.yaml``. This script is
the only author of docs/PARAMETERS.md: ``test/test_docs.py`` checks that the file holds exactly
its output. Usage: ``python scripts/gen_parameter_docs.py > docs/PARAMETERS.md``.
"""

import sys

from uvms_sim_ros.model import load_params, PARAM_SCHEMA
from uvms_sim_ros.model.sensor_params import load_sensor_params, SEED_SPEC, SENSOR_SCHEMAS
from uvms_sim_ros.sim.config import load_node_defaults, NODE_SCHEMA

HEADER = """\
# Parameters

<!-- GENERATED FILE: written by scripts/gen_parameter_docs.py from the parameter schemas and
msg_configs/uvms_sim.params.yaml; do not edit by hand. -->

The simulator node declares every parameter below as a ROS parameter (`ros2 param describe`
shows the same description, unit and range). Defaults are those of
`msg_configs/uvms_sim.params.yaml`, the node's parameter file; the offline tools read the `model`
group of the same file. **live** parameters may be changed while the node runs
(`ros2 param set`); all others are read-only after start-up. The model's equations and the
tags [P] (paper), [S] (standard source), [R] (this project's choice): docs/MODEL.md.
"""


def _value(value: object) -> str:
    if isinstance(value, tuple):
        return '[' + ', '.join(f'{v:g}' for v in value) + ']'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return f'{value:g}'
    if value == '':
        return "''"
    return str(value)


def _cell(text: str) -> str:
    return text.replace('|', '\\|')


def table(title: str, prefix: str, schema: tuple, defaults: object) -> list[str]:
    """Markdown section of one parameter group."""
    lines = ['', f'## {title}', '',
             '| parameter | default | unit | allowed | live | description |',
             '|---|---|---|---|---|---|']
    for spec in schema:
        lines.append(f'| `{prefix}{spec.name}` | `{_value(getattr(defaults, spec.name))}` | '
                     f'{_cell(spec.unit) or "-"} | {_cell(spec.range_text())} | '
                     f'{"live" if spec.live else ""} | {_cell(spec.description)} |')
    return lines


class _Block:
    """Attribute access to one sensor block's values (for :func:`table`)."""

    def __init__(self, values: dict) -> None:
        self.__dict__.update(values)


def generate() -> str:
    """Return the whole of docs/PARAMETERS.md."""
    lines = HEADER.rstrip('\n').split('\n')
    lines += table('Model parameters (`model.*`)', 'model.', PARAM_SCHEMA, load_params())
    lines += table('Node parameters (`node.*`)', 'node.', NODE_SCHEMA, load_node_defaults())
    sensors = load_sensor_params()
    lines += ['', '## Sensor parameters (`sensors.*`)', '',
              'One block per sensor, all read-only; measurement equations and noise models: '
              'docs/MODEL.md §11.']
    blocks = [('seed', 'sensors.', (SEED_SPEC,), sensors)]
    blocks += [(f'`sensors.{name}`', f'sensors.{name}.', schema, _Block(sensors[name]))
               for name, schema in SENSOR_SCHEMAS.items()]
    for title, prefix, schema, values in blocks:
        section = table(title, prefix, schema, values)
        section[1] = f'### {title}'
        lines += section
    return '\n'.join(lines) + '\n'


if __name__ == '__main__':
    sys.stdout.write(generate())
