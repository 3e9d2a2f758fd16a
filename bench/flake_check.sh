#!/usr/bin/env bash
# Runs the Release suite N times in a row (ctest -j 2, as CI does) and counts, per test, the runs
# it failed in: a test that fails now and then shows here, where one run would miss it.
#   bench/flake_check.sh [N] [BUILD_DIR]     (default 10 runs of build/)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
runs=${1:-10}
build=${2:-$here/build}
[ -f "$build/CTestTestfile.cmake" ] || { echo "flake_check: $build has no tests; run scripts/setup.sh first" >&2; exit 2; }
log=$(mktemp -d)
trap 'rm -rf "$log"' EXIT
failed_runs=0
for i in $(seq 1 "$runs"); do
  start=$SECONDS
  if ctest --test-dir "$build" -j 2 --output-on-failure >"$log/run$i.txt" 2>&1; then status=passed; else status=FAILED; failed_runs=$((failed_runs + 1)); fi
  tests=$(grep -Eo '[0-9]+ tests failed out of [0-9]+' "$log/run$i.txt" || echo "? tests failed out of ?")
  printf 'run %2d/%d: %s (%s), %d s, load %s\n' "$i" "$runs" "$status" "$tests" $((SECONDS - start)) "$(cut -d' ' -f1 /proc/loadavg)"
  failures=$(grep -E '^\s+[0-9]+ - .* \((Failed|Timeout|Subprocess aborted|SEGFAULT|Exception|Not Run)' "$log/run$i.txt" || true)
  if [ -n "$failures" ]; then echo "$failures" | sed 's/^ */    /'; elif [ "$status" = FAILED ]; then tail -n 5 "$log/run$i.txt" | sed 's/^/    | /'; fi
done
echo "$((runs - failed_runs)) of $runs runs passed"
if [ "$failed_runs" -gt 0 ]; then
  echo "tests that failed, with the number of runs they failed in:"
  cat "$log"/run*.txt | grep -E '^\s+[0-9]+ - .* \((Failed|Timeout|Subprocess aborted|SEGFAULT|Exception|Not Run)' |
    sed -E 's/^\s+[0-9]+ - ([^ ]+).*/\1/' | sort | uniq -c | sort -rn
  exit 1
fi
