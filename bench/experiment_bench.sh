#!/usr/bin/env bash
# The full experiment (default config, not --quick) on 30 minutes of synthetic data, timed on
# 2 threads, peak memory from /usr/bin/time -v. Target: <= 15 minutes wall on 2 cores.
# Usage: bench/experiment_bench.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
work=${2:-$(mktemp -d /tmp/headmotion-bench-XXXXXX)}
hm=$build/headmotion
[ -f "$work/corpus/rule.txt" ] || "$hm" synth --minutes 30 --seed 5 --out "$work/corpus"
takes=()
for w in "$work"/corpus/take_*.wav; do takes+=(--take "$w:${w%.wav}.bvh:${w%.wav}_segments.csv"); done
n=$(( ${#takes[@]} / 2 ))
ntest=$(( (n * 15 + 99) / 100 )); nvalid=$ntest; ntrain=$(( n - 2 * ntest ))
join() { local IFS=,; echo "$*"; }
split="takes:$(join $(seq 0 $((ntrain-1))))/$(join $(seq $ntrain $((ntrain+nvalid-1))))/$(join $(seq $((ntrain+nvalid)) $((n-1))))"
echo "== $n takes (30 min), split $split, 2 threads"
/usr/bin/time -v "$hm" experiment "${takes[@]}" --split "$split" --threads 2 --out "$work/experiment" 2> "$work/time.txt" || {
  tail -20 "$work/time.txt"; exit 1; }
wall=$(grep "Elapsed (wall clock)" "$work/time.txt" | awk '{print $NF}')
peak=$(grep "Maximum resident set size" "$work/time.txt" | awk '{print $NF}')
echo "wall time: $wall (target <= 15:00)"
echo "peak memory: $((peak / 1024)) MB"
awk -F: -v w="$wall" 'BEGIN{n=split(w,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; printf "ratio wall / 15 min: %.2f\n", s/900}'
echo "report: $work/experiment/report.md"
