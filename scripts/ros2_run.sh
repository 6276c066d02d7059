#!/usr/bin/env bash
# ros2_run.sh PKG EXE [args...]: `ros2 run` where ros2cli exists; otherwise the same lookup ros2
# run does (the package's prefix from the ament index, then <prefix>/lib/PKG/EXE), executed with
# the same arguments, so `--ros-args -p name:=value --params-file F` behave identically.
# The lookup is cyborg_common.ros2_run, shared with the experiment's process launcher.
set -euo pipefail
# shellcheck source=env.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/env.sh"
exec python -m cyborg_common.ros2_run "$@"
