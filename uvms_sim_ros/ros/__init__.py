# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The rclpy layer: thin adapters from ROS to the ROS-free core.

* :mod:`~uvms_sim_ros.ros.node` -- the simulator node (console script ``uvms_sim``);
* :mod:`~uvms_sim_ros.ros.parameters` -- ROS parameter declaration of ``model.*`` and
  ``node.*`` from their schemas, live-change checks;
* :mod:`~uvms_sim_ros.ros.messages` -- command messages to values, output rows to messages;
* :mod:`~uvms_sim_ros.ros.demo_commander` -- drives a running simulator over DDS;
* :mod:`~uvms_sim_ros.ros.demo_run` -- the whole demo (``uvms_demo``);
* :mod:`~uvms_sim_ros.ros.replay` -- republishes a bag's commands (``uvms_bag_replay``).
"""
