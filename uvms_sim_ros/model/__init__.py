# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The UVMS model (docs/MODEL.md): parameters, state layout, compiled dynamics, steppers.

Pure numerics: no rclpy, no rosbags (test/test_layers.py guards it).
"""

from uvms_sim_ros.model.layout import INPUT_NAMES, NX, OUTPUT_COLUMNS, STATE_NAMES
from uvms_sim_ros.model.model import Outputs, UVMSModel
from uvms_sim_ros.model.params import load_params, PARAM_SCHEMA, ParamSpec, UVMSParams

__all__ = ['INPUT_NAMES', 'NX', 'OUTPUT_COLUMNS', 'PARAM_SCHEMA', 'STATE_NAMES', 'Outputs',
           'ParamSpec', 'UVMSModel', 'UVMSParams', 'load_params']
