#!/usr/bin/env bash
# The report (metrics.json, figures, report.md) of any bag, sim or real.
#   scripts/report.sh BAG [--out DIR] [--goal X Y R] [--arena FILE]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[[ $# -ge 1 ]] || { echo "usage: scripts/report.sh BAG [--out DIR] [--goal X Y R] [--arena FILE]" >&2; exit 2; }
BAG="$1"; shift
OUT="$(dirname "$BAG")/report"
ARGS=()
while [[ $# -gt 0 ]]; do
  case "$1" in --out) OUT="$2"; shift 2 ;; *) ARGS+=("$1"); shift ;; esac
done
bash "$ROOT/scripts/setup.sh" > /dev/null
# shellcheck source=env.sh
source "$ROOT/scripts/env.sh"
bash "$ROOT/scripts/ros2_run.sh" swarm_experiment report "$BAG" --out "$OUT" "${ARGS[@]}"
echo "report: $OUT/report.md"
