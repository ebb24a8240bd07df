# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of the node's ROS-free core: node parameters, pacing, commands, demo, the loop."""

import math

import numpy as np
import pytest
from uvms_sim_ros.bag import open_bag
from uvms_sim_ros.bag.reader import read_raw
from uvms_sim_ros.errors import ConfigError
from uvms_sim_ros.model import INPUT_NAMES, load_params, UVMSModel
from uvms_sim_ros.paths import config_file
from uvms_sim_ros.sim.commands import (
    check_current,
    check_motor_torque,
    check_wrench,
    CommandIntake,
)
from uvms_sim_ros.sim.config import (
    control_steps,
    load_node_defaults,
    NODE_SCHEMA,
    NODE_SCHEMA_BY_NAME,
    NodeConfig,
)
from uvms_sim_ros.sim.demo import demo_command, demo_duration
from uvms_sim_ros.sim.loop import OUTPUT_ORDER, SimulationLoop
from uvms_sim_ros.sim.pacing import histogram_percentile, LatenessStats, Pacer, parse_histogram
from uvms_sim_ros.sim.recording import NodeRecording
import yaml

#: ``node.demo`` is a switch parameter: its spec turns booleans and names into a demo name
normalize_demo = NODE_SCHEMA_BY_NAME['demo'].check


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
    with pytest.raises(ConfigError, match='node.demo'):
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
    return frame, (*force, *torque)


def _intake(log=None):
    limits = {'max_force': 10.0, 'max_torque': 10.0, 'max_motor_torque': 1.0,
              'max_current': 1.0}
    return CommandIntake('base_link', 'world', limits, (0.0, 0.0, 0.0),
                         log or (lambda level, text: None))


def test_check_wrench():
    assert check_wrench(*_wrench((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), 'base_link', 10, 10) is None
    assert check_wrench(*_wrench(frame=''), 'base_link', 10, 10) is None
    cases = [(_wrench(frame='map'), 'frame'), (_wrench((math.nan, 0, 0)), 'nonfinite'),
             (_wrench(torque=(0, -math.inf, 0)), 'nonfinite'),
             (_wrench((11.0, 0, 0)), 'magnitude'), (_wrench(torque=(0, 0, -11.0)), 'magnitude')]
    intake = _intake()
    assert intake.submit_wrench(*_wrench((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)))
    assert intake.pending[:6].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    for msg, kind in cases:
        rej = check_wrench(*msg, 'base_link', 10, 10)
        assert rej is not None and rej.kind == kind and 'cmd/wrench' in rej.text
        assert not intake.submit_wrench(*msg)
    assert intake.pending[:6].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], \
        'a rejected command never touches the input'
    assert intake.rejected[('cmd/wrench', 'nonfinite')] == 2
    assert intake.rejected[('cmd/wrench', 'magnitude')] == 2
    assert intake.rejected_total == 5 and intake.accepted['cmd/wrench'] == 1


def test_check_motor_torque_and_current():
    intake = _intake()
    assert check_motor_torque([0.1, -0.2], 1.0) is None
    assert intake.submit_motor([0.1, -0.2])
    for data, kind in (([1.0], 'length'), ([0.0, 0.0, 0.0], 'length'),
                       ([math.nan, 0.0], 'nonfinite'), ([0.0, 2.0], 'magnitude')):
        rej = check_motor_torque(data, 1.0)
        assert rej is not None and rej.kind == kind
        assert not intake.submit_motor(data)
    assert intake.pending[6:8].tolist() == [0.1, -0.2]
    assert check_current('world', (0.0, 0.2, 0.0), 'world', 1.0) is None
    assert intake.submit_current('world', (0.0, 0.2, 0.0))
    assert intake.pending[8:11].tolist() == [0.0, 0.2, 0.0]
    assert check_current('base_link', (0.0, 0.2, 0.0), 'world', 1.0).kind == 'frame'
    assert check_current('world', (0.0, 3.0, 0.0), 'world', 1.0).kind == 'magnitude'


def test_rejections_are_warned_about_throttled():
    """One warning per (topic, kind) and throttle window; the count says how many followed."""
    logged = []
    intake = _intake(lambda level, text: logged.append((level, text)))
    for _ in range(5):
        intake.submit_motor([9.0, 0.0])
    assert len(logged) == 1 and logged[0][0] == 'warning' and 'max_motor_torque' in logged[0][1]
    assert intake.rejected[('cmd/motor_torque', 'magnitude')] == 5


def test_intake_applies_the_pending_input_once_and_times_commands_out():
    """apply() is the one place u changes; wrench and motor commands time out, currents not."""
    intake = _intake()
    u = np.zeros(len(INPUT_NAMES))
    dt = 0.0005
    assert intake.apply(u, 0, dt, 0.5) == 'initial'  # the first record is always due
    assert intake.apply(u, 20, dt, 0.5) is None      # nothing pending
    intake.step = 40
    intake.submit_wrench('', (1.0, 0, 0, 0, 0, 0))
    intake.submit_current('', (0.1, 0.0, 0.0))
    assert u[0] == 0.0, 'a submitted command waits for the next apply'
    assert intake.apply(u, 40, dt, 0.5) == 'cmd/wrench,cmd/current'
    assert u[0] == 1.0 and u[8] == 0.1
    assert intake.apply(u, 40 + 980, dt, 0.5) is None  # 0.49 s later: still held
    assert intake.apply(u, 40 + 1000, dt, 0.5) == 'timeout'
    assert u[0] == 0.0 and u[8] == 0.1, 'the current never times out'
    intake.submit_motor([0.2, 0.0])
    intake.reset()
    assert intake.apply(u, 2000, dt, 0.5) == 'cmd/motor_torque,reset'
    assert not u.any()


