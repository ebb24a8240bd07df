# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Topic names, message types and message definitions of the node and its bags (no ROS import).

Relative names (``cmd/wrench``) live under the node namespace, which is a parameter everywhere
(:func:`resolve`); absolute names (``/clock``) do not. The two bag-only records are

* ``applied_input`` of the custom type ``uvms_sim_ros/msg/AppliedInput`` (definition
  :data:`APPLIED_INPUT_MSGDEF`, registered in the bag from its text), one message each time the
  model input vector ``u`` changes, naming the physics step from which it holds; and
* ``run_info`` of type ``std_msgs/msg/String`` whose ``data`` is the YAML of
  :class:`uvms_sim_ros.wire.runinfo.RunInfo`, written once at the start.

The node subscribes and publishes exactly these names; the bag writer, reader, replay and
re-simulation tools look them up here.
"""

from __future__ import annotations

from dataclasses import dataclass

from uvms_sim_ros.model.layout import INPUT_NAMES
from uvms_sim_ros.wire.outputs import JOINT_NAMES

__all__ = [
    'APPLIED_INPUT', 'APPLIED_INPUT_MSGDEF', 'APPLIED_INPUT_TYPE', 'CLOCK', 'CMD_CURRENT',
    'CMD_MOTOR_TORQUE', 'CMD_WRENCH', 'COMMAND_TOPICS', 'EE_POSE', 'INPUT_NAMES',
    'JOINT_NAMES', 'JOINT_STATES', 'ODOM', 'OUTPUT_TOPICS', 'RUN_INFO', 'RUN_INFO_TYPE',
    'TOPICS', 'TOPIC_BY_NAME', 'TopicSpec', 'normalize_namespace', 'relative_name', 'resolve',
]


@dataclass(frozen=True)
class TopicSpec:
    """One recorded topic.

    Attributes:
        name: relative (resolved under the node namespace) or absolute (``/clock``) name.
        msgtype: ROS 2 type name, e.g. ``geometry_msgs/msg/WrenchStamped``.
        role: ``'command'`` (subscribed by the node), ``'output'`` (published by the node),
            ``'clock'`` or ``'record'`` (bag-only records).
        description: what the message holds, with units.

    """

    name: str
    msgtype: str
    role: str
    description: str

    def __post_init__(self) -> None:
        """Validate the role and the type name."""
        if self.role not in ('command', 'output', 'clock', 'record'):
            raise ValueError(f'TopicSpec {self.name!r}: role {self.role!r} is not one of '
                             "'command', 'output', 'clock', 'record'")
        if self.msgtype.count('/') != 2:
            raise ValueError(f'TopicSpec {self.name!r}: msgtype {self.msgtype!r} is not of the '
                             "form 'pkg/msg/Name'")


APPLIED_INPUT_TYPE = 'uvms_sim_ros/msg/AppliedInput'
RUN_INFO_TYPE = 'std_msgs/msg/String'

#: ``uvms_sim_ros/msg/AppliedInput``: the model input in effect from physics step ``step`` on.
APPLIED_INPUT_MSGDEF = """\
# Model input vector u that took effect at physics step `step` (zero-order hold until the
# next AppliedInput). Recorded by uvms_sim_ros for exact re-simulation.
builtin_interfaces/Time stamp
# index k of the physics step from which u holds: t_k = t0 + k * dt
uint64 step
# physics step (s)
float64 dt
# the model inputs in INPUT_NAMES order: f_u f_v f_w (N), tau_p tau_q tau_r (N m),
# tau_beta1 tau_beta2 (N m), current_x current_y current_z (m/s, world ENU) at `step`,
# current_rate_x current_rate_y current_rate_z (m/s^2); bags of 11 values have no rate
float64[] u
# what caused the change: a topic name (cmd/wrench ...), "timeout", "reset", "initial"
string source
"""

CMD_WRENCH = TopicSpec('cmd/wrench', 'geometry_msgs/msg/WrenchStamped', 'command',
                       'vehicle body wrench f_u f_v f_w (N), tau_p tau_q tau_r (N m), FLU')
CMD_MOTOR_TORQUE = TopicSpec('cmd/motor_torque', 'std_msgs/msg/Float64MultiArray', 'command',
                             'motor torques tau_beta1 tau_beta2 (N m)')
CMD_CURRENT = TopicSpec('cmd/current', 'geometry_msgs/msg/Vector3Stamped', 'command',
                        'water current (m/s, world ENU)')
JOINT_STATES = TopicSpec('joint_states', 'sensor_msgs/msg/JointState', 'output',
                         'joint1 joint2 motor1 motor2: position (rad), velocity (rad/s), effort '
                         '(transmitted joint torque for joints, motor torque for motors, N m)')
ODOM = TopicSpec('odom', 'nav_msgs/msg/Odometry', 'output',
                 'vehicle pose (world ENU, m; quaternion world<-body) and body twist (FLU)')
EE_POSE = TopicSpec('end_effector/pose', 'geometry_msgs/msg/PoseStamped', 'output',
                    'end-effector pose (world ENU, m; quaternion world<-end effector)')
CLOCK = TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', 'clock', 'simulation time')
APPLIED_INPUT = TopicSpec('applied_input', APPLIED_INPUT_TYPE, 'record',
                          'model input u and the physics step from which it holds')
RUN_INFO = TopicSpec('run_info', RUN_INFO_TYPE, 'record',
                     'YAML: model parameters, initial state, dt, steps per control period, '
                     'package version (written once at start)')

COMMAND_TOPICS = (CMD_WRENCH, CMD_MOTOR_TORQUE, CMD_CURRENT)
OUTPUT_TOPICS = (JOINT_STATES, ODOM, EE_POSE)
TOPICS = (*COMMAND_TOPICS, *OUTPUT_TOPICS, CLOCK, APPLIED_INPUT, RUN_INFO)
TOPIC_BY_NAME = {spec.name: spec for spec in TOPICS}


def normalize_namespace(namespace: str | None) -> str:
    """Return ``namespace`` as ``'/a/b'`` (or ``'/'`` for the root); ``None`` means the root."""
    if namespace is None or namespace.strip('/') == '':
        return '/'
    return '/' + namespace.strip('/')


def resolve(name: str, namespace: str | None) -> str:
    """Absolute topic name of ``name`` under ``namespace`` (absolute names are unchanged).

    >>> resolve('odom', '/uvms'), resolve('odom', None), resolve('/clock', '/uvms')
    ('/uvms/odom', '/odom', '/clock')
    """
    if name.startswith('/'):
        return name
    namespace = normalize_namespace(namespace)
    return f'/{name}' if namespace == '/' else f'{namespace}/{name}'


def relative_name(topic: str, namespace: str | None) -> str | None:
    """Inverse of :func:`resolve` for the known topics; ``None`` when ``topic`` is not one."""
    for spec in TOPICS:
        if resolve(spec.name, namespace) == topic:
            return spec.name
    return None
