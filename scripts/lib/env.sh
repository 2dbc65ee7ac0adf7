# Source me: the project environment (venv + colcon install space + ROS 2 settings).
# Used by every script in scripts/; safe to source repeatedly.
REHAB_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
REHAB_VENV="$REHAB_ROOT/.venv"
REHAB_WS="$REHAB_ROOT/ros_ws"
export REHAB_ROOT REHAB_VENV REHAB_WS
export PATH="$REHAB_VENV/bin:$PATH"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export PYTHONUNBUFFERED=1
# The venv is itself an ament prefix (the ROS wheels install share/ and lib/ there).
case ":${AMENT_PREFIX_PATH:-}:" in *":$REHAB_VENV:"*) ;; *)
  export AMENT_PREFIX_PATH="$REHAB_VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}";; esac
case ":${CMAKE_PREFIX_PATH:-}:" in *":$REHAB_VENV:"*) ;; *)
  export CMAKE_PREFIX_PATH="$REHAB_VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}";; esac
if [ -f "$REHAB_WS/install/local_setup.bash" ]; then
  # shellcheck disable=SC1091
  case $- in *u*) _rehab_nounset=1; set +u;; *) _rehab_nounset=;; esac
  COLCON_TRACE= AMENT_TRACE_SETUP_FILES= source "$REHAB_WS/install/local_setup.bash"
  [ -n "$_rehab_nounset" ] && set -u
  unset _rehab_nounset
fi
