# Source this (bash/zsh) to use the project's pip-installed ROS 2 Jazzy:
#   source launch-scripts/env.sh
# Afterwards `python` is the venv's python3.11, and `import rclpy` and
# `import rotor_rig_msgs.msg` work. Made by launch-scripts/setup-ros-venv.sh.
#
# Honours ROTOR_RIG_VENV (default: <repo>/.venv). Does NOT set ROS_DOMAIN_ID or
# the discovery range: DDS experiments must run in a private network
# namespace anyway (unshare -n), see docs/ros2-client-notes.md.
_rr_here="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)"
export ROTOR_RIG_VENV="${ROTOR_RIG_VENV:-$(cd "$_rr_here/.." && pwd)/.venv}"
if [ ! -x "$ROTOR_RIG_VENV/bin/python" ]; then
  echo "env.sh: no venv at $ROTOR_RIG_VENV; run launch-scripts/setup-ros-venv.sh" >&2
  unset _rr_here
  return 1 2>/dev/null || exit 1
fi
export VIRTUAL_ENV="$ROTOR_RIG_VENV"
case ":$PATH:" in *":$ROTOR_RIG_VENV/bin:"*) ;; *) export PATH="$ROTOR_RIG_VENV/bin:$PATH" ;; esac
# The ROS wheels lay the venv out like /opt/ros/jazzy; ament_index and CMake look here.
case ":${AMENT_PREFIX_PATH:-}:" in *":$ROTOR_RIG_VENV:"*) ;; *) export AMENT_PREFIX_PATH="$ROTOR_RIG_VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;; esac
case ":${CMAKE_PREFIX_PATH:-}:" in *":$ROTOR_RIG_VENV:"*) ;; *) export CMAKE_PREFIX_PATH="$ROTOR_RIG_VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}" ;; esac
# The venv's python re-execs itself once with LD_LIBRARY_PATH set (ros_wheels_bootstrapper
# .pth); exporting the same paths here also serves non-python tools and subprocesses.
_rr_sp="$ROTOR_RIG_VENV/lib/python3.11/site-packages"
_rr_ld="$ROTOR_RIG_VENV/lib"
for _rr_d in "$_rr_sp"/ros_*.libs; do [ -d "$_rr_d" ] && _rr_ld="$_rr_ld:$_rr_d"; done
case ":${LD_LIBRARY_PATH:-}:" in *":$ROTOR_RIG_VENV/lib:"*) ;; *) export LD_LIBRARY_PATH="$_rr_ld${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ;; esac
export ROS_DISTRO=jazzy          # ros2-client checks it (warns when unset)
export ROS_VERSION=2
export ROS_PYTHON_VERSION=3
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
# rclpy writes log files under ~/.ros/log unless told otherwise.
export ROS_LOG_DIR="${ROS_LOG_DIR:-${TMPDIR:-/tmp}/rotor-rig-ros-log}"
unset _rr_here _rr_sp _rr_ld _rr_d
