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
export PYTHONDONTWRITEBYTECODE=1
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
passed=(); failed=()
for t in test/rostest/*.test; do
  [ -e "$t" ] || continue
  name="$(basename "$t")"
  start=$(date +%s)
  # Not --text: with it rostest's exit status says nothing about the result. The SUMMARY check
  # guards against a run that exits 0 without passing.
  if rostest agile_cell "$name" > "$RESULTS/${name%.test}.log" 2>&1 \
      && grep -q "RESULT: SUCCESS" "$RESULTS/${name%.test}.log"; then
    passed+=("$name ($(( $(date +%s) - start )) s)")
  else
    # the first line of each failure rostest reports (the assertion), for the summary below
    why="$(grep -A1 -h '\]\[FAILURE\]\|\]\[ERROR\]' "$RESULTS/${name%.test}.log" | grep -v '^\[\|^--' \
           | head -n 2 | cut -c1-400 | tr '\n' ' ')"
    failed+=("$name ($(( $(date +%s) - start )) s): ${why:-see its log}")
    echo "---- $name FAILED; last lines of its log ----"
    tail -n 40 "$RESULTS/${name%.test}.log"
  fi
done
echo "rostest summary: ${#passed[@]} passed, ${#failed[@]} failed"
for p in "${passed[@]}"; do echo "  PASS $p"; done
for f in "${failed[@]}"; do echo "  FAIL $f"; done
[ ${#failed[@]} -eq 0 ] || status=1
exit $status
