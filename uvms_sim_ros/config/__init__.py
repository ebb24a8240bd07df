# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Configuration: YAML with line numbers and the one parameter-spec mechanism (no ROS)."""

from uvms_sim_ros.config.spec import check_mapping, load_group, ParamSpec
from uvms_sim_ros.config.yaml_io import load_yaml, loads_yaml, where

__all__ = ['ParamSpec', 'check_mapping', 'load_group', 'load_yaml', 'loads_yaml', 'where']
