# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Model outputs to ROS messages, and ROS command messages to model inputs.

Outputs (MODEL.md §1, REP-103/105): the world frame is ENU and the body frame FLU with the
identity mapping, so the model's numbers go into the messages unchanged:

* ``odom`` (nav_msgs/Odometry): pose of ``base_link`` in ``world`` (position m, quaternion
  world<-body), twist (u, v, w, p, q, r) in ``base_link``; covariances 0 (ground truth);
* ``joint_states`` (sensor_msgs/JointState): ``joint1``, ``joint2``: link angles alpha (rad),
  rates (rad/s) and the transmitted joint torque tau_n (N m) as effort; ``motor1``,
  ``motor2``: motor angle beta/N and rate beta_dot/N seen from the link side of the gear,
  effort N tau_beta (the applied motor torque reflected to the link side), so that each
  (position, velocity, effort) triple is power-conjugate;
* ``end_effector/pose`` (geometry_msgs/PoseStamped): end-effector pose in ``world``;
* ``/clock`` (rosgraph_msgs/Clock).

The messages are built once and refilled in place every control period (:class:`OutputMessages`).
Commands are checked by :func:`check_wrench`, :func:`check_motor_torque` and
:func:`check_current`, which write the accepted values into a caller buffer or return a
:class:`Rejection` naming the problem.
"""

from __future__ import annotations

from array import array
from collections.abc import Sequence
import math
from typing import Any, NamedTuple

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from uvms_sim_ros.model.layout import OUTPUT_COLUMNS
from uvms_sim_ros.ros.cdr import CdrTemplate, clock_cdr

__all__ = ['JOINT_NAMES', 'OutputMessages', 'REJECT_KINDS', 'Rejection', 'check_current',
           'check_motor_torque', 'check_wrench']

JOINT_NAMES = ('joint1', 'joint2', 'motor1', 'motor2')

#: positions in an output row (OUTPUT_COLUMNS) of the first entry of each group
_C_POS, _C_QUAT, _C_TWIST, _C_ALPHA, _C_ALPHA_DOT, _C_BETA, _C_BETA_DOT, _C_TAU, _C_EE, _C_EE_Q = (
    OUTPUT_COLUMNS.index(c) for c in ('x', 'qx', 'u', 'alpha1', 'alpha1_dot', 'beta1',
                                      'beta1_dot', 'tau_joint1', 'x_e', 'ee_qx'))

#: rejection categories counted in ~/status
REJECT_KINDS = ('nonfinite', 'length', 'magnitude', 'frame')


class Rejection(NamedTuple):
    """Why a command message was refused: ``kind`` in :data:`REJECT_KINDS` and a sentence."""

    kind: str
    text: str


class OutputMessages:
    """The output messages, pre-built once and refilled in place by :meth:`fill`.

    Args:
        world_frame: frame id of the world (ENU).
        base_frame_id: frame id of the vehicle body (FLU), prefix included.
        gear_ratio: N, for the link-side motor values.

    """

    def __init__(self, world_frame: str, base_frame_id: str, gear_ratio: float) -> None:
        """Build the messages with their constant fields."""
        self.gear_ratio = float(gear_ratio)
        js = JointState()
        js.name = list(JOINT_NAMES)
        js.position = array('d', [0.0] * 4)
        js.velocity = array('d', [0.0] * 4)
        js.effort = array('d', [0.0] * 4)
        self.joint_states = js
        odom = Odometry()
        odom.header.frame_id = world_frame
        odom.child_frame_id = base_frame_id
        self.odom = odom
        ee = PoseStamped()
        ee.header.frame_id = world_frame
        self.ee_pose = ee
        self.clock = Clock()
        # cached sub-objects: one attribute lookup per field per tick
        self._stamps = (js.header.stamp, odom.header.stamp, ee.header.stamp, self.clock.clock)
        self._js = (js.position, js.velocity, js.effort)
        self._odom_p = odom.pose.pose.position
        self._odom_q = odom.pose.pose.orientation
        self._odom_v = odom.twist.twist.linear
        self._odom_w = odom.twist.twist.angular
        self._ee_p = ee.pose.position
        self._ee_q = ee.pose.orientation
        self._cdr_js, self._cdr_odom, self._cdr_ee = _templates(world_frame, base_frame_id)

    def stamp(self, sec: int, nanosec: int) -> None:
        """Set the simulation time stamp of every message (and the clock)."""
        for st in self._stamps:
            st.sec = sec
            st.nanosec = nanosec

    def fill(self, out: Any, tau_beta: Any) -> None:
        """Copy model outputs ``out`` (:class:`uvms_sim_ros.model.Outputs`) into the messages.

        ``tau_beta`` are the two applied motor torques (N m, motor side).
        """
        self.fill_row(out.as_row().tolist(), tau_beta)

    def fill_row(self, row: Sequence[float], tau_beta: Any) -> None:
        """Copy one output row (``UVMSModel.output_row``, OUTPUT_COLUMNS order) into the messages.

        ``row`` is best a list (``row.tolist()``: one conversion instead of one per field).
        ``tau_beta``: the two applied motor torques (N m, motor side).
        """
        pos, vel, eff = self._js
        pos[:], vel[:], eff[:] = (array('d', v) for v in self._joint_values(row, tau_beta))
        p = self._odom_p
        p.x, p.y, p.z = row[_C_POS], row[_C_POS + 1], row[_C_POS + 2]
        q = self._odom_q
        q.x, q.y, q.z, q.w = row[_C_QUAT], row[_C_QUAT + 1], row[_C_QUAT + 2], row[_C_QUAT + 3]
        v = self._odom_v
        v.x, v.y, v.z = row[_C_TWIST], row[_C_TWIST + 1], row[_C_TWIST + 2]
        w = self._odom_w
        w.x, w.y, w.z = row[_C_TWIST + 3], row[_C_TWIST + 4], row[_C_TWIST + 5]
        p = self._ee_p
        p.x, p.y, p.z = row[_C_EE], row[_C_EE + 1], row[_C_EE + 2]
        q = self._ee_q
        q.x, q.y, q.z, q.w = row[_C_EE_Q], row[_C_EE_Q + 1], row[_C_EE_Q + 2], row[_C_EE_Q + 3]

    def serialize(self, row: Sequence[float], tau_beta: Any,
                  t_ns: int) -> tuple[bytes, bytes, bytes, bytes]:
        """Return the CDR bytes of (/clock, joint_states, odom, end_effector/pose) at ``t_ns``.

        The node's fast path: the same messages :meth:`stamp` + :meth:`fill_row` would build,
        serialized from fixed-layout templates (:mod:`uvms_sim_ros.ros.cdr`, 1-2 us each) instead
        of ``serialize_message`` (~5-15 us each). The message objects are not touched.
        """
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        pos, vel, eff = self._joint_values(row, tau_beta)
        p, q, e, eq = _C_POS, _C_QUAT, _C_EE, _C_EE_Q
        odom = self._cdr_odom.pack(sec, nsec, *row[p:p + 3], *row[q:q + 4],
                                   *row[_C_TWIST:_C_TWIST + 6])
        ee = self._cdr_ee.pack(sec, nsec, *row[e:e + 3], *row[eq:eq + 4])
        return clock_cdr(t_ns), self._cdr_js.pack(sec, nsec, *pos, *vel, *eff), odom, ee

    def _joint_values(self, row: Sequence[float],
                      tau_beta: Any) -> tuple[tuple[float, ...], tuple[float, ...],
                                              tuple[float, ...]]:
        """(position, velocity, effort) of joint1, joint2, motor1, motor2 (module docstring)."""
        n = self.gear_ratio
        a, ad, b, bd, tau = _C_ALPHA, _C_ALPHA_DOT, _C_BETA, _C_BETA_DOT, _C_TAU
        return ((row[a], row[a + 1], row[b] / n, row[b + 1] / n),
                (row[ad], row[ad + 1], row[bd] / n, row[bd + 1] / n),
                (row[tau], row[tau + 1], float(tau_beta[0]) * n, float(tau_beta[1]) * n))


def _templates(world_frame: str, base_frame_id: str) -> tuple[CdrTemplate, ...]:
    """CDR layouts of JointState, Odometry and PoseStamped as the node fills them.

    (/clock has no strings: :func:`uvms_sim_ros.ros.cdr.clock_cdr` packs it, for the bag
    writer too.)
    """
    js = CdrTemplate()
    js.time()
    js.string('')  # header.frame_id: joint states carry no frame
    js.uint32(len(JOINT_NAMES))
    for name in JOINT_NAMES:
        js.string(name)
    for _ in range(3):  # position, velocity, effort
        js.uint32(len(JOINT_NAMES))
        js.doubles(len(JOINT_NAMES))
    odom = CdrTemplate()
    odom.time()
    odom.string(world_frame)
    odom.string(base_frame_id)
    odom.doubles(7)   # pose.pose: position, orientation (x, y, z, w)
    odom.zeros(36)    # pose.covariance (ground truth)
    odom.doubles(6)   # twist.twist: linear, angular
    odom.zeros(36)    # twist.covariance
    ee = CdrTemplate()
    ee.time()
    ee.string(world_frame)
    ee.doubles(7)
    return js, odom, ee


def _finite(values: tuple[float, ...] | list[float]) -> bool:
    isfinite = math.isfinite
    return all(isfinite(v) for v in values)


def _frame(frame_id: str, expected: str, topic: str) -> Rejection | None:
    if frame_id and frame_id != expected:
        return Rejection('frame', f"{topic}: frame_id '{frame_id}' is not '{expected}' "
                                  '(empty means that frame)')
    return None


def check_wrench(msg: Any, frame_id: str, max_force: float, max_torque: float,
                 out: Any, topic: str = 'cmd/wrench') -> Rejection | None:
    """Check a geometry_msgs/WrenchStamped; on success write (f_u..tau_r) into ``out[0:6]``.

    Accepted: frame id ``frame_id`` or empty, finite values, |force| <= ``max_force`` N and
    |torque| <= ``max_torque`` N m per component.
    """
    bad = _frame(msg.header.frame_id, frame_id, topic)
    if bad is not None:
        return bad
    f = msg.wrench.force
    t = msg.wrench.torque
    vals = (f.x, f.y, f.z, t.x, t.y, t.z)
    if not _finite(vals):
        return Rejection('nonfinite', f'{topic}: non-finite value in {vals} (NaN or inf)')
    for v in vals[:3]:
        if abs(v) > max_force:
            return Rejection('magnitude', f'{topic}: force component {v:g} N exceeds '
                                          f'node.max_force = {max_force:g} N')
    for v in vals[3:]:
        if abs(v) > max_torque:
            return Rejection('magnitude', f'{topic}: torque component {v:g} N m exceeds '
                                          f'node.max_torque = {max_torque:g} N m')
    for i in range(6):
        out[i] = vals[i]
    return None


def check_motor_torque(msg: Any, max_motor_torque: float, out: Any,
                       topic: str = 'cmd/motor_torque') -> Rejection | None:
    """Check a std_msgs/Float64MultiArray [tau_beta1, tau_beta2]; write it into ``out[0:2]``."""
    data = msg.data
    if len(data) != 2:
        return Rejection('length', f'{topic}: expected 2 values [tau_beta1, tau_beta2] (N m), '
                                   f'got {len(data)}')
    a, b = float(data[0]), float(data[1])
    if not _finite((a, b)):
        return Rejection('nonfinite', f'{topic}: non-finite value in [{a}, {b}] (NaN or inf)')
    for v in (a, b):
        if abs(v) > max_motor_torque:
            return Rejection('magnitude', f'{topic}: motor torque {v:g} N m exceeds '
                                          f'node.max_motor_torque = {max_motor_torque:g} N m')
    out[0] = a
    out[1] = b
    return None


def check_current(msg: Any, frame_id: str, max_current: float, out: Any,
                  topic: str = 'cmd/current') -> Rejection | None:
    """Check a geometry_msgs/Vector3Stamped current (m/s, world ENU); write it into ``out``."""
    bad = _frame(msg.header.frame_id, frame_id, topic)
    if bad is not None:
        return bad
    v = msg.vector
    vals = (v.x, v.y, v.z)
    if not _finite(vals):
        return Rejection('nonfinite', f'{topic}: non-finite value in {vals} (NaN or inf)')
    for c in vals:
        if abs(c) > max_current:
            return Rejection('magnitude', f'{topic}: current component {c:g} m/s exceeds '
                                          f'node.max_current = {max_current:g} m/s')
    out[0], out[1], out[2] = vals
    return None
