#!/usr/bin/env bash
# make demo: runs demo.launch headless on a trial and exits 0 when the trial ended (the demo
# supervisor wrote kpi.json after the cell reached end_game/done), non-zero otherwise (a crash,
# a setup failure, no end). Usage: run_demo.sh [TRIAL] [OUT] [GUI 0|1] [VIZ true|false] [RTF] [name:=value ...]
# (the name:=value words after RTF are passed to demo.launch as they are, e.g. planner_order_search_s:=1)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TRIAL="$(cd "$ROOT" && realpath "${1:-config/trials/default.yaml}")" || { echo "run_demo: no trial '${1:-}'" >&2; exit 2; }
OUT="$(cd "$ROOT" && realpath -m "${2:-output}")"
python -m agile_cell.sim.check_trial "$TRIAL" || exit 1
GUI="${3:-0}"
VIZ="${4:-true}"
RTF="${5:-1.0}"
gui=false; [ "$GUI" = "1" ] && gui=true
mkdir -p "$OUT"
rm -f "$OUT/kpi.json" "$OUT/score.log" "$OUT/problem.pddl" "$OUT/plan.pddl"
export ROS_LOG_DIR="$OUT/ros_log"
# Our own ROS master: the port of ROS_MASTER_URI if the user set it and nothing listens there,
# otherwise a free port, so two runs on one machine (users, CI jobs) never share a master.
port="$(python3 - <<'PY'
import os, socket, urllib.parse
configured = os.environ.get("ROS_MASTER_URI")
port = urllib.parse.urlparse(configured).port if configured else None
if port:
    probe = socket.socket()
    if probe.connect_ex(("127.0.0.1", port)) == 0:
        port = None
    probe.close()
if not port:
    free = socket.socket()
    free.bind(("127.0.0.1", 0))
    port = free.getsockname()[1]
    free.close()
print(port)
PY
)"
export ROS_MASTER_URI="http://localhost:$port"
echo "run_demo: ROS master $ROS_MASTER_URI (export ROS_MASTER_URI=$ROS_MASTER_URI to inspect the run)"
start=$(date +%s)
roslaunch -p "$port" agile_cell demo.launch trial:="$TRIAL" output_dir:="$OUT" gui:="$gui" viz:="$VIZ" \
    real_time_factor:="$RTF" "${@:6}"
status=$?
wall=$(( $(date +%s) - start ))
verdict=1
if [ -f "$OUT/kpi.json" ]; then
  python3 - "$OUT/kpi.json" <<'PY'
import json, sys
kpi = json.load(open(sys.argv[1]))
if kpi.get("planning_gave_up"):
    print(f"run_demo: the planning loop gave up: {kpi['planning_gave_up']}", file=sys.stderr)
    sys.exit(3)
sys.exit(0 if kpi.get("competition_state") in ("end_game", "done") else 1)
PY
  verdict=$?
fi
if [ "$verdict" -eq 0 ]; then
  echo "run_demo: trial ended; outputs in $OUT (make demo wall time ${wall} s)"
  exit 0
fi
if [ "$verdict" -eq 3 ]; then
  echo "run_demo: the trial was ended early; outputs in $OUT, logs in $OUT/ros_log" >&2
  exit 1
fi
echo "run_demo: the trial did not end (roslaunch exit $status, ${wall} s); logs in $OUT/ros_log" >&2
[ "$status" -ne 0 ] && exit "$status"
exit 1
