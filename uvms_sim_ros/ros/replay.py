# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``uvms_bag_replay BAG [--rate R] [--namespace NS] [--clock] [--start] [--topics ...]``.

Publishes the recorded command topics of a bag (``cmd/wrench``, ``cmd/motor_torque``,
``cmd/current``; the CDR bytes exactly as recorded) to a live simulator node, so that a
recorded experiment drives the simulator again.

Timing:

* default: wall-clock timing of the recording scaled by ``--rate`` (2 = twice as fast): the
  command recorded at bag time t is sent (t - t_first) / R seconds after the first one;
* ``--clock``: follow the live node's ``/clock`` instead and send each command as soon as
  the node's simulation time reaches the recorded time. Independent of the node's
  ``real_time_factor`` and of the start delay; commands then take effect at the same
  control period as in the recording unless they arrive late (counted and reported; a node
  already past recorded commands when the replay starts gets a warning);
* ``--start``: for a node started with ``node.start_paused:=true``, send what was recorded
  at t = 0, then resume it (its ``~/pause`` with data false), so that nothing is late.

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
        #: index of the next command to send (run_clock and send_due go on from there)
        self.next = 0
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

    def send_due(self, t_ns: int) -> int:
        """Send the commands recorded at or before ``t_ns`` not sent yet; return how many."""
        count = 0
        while self.next < len(self.commands) and self.commands[self.next].t_ns <= t_ns:
            self._send(self.commands[self.next])
            self.next += 1
            count += 1
        return count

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
        for cmd in self.commands[self.next:]:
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
            self.next += 1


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
    parser.add_argument('--start', action='store_true',
                        help='resume a simulator started with node.start_paused:=true once the '
                             'replay is ready (its ~/pause service with data false), so that '
                             'no command arrives late')
    parser.add_argument('--node', default='uvms_sim',
                        help='name of the simulator node for --start (default uvms_sim)')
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


def _resume(node: Any, namespace: str, name: str, timeout: float) -> bool:
    """Call ``<namespace>/<name>/pause`` with data false; print what went wrong if it fails."""
    from std_srvs.srv import SetBool

    service = f'{namespace.rstrip("/")}/{name}/pause'
    client = node.create_client(SetBool, service)
    if not client.wait_for_service(timeout_sec=timeout):
        print(f'uvms_bag_replay: --start: no service {service} after {timeout:g} s (--node)',
              file=sys.stderr)
        return False
    future = client.call_async(SetBool.Request(data=False))
    deadline = time.monotonic() + timeout
    while not future.done() and time.monotonic() < deadline:
        time.sleep(0.01)
    if not future.done() or not future.result().success:
        print(f'uvms_bag_replay: --start: {service} did not resume the node', file=sys.stderr)
        return False
    print(f'started {service[:-len("/pause")]}: {future.result().message}', flush=True)
    return True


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
        if args.start:
            # the paused node is at t = 0: what was recorded there goes out before it runs
            if replayer.send_due(0):
                time.sleep(args.settle)
            if not _resume(node, namespace, args.node, max(1.0, deadline - time.monotonic())):
                return 1
        # a node's subscriptions exist before it spins (start-up, kernel compilation): only
        # its first /clock shows that it processes commands
        if not replayer.wait_for_clock(max(0.0, deadline - time.monotonic())):
            if args.clock:
                print(f'uvms_bag_replay: no /clock from the node after {args.wait:g} s',
                      file=sys.stderr)
                return 1
            print(f'uvms_bag_replay: warning: no /clock after {args.wait:g} s; replaying anyway',
                  file=sys.stderr)
        behind = [c for c in commands[replayer.next:] if c.t_ns < replayer.clock_ns]
        if args.clock and behind:
            now = replayer.clock_ns * 1e-9
            print(f'uvms_bag_replay: warning: the node is at t = {now:.3f} s, '
                  f'past {len(behind)} of the recorded commands (the first at '
                  f'{commands[0].t_ns * 1e-9:.3f} s): they go out now, late. Start the simulator '
                  'with -p node.start_paused:=true and replay with --clock --start',
                  file=sys.stderr, flush=True)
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
    except Exception:  # noqa: BLE001 - RCLError when a signal shut the context down mid-call
        if rclpy.ok():
            raise
        rc = 130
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
