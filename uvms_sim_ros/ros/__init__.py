# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The rclpy layer: the real-time simulation node and its helpers (issue 4).

Modules:

* :mod:`~uvms_sim_ros.ros.node_params` -- the ``node.*`` parameter schema and the defaults
  from ``msg_configs/uvms_sim.params.yaml`` (no rclpy);
* :mod:`~uvms_sim_ros.ros.declare` -- ROS parameter declaration of ``model.*`` and ``node.*``
  from the schemas, and validation of live changes;
* :mod:`~uvms_sim_ros.ros.convert` -- pre-built output messages and command validation;
* :mod:`~uvms_sim_ros.ros.pacing` -- absolute-deadline pacing and lateness statistics;
* :mod:`~uvms_sim_ros.ros.demo` -- the built-in demo command sequence;
* :mod:`~uvms_sim_ros.ros.sim_node` -- the node (console script ``uvms_sim``);
* :mod:`~uvms_sim_ros.ros.demo_commander` -- a command publisher (``uvms_demo_commander``).

The interface is documented in ``README.md, section ROS interface``.
"""
