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

# DDS never leaves this machine; the demo uses domain 43 unless told otherwise (scripts/env.sh).
. "$REPO/scripts/env.sh" 43

cd "$REPO"
OUT="${UVMS_DEMO_OUT:-out/demo}"
# MAIN JOB, part 1: the simulator node on its built-in demo. uvms_demo starts uvms_sim
# recording a bag, drives it over DDS with uvms_demo_commander for 10 s (surge force, motor
# torques, a side current), stops it with SIGINT, reads the bag back and plots it.
echo "[run_demo] ROS_DOMAIN_ID=$ROS_DOMAIN_ID: uvms_demo --out $OUT $*"
uvms_demo --out "$OUT" "$@"
# Part 2: a figure of the paper, offline (Fig. 4a: fixed base, rigid vs torsional joints),
# with its claim checked by numbers.
echo "[run_demo] uvms_scenario fig4a --out $OUT/fig4a"
uvms_scenario fig4a --out "$OUT/fig4a"
echo "[run_demo] plots: $OUT/demo.png (the node run, from its bag) and $OUT/fig4a/fig4a.png"
