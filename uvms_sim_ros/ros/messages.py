# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""rclpy messages <-> plain values: the command values the intake checks, the output messages.

The node publishes the CDR bytes of :class:`uvms_sim_ros.wire.outputs.OutputEncoder`; the
message objects here (:func:`output_messages`) hold the same values, filled from the one
mapping :func:`uvms_sim_ros.wire.outputs.output_fields`, for callers that want rclpy objects
(and for the test that the bytes deserialize to exactly them).
"""

from __future__ import annotations

from collections.abc import Sequence
import importlib
from typing import Any

from geometry_msgs.msg import PoseStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from uvms_sim_ros.wire.outputs import JOINT_NAMES, output_fields

__all__ = ['current_values', 'message_class', 'motor_values', 'output_messages',
           'wrench_values']


def message_class(msgtype: str) -> Any:
    """Return the rclpy message class of the type name ``pkg/msg/Name``."""
    pkg, _, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.msg'), name)


def wrench_values(msg: WrenchStamped) -> tuple[str, tuple[float, ...]]:
    """(frame id, (f_u, f_v, f_w, tau_p, tau_q, tau_r)) of a wrench command."""
    f, t = msg.wrench.force, msg.wrench.torque
    return msg.header.frame_id, (f.x, f.y, f.z, t.x, t.y, t.z)


def motor_values(msg: Float64MultiArray) -> Sequence[float]:
    """Return the values of a motor-torque command (any length: the intake checks it)."""
    return msg.data


def current_values(msg: Vector3Stamped) -> tuple[str, tuple[float, float, float]]:
    """(frame id, (x, y, z)) of a current command (m/s, world ENU)."""
    v = msg.vector
    return msg.header.frame_id, (v.x, v.y, v.z)


def output_messages(row: Sequence[float], tau_beta: Any, gear_ratio: float, world_frame: str,
                    base_frame_id: str, t_ns: int) -> tuple[Any, Any, Any, Any]:
    """(Clock, JointState, Odometry, PoseStamped) of one output row, stamped ``t_ns``."""
    fields = output_fields(row, tau_beta, gear_ratio)
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = sec, nsec
    js = JointState()
    js.header.stamp.sec, js.header.stamp.nanosec = sec, nsec
    js.name = list(JOINT_NAMES)
    jf = fields['joint_states']
    js.position, js.velocity, js.effort = (list(jf[k]) for k in ('position', 'velocity',
                                                                 'effort'))
    odom = Odometry()
    odom.header.stamp.sec, odom.header.stamp.nanosec = sec, nsec
    odom.header.frame_id = world_frame
    odom.child_frame_id = base_frame_id
    of = fields['odom']
    _pose(odom.pose.pose, of)
    tw = odom.twist.twist
    (tw.linear.x, tw.linear.y, tw.linear.z,
     tw.angular.x, tw.angular.y, tw.angular.z) = of['twist']
    ee = PoseStamped()
    ee.header.stamp.sec, ee.header.stamp.nanosec = sec, nsec
    ee.header.frame_id = world_frame
    _pose(ee.pose, fields['end_effector/pose'])
    return clock, js, odom, ee


def _pose(pose: Any, fields: dict[str, tuple[float, ...]]) -> None:
    pose.position.x, pose.position.y, pose.position.z = fields['position']
    o = pose.orientation
    o.x, o.y, o.z, o.w = fields['quaternion']
