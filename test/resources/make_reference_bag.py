# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Regenerate ``test/resources/reference_bag``: a short node run with commands on every input.

Runs the simulator node (namespace ``/uvms``, real time, recording to MCAP) and a commander
in one process; the commander publishes, at 20 Hz of wall time, ``cmd/wrench`` (surge force
and yaw torque), ``cmd/motor_torque`` (opposite sines) and ``cmd/current`` (a step to a
cross-flow). The node stops itself at ``node.duration`` = :data:`DURATION` s of simulation
time and finalizes the bag.

Usage (from the repository root, venv active)::

    python test/resources/make_reference_bag.py [OUT]     # default test/resources/reference_bag

DDS stays on this machine: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, ROS_DOMAIN_ID 93 unless
set. An existing OUT is replaced.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
import shutil
import sys
import threading
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', '93')

HERE = Path(__file__).resolve().parent
DURATION = 3.0          # s of simulation time
NAMESPACE = '/uvms'
RATE = 20.0             # Hz (wall clock) of the commander


def command_values(t: float) -> dict[str, list[float]]:
    """Return the commands at ``t`` s (wall clock) after the commander started."""
    wrench = [40.0 * math.sin(1.5 * t) + 20.0, 0.0, 5.0 * (t > 1.0), 0.0, 0.0,
              2.0 * math.cos(2.0 * t)]
    motor = [0.2 * math.sin(math.pi * t), -0.15 * math.sin(math.pi * t + 0.5)]
    current = [0.0, 0.3, 0.0] if t >= 1.5 else [0.1, 0.0, 0.0]
    return {'wrench': wrench, 'motor': motor, 'current': current}


def record(out: Path) -> Path:
    """Record the reference run into ``out`` (replaced if present); return the bag path."""
    from geometry_msgs.msg import Vector3Stamped, WrenchStamped
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from std_msgs.msg import Float64MultiArray
    from uvms_sim_ros.ros.node import UVMSSimNode

    if out.exists():
        shutil.rmtree(out)
    rclpy.init()
    try:
        params = [Parameter('node.record_path', value=str(out)),
                  Parameter('node.record_storage', value='mcap'),
                  Parameter('node.duration', value=DURATION),
                  Parameter('node.real_time_factor', value=1.0)]
        sim = UVMSSimNode(namespace=NAMESPACE, parameter_overrides=params)
        cmd = rclpy.create_node('reference_commander', namespace=NAMESPACE)
        pubs = {'wrench': cmd.create_publisher(WrenchStamped, 'cmd/wrench', 10),
                'motor': cmd.create_publisher(Float64MultiArray, 'cmd/motor_torque', 10),
                'current': cmd.create_publisher(Vector3Stamped, 'cmd/current', 10)}
        executor = SingleThreadedExecutor()
        executor.add_node(sim)
        executor.add_node(cmd)
        spin = threading.Thread(target=executor.spin, daemon=True)
        spin.start()
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline and any(
                sim.count_publishers(f'{NAMESPACE}/{t}') == 0
                for t in ('cmd/wrench', 'cmd/motor_torque', 'cmd/current')):
            time.sleep(0.01)
        sim.start()
        t_start = time.monotonic()
        k = 0
        while not sim.loop.finished.is_set() and time.monotonic() - t_start < DURATION + 10.0:
            t = k / RATE
            values = command_values(t)
            w = WrenchStamped()
            w.header.frame_id = sim.cfg.base_frame_id
            (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z,
             w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) = values['wrench']
            pubs['wrench'].publish(w)
            m = Float64MultiArray()
            m.data = values['motor']
            pubs['motor'].publish(m)
            c = Vector3Stamped()
            c.header.frame_id = sim.cfg.world_frame
            c.vector.x, c.vector.y, c.vector.z = values['current']
            pubs['current'].publish(c)
            k += 1
            time.sleep(max(0.0, t_start + k / RATE - time.monotonic()))
        sim.stop()
        executor.shutdown(timeout_sec=5.0)
        spin.join(timeout=5.0)
        cmd.destroy_node()
        sim.destroy_node()
    finally:
        rclpy.try_shutdown()
    return out


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else HERE / 'reference_bag'
    record(out)
    from uvms_sim_ros.bag import open_bag
    bag = open_bag(out)
    counts = {name: len(s) for name, s in bag.series.items()}
    print(f'{out}: {counts}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
