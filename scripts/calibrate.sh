#!/usr/bin/env bash
# Fit the tracker's thresholds once, on the conventionally controlled cyborg
# (swarm_experiment.calibrate): prints the search, writes docs/calibration/.
#   scripts/calibrate.sh [--seeds 10] [--theta 0.8,1.2] [--v 0.03,0.035,0.0375,0.04,0.0425] [--apply]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "calibrate.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
cd "$ROOT"
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment calibrate "$@"
