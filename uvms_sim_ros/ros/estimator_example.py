# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""An example estimator node: depth and heading from ``sensors/pressure`` and ``sensors/imu``.

``uvms_estimator_example`` subscribes to the simulator's pressure and IMU topics, runs
:class:`uvms_sim_ros.sim.estimator.DepthHeadingEstimator` on every sample and publishes
``estimate/pose`` (geometry_msgs/PoseWithCovarianceStamped, frame ``world``): z = -depth and a
yaw-only orientation, stamped with the stamp of the sensor sample (simulation time). Only z and
yaw are estimated; the other variances are -1. rho, g, the initial yaw and the pressure sensor
block come from the parameter file (the same defaults as the simulator's).

``uvms_estimator_example --demo OUT`` runs the simulator (pressure and IMU on, real time, a held
heave force and yaw torque, recording ``OUT/bag``) and the estimator in one process, writes
the estimates the node published to ``OUT/estimate.csv`` and draws ``OUT/estimator.png``:
the estimate against the ground truth of the bag (``odom``).
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path
import sys
import threading
import time
from typing import Any

from geometry_msgs.msg import PoseWithCovarianceStamped, WrenchStamped
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from sensor_msgs.msg import FluidPressure, Imu
from uvms_sim_ros.bag.reader import open_bag
from uvms_sim_ros.model.params import load_params
from uvms_sim_ros.model.sensor_params import load_sensor_params
from uvms_sim_ros.ros.node import UVMSSimNode
from uvms_sim_ros.sim.estimator import DepthHeadingEstimator, EstimatorConstants, quaternion_yaw

__all__ = ['EstimatorNode', 'main', 'run_demo']

DEMO_WRENCH = (0.0, 0.0, -20.0, 0.0, 0.0, 2.0)  # f_w N (down), tau_r N m (body FLU)


def _stamp(header: Any) -> float:
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


class EstimatorNode(Node):
    """Subscribe to pressure and IMU, publish ``estimate/pose`` (module docstring)."""

    def __init__(self, node_name: str = 'uvms_estimator_example', **kwargs: Any) -> None:
        """Build the estimator from the default parameter file; create the topics."""
        super().__init__(node_name, **kwargs)
        sensors = load_sensor_params()
        self.estimator = DepthHeadingEstimator(
            EstimatorConstants.from_params(load_params(), sensors))
        c = self.estimator.c
        self._depth_var = (float(sensors['pressure']['noise']) / (c.rho * c.g)) ** 2
        self._gyro_psd = float(sensors['imu']['gyro_noise_density']) ** 2
        self._t0: float | None = None
        #: (stamp s, sensor 'pressure' or 'imu', depth m, heading rad) of every estimate
        self.history: list[tuple[float, str, float, float]] = []
        qos = QoSProfile(depth=1000)
        self._pub = self.create_publisher(PoseWithCovarianceStamped, 'estimate/pose', qos)
        self.create_subscription(FluidPressure, 'sensors/pressure', self._on_pressure, qos)
        self.create_subscription(Imu, 'sensors/imu', self._on_imu, qos)

    def _on_pressure(self, msg: FluidPressure) -> None:
        try:
            self.estimator.pressure(msg.fluid_pressure)
        except ValueError as exc:
            self.get_logger().warning(f'pressure sample rejected: {exc}')
            return
        self._publish(msg.header, 'pressure')

    def _on_imu(self, msg: Imu) -> None:
        o = msg.orientation
        ahrs = (quaternion_yaw(o.x, o.y, o.z, o.w)
                if msg.orientation_covariance[0] >= 0.0 else None)
        t, last = _stamp(msg.header), self.estimator.imu_time
        if last is not None and t <= last:
            self.get_logger().warning(f'IMU sample of {t:.3f} s after {last:.3f} s: ignored')
            return
        try:
            self.estimator.imu(t, msg.angular_velocity.z, ahrs)
        except ValueError as exc:
            self.get_logger().warning(f'IMU sample rejected: {exc}')
            return
        self._publish(msg.header, 'imu')

    def _publish(self, header: Any, sensor: str) -> None:
        est = self.estimator
        if est.depth is None:
            return
        t = _stamp(header)
        if self._t0 is None:
            self._t0 = t
        out = PoseWithCovarianceStamped()
        out.header.stamp = header.stamp
        out.header.frame_id = 'world'
        out.pose.pose.position.z = -est.depth
        out.pose.pose.orientation.z = math.sin(0.5 * est.heading)
        out.pose.pose.orientation.w = math.cos(0.5 * est.heading)
        cov = [0.0] * 36
        cov[0] = cov[7] = cov[21] = cov[28] = -1.0   # x, y, roll, pitch: not estimated
        cov[14] = self._depth_var
        cov[35] = self._gyro_psd * (t - self._t0)    # angle random walk of the gyro, rad^2
        out.pose.covariance = cov
        self._pub.publish(out)
        self.history.append((t, sensor, est.depth, est.heading))


def run_demo(out: Path, duration: float = 10.0) -> dict[str, float]:
    """Run simulator and estimator for ``duration`` s; write the CSV and the figure (docstring)."""
    out.mkdir(parents=True, exist_ok=True)
    bag = out / 'bag'
    overrides = {'node.real_time_factor': 1.0, 'node.duration': duration,
                 'node.command_timeout': 0.0, 'node.record_path': str(bag),
                 'model.position0': [0.0, 0.0, -1.0],
                 'sensors.imu.enabled': True, 'sensors.pressure.enabled': True}
    rclpy.init()
    sim = UVMSSimNode(parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    est = EstimatorNode()
    cmd = est.create_publisher(WrenchStamped, 'cmd/wrench', QoSProfile(depth=10))
    executor = SingleThreadedExecutor()
    executor.add_node(sim)
    executor.add_node(est)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (
                sim.count_subscribers('sensors/imu') and sim.count_publishers('cmd/wrench')):
            time.sleep(0.01)
        sim.start()
        w = WrenchStamped()
        (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z,
         w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) = DEMO_WRENCH
        cmd.publish(w)
        sim.loop.finished.wait(duration * 10 + 60.0)
        time.sleep(0.5)  # let the last samples arrive before the estimator stops listening
    finally:
        sim.stop()
        executor.shutdown(timeout_sec=5.0)
        thread.join(timeout=5.0)
        history = list(est.history)
        est.destroy_node()
        sim.destroy_node()
        rclpy.try_shutdown()
    with open(out / 'estimate.csv', 'w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(['t_s', 'sensor', 'depth_m', 'heading_rad'])
        writer.writerows(history)
    return plot_estimate(bag, history, out / 'estimator.png')


def plot_estimate(bag: Path, history: list[tuple[float, str, float, float]],
                  png: Path) -> dict[str, float]:
    """Draw depth and heading estimates against odom; return the largest errors (m, rad).

    The depth error is taken at the pressure samples, the heading error at the IMU samples:
    in between, an estimate is held (10 Hz pressure against 200 Hz IMU by default).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    odom = open_bag(bag).odom
    t_true = odom.stamp
    depth_true = -odom['position'][:, 2]
    yaw_true = np.unwrap(odom['euler'][:, 2])
    p = np.array([(t, d) for t, s, d, _ in history if s == 'pressure'], dtype=float)
    i = np.array([(t, h) for t, s, _, h in history if s == 'imu'], dtype=float)
    t_p, depth = p[:, 0], p[:, 1]
    t, heading = i[:, 0], np.unwrap(i[:, 1])
    err_d = depth - np.interp(t_p, t_true, depth_true)
    err_h = heading - np.interp(t, t_true, yaw_true)
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    axes[0, 0].plot(t_true, depth_true, label='truth (odom)')
    axes[0, 0].plot(t_p, depth, '.', ms=3, label='estimate (pressure, 10 Hz)')
    axes[0, 0].set_ylabel('depth of base_link (m)')
    axes[1, 0].plot(t_p, 1e3 * err_d, '.-')
    axes[1, 0].set_ylabel('depth error (mm)')
    axes[0, 1].plot(t_true, np.degrees(yaw_true), label='truth (odom)')
    axes[0, 1].plot(t, np.degrees(heading), '--', label='estimate (gyro z)')
    axes[0, 1].set_ylabel('heading (deg)')
    axes[1, 1].plot(t, np.degrees(err_h))
    axes[1, 1].set_ylabel('heading error (deg)')
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[0]:
        ax.legend()
    for ax in axes[1]:
        ax.set_xlabel('simulation time (s)')
    fig.suptitle('uvms_estimator_example: estimate vs ground truth')
    fig.tight_layout()
    fig.savefig(png, dpi=80)
    plt.close(fig)
    return {'pressure_samples': float(len(t_p)), 'imu_samples': float(len(t)),
            'max_depth_error_m': float(np.max(np.abs(err_d))),
            'max_heading_error_rad': float(np.max(np.abs(err_h)))}


def main(args: list[str] | None = None) -> int:
    """Run the estimator node, or with ``--demo OUT`` the whole demo; return the exit code."""
    parser = argparse.ArgumentParser(
        prog='uvms_estimator_example',
        description='Example estimator: depth from sensors/pressure and heading from the '
                    'sensors/imu gyro, published on estimate/pose (simulation-time stamps).')
    parser.add_argument('--demo', metavar='OUT', type=Path,
                        help='run the simulator and the estimator in one process, record '
                             'OUT/bag and draw OUT/estimator.png (estimate vs ground truth)')
    parser.add_argument('--duration', type=float, default=10.0,
                        help='demo length in s of simulation time (default 10)')
    argv = sys.argv[1:] if args is None else args
    ns, ros_args = parser.parse_known_args(argv)
    if ns.demo is not None:
        summary = run_demo(ns.demo, ns.duration)
        print(' '.join(f'{k} {v:.4g}' for k, v in summary.items()))
        return 0
    rclpy.init(args=ros_args)
    node = EstimatorNode()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
