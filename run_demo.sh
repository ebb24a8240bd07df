#!/usr/bin/env bash
# Copyright 2026 uvms_sim_ros contributors
# SPDX-License-Identifier: Apache-2.0
#
# Set up the venv (scripts/setup_env.sh, idempotent) and run the main job.
# Extra arguments are passed to the main job.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="${UVMS_VENV:-$REPO/.venv}"
export UVMS_VENV="$VENV"

"$REPO/scripts/setup_env.sh"

# DDS never leaves this machine; the demo uses domain 43 unless told otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-43}"
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$VENV:"*) ;;
  *) export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
export PATH="$VENV/bin:$PATH"
export MPLBACKEND="${MPLBACKEND:-Agg}"
export PYTHONUNBUFFERED=1

cd "$REPO"
# MAIN JOB -- placeholder until the lead finalizes it: the offline scenario runner for the
# paper's Fig. 4a (uvms_sim_ros.scenario.cli, console script uvms_scenario, issue 3).
echo "[run_demo] ROS_DOMAIN_ID=$ROS_DOMAIN_ID: uvms_scenario fig4a --out out/demo $*"
exec uvms_scenario fig4a --out out/demo "$@"
