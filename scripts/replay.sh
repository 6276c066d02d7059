#!/usr/bin/env bash
# Play a recorded run, or with --replan decide it anew from its mocap (swarm_experiment.replay).
#   scripts/replay.sh BAG [--rate R] [--replan] [--algorithm tgi|boids|individual] [--out DIR]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "replay.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment replay "$@"
