# Source this file (bash) for a shell where roslaunch/rosrun/rostopic/rosservice/rostest see
# agile_cell: Debian's python first, the project virtualenv, and the built catkin workspace.
_agile_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
_agile_ws="$("$_agile_root/scripts/workspace_path.sh")"
if [ ! -f "$_agile_ws/devel/setup.bash" ]; then
  echo "agile_cell: not built yet; run 'make test' or 'make demo' first" >&2
else
  export PATH="/usr/bin:/bin:$PATH"
  # shellcheck disable=SC1091
  source "$_agile_ws/devel/setup.bash"
  export VIRTUAL_ENV="$_agile_root/.venv"
  export PATH="$VIRTUAL_ENV/bin:$PATH"
  export ROS_PYTHON_VERSION=3
  export AGILE_CELL_ROOT="$_agile_root"
  export AGILE_CELL_WS="$_agile_ws"
fi
unset _agile_root _agile_ws
