#!/usr/bin/env bash
# make demo: runs demo.launch headless on a trial and exits with the launch's status.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TRIAL="$(cd "$ROOT" && realpath "${1:-config/trials/default.yaml}")"
OUT="$(mkdir -p "$ROOT/${2:-output}" 2>/dev/null; cd "$ROOT" && realpath -m "${2:-output}")"
GUI="${3:-0}"
gui=false; [ "$GUI" = "1" ] && gui=true
mkdir -p "$OUT"
export ROS_LOG_DIR="$OUT/ros_log"
exec roslaunch --required agile_cell demo.launch trial:="$TRIAL" output_dir:="$OUT" gui:="$gui"
