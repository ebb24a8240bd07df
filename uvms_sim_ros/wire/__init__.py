# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Wire formats shared by the node and the bag tools, without ROS or rosbags.

:mod:`~uvms_sim_ros.wire.cdr` (fixed-layout CDR serialization),
:mod:`~uvms_sim_ros.wire.outputs` (model output row -> message fields and bytes),
:mod:`~uvms_sim_ros.wire.topics` (topic names, types, the AppliedInput definition),
:mod:`~uvms_sim_ros.wire.runinfo` (the run_info record).
"""
