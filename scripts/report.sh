#!/usr/bin/env bash
# The report (metrics.json, figures, report.md) of any bag, sim or real (swarm_experiment.report).
#   scripts/report.sh BAG [--out DIR] [--goal X Y R] [--arena NAME|FILE] [--algorithm A] [--seed N]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "report.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment report "$@"
