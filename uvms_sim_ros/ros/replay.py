# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``uvms_bag_replay BAG [--rate R] [--namespace NS] [--clock] [--topics ...]``.

Publishes the recorded command topics of a bag (``cmd/wrench``, ``cmd/motor_torque``,
``cmd/current``; the CDR bytes exactly as recorded) to a live simulator node, so that a
recorded experiment drives the simulator again.

Timing:

* default: wall-clock timing of the recording scaled by ``--rate`` (2 = twice as fast): the
  command recorded at bag time t is sent (t - t_first) / R seconds after the first one;
* ``--clock``: follow the live node's ``/clock`` instead and send each command as soon as
  the node's simulation time reaches the recorded time. Independent of the node's
  ``real_time_factor`` and of the start delay; commands then take effect at the same
  control period as in the recording unless they arrive late (counted and reported).

Before the first command the tool waits (``--wait``, default 10 s in all) until every command
topic has a subscriber, then ``--settle`` s (default 0.5: samples sent right after discovery
can reach the node up to ~0.1 s late), prints ``ready: ...``, and waits for the node's first
``/clock`` (its subscriptions exist before it runs; what is sent earlier is lost beyond the
queue depth). It prints ``replaying ...`` when it starts sending.

Exit status: 0 done, 1 nothing to replay or no subscriber, 2 bad bag or arguments,
130 interrupted.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
import os
import sys
import threading
import time
from typing import Any

from uvms_sim_ros.bag.reader import RawMessage, read_raw
from uvms_sim_ros.errors import BagError
from uvms_sim_ros.ros.messages import message_class
from uvms_sim_ros.wire import topics as tp

__all__ = ['COMMAND_NAMES', 'Replayer', 'main', 'wall_schedule']

COMMAND_NAMES = tuple(spec.name for spec in tp.COMMAND_TOPICS)


def wall_schedule(commands: Sequence[RawMessage], rate: float) -> list[float]:
    """Send times (s after the start) of ``commands`` for wall-clock replay at ``rate``."""
    if not (rate > 0.0):
        raise ValueError(f'--rate {rate!r}: expected a value > 0')
    if not commands:
        return []
    first = commands[0].t_ns
    return [(c.t_ns - first) * 1e-9 / rate for c in commands]


