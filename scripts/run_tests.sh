#!/usr/bin/env bash
# Runs the unit tests (pytest, no ROS master) and every rostest in test/rostest/, then prints
# both summaries. Exits non-zero if anything failed. Called by `make test` inside setup.bash.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
RESULTS="$ROOT/test-results"
rm -rf "$RESULTS"; mkdir -p "$RESULTS"
export ROS_LOG_DIR="$RESULTS/ros_log"
export ROS_HOME="$RESULTS/ros_home"
# The kinematics' planning facts (agile_cell.actions.kinematics_cache: named by a hash of the
# code they come from, so never stale) outlive the test run, as they do for `make demo` in
# ~/.ros: only the first run on a machine, or the first after a change to the kinematics,
# computes them (docs/performance.md, "Start-up").
KINEMATICS_CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/agile_cell/kinematics"
mkdir -p "$KINEMATICS_CACHE" "$ROS_HOME" && ln -sfn "$KINEMATICS_CACHE" "$ROS_HOME/agile_cell"
# Compiled bytecode goes to a cache of its own, outside the checkout (which stays clean), and
# outlives the run, even where the environment says not to write any (PYTHONDONTWRITEBYTECODE):
# some 150 python processes start in a run (every node of every rostest, the pytest workers) and,
# with no bytecode written, each would compile every module of the project it imports again
# (docs/performance.md, "Start-up"). With a prefix Python reads no other bytecode, so the first
# run also compiles rospy, numpy and the rest once. Each cached file is checked against its
# source: none is stale.
unset PYTHONDONTWRITEBYTECODE
export PYTHONPYCACHEPREFIX="${XDG_CACHE_HOME:-$HOME/.cache}/agile_cell/pycache"
# Third-party IPC domains are read in place from the checkout's ../shared (never copied in).
if [ -z "${AGILE_CELL_IPC_DATA:-}" ] && [ -d "$ROOT/../shared/data/ipc" ]; then
  export AGILE_CELL_IPC_DATA="$(realpath "$ROOT/../shared/data/ipc")"
fi
echo "IPC data: ${AGILE_CELL_IPC_DATA:-absent (the IPC tests skip, saying so)}"
status=0

if [ "${1:-}" != "--rostest-only" ]; then
  echo "==================== pytest (unit, no ROS master) ===================="
  # one pytest worker per core (pytest-xdist); AGILE_CELL_TEST_WORKERS=0 runs them in this process
  python -m pytest -q -p no:cacheprovider -n "${AGILE_CELL_TEST_WORKERS:-auto}" test/unit \
    --junitxml="$RESULTS/pytest.xml" || status=1
fi

echo "==================== rostest (ROS wiring) ===================="
# Two lanes (AGILE_CELL_ROSTEST_LANES=1: one): the end-to-end demo_* tests one after the other in
# one, the smaller tests in the other (two end-to-end tests at once on 2 cores take longer than
# one after the other). Each rostest starts its own master on a free port; their logs and results
# are per test, so nothing is shared but the CPU.
run_one() {  # run_one NAME: one rostest; writes RESULTS/NAME.result "PASS|FAIL <s> <why>"
  local name="$1" start why
  start=$(date +%s)
  # Not --text: with it rostest's exit status says nothing about the result. The SUMMARY check
  # guards against a run that exits 0 without passing.
  if rostest agile_cell "$name" > "$RESULTS/${name%.test}.log" 2>&1 \
      && grep -q "RESULT: SUCCESS" "$RESULTS/${name%.test}.log"; then
    echo "PASS $(( $(date +%s) - start ))" > "$RESULTS/${name%.test}.result"
  else
    # the first line of each failure rostest reports (the assertion), for the summary below
    why="$(grep -A1 -h '\]\[FAILURE\]\|\]\[ERROR\]' "$RESULTS/${name%.test}.log" | grep -v '^\[\|^--' \
           | head -n 2 | cut -c1-400 | tr '\n' ' ')"
    echo "FAIL $(( $(date +%s) - start )) ${why:-see its log}" > "$RESULTS/${name%.test}.result"
  fi
  echo "  done: $name ($(cut -d' ' -f1,2 "$RESULTS/${name%.test}.result")s)"
}
run_lane() { local name; for name in "$@"; do run_one "$name"; done; }

all=(); heavy=(); light=()
for t in test/rostest/*.test; do
  [ -e "$t" ] || continue
  name="$(basename "$t")"; all+=("$name")
  case "$name" in demo_*) heavy+=("$name") ;; *) light+=("$name") ;; esac
done
# demo_agility last in its lane: its gear places have the longest motion searches (a CPU-time
# budget), so it is the test the other lane's load hurts most (a place search slowed by it can time
# out and cost points); by then the light lane has finished.
ordered=(); for name in "${heavy[@]}"; do [ "$name" = demo_agility.test ] || ordered+=("$name"); done
for name in "${heavy[@]}"; do [ "$name" = demo_agility.test ] && ordered+=("$name"); done
heavy=("${ordered[@]}")
lanes_started=$(date +%s)
if [ "${AGILE_CELL_ROSTEST_LANES:-2}" = "1" ]; then
  run_lane "${all[@]}"
else
  run_lane "${heavy[@]}" & heavy_lane=$!
  run_lane "${light[@]}" & light_lane=$!
  wait "$heavy_lane" "$light_lane"
fi
passed=(); failed=()
for name in "${all[@]}"; do
  read -r verdict seconds why < "$RESULTS/${name%.test}.result" 2>/dev/null || verdict="FAIL"
  if [ "$verdict" = "PASS" ]; then
    passed+=("$name (${seconds} s)")
  else
    failed+=("$name (${seconds:-?} s): ${why:-see its log}")
    echo "---- $name FAILED; last lines of its log ----"
    tail -n 40 "$RESULTS/${name%.test}.log"
  fi
done
echo "rostest summary: ${#passed[@]} passed, ${#failed[@]} failed in $(( $(date +%s) - lanes_started )) s"
for p in "${passed[@]}"; do echo "  PASS $p"; done
for f in "${failed[@]}"; do echo "  FAIL $f"; done
[ ${#failed[@]} -eq 0 ] || status=1
exit $status
