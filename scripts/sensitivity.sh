#!/usr/bin/env bash
# Morris screening of the insect model's parameters (swarm_experiment.sensitivity): each finished
# trial is stored in DIR/morris_samples.jsonl as it ends, so the same command resumes a stopped run.
#   scripts/sensitivity.sh --trajectories R [--seeds S] [--parameters P,...] [--jobs J] [--budget N] --out DIR
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "sensitivity.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment sensitivity "$@"
