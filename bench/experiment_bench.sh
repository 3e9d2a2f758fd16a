#!/usr/bin/env bash
# The full experiment (default config, not --quick) on 30 minutes of synthetic data, timed on
# 2 threads, peak memory from /usr/bin/time -v. Target: <= 15 minutes wall on 2 cores.
# Usage: bench/experiment_bench.sh [BUILD_DIR] [WORK_DIR]
#   BENCH_SYNTH_ARGS  options of the corpus (e.g. "--lag-ms 200"; default none: seed 5's corpus)
#   BENCH_SIDE="--cca-context auto"   also runs the experiment with these options, after the
#                     default one on the same corpus, and prints both wall times and their ratio
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
work=${2:-$(mktemp -d /tmp/headmotion-bench-XXXXXX)}
hm=$build/headmotion
[ -f "$work/corpus/rule.txt" ] || "$hm" synth --minutes 30 --seed 5 ${BENCH_SYNTH_ARGS:-} --out "$work/corpus" >/dev/null
takes=()
for w in "$work"/corpus/take_*.wav; do takes+=(--take "$w:${w%.wav}.bvh:${w%.wav}_segments.csv"); done
n=$(( ${#takes[@]} / 2 ))
ntest=$(( (n * 15 + 99) / 100 )); nvalid=$ntest; ntrain=$(( n - 2 * ntest ))
join() { local IFS=,; echo "$*"; }
split="takes:$(join $(seq 0 $((ntrain-1))))/$(join $(seq $ntrain $((ntrain+nvalid-1))))/$(join $(seq $((ntrain+nvalid)) $((n-1))))"
echo "== $n takes (30 min), split $split, 2 threads"
run_one() {  # name, extra options
  local load; load=$(cut -d' ' -f1-3 /proc/loadavg)
  /usr/bin/time -v "$hm" experiment "${takes[@]}" --split "$split" --threads 2 $2 --out "$work/$1" 2> "$work/time_$1.txt" || {
    tail -20 "$work/time_$1.txt"; exit 1; }
  local wall peak
  wall=$(grep "Elapsed (wall clock)" "$work/time_$1.txt" | awk '{print $NF}')
  peak=$(grep "Maximum resident set size" "$work/time_$1.txt" | awk '{print $NF}')
  echo "$1 ${2:-(defaults)}: wall time $wall (target <= 15:00), peak memory $((peak / 1024)) MB, load before $load"
  awk -F: -v w="$wall" 'BEGIN{n=split(w,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; printf "  ratio wall / 15 min: %.2f\n", s/900; print s > "/dev/stderr"}' 2>> "$work/seconds"
}
: > "$work/seconds"
run_one experiment ""
if [ -n "${BENCH_SIDE:-}" ]; then
  run_one side "$BENCH_SIDE"
  awk 'NR==1{a=$1} NR==2{printf "side / default wall time: %.2f\n", $1/a}' "$work/seconds"
fi
echo "report: $work/experiment/report.md"
