#!/usr/bin/env bash
# The test command: set up when needed (seconds when nothing changed), then pytest over tests/ in
# two lanes, each in two processes (pytest-xdist; CYBORG_TEST_WORKERS to change):
#   scripts/test.sh [--fast] [pytest args...]     e.g. scripts/test.sh --fast -k radio -x
# --fast: the lane without DDS node processes (unit, core and headless tests), for development.
# Without it (what CI runs): the fast lane, then the graph tests (marked `graph`: real node
# processes over DDS), which run only when the fast lane passed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
# shellcheck source=env.sh
source "$ROOT/scripts/env.sh"
cd "$ROOT"
# pytest.ini sets the per-test timeout, so a hung node fails its test instead of stalling CI;
# the tests marked `long` start first (tests/conftest.py) and an idle process takes tests from
# the other (worksteal), so both end together.
PYTEST=(python -m pytest tests -n "${CYBORG_TEST_WORKERS:-2}" --dist worksteal)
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
lane -m "not graph" "$@"
if [[ "$GRAPH" == true ]]; then
  lane -m graph "$@"
fi
