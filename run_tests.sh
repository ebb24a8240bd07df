#!/usr/bin/env bash
# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
#
# Set up the venv (scripts/setup_env.sh, idempotent) and run the test suite.
# Extra arguments go to pytest, e.g. ./run_tests.sh -k flake8   or   ./run_tests.sh -m 'not slow'
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="${UVMS_VENV:-$REPO/.venv}"
export UVMS_VENV="$VENV"

"$REPO/scripts/setup_env.sh"

# DDS never leaves this machine; tests use domain 42 unless told otherwise (scripts/env.sh).
. "$REPO/scripts/env.sh" 42

cd "$REPO"
echo "[run_tests] ROS_DOMAIN_ID=$ROS_DOMAIN_ID ROS_AUTOMATIC_DISCOVERY_RANGE=$ROS_AUTOMATIC_DISCOVERY_RANGE"
exec "$VENV/bin/python" -m pytest -q test "$@"
