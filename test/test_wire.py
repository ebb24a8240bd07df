# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The wire formats: output rows to message fields, CDR templates against rclpy's serializer."""

import struct

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from uvms_sim_ros.model import INPUT_NAMES, load_params, OUTPUT_COLUMNS, UVMSModel
from uvms_sim_ros.ros.messages import output_messages
from uvms_sim_ros.wire.cdr import CdrTemplate
from uvms_sim_ros.wire.outputs import OUTPUT_FIELDS, output_fields, OutputEncoder


def test_output_messages_follow_model_outputs():
    params = load_params(overrides={'N': 10.0, 'alpha0': [1.0, 0.2]})
    model = UVMSModel(params)
    x = model.initial_state()
    u = np.zeros(len(INPUT_NAMES))
    u[6:8] = (0.05, -0.02)
    out = model.outputs(0.0, x, u)
    clock, js, odom, ee = output_messages(out.as_row().tolist(), u[6:8], params.N, 'world',
                                          'uvms1/base_link', 3_000_000_250)
    assert list(js.position) == pytest.approx([1.0, 0.2, 1.0, 0.2])  # beta / N = alpha
    assert list(js.effort[2:]) == pytest.approx([0.5, -0.2])  # N tau_beta
    assert odom.child_frame_id == 'uvms1/base_link'
    assert odom.header.stamp.sec == 3 and clock.clock.nanosec == 250
    q = odom.pose.pose.orientation
    assert (q.x, q.y, q.z, q.w) == pytest.approx(tuple(out.quaternion))
    assert ee.pose.position.z == pytest.approx(out.ee_position[2])


@pytest.mark.parametrize('world,base', [('world', 'base_link'), ('map', 'uvms1/base_link'),
                                        ('w', 'b\u00e4se')])
def test_output_serialization_matches_rclpy(world, base):
    """The node's CDR templates give serialize_message's layout and values (any frame id).

    Same length, and rclpy deserializes them to the very messages that output_messages
    builds. (The bytes differ only in alignment padding, which rclpy leaves uninitialized and
    we zero.)
    """
    params = load_params(overrides={'N': 7.0})
    encoder = OutputEncoder(world, base, params.N)
    rng = np.random.default_rng(3)
    for t_ns in (0, 1_500_000_000, 123_456_789_012):
        row = rng.normal(size=len(OUTPUT_COLUMNS)).tolist()
        tau = rng.normal(size=2)
        fast = encoder.serialize(row, tau, t_ns)
        ref = output_messages(row, tau, params.N, world, base, t_ns)
        for data, msg in zip(fast, ref, strict=True):
            assert len(data) == len(serialize_message(msg))
            assert deserialize_message(data, type(msg)) == msg
        # encode() from stored field values gives the same bytes as serialize()
        fields = output_fields(row, tau, params.N)
        for topic, data in zip(('joint_states', 'odom', 'end_effector/pose'), fast[1:]):
            assert encoder.encode(topic, fields[topic], t_ns) == data
            assert tuple(fields[topic]) == OUTPUT_FIELDS[topic]
    with pytest.raises(ValueError, match='not an output topic'):
        encoder.encode('cmd/wrench', {}, 0)


def test_cdr_template_rejects_wrong_value_count():
    t = CdrTemplate()
    t.time()
    t.string('frame')
    t.doubles(3)
    assert len(t.pack(1, 2, 0.1, 0.2, 0.3)) == t.size
    with pytest.raises(struct.error):
        t.pack(1, 2, 0.1, 0.2)
    with pytest.raises(struct.error):
        t.pack(1, 2, 0.1, 0.2, 0.3, 0.4)