class Replayer:
    """Publishes recorded commands from an rclpy node (which the caller spins).

    Args:
        node: the rclpy node to create the publishers (and the /clock subscription) on.
        commands: the messages to send, in timestamp order.

    """

    def __init__(self, node: Any, commands: Sequence[RawMessage]) -> None:
        """Create one publisher per recorded command topic."""
        from rclpy.qos import QoSProfile
        from rosgraph_msgs.msg import Clock

        self.node = node
        self.commands = list(commands)
        self.sent = 0
        self.late = 0
        self._clock_ns = -1
        self._clock_cv = threading.Condition()
        qos = QoSProfile(depth=10)
        self.publishers = {}
        for name in dict.fromkeys(c.topic for c in self.commands):
            cls = message_class(tp.TOPIC_BY_NAME[name].msgtype)
            self.publishers[name] = node.create_publisher(cls, name, qos)
        self._clock_sub = node.create_subscription(Clock, '/clock', self._on_clock, qos)

    def _on_clock(self, msg: Any) -> None:
        t_ns = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
        with self._clock_cv:
            self._clock_ns = max(self._clock_ns, t_ns)
            self._clock_cv.notify_all()

    @property
    def clock_ns(self) -> int:
        """Latest /clock of the live node (ns), -1 before the first one."""
        return self._clock_ns

    def wait_for_subscribers(self, timeout: float) -> list[str]:
        """Wait until every publisher has a subscriber; return the topics that have none."""
        deadline = time.monotonic() + timeout
        while True:
            missing = [n for n, p in self.publishers.items() if p.get_subscription_count() == 0]
            if not missing or time.monotonic() >= deadline:
                return missing
            time.sleep(0.02)

    def wait_for_clock(self, timeout: float) -> bool:
        """Wait until the live node has published /clock (it is running); True if it has."""
        deadline = time.monotonic() + timeout
        with self._clock_cv:
            while self._clock_ns < 0:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._clock_cv.wait(min(remaining, 0.05))
        return True

    def _send(self, cmd: RawMessage) -> None:
        self.publishers[cmd.topic].publish(cmd.data)
        self.sent += 1

    def run_wall(self, rate: float, stop: Callable[[], bool] = lambda: False) -> None:
        """Send with the recorded timing scaled by ``rate`` (see :func:`wall_schedule`)."""
        start = time.monotonic()
        for cmd, at in zip(self.commands, wall_schedule(self.commands, rate)):
            while not stop():
                delay = start + at - time.monotonic()
                if delay <= 0:
                    break
                time.sleep(min(delay, 0.05))
            if stop():
                return
            self._send(cmd)

    def run_clock(self, stop: Callable[[], bool] = lambda: False,
                  clock_timeout: float = 10.0) -> None:
        """Send each command when the live /clock reaches its recorded time.

        A command whose time the live clock has already passed is sent at once and counted
        in :attr:`late`. Raises TimeoutError when /clock does not advance for
        ``clock_timeout`` wall seconds (node paused, diverged or gone).
        """
        for cmd in self.commands:
            with self._clock_cv:
                last_change, seen = time.monotonic(), self._clock_ns
                while self._clock_ns < cmd.t_ns and not stop():
                    self._clock_cv.wait(0.05)
                    if self._clock_ns != seen:
                        last_change, seen = time.monotonic(), self._clock_ns
                    elif time.monotonic() - last_change > clock_timeout:
                        raise TimeoutError(f'/clock stayed at {seen * 1e-9:.6f} s for '
                                           f'{clock_timeout:g} s while waiting for '
                                           f't = {cmd.t_ns * 1e-9:.6f} s')
                late = self._clock_ns > cmd.t_ns
            if stop():
                return
            self.late += int(late)
            self._send(cmd)


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point (see the module docstring)."""
    parser = argparse.ArgumentParser(
        prog='uvms_bag_replay',
        description='Publish the recorded commands of a bag to a live uvms simulator node.')
    parser.add_argument('bag', help='bag directory or .mcap/.db3 file')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='wall-clock speed factor of the replay (default 1; ignored with '
                             '--clock)')
    parser.add_argument('--namespace', default=None,
                        help='namespace to publish under (default: the one of the bag)')
    parser.add_argument('--clock', action='store_true',
                        help="follow the live node's /clock instead of the wall clock")
    parser.add_argument('--topics', nargs='+', choices=COMMAND_NAMES, default=COMMAND_NAMES,
                        help='command topics to replay (default: all)')
    parser.add_argument('--wait', type=float, default=10.0,
                        help='seconds to wait for the subscribers and the first /clock of the '
                             'node before starting (default 10)')
    parser.add_argument('--settle', type=float, default=0.5,
                        help='seconds to wait after discovery before the first command '
                             '(default 0.5)')
    parser.add_argument('--bag-namespace', default=None,
                        help='namespace the bag was recorded under (default: from the bag)')
    args, ros_args = parser.parse_known_args(argv)
    try:
        if not (args.rate > 0.0):
            raise ValueError(f'--rate {args.rate!r}: expected a value > 0')
        commands, bag_ns = read_raw(args.bag, tuple(args.topics), namespace=args.bag_namespace)
    except (BagError, ValueError) as exc:
        print(f'uvms_bag_replay: error: {exc}', file=sys.stderr)
        return 2
    if not commands:
        print(f'uvms_bag_replay: {args.bag} has no messages on {list(args.topics)} under '
              f'namespace {bag_ns!r}', file=sys.stderr)
        return 1
    namespace = tp.normalize_namespace(args.namespace if args.namespace is not None else bag_ns)
    return _run(args, ros_args, commands, namespace)


def _run(args: argparse.Namespace, ros_args: list[str], commands: list[RawMessage],
         namespace: str) -> int:
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=['uvms_bag_replay', *ros_args])
    node = rclpy.create_node('uvms_bag_replay', namespace=namespace)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin = threading.Thread(target=_spin, args=(executor,), daemon=True)
    replayer = Replayer(node, commands)
    spin.start()
    span = (commands[-1].t_ns - commands[0].t_ns) * 1e-9
    rc = 0
    try:
        deadline = time.monotonic() + args.wait
        missing = replayer.wait_for_subscribers(args.wait)
        if missing:
            print(f'uvms_bag_replay: no subscriber on {missing} under {namespace!r} after '
                  f'{args.wait:g} s (ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")})',
                  file=sys.stderr)
            return 1
        time.sleep(args.settle)     # let DDS finish matching: early samples can be delayed
        print(f'ready: {len(replayer.publishers)} command topics matched under {namespace}; '
              'waiting for /clock', flush=True)
        # a node's subscriptions exist before it spins (start-up, kernel compilation): only
        # its first /clock shows that it processes commands
        if not replayer.wait_for_clock(max(0.0, deadline - time.monotonic())):
            if args.clock:
                print(f'uvms_bag_replay: no /clock from the node after {args.wait:g} s',
                      file=sys.stderr)
                return 1
            print(f'uvms_bag_replay: warning: no /clock after {args.wait:g} s; replaying anyway',
                  file=sys.stderr)
        print(f'replaying {len(commands)} commands ({span:.3f} s of bag time) to '
              f'{namespace} ' + ('following /clock' if args.clock else f'at rate {args.rate:g}'),
              flush=True)
        if args.clock:
            replayer.run_clock(stop=lambda: not rclpy.ok())
        else:
            replayer.run_wall(args.rate, stop=lambda: not rclpy.ok())
        time.sleep(0.2)             # let the last messages leave before shutting down
        late = f', {replayer.late} late' if args.clock else ''
        print(f'sent {replayer.sent} commands{late}', flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        rc = 130
    except TimeoutError as exc:
        print(f'uvms_bag_replay: {exc}', file=sys.stderr)
        rc = 1
    finally:
        executor.shutdown(timeout_sec=2.0)
        spin.join(timeout=5.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return rc


def _spin(executor: Any) -> None:
    from rclpy.executors import ExternalShutdownException
    try:
        executor.spin()
    except (ExternalShutdownException, Exception):  # noqa: BLE001 - shutting down
        pass


if __name__ == '__main__':
    raise SystemExit(main())