# ---------------------------------------------------------------- the loop, without DDS

class _Sink:
    """Collects what the loop hands out: published bytes, log lines, status reports."""

    def __init__(self):
        self.published = []
        self.logs = []
        self.status = []

    def publish(self, data):
        self.published.append(data)

    def log(self, level, text):
        self.logs.append((level, text))


def _loop(**node):
    params = load_params()
    cfg = NodeConfig(**{**load_node_defaults().to_dict(), 'real_time_factor': 0.0,
                        'thread_priority': 0, **node})
    sink = _Sink()
    loop = SimulationLoop(UVMSModel(params), cfg, sink.log, sink.publish,
                          on_status=sink.status.append)
    return loop, sink


def test_loop_ticks_step_the_model_with_the_applied_input():
    """A tick applies the pending command, advances n steps and hands out the four messages."""
    loop, sink = _loop()
    model = loop.model
    loop.intake.submit_wrench('', (20.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    with loop.sim_lock:
        loop.tick()
        loop.tick()
    assert loop.step == 2 * loop.n_steps == 40
    u = np.zeros(len(INPUT_NAMES))
    u[0] = 20.0
    expected = model.step_n(model.step_n(loop.x0, u, 0.0, None, 20), u, 0.01, None, 20)
    np.testing.assert_array_equal(loop.x, expected)
    assert len(sink.published) == 2 and all(len(d) == len(OUTPUT_ORDER) for d in sink.published)
    assert loop.published_ticks == 2 and loop.sim_time == pytest.approx(0.02)


def test_loop_services_pause_step_reset_and_duration():
    """step_once needs a pause, reset restores x(0) (time goes on), duration ends the run."""
    loop, sink = _loop(duration=0.03, demo='default')
    assert loop.step_once() == (False, 'not paused: call ~/pause with data: true first')
    assert loop.set_paused(True).startswith('paused')
    ok, text = loop.step_once()
    assert ok and text.endswith('0.010000 s') and loop.step == 20
    assert loop.x[0] != loop.x0[0] or loop.x[11] != 0.0  # the demo's surge force acts
    assert 'reset to the initial state at t = 0.010000 s' in loop.reset()
    np.testing.assert_array_equal(loop.x, loop.x0)
    assert not loop.demo_active, 'a reset ends the demo'
    loop.step_once()
    loop.step_once()
    assert loop.finished.is_set() and any('node.duration' in t for _, t in sink.logs)


def test_loop_thread_runs_as_fast_as_possible_and_stops():
    """At real_time_factor 0 the thread ticks without waiting until node.duration, then stops."""
    loop, sink = _loop(duration=0.5)
    done = []
    loop.on_finished.append(lambda: done.append(loop.step))
    loop.start()
    assert loop.finished.wait(30.0), 'the loop did not reach node.duration'
    loop.stop()
    assert done == [1000] and loop.failed is None
    assert len(sink.published) == 1 + 50  # the initial state, then one per period


def test_loop_divergence_stops_publishing_until_reset():
    """A diverging model is caught: an error log, a status report, no message; reset recovers."""
    loop, sink = _loop()
    loop.x[11] = 1e9  # an absurd surge speed u: the step diverges
    with loop.sim_lock:
        loop.tick()
    assert loop.diverged is not None and loop.step == 0 and not sink.published
    assert sink.status and sink.status[-1].level == 'error'
    assert any(level == 'error' and 'diverged' in text for level, text in sink.logs)
    loop.reset()
    assert loop.diverged is None and len(sink.published) == 1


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


class _TickCounter:
    """An extra output stream: a std_msgs/UInt32 with the tick's physics step, every tick."""

    topics = (('debug/step', 'std_msgs/msg/UInt32'),)

    def messages(self, loop, row, t_ns):
        return [('debug/step', b'\x00\x01\x00\x00' + int(loop.step).to_bytes(4, 'little'))]


def test_extra_streams_are_published_and_recorded(tmp_path):
    """A registered OutputStream rides along every tick, to the publisher and into the bag."""
    loop, sink = _loop(duration=0.03)
    info = NodeRecording.run_info(loop.model.params.to_dict(), loop.x0, loop.dt, loop.n_steps,
                                  '/', loop.cfg.to_dict(), 'uvms_sim')
    loop.recording = NodeRecording(str(tmp_path / 'bag'), 'mcap', '/', info, sink.log)
    loop.streams.append(_TickCounter())
    loop.start()
    assert loop.finished.wait(30.0)
    loop.stop()
    loop.recording.close()
    assert [dict(items)['debug/step'][4:] for items in sink.published] == [
        k.to_bytes(4, 'little') for k in (0, 20, 40, 60)]
    raw, _ = read_raw(tmp_path / 'bag', ('odom',))
    assert len(raw) == 4
    data = open_bag(tmp_path / 'bag')
    assert data.other_topics['/debug/step'] == 'std_msgs/msg/UInt32'
