# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Helpers of the DDS tests: a module's own ROS context, waiting on a condition, SCHED_FIFO."""

import os
import threading
import time

import pytest
import rclpy


def ros_context_fixture(domain):
    """Return a module-scoped autouse fixture that runs the module's tests in rclpy on domain."""
    @pytest.fixture(scope='module', autouse=True)
    def ros_context():
        rclpy.init(domain_id=domain)
        yield
        rclpy.try_shutdown()
    return ros_context


def wait_until(cond, what='condition', timeout=15.0):
    """Return once cond() holds; raise AssertionError naming ``what`` after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return
        time.sleep(0.005)
    raise AssertionError(f'timed out after {timeout} s waiting for {what}')


def fifo_permitted():
    """Tell whether this process may use SCHED_FIFO (probed in a short-lived thread)."""
    result = []

    def probe():
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
            result.append(True)
        except PermissionError:
            result.append(False)

    t = threading.Thread(target=probe)
    t.start()
    t.join()
    return result[0]
