# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The node's CDR parse of its commands agrees with rclpy's serializer; bad bytes are named."""

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from uvms_sim_ros.model.layout import U_MOTOR
from uvms_sim_ros.sim.commands import CommandIntake
from uvms_sim_ros.wire.commands import (
    CommandFormatError,
    parse_float64_array,
    parse_vector3_stamped,
    parse_wrench_stamped,
)


@pytest.mark.parametrize('frame', ['', 'base_link', 'uvms1/base_link', 'x' * 13])
def test_stamped_messages(frame):
    w = WrenchStamped()
    w.header.frame_id = frame
    w.header.stamp.sec, w.header.stamp.nanosec = -3, 999
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = 1.5, -2.25, 1e300
    w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = float('nan'), 0.0, -7.0
    got_frame, values = parse_wrench_stamped(serialize_message(w))
    assert got_frame == frame and values[:3] == (1.5, -2.25, 1e300) and values[4:] == (0.0, -7.0)
    assert values[3] != values[3]
    v = Vector3Stamped()
    v.header.frame_id = frame
    v.vector.x, v.vector.y, v.vector.z = 0.1, 0.2, 0.3
    assert parse_vector3_stamped(serialize_message(v)) == (frame, (0.1, 0.2, 0.3))


@pytest.mark.parametrize('data', [[], [1.0], [0.5, -0.25], list(range(9))])
@pytest.mark.parametrize('dims', [0, 1, 2])
def test_float64_array(data, dims):
    msg = Float64MultiArray(data=[float(x) for x in data])
    msg.layout.dim = [MultiArrayDimension(label='abc'[:i + 1], size=i, stride=2 * i)
                      for i in range(dims)]
    msg.layout.data_offset = 3
    assert parse_float64_array(serialize_message(msg)) == tuple(float(x) for x in data)


@pytest.mark.parametrize('raw', [b'', b'\x00\x01\x00', b'\x07\x07\x00\x00' + bytes(40),
                                 b'\x00\x01\x00\x00' + bytes(10),
                                 serialize_message(Float64MultiArray(data=[1.0])) + bytes(8),
                                 b'\x00\x01\x00\x00' + b'\xff' * 16])
def test_bad_bytes(raw):
    with pytest.raises(CommandFormatError):
        parse_float64_array(raw)
    with pytest.raises(CommandFormatError):
        parse_wrench_stamped(raw[:20])


def test_intake_counts_bad_bytes_as_format_rejections():
    logs = []
    intake = CommandIntake('base_link', 'world', dict.fromkeys(
        ('max_force', 'max_torque', 'max_motor_torque', 'max_current'), 100.0), (0, 0, 0),
        lambda level, text: logs.append(text))
    assert not intake.submit_motor_cdr(b'\x00\x01\x00\x00\x01')
    assert intake.submit_motor_cdr(serialize_message(Float64MultiArray(data=[1.0, 2.0])))
    assert not intake.submit_motor_cdr(serialize_message(Float64MultiArray(data=[])))
    assert intake.rejected[('cmd/motor_torque', 'format')] == 1
    assert intake.rejected[('cmd/motor_torque', 'length')] == 1
    assert intake.received['cmd/motor_torque'] == 3 and intake.accepted['cmd/motor_torque'] == 1
    assert intake.pending[U_MOTOR].tolist() == [1.0, 2.0]
    assert 'cmd/motor_torque: std_msgs/msg/Float64MultiArray: 1 bytes after the CDR header' \
        in logs[0], logs
