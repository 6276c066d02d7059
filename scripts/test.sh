#!/usr/bin/env bash
# The test command: set up when needed (seconds when nothing changed), then pytest over every
# package's src/<package>/test/ and the repository's tests/ (pytest.ini's testpaths) in two lanes:
#   scripts/test.sh [--fast] [pytest args...]     e.g. scripts/test.sh --fast -k radio -x
# --fast: the lane without DDS node processes (unit, core and headless tests), for development, in
# two processes (pytest-xdist; CYBORG_TEST_WORKERS to change). Without it (what CI runs): the fast
# lane, then the graph tests (marked `graph`: real node processes over DDS), two side by side
# (CYBORG_GRAPH_WORKERS to change; each test process has its own ROS domain), which run only when
# the fast lane passed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
# shellcheck source=env.sh
source "$ROOT/scripts/env.sh"
cd "$ROOT"
# pytest.ini sets the per-test timeout, so a hung node fails its test instead of stalling CI;
# the tests marked `long` start first (cyborg_test_common/plugin.py) and an idle process takes tests from
# the other (worksteal), so both end together.
PYTEST=(python -m pytest --dist worksteal)
GRAPH=true
if [[ "${1:-}" == "--fast" ]]; then
  shift
  GRAPH=false
fi
lane() {
  # pytest exits 5 when the arguments select no test of a lane (say -k naming graph tests only)
  local status=0
  "${PYTEST[@]}" "$@" || status=$?
  if [[ "$status" == 5 ]]; then
    return 0
  fi
  return "$status"
}
lane -n "${CYBORG_TEST_WORKERS:-2}" -m "not graph" "$@"
if [[ "$GRAPH" == true ]]; then
  # two side by side: their bounds held with a two-core CPU hog beside them (docs/architecture.md)
  lane -n "${CYBORG_GRAPH_WORKERS:-2}" -m graph "$@"
fi
