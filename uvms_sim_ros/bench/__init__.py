# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Benchmark scripts (not tests): the node benchmark ``node_bench`` and others."""
