#!/usr/bin/env bash
# The same graph against the real world: mocap from the lab's driver, radio to real backpacks
# (swarm_experiment.real_run; --help for the options).
#   scripts/real_run.sh [--mocap-params FILE] [--radio-params FILE] [--algorithm A] [--duration S]
#                       [--max-bag-duration S] [--out DIR] [--live [PORT]]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "real_run.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment real_run "$@"
