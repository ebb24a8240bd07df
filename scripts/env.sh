# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
#
# Sourced (not run) by run_demo.sh and run_tests.sh after scripts/setup_env.sh: the shared
# environment of everything that runs from the venv. Needs VENV; $1 is the default
# ROS_DOMAIN_ID (a caller's own ROS_DOMAIN_ID wins). DDS never leaves this machine.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$1}"
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$VENV:"*) ;;
  *) export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
export PATH="$VENV/bin:$PATH"   # console scripts (uvms_sim, ...), also for subprocess tests
export MPLBACKEND="${MPLBACKEND:-Agg}"
export PYTHONUNBUFFERED=1
