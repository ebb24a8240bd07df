# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Write-throughput benchmark of :class:`uvms_sim_ros.bag.BagRecorder` (a script, not a test).

Records the message mix of a node run (per step: ``/clock``; per output period: ``odom``,
``joint_states``, ``end_effector/pose``; per command: ``cmd/wrench`` + ``applied_input``)
and prints, per storage and writer mode, the caller-side cost per message (what the
real-time loop pays), end-to-end messages/s and MB/s including ``close()``.

Usage: ``python -m uvms_sim_ros.bench.bag_write [--steps N] [--out DIR]``
"""

from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import tempfile
import time

import numpy as np
from uvms_sim_ros.bag import BagRecorder
from uvms_sim_ros.model import INPUT_NAMES


def _messages() -> dict[str, object]:
    from geometry_msgs.msg import PoseStamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = 'world', 'uvms/base_link'
    odom.pose.pose.orientation.w = 1.0
    joints = JointState()
    joints.name = ['joint1', 'joint2', 'motor1', 'motor2']
    joints.position = joints.velocity = joints.effort = [0.1, 0.2, 0.3, 0.4]
    pose = PoseStamped()
    pose.header.frame_id = 'world'
    wrench = WrenchStamped()
    return {'odom': odom, 'joint_states': joints, 'end_effector/pose': pose,
            'cmd/wrench': wrench}


def run(storage: str, threaded: bool, steps: int, out: Path, prebuilt: bool) -> dict[str, float]:
    """Record ``steps`` physics steps; return timing figures."""
    from rclpy.serialization import serialize_message

    msgs = _messages()
    raw = {k: serialize_message(v) for k, v in msgs.items()}
    path = out / f'bench_{storage}_{"thread" if threaded else "sync"}'
    shutil.rmtree(path, ignore_errors=True)
    u = np.zeros(len(INPUT_NAMES))
    rec = BagRecorder(path, storage, namespace='/uvms', threaded=threaded)
    count = 0
    t_start = time.perf_counter()
    for k in range(steps):
        t_ns = k * 1_000_000
        rec.write_clock(t_ns)
        count += 1
        if k % 10 == 0:
            for name in ('odom', 'joint_states', 'end_effector/pose'):
                rec.write(name, raw[name] if prebuilt else serialize_message(msgs[name]),
                          t_ns)
            count += 3
        if k % 50 == 0:
            rec.write('cmd/wrench', raw['cmd/wrench'] if prebuilt
                      else serialize_message(msgs['cmd/wrench']), t_ns)
            rec.write_applied_input(t_ns, k, 1e-3, u, 'cmd/wrench')
            count += 2
    t_caller = time.perf_counter() - t_start
    rec.close()
    t_total = time.perf_counter() - t_start
    size = sum(f.stat().st_size for f in path.iterdir())
    return {'messages': count, 'caller_us_per_msg': t_caller / count * 1e6,
            'msgs_per_s': count / t_total, 'mb_per_s': size / t_total / 1e6,
            'bytes': size, 'flushes': rec.flushes}


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=50_000,
                        help='physics steps to record (1 ms each; default 50000 = 50 s)')
    parser.add_argument('--out', type=Path, default=None, help='directory for the bags')
    args = parser.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix='uvms_bench_'))
    out.mkdir(parents=True, exist_ok=True)
    print(f'{"storage":8} {"mode":6} {"input":10} {"msgs":>7} {"caller us/msg":>14} '
          f'{"msgs/s":>9} {"MB/s":>6} {"MB":>6}')
    for storage in ('mcap', 'sqlite3'):
        for threaded in (True, False):
            for prebuilt in (False, True):
                r = run(storage, threaded, args.steps, out, prebuilt)
                print(f'{storage:8} {"thread" if threaded else "sync":6} '
                      f'{"cdr bytes" if prebuilt else "rclpy msg":10} {r["messages"]:7d} '
                      f'{r["caller_us_per_msg"]:14.2f} {r["msgs_per_s"]:9.0f} '
                      f'{r["mb_per_s"]:6.1f} {r["bytes"] / 1e6:6.2f}')
    if args.out is None:
        shutil.rmtree(out, ignore_errors=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
