# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The simulation node's core without ROS: settings, command intake, paced loop, status, bag.

:mod:`~uvms_sim_ros.sim.config` (``node.*`` parameters), :mod:`~uvms_sim_ros.sim.commands`
(command validation, pending input), :mod:`~uvms_sim_ros.sim.pacing` (deadlines, lateness),
:mod:`~uvms_sim_ros.sim.loop` (the loop thread), :mod:`~uvms_sim_ros.sim.status` (the status
report), :mod:`~uvms_sim_ros.sim.recording` (the run's bag), :mod:`~uvms_sim_ros.sim.demo`
(the built-in demo). The rclpy node (:mod:`uvms_sim_ros.ros.node`) is a thin layer on them.
"""
