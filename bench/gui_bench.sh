#!/usr/bin/env bash
# GUI frame-rate and memory benchmark: headmotion-gui under xvfb-run with four heads (ground
# truth, M_MFCC, M_AE, M_CCCAE of the real take's experiment, test split) at 1600x900, looped
# playback, no vsync. Prints frames/s (target >= 60) and resident memory after the first minute
# and at the end (default 10 minutes: the two must be within 5 %).
#   bench/gui_bench.sh [BUILD_DIR]       BENCH_SECONDS=600  BENCH_EXPERIMENT=DIR (else one is made)
#                                        BENCH_AA=auto|fxaa|msaa4|none (the GUI's --aa; default auto)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
seconds=${BENCH_SECONDS:-600}
shared=${HEADMOTION_SHARED:-$here/../shared}
wav=$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0.wav
bvh=$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0.bvh
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

exp=${BENCH_EXPERIMENT:-}
if [ -z "$exp" ]; then
  [ -f "$wav" ] || { echo "gui_bench: no ../shared take and no BENCH_EXPERIMENT: nothing to show"; exit 1; }
  exp=$work/experiment
  echo "gui_bench: running a --quick experiment on the real take first"
  "$build/headmotion" experiment --take "$wav:$bvh" --quick --out "$exp" >/dev/null 2>"$work/experiment.log" ||
    { cat "$work/experiment.log"; exit 1; }
fi
motions=(--motion "groundtruth=$exp/groundtruth_test.csv")
for s in mfcc ae cccae; do motions+=(--motion "$s=$exp/predictions/${s}_test.csv"); done
audio=()
[ -f "$wav" ] && audio=(--audio "$wav")

echo "gui_bench: load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
xvfb-run -a -s '-screen 0 1600x900x24' "$build/headmotion-gui" --size 1600x900 "${audio[@]}" "${motions[@]}" \
  --aa "${BENCH_AA:-auto}" --benchmark "$seconds" > "$work/out" 2> "$work/err" || { cat "$work/err"; exit 1; }
grep '^benchmark' "$work/out"
grep -m1 '^anti-aliasing' "$work/err" | sed 's/^/gui_bench: /' || true
awk -v seconds="$seconds" '
  /^benchmark [0-9]+ s:/ { at = $2; fps = $4; mb = $(NF-1);
    if (first == "") { first = mb; firstFps = fps; firstAt = at } last = mb; lastFps = fps; lastAt = at }
  /^benchmark total:/ { total = $3; cpu = $(NF-1) }
  END {
    if (first == "") { print "gui_bench: no measurement"; exit 1 }
    growth = 100 * (last - first) / first;
    printf "gui_bench: 4 heads, 1600x900, Xvfb/llvmpipe, --aa '"${BENCH_AA:-auto}"': %.1f frames/s overall (target >= 60); ", total;
    printf "resident %.1f MB after %d s, %.1f MB after %d s (%+.1f %%, limit 5 %%)\n", first, firstAt, last, lastAt, growth;
    printf "gui_bench: %.1f ms of CPU per frame (all threads), i.e. at most %.0f frames/s on 2 idle cores; load average now: ", cpu, 2000 / cpu;
    system("cut -d\" \" -f1-3 /proc/loadavg")
    if (growth > 5 || growth < -5) exit 2
  }' "$work/out"
