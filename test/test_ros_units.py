# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of the node's helpers: node parameters, pacing, command checks, demo, messages."""

import math
import struct

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import load_params, OUTPUT_COLUMNS, UVMSModel
from uvms_sim_ros.paths import config_file
from uvms_sim_ros.ros.cdr import CdrTemplate
from uvms_sim_ros.ros.convert import (
    check_current,
    check_motor_torque,
    check_wrench,
    OutputMessages,
)
from uvms_sim_ros.ros.demo import demo_command, demo_duration
from uvms_sim_ros.ros.node_params import (
    control_steps,
    load_node_defaults,
    NODE_SCHEMA,
    NodeConfig,
    normalize_demo,
)
from uvms_sim_ros.ros.pacing import histogram_percentile, LatenessStats, Pacer, parse_histogram
import yaml


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.sleeps = []

    def __call__(self):
        return self.now

    def sleep(self, dt):
        self.sleeps.append(dt)
        self.now += dt


def test_node_defaults_file_matches_schema():
    cfg = load_node_defaults()
    assert cfg.publish_rate == 100.0 and cfg.real_time_factor == 1.0
    assert cfg.command_timeout == 0.5 and cfg.demo == ''
    assert cfg.base_frame_id == 'base_link' and cfg.world_frame == 'world'
    raw = yaml.safe_load(config_file('uvms_sim.params.yaml').read_text())
    group = raw['/**']['ros__parameters']['node']
    assert set(group) == {s.name for s in NODE_SCHEMA}


def test_node_defaults_reject_unknown_and_bad_keys(tmp_path):
    good = yaml.safe_load(config_file('uvms_sim.params.yaml').read_text())
    bad = dict(good['/**']['ros__parameters']['node'], publish_rat=100.0)
    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'node': bad}}}))
    with pytest.raises(ConfigError, match="unknown node parameter 'node.publish_rat'"):
        load_node_defaults(path)
    bad = dict(good['/**']['ros__parameters']['node'], real_time_factor=-2.0)
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'node': bad}}}))
    with pytest.raises(ConfigError, match=r"node\.real_time_factor' = -2\.0.*\[0, 1000\]"):
        load_node_defaults(path)


def test_node_config_validation_and_frame_prefix():
    values = load_node_defaults().to_dict()
    cfg = NodeConfig(**{**values, 'frame_prefix': 'uvms1/'})
    assert cfg.base_frame_id == 'uvms1/base_link' and cfg.ee_frame_id == 'uvms1/end_effector'
    for key, value in (('publish_rate', 0.0), ('record_storage', 'zip'), ('world_frame', ''),
                       ('max_current', 6.0), ('command_timeout', math.nan)):
        with pytest.raises(ConfigError, match=f'node.{key}'):
            NodeConfig(**{**values, key: value})


@pytest.mark.parametrize('value, expected', [
    (True, 'default'), (False, ''), ('', ''), ('off', ''), ('default', 'default'),
    ('TRUE', 'default')])
def test_normalize_demo(value, expected):
    assert normalize_demo(value) == expected


def test_normalize_demo_rejects_unknown():
    with pytest.raises(ValueError, match='node.demo'):
        normalize_demo('disco')


def test_control_steps():
    assert control_steps(0.0005, 100.0) == 20
    assert control_steps(0.0005, 2000.0) == 1
    assert control_steps(0.001, 50.0) == 20
    with pytest.raises(ConfigError, match='whole multiple'):
        control_steps(0.0005, 300.0)
    with pytest.raises(ConfigError, match='whole multiple'):
        control_steps(0.0005, 4000.0)  # shorter than one physics step


def test_pacer_uses_absolute_deadlines():
    clock = FakeClock()
    pacer = Pacer(0.01, 1.0, clock=clock, sleep=clock.sleep)
    assert pacer.wait() == 0.0
    assert clock.now == pytest.approx(100.01)
    clock.now += 0.004  # the tick took 4 ms: the next wait is 6 ms, not 10
    assert pacer.wait() == 0.0
    assert clock.sleeps[-1] == pytest.approx(0.006)
    assert clock.now == pytest.approx(100.02)
    clock.now += 0.013  # a 13 ms tick: the next starts 3 ms late, then it catches up
    assert pacer.wait() == pytest.approx(0.003)
    assert pacer.wait() == 0.0 and clock.now == pytest.approx(100.04)
    assert pacer.overruns == 0


