# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Shared pytest configuration: keep DDS on this machine, register markers."""

import os

# Set at import, before any test module imports rclpy: DDS discovery stays on localhost and
# the suite gets its own domain (42 unless the caller chose one).
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', '42')
os.environ.setdefault('MPLBACKEND', 'Agg')


def pytest_configure(config):
    """Register the markers used by this suite (also listed in pyproject.toml)."""
    config.addinivalue_line('markers', 'slow: long-running test (deselect with -m "not slow")')
    config.addinivalue_line('markers', 'linter: a lint / static-analysis test')
