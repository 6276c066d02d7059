#!/usr/bin/env bash
# Seeded trials per algorithm on the headless transport (or --graph: through the ROS graph),
# with DIR/summary.json, DIR/summary.md and the comparison figures (swarm_experiment.batch).
#   scripts/batch.sh --trials N --algorithms tgi,boids,individual [--arena NAME] [--duration S] [--jobs J] --out DIR
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "batch.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment batch "$@"
