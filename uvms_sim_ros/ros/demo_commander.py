# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``uvms_demo_commander``: publish the built-in demo command sequence to a running uvms_sim.

An example of driving the simulator from another node. It waits until ``uvms_sim`` subscribes
to its command topics, then publishes the profile of :mod:`uvms_sim_ros.sim.demo` on
``cmd/wrench``, ``cmd/motor_torque`` and ``cmd/current`` at ``rate`` Hz for the demo's
duration (10 s), publishes zero commands and exits with 0. Time is the node clock, so
``--ros-args -p use_sim_time:=true`` follows the simulator's ``/clock`` (useful when the
simulator does not run at real_time_factor 1). Topic names are relative: ``-r __ns:=/uvms``
drives a simulator in that namespace.

Parameters: ``demo`` (str, 'default'), ``rate`` (Hz, 20.0), ``frame_prefix`` (str, '', as the
simulator's ``node.frame_prefix``), ``wait_for_sim`` (s, 20.0: give up with exit code 1 when
no simulator subscribes within this wall time).
"""

from __future__ import annotations

import sys
import time

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from uvms_sim_ros.sim.demo import demo_command, demo_duration, DEMOS

__all__ = ['DemoCommander', 'USAGE', 'main']

USAGE = """\
usage: uvms_demo_commander [-h] [--ros-args [-p NAME:=VALUE ...] [-r __ns:=/NS]]

Publishes the built-in demo command sequence (10 s: surge force, motor torques, a side
current) on cmd/wrench, cmd/motor_torque and cmd/current of a running uvms_sim, then zero
commands, and exits 0. It waits until a simulator subscribes (exit 1 after wait_for_sim s).

Parameters (after --ros-args, -p NAME:=VALUE):
  demo          demo profile name (default 'default')
  rate          publishing rate, Hz, in (0, 1000] (default 20.0)
  frame_prefix  as the simulator's node.frame_prefix (default '')
  wait_for_sim  wall time to wait for a simulator, s (default 20.0)
  use_sim_time  true: follow the simulator's /clock (at real_time_factor != 1)
Example, a simulator in namespace /uvms:
  uvms_demo_commander --ros-args -r __ns:=/uvms
The simulator's topics and parameters: docs/ROS_INTERFACE.md, docs/PARAMETERS.md.
Exit status: 0 done, 1 no simulator, 2 invalid parameter."""


class DemoCommander(Node):
    """Publishes a demo profile on the simulator's command topics."""

    def __init__(self, **kwargs: object) -> None:
        """Declare the parameters and create the publishers."""
        super().__init__('uvms_demo_commander', **kwargs)
        self.demo = str(self.declare_parameter('demo', 'default').value)
        if self.demo not in DEMOS:
            raise ValueError(f"parameter 'demo' = {self.demo!r}: expected one of "
                             f'{sorted(DEMOS)}')
        self.rate = float(self.declare_parameter('rate', 20.0).value)
        if not 0.0 < self.rate <= 1000.0:
            raise ValueError(f"parameter 'rate' = {self.rate!r} Hz: expected (0, 1000]")
        prefix = str(self.declare_parameter('frame_prefix', '').value)
        self.wait_for_sim = float(self.declare_parameter('wait_for_sim', 20.0).value)
        self.base_frame = prefix + 'base_link'
        self.pub_wrench = self.create_publisher(WrenchStamped, 'cmd/wrench', 10)
        self.pub_motor = self.create_publisher(Float64MultiArray, 'cmd/motor_torque', 10)
        self.pub_current = self.create_publisher(Vector3Stamped, 'cmd/current', 10)
        self.wrench = WrenchStamped()
        self.wrench.header.frame_id = self.base_frame
        self.motor = Float64MultiArray(data=[0.0, 0.0])
        self.current = Vector3Stamped()
        self.current.header.frame_id = 'world'
        self.t_start: float | None = None
        self.done = False
        self.sent = 0

    def connected(self) -> bool:
        """Tell whether a simulator subscribes to all three command topics."""
        return all(p.get_subscription_count() > 0
                   for p in (self.pub_wrench, self.pub_motor, self.pub_current))

    def now_s(self) -> float:
        """Node-clock time (s): wall time, or /clock with use_sim_time."""
        return self.get_clock().now().nanoseconds * 1e-9

    def publish_at(self, t: float) -> None:
        """Publish the demo commands ``t`` s after the start (zeros once it is over)."""
        cmd = demo_command(self.demo, t)
        stamp = self.get_clock().now().to_msg()
        w = self.wrench
        w.header.stamp = stamp
        wrench = cmd.wrench if cmd is not None else (0.0,) * 6
        f, tq = w.wrench.force, w.wrench.torque
        f.x, f.y, f.z, tq.x, tq.y, tq.z = (float(v) for v in wrench)
        self.pub_wrench.publish(w)
        self.motor.data = [float(v) for v in (cmd.motor if cmd is not None else (0.0, 0.0))]
        self.pub_motor.publish(self.motor)
        current = (0.0, 0.0, 0.0) if cmd is None else cmd.current
        if current is not None:
            c = self.current
            c.header.stamp = stamp
            c.vector.x, c.vector.y, c.vector.z = (float(v) for v in current)
            self.pub_current.publish(c)
        self.sent += 1
        if cmd is None:
            self.done = True

    def tick(self) -> None:
        """Timer callback: publish the profile at the current time since the start."""
        if self.done:
            return
        now = self.now_s()
        if self.t_start is None:
            if now <= 0.0:  # use_sim_time and no /clock yet
                return
            self.t_start = now
            self.get_logger().info(f'demo {self.demo!r}: {demo_duration(self.demo):g} s at '
                                   f'{self.rate:g} Hz')
        self.publish_at(now - self.t_start)


def main(args: list[str] | None = None) -> int:
    """Console script ``uvms_demo_commander``."""
    argv = sys.argv[1:] if args is None else list(args)
    if argv[:1] in (['-h'], ['--help']):
        print(USAGE)
        return 0
    rclpy.init(args=args)
    node = None
    rc = 0
    try:
        try:
            node = DemoCommander()
        except ValueError as exc:
            print(f'uvms_demo_commander: {exc}', file=sys.stderr)
            return 2
        deadline = time.monotonic() + node.wait_for_sim
        while rclpy.ok() and not node.connected():
            if time.monotonic() > deadline:
                print(f'uvms_demo_commander: no simulator subscribes to '
                      f'{node.pub_wrench.topic_name} within {node.wait_for_sim:g} s',
                      file=sys.stderr)
                return 1
            rclpy.spin_once(node, timeout_sec=0.1)
        node.create_timer(1.0 / node.rate, node.tick)
        while rclpy.ok() and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
        node.get_logger().info(f'demo {node.demo!r} done ({node.sent} command sets)')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return rc


if __name__ == '__main__':
    sys.exit(main())
