# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Simulator of an underwater vehicle-manipulator system (UVMS) for ROS 2 Jazzy.

Subpackages: :mod:`uvms_sim_ros.model` (pure numerics), :mod:`uvms_sim_ros.ros` (rclpy node),
:mod:`uvms_sim_ros.bag` (rosbag tools), :mod:`uvms_sim_ros.scenario` (paper scenarios).
"""

__version__ = '0.1.0'
