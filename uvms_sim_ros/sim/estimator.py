# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A small depth-and-heading estimator from the pressure sensor and the IMU (an example).

ROS-free, so it is tested without DDS; :mod:`uvms_sim_ros.ros.estimator_example` wraps it in a
node. It assumes a nearly level vehicle (small roll and pitch):

* depth of ``base_link`` below z = 0, m: d = (p - p_atm) / (rho g) + z_m, with z_m the pressure
  sensor's mount height in ``base_link`` (the inverse of eq 11.3, docs/MODEL.md §11);
* heading (yaw), rad: the gyro z rate integrated over the IMU sample stamps (trapezoid rule),
  and, when the IMU also gives an AHRS orientation, pulled towards the AHRS yaw with gain
  ``ahrs_gain`` per sample (a complementary filter).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from uvms_sim_ros.model.params import UVMSParams
from uvms_sim_ros.model.sensor_params import SensorParams

__all__ = ['DepthHeadingEstimator', 'EstimatorConstants', 'quaternion_yaw', 'wrap_angle']


def wrap_angle(a: float) -> float:
    """Return ``a`` (rad) wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def quaternion_yaw(x: float, y: float, z: float, w: float) -> float:
    """Yaw (rad, ZYX Euler) of the unit quaternion (x, y, z, w)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclass(frozen=True)
class EstimatorConstants:
    """What the estimator knows of the vehicle: rho (kg/m^3), g (m/s^2), p_atm (Pa), z_m (m)."""

    rho: float
    g: float
    atmospheric_pressure: float
    pressure_mount_z: float
    heading0: float = 0.0
    ahrs_gain: float = 0.02

    @classmethod
    def from_params(cls, params: UVMSParams, sensors: SensorParams,
                    ahrs_gain: float = 0.02) -> EstimatorConstants:
        """Take rho, g, the initial yaw and the pressure sensor block from the parameters."""
        block = sensors['pressure']
        return cls(rho=float(params.rho), g=float(params.g),
                   atmospheric_pressure=float(block['atmospheric_pressure']),
                   pressure_mount_z=float(block['mount_xyz'][2]),
                   heading0=float(params.euler0[2]), ahrs_gain=ahrs_gain)


class DepthHeadingEstimator:
    """Depth from pressure, heading from the integrated gyro (module docstring)."""

    def __init__(self, constants: EstimatorConstants) -> None:
        """Start at depth unknown (None) and heading ``constants.heading0``."""
        self.c = constants
        self.depth: float | None = None
        self.heading = constants.heading0
        self._last: tuple[float, float] | None = None  # (t s, gyro z rad/s) of the last IMU

    @property
    def imu_time(self) -> float | None:
        """Stamp (s) of the last IMU sample used, None before the first."""
        return None if self._last is None else self._last[0]

    def pressure(self, p: float) -> float:
        """Update with an absolute pressure ``p`` (Pa); return the depth of base_link (m)."""
        if not math.isfinite(p):
            raise ValueError(f'pressure sample {p!r} Pa: expected a finite number')
        c = self.c
        self.depth = (p - c.atmospheric_pressure) / (c.rho * c.g) + c.pressure_mount_z
        return self.depth

    def imu(self, t: float, gyro_z: float, ahrs_yaw: float | None = None) -> float:
        """Update with the gyro z rate (rad/s) sampled at ``t`` (s); return the heading (rad).

        Samples must come in stamp order; an older or repeated stamp is ignored.
        """
        if not (math.isfinite(t) and math.isfinite(gyro_z)):
            raise ValueError(f'IMU sample t={t!r} s, gyro z={gyro_z!r} rad/s: expected finite')
        if self._last is not None:
            t0, w0 = self._last
            if t <= t0:
                return self.heading
            self.heading += 0.5 * (w0 + gyro_z) * (t - t0)
        self._last = (t, gyro_z)
        if ahrs_yaw is not None and math.isfinite(ahrs_yaw):
            self.heading += self.c.ahrs_gain * wrap_angle(ahrs_yaw - self.heading)
        self.heading = wrap_angle(self.heading)
        return self.heading
