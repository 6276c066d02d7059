#!/usr/bin/env bash
# What precedes each entanglement, in bags or a batch's trials run again
# (swarm_experiment.entanglement_causes): DIR/causes.md and DIR/causes.json.
#   scripts/entanglement_causes.sh BAG... --out DIR
#   scripts/entanglement_causes.sh --batch BATCH_DIR --out DIR [--jobs J]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "entanglement_causes.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment entanglement_causes "$@"
