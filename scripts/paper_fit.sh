#!/usr/bin/env bash
# The declared calibration of the insect model on the paper's figures (swarm_experiment.paper_fit,
# declared in config/fit_paper.yaml): each finished evaluation is stored in DIR/fit.journal as it
# ends, so the same command resumes a stopped search; an accepted fit writes the profile
# config/arena_sim_paper_fit.yaml (--model paper_fit).
#   scripts/paper_fit.sh [--simulated] [--evaluations N] [--jobs J] --out DIR
#   scripts/paper_fit.sh --held-out BATCH [--beside BATCH] --out DIR
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" > /dev/null || { echo "paper_fit.sh: set-up failed; run scripts/setup.sh to see why" >&2; exit 1; }
exec bash "$ROOT/scripts/ros2_run.sh" swarm_experiment paper_fit "$@"
