# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A controller stand-in that floods the simulator with commands (for ``uvms_node_bench``).

Publishes ``cmd/wrench`` and ``cmd/motor_torque`` (valid, pre-serialized) at ``--rate`` Hz
each for ``--duration`` s of wall clock, paced on absolute deadlines (a late publisher
catches up in a burst rather than drifting), then prints one JSON line: messages sent per
topic, the achieved rate and the worst lag behind the schedule. It runs as its own process,
so that its publishing competes with the node for the CPU as a real controller would, not for
the node's interpreter lock. Example::

    python -m uvms_sim_ros.bench.command_flood --rate 1000 --duration 30 --domain 88
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

__all__ = ['main']


def main(argv: list[str] | None = None) -> int:
    """Publish the flood; print the JSON summary."""
    ap = argparse.ArgumentParser(prog='command_flood', description=__doc__.split('\n')[0])
    ap.add_argument('--rate', type=float, required=True, help='Hz per topic')
    ap.add_argument('--duration', type=float, required=True, help='wall seconds')
    ap.add_argument('--domain', type=int, required=True, help='ROS_DOMAIN_ID')
    ap.add_argument('--wait', type=float, default=30.0,
                    help='longest wait for the simulator to subscribe (s)')
    args = ap.parse_args(argv)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    from geometry_msgs.msg import WrenchStamped
    import rclpy
    from rclpy.qos import QoSProfile
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64MultiArray

    rclpy.init(domain_id=args.domain)
    node = rclpy.create_node('uvms_command_flood')
    qos = QoSProfile(depth=1000)
    pubs = {'cmd/wrench': node.create_publisher(WrenchStamped, 'cmd/wrench', qos),
            'cmd/motor_torque': node.create_publisher(Float64MultiArray, 'cmd/motor_torque',
                                                      qos)}
    wrench = WrenchStamped()
    wrench.header.frame_id = 'base_link'
    wrench.wrench.force.x = 1.0
    payload = {'cmd/wrench': serialize_message(wrench),
               'cmd/motor_torque': serialize_message(Float64MultiArray(data=[0.01, 0.0]))}
    deadline = time.monotonic() + args.wait
    while any(p.get_subscription_count() == 0 for p in pubs.values()):
        if time.monotonic() > deadline:
            print(json.dumps({'error': 'no subscriber'}), flush=True)
            return 2
        time.sleep(0.01)
    print(json.dumps({'ready': True}), flush=True)
    period = 1.0 / args.rate
    sent = dict.fromkeys(pubs, 0)
    worst_lag = 0.0
    items = [(pubs[t], payload[t], t) for t in pubs]
    t0 = time.monotonic()
    end = t0 + args.duration
    k = 0
    try:
        while True:
            due = t0 + k * period
            if due >= end:
                break
            now = time.monotonic()
            if due > now:
                time.sleep(due - now)
            else:
                worst_lag = max(worst_lag, now - due)
            for pub, raw, topic in items:
                pub.publish(raw)
                sent[topic] += 1
            k += 1
    except KeyboardInterrupt:
        pass
    wall = time.monotonic() - t0
    print(json.dumps({'sent': sent, 'wall_s': wall,
                      'achieved_hz_per_topic': k / wall if wall > 0 else 0.0,
                      'worst_lag_ms': worst_lag * 1e3}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