def test_pacer_rtf_scaling_and_reanchor():
    clock = FakeClock()
    pacer = Pacer(0.01, 2.0, max_lag=0.5, clock=clock, sleep=clock.sleep)
    pacer.wait()
    assert clock.now == pytest.approx(100.005)  # 10 ms of simulation in 5 ms at RTF 2
    clock.now += 2.0  # suspended: re-anchor instead of bursting
    assert pacer.wait() == pytest.approx(2.0 - 0.005)
    assert pacer.overruns == 1
    t = clock.now
    pacer.wait()
    assert clock.now == pytest.approx(t + 0.005)
    pacer.set_rtf(0.0)
    assert pacer.wait() is None and clock.now == pytest.approx(t + 0.005)


def test_pacer_long_wait_can_be_stopped():
    clock = FakeClock()
    pacer = Pacer(1.0, 1.0, clock=clock, sleep=clock.sleep)
    assert pacer.wait(should_stop=lambda: clock.now > 100.2) is None
    assert clock.now < 100.3


def test_lateness_stats_percentiles():
    stats = LatenessStats()
    for i in range(100):
        stats.add(i * 1e-5)  # 0 .. 0.99 ms
    stats.add(0.005)
    assert stats.count == 101 and stats.late == 1
    assert stats.percentile(50) == pytest.approx(0.5e-3, abs=2e-5)
    assert stats.percentile(99) == pytest.approx(0.99e-3, abs=2e-5)
    assert stats.max == 0.005
    stats.new_window()
    assert math.isnan(stats.window_percentile(50)) and stats.count == 101
    stats.add(1.0)  # beyond the histogram: counted in the last bin
    assert stats.window_percentile(50) == pytest.approx(0.1, abs=1e-4)


def _wrench(force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0), frame='base_link'):
    m = WrenchStamped()
    m.header.frame_id = frame
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = force
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = torque
    return m


