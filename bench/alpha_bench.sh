#!/usr/bin/env bash
# Seconds per alpha of `headmotion alpha-sweep` (CCCAE fine-tuning + M_CCCAE from the pre-trained
# autoencoder, the experiment's own budget), against the experiment's own wall time, on
#   (1) the 30-minute synthetic corpus of bench/experiment_bench.sh (its experiment, default
#       config, 2 threads), and
#   (2) the real take ../shared/data/zeggs-067-speech2 (time split 0.7/0.15/0.15), when it is there.
# Each: the experiment (timed), then alpha-sweep with 2 alpha values on 2 threads (timed); per
# alpha from the sweep's wall time / 2 and from each DIR/alpha/<alpha>/alpha.json "seconds"
# (training, scoring and saving; not opening the folder).
# Usage: bench/alpha_bench.sh [BUILD_DIR] [WORK_DIR]
#   BENCH_ALPHAS=a,b   the alpha values (default 0.5,2)
#   BENCH_SKIP_SYNTH=1 the real take only (a shorter run)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
work=${2:-$(mktemp -d /tmp/headmotion-alpha-bench-XXXXXX)}
hm=$build/headmotion
alphas=${BENCH_ALPHAS:-0.5,2}
count=$(echo "$alphas" | tr ',' '\n' | wc -l)
shared=${HEADMOTION_SHARED:-$here/../shared}
now() { date +%s.%N; }
echo "== $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), alphas $alphas"

# The sweep on an experiment folder that took $2 seconds; prints seconds per alpha and the ratio.
sweep() {
  local dir=$1 experiment=$2 name=$3 t0 t1 a f per=""
  t0=$(now)
  "$hm" alpha-sweep --experiment "$dir" --alpha "$alphas" --threads 2 > "$dir.sweep.log" 2>&1 || { tail -20 "$dir.sweep.log"; exit 1; }
  t1=$(now)
  for a in ${alphas//,/ }; do
    f=$dir/alpha/$(awk -v a="$a" 'BEGIN{printf "%g", a}')/alpha.json  # the folder name for up to 3 decimals
    [ -f "$f" ] && per+=$(grep -o '"seconds": [0-9.e+-]*' "$f" | awk -v a="$a" '{printf "alpha %s %.1f s  ", a, $2}')
  done
  awk -v name="$name" -v e="$experiment" -v s="$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')" -v n="$count" -v per="$per" 'BEGIN{
    printf "%s: experiment %.1f s; alpha-sweep %.1f s for %d alphas = %.1f s per alpha, %.3f of the experiment\n", name, e, s, n, s/n, (s/n)/e;
    printf "%s: per alpha (alpha.json): %s\n", name, per }'
  grep -E "^alpha .* test cccae " "$dir.sweep.log" || true
}

# (1) the synthetic corpus, through the experiment benchmark (its corpus, split and timing)
if [ "${BENCH_SKIP_SYNTH:-0}" != 1 ]; then
  echo "-- synthetic: bench/experiment_bench.sh"
  [ -f "$work/time.txt" ] && [ -f "$work/experiment/report.md" ] || "$here/bench/experiment_bench.sh" "$build" "$work"
  wall=$(grep "Elapsed (wall clock)" "$work/time.txt" | awk '{n=split($NF,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}')
  rm -rf "$work/experiment/alpha"
  sweep "$work/experiment" "$wall" synthetic
fi

# (2) the real take
real=$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0
if [ -f "$real.wav" ] && [ -f "$real.bvh" ]; then
  echo "-- real take: $real (time split 0.7/0.15/0.15), 2 threads"
  t0=$(now)
  "$hm" experiment --take "$real.wav:$real.bvh" --split time:0.7,0.15,0.15 --threads 2 --out "$work/real" > "$work/real.log" 2>&1 || {
    tail -20 "$work/real.log"; exit 1; }
  t1=$(now)
  sweep "$work/real" "$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')" real
else
  echo "-- real take: not found under $shared (skipped)"
fi
echo "== done, load $(cut -d' ' -f1-3 /proc/loadavg); results in $work"
