#!/usr/bin/env bash
# The real take under cross-validation: `headmotion experiment --split kfold:K --seed 1` with
# scripts/run.sh's options (default config, not --quick), timed; prints the pooled and per-fold
# Table 2 rows (local CCA, p, windows) and each row's chance mean and 95th percentile.
# Usage: bench/kfold_bench.sh [K (default 6)] [BUILD_DIR] [WORK_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
k=${1:-6}
build=${2:-$here/build}
work=${3:-$(mktemp -d /tmp/headmotion-kfold-XXXXXX)}
hm=$build/headmotion
mkdir -p "$work"
shared=${HEADMOTION_SHARED:-$here/../shared}
take="$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0"
[ -f "$take.wav" ] || { echo "no real take at $take.wav"; exit 1; }
echo "== the real take, kfold:$k, seed 1, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/time -v "$hm" experiment --take "$take.wav:$take.bvh" --split "kfold:$k" --seed 1 --out "$work/e" \
  > "$work/stdout.txt" 2> "$work/time.txt" || { tail -20 "$work/time.txt"; exit 1; }
echo "wall time: $(grep "Elapsed (wall clock)" "$work/time.txt" | awk '{print $NF}'), load after $(cut -d' ' -f1-3 /proc/loadavg)"
# The pooled run's own log lines (not a fold's, which start "fold k/K: "): "chance <split>: mean M, 95th percentile P ..."
grep '^chance ' "$work/e/log.txt" | sed 's/^chance \([a-z0-9]*\): mean \([0-9.]*\), 95th percentile \([0-9.]*\).*/\1 \2 \3/' > "$work/chance.txt"
echo "system split local_cca [ci_low, ci_high] p windows | chance mean p95"
awk -F, 'NR == FNR { mean[$1] = $2; p95[$1] = $3; next }
  FNR > 1 && $3 == "" { printf "%-9s %-6s %.3f [%.3f, %.3f] p %.3f %3d | %.3f %.3f\n", $1, $2, $5, $7, $8, $9, $10, mean[$2], p95[$2] }' \
  FS=' ' "$work/chance.txt" FS=, "$work/e/table2.csv"
echo "report: $work/e/report.md"