def test_check_wrench():
    out = [9.0] * 6
    assert check_wrench(_wrench((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), 'base_link', 10, 10,
                        out) is None
    assert out == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert check_wrench(_wrench(frame=''), 'base_link', 10, 10, out) is None
    out = [9.0] * 6
    cases = [(_wrench(frame='map'), 'frame'), (_wrench((math.nan, 0, 0)), 'nonfinite'),
             (_wrench(torque=(0, -math.inf, 0)), 'nonfinite'),
             (_wrench((11.0, 0, 0)), 'magnitude'), (_wrench(torque=(0, 0, -11.0)), 'magnitude')]
    for msg, kind in cases:
        rej = check_wrench(msg, 'base_link', 10, 10, out)
        assert rej is not None and rej.kind == kind and 'cmd/wrench' in rej.text
    assert out == [9.0] * 6, 'a rejected command never touches the input'


def test_check_motor_torque_and_current():
    out = [0.0, 0.0]
    assert check_motor_torque(Float64MultiArray(data=[0.1, -0.2]), 1.0, out) is None
    assert out == [0.1, -0.2]
    for data, kind in (([1.0], 'length'), ([0.0, 0.0, 0.0], 'length'),
                       ([math.nan, 0.0], 'nonfinite'), ([0.0, 2.0], 'magnitude')):
        rej = check_motor_torque(Float64MultiArray(data=data), 1.0, out)
        assert rej is not None and rej.kind == kind
    assert out == [0.1, -0.2]
    v = Vector3Stamped()
    v.header.frame_id = 'world'
    v.vector.y = 0.2
    cur = [0.0] * 3
    assert check_current(v, 'world', 1.0, cur) is None and cur == [0.0, 0.2, 0.0]
    v.header.frame_id = 'base_link'
    assert check_current(v, 'world', 1.0, cur).kind == 'frame'
    v.header.frame_id = 'world'
    v.vector.y = 3.0
    assert check_current(v, 'world', 1.0, cur).kind == 'magnitude'


def test_output_messages_follow_model_outputs():
    params = load_params(overrides={'N': 10.0, 'alpha0': [1.0, 0.2]})
    model = UVMSModel(params)
    x = model.initial_state()
    u = np.zeros(11)
    u[6:8] = (0.05, -0.02)
    out = model.outputs(0.0, x, u)
    msgs = OutputMessages('world', 'uvms1/base_link', params.N)
    msgs.stamp(3, 250)
    msgs.fill(out, u[6:8])
    js = msgs.joint_states
    assert list(js.position) == pytest.approx([1.0, 0.2, 1.0, 0.2])  # beta / N = alpha
    assert list(js.effort[2:]) == pytest.approx([0.5, -0.2])  # N tau_beta
    assert msgs.odom.child_frame_id == 'uvms1/base_link'
    assert msgs.odom.header.stamp.sec == 3 and msgs.clock.clock.nanosec == 250
    q = msgs.odom.pose.pose.orientation
    assert (q.x, q.y, q.z, q.w) == pytest.approx(tuple(out.quaternion))
    assert msgs.ee_pose.pose.position.z == pytest.approx(out.ee_position[2])


@pytest.mark.parametrize('world,base', [('world', 'base_link'), ('map', 'uvms1/base_link'),
                                        ('w', 'b\u00e4se')])
def test_output_serialization_matches_rclpy(world, base):
    """The node's CDR templates give serialize_message's layout and values (any frame id).

    Same length, and rclpy deserializes them to the very messages that fill_row builds. (The
    bytes differ only in alignment padding, which rclpy leaves uninitialized and we zero.)
    """
    from rclpy.serialization import deserialize_message, serialize_message
    params = load_params(overrides={'N': 7.0})
    msgs = OutputMessages(world, base, params.N)
    rng = np.random.default_rng(3)
    for t_ns in (0, 1_500_000_000, 123_456_789_012):
        row = rng.normal(size=len(OUTPUT_COLUMNS)).tolist()
        tau = rng.normal(size=2)
        fast = msgs.serialize(row, tau, t_ns)
        msgs.stamp(*divmod(t_ns, 1_000_000_000))
        msgs.fill_row(row, tau)
        ref = (msgs.clock, msgs.joint_states, msgs.odom, msgs.ee_pose)
        for data, msg in zip(fast, ref, strict=True):
            assert len(data) == len(serialize_message(msg))
            assert deserialize_message(data, type(msg)) == msg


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


def test_demo_profile():
    assert demo_duration('default') == 10.0
    c = demo_command('default', 0.5)
    assert c.wrench[0] == 20.0 and c.motor == (0.0, 0.0) and c.current is None
    c = demo_command('default', 1.5)
    assert c.motor[0] == pytest.approx(0.1) and c.motor[1] == pytest.approx(-0.1)
    c = demo_command('default', 6.0)
    assert c.wrench[0] == 0.0 and c.current == (0.0, 0.3, 0.0)
    assert demo_command('default', 10.0) is None


def test_lateness_histogram_snapshots_difference_to_window_percentiles():
    stats = LatenessStats()
    for _ in range(50):
        stats.add(0.002)  # start-up: 2 ms late
    first = parse_histogram(stats.histogram_text())
    for i in range(100):
        stats.add(i * 1e-5)
    last = parse_histogram(stats.histogram_text())
    window = {b: c - first.get(b, 0) for b, c in last.items() if c > first.get(b, 0)}
    assert sum(window.values()) == 100
    assert histogram_percentile(window, 99) == pytest.approx(0.985e-3, abs=1e-5)
    assert histogram_percentile(last, 99) == pytest.approx(2.005e-3, abs=1e-5)
    assert math.isnan(histogram_percentile({}, 50))


def test_thread_priority_is_an_integer_parameter():
    values = load_node_defaults().to_dict()
    assert values['thread_priority'] == 50
    assert NodeConfig(**{**values, 'thread_priority': 0}).thread_priority == 0
    for bad in (100, -1, 50.0, True):
        with pytest.raises(ConfigError, match='node.thread_priority'):
            NodeConfig(**{**values, 'thread_priority': bad})
