# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Benchmark of the simulation node (``uvms_node_bench``; a script, not a test).

Starts ``uvms_sim`` as a separate process (its own ROS domain, DDS on localhost) and subscribes
to everything it publishes, like a real consumer would. Cases:

* ``rtf1``: defaults (real_time_factor 1) for ``--duration`` s (30): achieved real-time factor
  (from ``/clock`` against the wall clock), tick lateness p50/p99/max and late ticks (> 1 ms)
  over the same window (the difference of two snapshots of the cumulative lateness histogram
  in the node's ``~/status``), and the CPU share of one core of the node process
  (``/proc/<pid>/stat`` utime + stime over the window);
* ``rtf0``: real_time_factor 0 (as fast as possible, publishing on) for ``--fast-duration`` s
  (10): achieved speed-up;
* the same two with recording (``node.record_path``, MCAP) unless ``--no-record``;
* ``flood<R>`` (``--flood R``, repeatable): real_time_factor 1 while a controller stand-in
  (:mod:`uvms_sim_ros.bench.command_flood`, its own process) publishes ``cmd/wrench`` and
  ``cmd/motor_torque`` at R Hz each for ``--duration`` s, with and without recording: RTF,
  lateness, commands sent, received by the node (``accepted.*`` + ``rejected.*`` of
  ``~/status`` after the queues drained), lost (sent - received) and the rate the publisher
  achieved. ``--flood-only`` skips the other cases.

``--sensors`` turns on all four sensors at their default rates (IMU 200 Hz, DVL 5 Hz, pressure
10 Hz, encoders 100 Hz) in every case, and the listener subscribes to their topics too.

Prints a table, optionally writes JSON (``--json``). Example: ``uvms_node_bench --duration 30``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any

from uvms_sim_ros.sim.pacing import (
    histogram_percentile,
    LATE_THRESHOLD,
    LatenessStats,
    parse_histogram,
)

__all__ = ['dds_cpu_seconds', 'main', 'run_case']

SENSOR_NAMES = ('imu', 'dvl', 'pressure', 'encoders')

CLK_TCK = os.sysconf('SC_CLK_TCK')


def _sim_command() -> list[str]:
    local = Path(sys.executable).parent / 'uvms_sim'
    found = str(local) if local.exists() else shutil.which('uvms_sim')
    return [found] if found else [sys.executable, '-m', 'uvms_sim_ros.ros.node']


def _stat(path: str) -> tuple[str, list[str]]:
    """Return the name and the fields after it of a ``/proc/.../stat`` file (proc(5))."""
    with open(path, encoding='ascii', errors='replace') as f:
        head, _, tail = f.read().rpartition(')')
    return head[head.find('(') + 1:], tail.split()


def _cpu_seconds(pid: int) -> float:
    """Return utime + stime (s) of process ``pid`` (Linux /proc)."""
    fields = _stat(f'/proc/{pid}/stat')[1]
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def dds_cpu_seconds(pid: int) -> float:
    """Return utime + stime (s) of the threads of ``pid`` named ``dds.*`` (Fast DDS's own).

    The rest of the process is the Python threads: the loop, which also runs the publishing
    calls, and the executor. Linux /proc; a thread that ends in between is left out.
    """
    total = 0
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            name, fields = _stat(f'/proc/{pid}/task/{tid}/stat')
        except OSError:
            continue
        if name.startswith('dds.'):
            total += int(fields[11]) + int(fields[12])
    return total / CLK_TCK


def _rss_mb(pid: int) -> float:
    """Return the resident set size (MB) of process ``pid`` (Linux /proc)."""
    with open(f'/proc/{pid}/status', encoding='ascii') as f:
        for line in f:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    return float('nan')


class _Listener:
    """Client node: counts the outputs, keeps the last /clock and ~/status."""

    def __init__(self, context: Any, sensors: bool = False, scene: bool = False,
                 sensor_qos: str = 'reliable') -> None:
        from diagnostic_msgs.msg import DiagnosticStatus
        from geometry_msgs.msg import PoseStamped, TwistWithCovarianceStamped
        from nav_msgs.msg import Odometry
        import rclpy
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import FluidPressure, Imu, JointState

        self.node = rclpy.create_node('uvms_node_bench', context=context)
        self.counts = {'odom': 0, 'joint_states': 0, 'end_effector/pose': 0, '/clock': 0}
        self.clock = (0.0, 0.0)  # (wall at receipt, sim time)
        self.status: dict[str, str] = {}
        for topic, kind in (('odom', Odometry), ('joint_states', JointState),
                            ('end_effector/pose', PoseStamped)):
            self.node.create_subscription(kind, topic, self._counter(topic), 100)
        if sensors:
            # REP-2003: sensor data consumers subscribe with SensorDataQoS (best effort)
            from rclpy.qos import qos_profile_sensor_data
            qos = qos_profile_sensor_data if sensor_qos == 'sensor_data' else 100
            for topic, kind in (('sensors/imu', Imu), ('sensors/dvl', TwistWithCovarianceStamped),
                                ('sensors/pressure', FluidPressure),
                                ('sensors/encoders', JointState)):
                self.counts[topic] = 0
                self.node.create_subscription(kind, topic, self._counter(topic), qos)
        # as every node with use_sim_time does (rclpy's TimeSource, rclcpp::ClockQoS)
        clock_qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.node.create_subscription(Clock, '/clock', self._on_clock, clock_qos)
        self.node.create_subscription(DiagnosticStatus, 'uvms_sim/status', self._on_status, 10)
        if scene:  # what RViz or Foxglove subscribes to
            from visualization_msgs.msg import MarkerArray
            self.node.create_subscription(MarkerArray, 'markers', self._counter('markers'), 10)
            self.counts['markers'] = 0
            try:
                from tf2_msgs.msg import TFMessage
            except ImportError:
                pass
            else:
                self.node.create_subscription(TFMessage, '/tf', self._counter('/tf'), 100)
                self.counts['/tf'] = 0

    def _counter(self, topic: str) -> Any:
        def cb(msg: Any) -> None:
            self.counts[topic] += 1
        return cb

    def _on_clock(self, msg: Any) -> None:
        self.counts['/clock'] += 1
        self.clock = (time.monotonic(), msg.clock.sec + msg.clock.nanosec * 1e-9)

    def _on_status(self, msg: Any) -> None:
        self.status = {kv.key: kv.value for kv in msg.values}


def run_case(name: str, duration: float, rtf: float, record_dir: Path | None,
             context: Any, executor: Any, extra: list[str] | None = None,
             command_rate: float = 0.0, sensors: bool = False, scene: bool = False,
             flood_rate: float = 0.0, domain: int = 0,
             sensor_qos: str = 'reliable') -> dict[str, Any]:
    """Run ``uvms_sim`` for ``duration`` wall seconds and measure it; return the figures.

    ``command_rate`` > 0 also publishes a small ``cmd/wrench`` at that rate (Hz, wall clock)
    during the measurement, like a controller would; ``sensors`` enables and subscribes to
    all four sensors, with ``sensor_qos`` 'reliable' (depth 100) or 'sensor_data'
    (SensorDataQoS, best effort, as REP-2003 recommends for sensor consumers); ``scene`` also
    subscribes to /tf and the markers, as a viewer would.
    """
    args = ['--ros-args', '-p', f'node.real_time_factor:={rtf}']
    if record_dir is not None:
        args += ['-p', f'node.record_path:={record_dir / name}']
    args += extra or []
    if sensors:
        for sensor in SENSOR_NAMES:
            args += ['-p', f'sensors.{sensor}.enabled:=true']
    proc = subprocess.Popen(_sim_command() + args, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    listener = _Listener(context, sensors, scene, sensor_qos)
    executor.add_node(listener.node)
    timer = None
    if command_rate > 0.0:
        from geometry_msgs.msg import WrenchStamped

        pub = listener.node.create_publisher(WrenchStamped, 'cmd/wrench', 10)
        cmd = WrenchStamped()
        cmd.header.frame_id = 'base_link'
        cmd.wrench.force.x = 1.0

        def send() -> None:
            pub.publish(cmd)
        timer = listener.node.create_timer(1.0 / command_rate, send)
        timer.cancel()
    try:
        deadline = time.monotonic() + 60.0
        while not listener.status and time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError(f'uvms_sim exited with {proc.returncode}:\n'
                                   f'{proc.stdout.read() if proc.stdout else ""}')
            executor.spin_once(timeout_sec=0.05)
        if not listener.status:
            raise RuntimeError('no ~/status from uvms_sim within 60 s')
        # settle for 1 s, then measure
        end_settle = time.monotonic() + 1.0
        while time.monotonic() < end_settle:
            executor.spin_once(timeout_sec=0.05)
        flood = None
        if flood_rate > 0.0:
            flood = subprocess.Popen(
                [sys.executable, '-m', 'uvms_sim_ros.bench.command_flood', '--rate',
                 str(flood_rate), '--duration', str(duration), '--domain', str(domain)],
                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, text=True)
            assert flood.stdout is not None
            ready = flood.stdout.readline()
            if '"ready"' not in ready:
                raise RuntimeError(f'command_flood did not start: {ready!r}')
        counts0 = dict(listener.counts)
        clock0 = listener.clock
        hist0 = parse_histogram(listener.status.get('lateness_histogram_10us_total', ''))
        if timer is not None:
            timer.reset()
        cpu0, wall0 = _cpu_seconds(proc.pid), time.monotonic()
        dds0 = dds_cpu_seconds(proc.pid)
        end = wall0 + duration
        # memory: from one minute into a long run (start-up allocations done), else the start
        rss_at = wall0 + (60.0 if duration > 120.0 else 0.0)
        rss0 = None
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
            if rss0 is None and time.monotonic() >= rss_at:
                rss0 = _rss_mb(proc.pid)
        rss1 = _rss_mb(proc.pid)
        cpu1, wall1 = _cpu_seconds(proc.pid), time.monotonic()
        dds1 = dds_cpu_seconds(proc.pid)
        clock1 = listener.clock
        counts1 = dict(listener.counts)
        status = dict(listener.status)
        if flood is not None:
            flood_out, _ = flood.communicate(timeout=60)
            flood_result = json.loads(flood_out.strip().splitlines()[-1])
            sent = sum(flood_result['sent'].values())
            drain = time.monotonic() + 10.0       # the queues drain, ~/status reports it
            while time.monotonic() < drain and _received(listener.status) < sent:
                executor.spin_once(timeout_sec=0.05)
            flood_status = dict(listener.status)
    finally:
        executor.remove_node(listener.node)
        listener.node.destroy_node()
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            out, _ = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
    wall = wall1 - wall0
    result: dict[str, Any] = {
        'case': name, 'rtf_target': rtf, 'recording': record_dir is not None,
        'sensors': sensors,
        'command_rate_hz': command_rate,
        'wall_s': round(wall, 3),
        'rtf_achieved': (clock1[1] - clock0[1]) / max(clock1[0] - clock0[0], 1e-9),
        'cpu_share_of_one_core': (cpu1 - cpu0) / wall,
        'dds_threads_cpu_share': (dds1 - dds0) / wall,
        'topic_rates_hz': {k: (counts1[k] - counts0[k]) / wall for k in counts1},
        'exit_code': proc.returncode,
        'rss_mb_end': rss1,
        'rss_growth_mb': rss1 - (rss0 if rss0 is not None else rss1),
        'rss_from_s': rss_at - wall0,
    }
    if rtf > 0:
        # lateness over the measurement window: difference of two cumulative histograms
        hist1 = parse_histogram(status.get('lateness_histogram_10us_total', ''))
        window = {b: c - hist0.get(b, 0) for b, c in hist1.items() if c > hist0.get(b, 0)}
        late_bin = int(LATE_THRESHOLD / LatenessStats.BIN)
        result.update({
            'lateness_p50_ms': histogram_percentile(window, 50) * 1e3,
            'lateness_p99_ms': histogram_percentile(window, 99) * 1e3,
            'lateness_max_ms': (max(window) + 1) * LatenessStats.BIN * 1e3 if window else 0.0,
            'late_ticks': sum(c for b, c in window.items() if b >= late_bin),
            'paced_ticks': sum(window.values()),
            'overruns': int(status.get('overruns_total', '0')),
            'startup_lateness_max_ms': float(status.get('lateness_max_ms_total', 'nan')),
        })
    if flood_rate > 0.0:
        received = _received(flood_status)
        result.update({
            'flood_rate_hz_per_topic': flood_rate,
            'commands_sent': sent, 'commands_received': received,
            'commands_accepted': sum(int(v) for k, v in flood_status.items()
                                     if k.startswith('accepted.')),
            'commands_lost': sent - received,
            'publisher_hz_per_topic': flood_result['achieved_hz_per_topic'],
            'publisher_worst_lag_ms': flood_result['worst_lag_ms'],
        })
    if record_dir is not None:
        result['record_dropped'] = int(status.get('record_dropped', '0'))
        result['bag_finalized'] = (record_dir / name / 'metadata.yaml').exists()
    if proc.returncode != 0 or 'Traceback' in (out or ''):
        result['output'] = out
    return result


def _received(status: dict[str, str]) -> int:
    """Commands the node received: accepted plus rejected, from ``~/status``."""
    return sum(int(v) for k, v in status.items()
               if k.startswith('accepted.') or (k.startswith('rejected.') and k.count('.') > 1))


def _cell(r: dict[str, Any], key: str, fmt: str) -> str:
    return format(r[key], fmt) if key in r else '-'


def _table(results: list[dict[str, Any]]) -> str:
    lines = [f'{"case":<14} {"rec":<4} {"RTF":>8} {"CPU":>7} {"DDS":>6} {"p50 ms":>8} '
             f'{"p99 ms":>8} {"max ms":>8} {"late":>6} {"odom Hz":>8} {"imu Hz":>7}']
    for r in results:
        def f(key: str, fmt: str, r: dict[str, Any] = r) -> str:
            return _cell(r, key, fmt)
        lines.append(
            f'{r["case"]:<14} {"yes" if r["recording"] else "no":<4} '
            f'{r["rtf_achieved"]:>8.3f} {r["cpu_share_of_one_core"] * 100:>6.1f}% '
            f'{r["dds_threads_cpu_share"] * 100:>5.1f}% '
            f'{f("lateness_p50_ms", ">8.3f"):>8} {f("lateness_p99_ms", ">8.3f"):>8} '
            f'{f("lateness_max_ms", ">8.3f"):>8} {f("late_ticks", ">6d"):>6} '
            f'{r["topic_rates_hz"]["odom"]:>8.1f} '
            f'{r["topic_rates_hz"].get("sensors/imu", float("nan")):>7.1f}')
    floods = [r for r in results if 'commands_sent' in r]
    if floods:
        lines.append('')
        lines.append(f'{"case":<14} {"rec":<4} {"Hz/topic":>8} {"pub Hz":>8} {"sent":>8} '
                     f'{"received":>8} {"lost":>6} {"RTF":>7} {"p99 ms":>8} {"max ms":>8}')
        for r in floods:
            lines.append(
                f'{r["case"]:<14} {"yes" if r["recording"] else "no":<4} '
                f'{r["flood_rate_hz_per_topic"]:>8.0f} {r["publisher_hz_per_topic"]:>8.1f} '
                f'{r["commands_sent"]:>8d} {r["commands_received"]:>8d} '
                f'{r["commands_lost"]:>6d} {r["rtf_achieved"]:>7.4f} '
                f'{_cell(r, "lateness_p99_ms", ">8.3f"):>8} '
                f'{_cell(r, "lateness_max_ms", ">8.3f"):>8}')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Console script ``uvms_node_bench``."""
    ap = argparse.ArgumentParser(prog='uvms_node_bench', description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=30.0,
                    help='measured wall seconds of the real-time cases (default 30)')
    ap.add_argument('--fast-duration', type=float, default=10.0,
                    help='measured wall seconds of the real_time_factor 0 cases (default 10)')
    ap.add_argument('--no-record', action='store_true', help='skip the recording cases')
    ap.add_argument('--command-rate', type=float, default=0.0,
                    help='also publish cmd/wrench at this rate (Hz) while measuring (default 0)')
    ap.add_argument('--domain', type=int, default=int(os.environ.get('UVMS_BENCH_DOMAIN', 88)),
                    help='ROS_DOMAIN_ID of the benchmark (default 88)')
    ap.add_argument('--fast-publish-rate', type=float, default=0.0,
                    help='node.publish_rate (Hz) of the real_time_factor 0 cases (default: the '
                         'node default, 100)')
    ap.add_argument('--sensors', action='store_true',
                    help='enable all four sensors at their default rates in every case')
    ap.add_argument('--sensor-qos', choices=('reliable', 'sensor_data'), default='reliable',
                    help='QoS of the sensor subscriptions: reliable (default) or sensor_data '
                         '(best effort, as REP-2003 recommends for sensor consumers)')
    ap.add_argument('--param', action='append', default=[], metavar='NAME:=VALUE',
                    help='an extra node parameter of every case, e.g. node.publish_tf:=false '
                         '(repeatable)')
    ap.add_argument('--scene', action='store_true',
                    help='also subscribe to /tf and the markers (as RViz or Foxglove would)')
    ap.add_argument('--flood', type=float, action='append', default=[], metavar='HZ',
                    help='also run a command flood of HZ per topic on cmd/wrench and '
                         'cmd/motor_torque, with and without recording (repeatable)')
    ap.add_argument('--keep-bags', type=Path, metavar='DIR',
                    help='record the bags into DIR (kept) instead of a temporary directory')
    ap.add_argument('--flood-only', action='store_true', help='run only the flood cases')
    ap.add_argument('--record-only', action='store_true',
                    help='run only the recording cases (a soak: --flood 1000 --flood-only '
                         '--record-only --duration 600 --keep-bags DIR)')
    ap.add_argument('--json', type=Path, help='also write the results to this JSON file')
    args = ap.parse_args(argv)

    os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=args.domain)
    executor = SingleThreadedExecutor(context=context)
    results = []
    tmp = args.keep_bags or Path(tempfile.mkdtemp(prefix='uvms_node_bench_'))
    try:
        cases = [] if args.flood_only else [('rtf1', args.duration, 1.0, None, 0.0),
                                            ('rtf0', args.fast_duration, 0.0, None, 0.0)]
        if not args.no_record and not args.flood_only:
            cases += [('rtf1_record', args.duration, 1.0, tmp, 0.0),
                      ('rtf0_record', args.fast_duration, 0.0, tmp, 0.0)]
        for hz in args.flood:
            cases.append((f'flood{hz:g}', args.duration, 1.0, None, hz))
            if not args.no_record:
                cases.append((f'flood{hz:g}_record', args.duration, 1.0, tmp, hz))
        if args.record_only:
            cases = [c for c in cases if c[3] is not None]
        for name, duration, rtf, rec, flood in cases:
            print(f'[uvms_node_bench] {name}: {duration:g} s ...', flush=True)
            extra = [a for p in args.param for a in ('-p', p)]
            if rtf == 0.0 and args.fast_publish_rate > 0.0:
                extra += ['-p', f'node.publish_rate:={args.fast_publish_rate}']
            results.append(run_case(name, duration, rtf, rec, context, executor, extra=extra,
                                    command_rate=args.command_rate, sensors=args.sensors,
                                    scene=args.scene, flood_rate=flood,
                                    domain=args.domain, sensor_qos=args.sensor_qos))
    except KeyboardInterrupt:
        print('[uvms_node_bench] interrupted', file=sys.stderr)
        return 130
    finally:
        executor.shutdown(timeout_sec=2.0)
        rclpy.try_shutdown(context=context)
        if args.keep_bags is None:
            shutil.rmtree(tmp, ignore_errors=True)
    print(_table(results))
    print('(CPU = share of one core of the uvms_sim process, DDS = the part of it in the '
          'threads of Fast DDS; lateness = tick start after its deadline, 10 us bins, over the '
          f'measured window; {os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f})')
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    bad = [r['case'] for r in results if r['exit_code'] != 0]
    if bad:
        print(f'[uvms_node_bench] unclean exit in {bad}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
