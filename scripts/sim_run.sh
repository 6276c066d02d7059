#!/usr/bin/env bash
# The main job: a simulated cyborg-swarm experiment through the ROS 2 graph, recorded to a
# rosbag2 MCAP bag, with a report (swarm_experiment.sim_run; --help for the options).
#   scripts/sim_run.sh [--algorithm tgi|boids|individual] [--cyborgs N] [--duration S] [--seed N]
#                      [--arena NAME|FILE] [--rate RTF] [--out DIR] [--quiet] [--live [PORT]]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "sim_run.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment sim_run "$@"
