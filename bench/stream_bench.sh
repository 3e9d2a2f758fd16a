#!/usr/bin/env bash
# The streaming path (core streaming.h) on a real experiment's models:
#   1. speed: the take streamed in 10 ms blocks at 48, 44.1 and 16 kHz through M_MFCC and M_CCCAE
#      (then their post-filtered versions) on ONE thread; time per block (real time: < 10 ms)
#      and the look-ahead each stage adds;
#   2. look-ahead: local CCA (Table 2's scorer, `headmotion evaluate`) of the test split
#      predicted with the regression's future context cut to L = 25 (the paper), 15, 10, 5, 0
#      frames, the missing frames padded with the last available one. L < 25 is NOT the paper's
#      model. The L = 25 files are checked to equal the experiment's own predictions.
# The experiment is `headmotion experiment --quick` on the real take (../shared), else on a
# 3-minute synthetic corpus; STREAM_BENCH_SYNTH_MINUTES=N takes an N-minute synthetic corpus
# even with the real take (a test split of many windows, for the look-ahead table). Nothing is
# written into the source tree.
#   bench/stream_bench.sh [BUILD_DIR]
set -euo pipefail
# shellcheck source=bench/common.sh
source "$(dirname "$0")/common.sh"
bench=$build/stream_bench
[ -x "$bench" ] || { echo "stream_bench: build the stream_bench target in $build first" >&2; exit 1; }

minutes=${STREAM_BENCH_SYNTH_MINUTES:-}
if [ -f "$real_take.wav" ] && [ -z "$minutes" ]; then
  corpus="the real take (ZEGGS 067_Speech_2)"
  takes=(--take "$real_take.wav:$real_take.bvh")
  wav=$real_take.wav
else
  minutes=${minutes:-3}
  corpus="a $minutes-minute synthetic corpus"
  "$cli" synth --minutes "$minutes" --seed 1 --out "$work/synth" > /dev/null
  takes=()
  for w in "$work"/synth/take_*.wav; do takes+=(--take "$w:${w%.wav}.bvh"); done
  wav=$(ls "$work"/synth/take_*.wav | head -1)
fi
echo "stream_bench: $corpus; $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$cli" experiment "${takes[@]}" --quick --out "$work/exp" > "$work/exp.log" 2>&1

echo "== speed (one thread, 10 ms blocks)"
for rate in 48000 44100 16000; do
  OMP_NUM_THREADS=1 "$bench" speed "$work/exp" "$wav" "$rate" mfcc,cccae
done
OMP_NUM_THREADS=1 "$bench" speed "$work/exp" "$wav" 48000 mfcc_pf,cccae_pf

echo "== look-ahead (test split; L < 25 is not the paper's model)"
mkdir -p "$work/la"
Ls=(25 15 10 5 0)
systems=(mfcc mfcc_pf ae ae_pf cccae cccae_pf)
"$bench" lookahead "$work/exp" "$work/la" "$(IFS=,; echo "${Ls[*]}")" > /dev/null
for s in "${systems[@]}"; do
  cmp -s "$work/la/${s}_L25.csv" "$work/exp/predictions/${s}_test.csv" ||
    { echo "stream_bench: ${s} at L = 25 differs from the experiment's predictions" >&2; exit 1; }
done
args=()
for L in "${Ls[@]}"; do for s in "${systems[@]}"; do args+=(--system "${s}_L$L=$work/la/${s}_L$L.csv"); done; done
"$cli" evaluate --experiment "$work/exp" "${args[@]}" --out "$work/ev" > "$work/ev.log" 2>&1
windows=$(awk -F, '$1 == "mfcc" && $2 == "test" && $3 == "" { print $10 }' "$work/ev/table2.csv")
echo "local CCA of the test split ($windows windows), NMSE in brackets"
awk -F, -v systems="${systems[*]}" -v Ls="${Ls[*]}" '
  $2 == "test" && $3 == "" && $1 ~ /_L[0-9]+$/ { cca[$1] = $5; nmse[$1] = $4 }
  END {
    ns = split(systems, s, " "); nl = split(Ls, l, " ")
    line = "| L |"; for (i = 1; i <= ns; i++) line = line " " s[i] " |"; print line
    line = "|---|"; for (i = 1; i <= ns; i++) line = line "---|"; print line
    for (j = 1; j <= nl; j++) {
      line = "| " l[j] " |"
      for (i = 1; i <= ns; i++) { k = s[i] "_L" l[j]; line = line sprintf(" %.3f (%.2f) |", cca[k], nmse[k]) }
      print line
    }
  }' "$work/ev/table2.csv"
