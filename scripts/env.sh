# shellcheck shell=bash
# Source this file to get the workspace environment: the venv (ROS 2 Jazzy from PyPI) and the colcon install space.
# Used by the Makefile, ./multiscope and .ci/run; safe to source from an interactive shell too.
_ms_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export MULTISCOPE_ROOT="$_ms_root"
export VIRTUAL_ENV="$_ms_root/.venv"
case ":$PATH:" in *":$VIRTUAL_ENV/bin:"*) ;; *) export PATH="$VIRTUAL_ENV/bin:$PATH" ;; esac
# The ros-jazzy wheels install their ament index, CMake configs and shared libraries under the venv prefix.
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export LD_LIBRARY_PATH="$VIRTUAL_ENV/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export COLCON_PYTHON_EXECUTABLE="$VIRTUAL_ENV/bin/python3"
if [ -f "$_ms_root/install/local_setup.bash" ]; then
  # colcon's scripts read unset variables: relax `set -u` while sourcing them, then restore it.
  case $- in *u*) _ms_nounset=1; set +u ;; *) _ms_nounset=0 ;; esac
  # shellcheck disable=SC1091
  . "$_ms_root/install/local_setup.bash"
  [ "$_ms_nounset" = 1 ] && set -u
  unset _ms_nounset
fi
unset _ms_root
