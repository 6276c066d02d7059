# shellcheck shell=bash
# Source this file to get the built workspace in a shell: the venv (or /opt/ros/jazzy) plus install/.
#   source scripts/env.sh
# Every other script sources it. CYBORG_ENV_NO_INSTALL=1 skips install/ (used while building it).
_cyborg_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export CYBORG_WS="$_cyborg_root"

if [[ -f /opt/ros/jazzy/setup.bash ]]; then
  # setup.bash reads unset variables; it is not written for `set -u`.
  set +u
  # shellcheck disable=SC1091
  source /opt/ros/jazzy/setup.bash
fi
if [[ -x "$_cyborg_root/.venv/bin/python" ]]; then
  export VIRTUAL_ENV="$_cyborg_root/.venv"
  export PATH="$VIRTUAL_ENV/bin:$PATH"
  if [[ ! -d /opt/ros/jazzy ]]; then
    # The venv is the ROS prefix when ROS comes from PyPI wheels.
    export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
    export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
    export ROS_DISTRO="${ROS_DISTRO:-jazzy}"  # the wheels are Jazzy's (a sourced ROS sets it)
  fi
fi
if [[ "${CYBORG_ENV_NO_INSTALL:-0}" != 1 && -f "$_cyborg_root/install/local_setup.bash" ]]; then
  set +u
  # shellcheck disable=SC1091
  source "$_cyborg_root/install/local_setup.bash"
fi
# Fast DDS is the RMW both the wheels and a stock Jazzy ship.
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export PYTHONUNBUFFERED=1
unset _cyborg_root
