#!/usr/bin/env bash
# GUI frame-rate and memory benchmark: headmotion-gui under xvfb-run with four heads (ground
# truth, M_MFCC, M_AE, M_CCCAE of the real take's experiment, test split) at 1600x900, looped
# playback, no vsync, at the defaults (--aa auto: FXAA on llvmpipe). Prints frames/s (target
# >= 60), the CPU a frame, and resident memory after the first minute and at the end (default
# 10 minutes: the two must be within 5 %).
#   bench/gui_bench.sh [BUILD_DIR [OLD_BUILD_DIR]]
#     BENCH_SECONDS=600 (20 with OLD_BUILD_DIR)   BENCH_EXPERIMENT=DIR (else one is made)
#     GUI_ARGS, OLD_GUI_ARGS   options added to the new and the old side (e.g. GUI_ARGS="--aa msaa4")
#     BENCH_PAIRS=3            with OLD_BUILD_DIR: runs of each side, alternating, each with its load
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
old=${2:-}
seconds=${BENCH_SECONDS:-$([ -n "$old" ] && echo 20 || echo 600)}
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

run() {  # side build-dir extra-args
  local side=$1 dir=$2 args=$3 load
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  # shellcheck disable=SC2086
  xvfb-run -a -s '-screen 0 1600x900x24' "$dir/headmotion-gui" --size 1600x900 "${audio[@]}" "${motions[@]}" $args \
    --benchmark "$seconds" > "$work/out" 2> "$work/err" || { cat "$work/err"; exit 1; }
  awk -v side="$side" -v load="$load" -v aa="$(grep -m1 '^anti-aliasing' "$work/err" || echo 'anti-aliasing: (not printed)')" '
    /^benchmark total:/ { printf "%s: %.1f frames/s, %.1f ms CPU a frame; %s; load %s before\n", side, $3, $(NF-1), aa, load;
      printf "%s %s %s\n", side, $3, $(NF-1) > "/dev/stderr" }' "$work/out" 2>> "$work/sums"
}

if [ -n "$old" ]; then
  : > "$work/sums"
  for pair in $(seq 1 "${BENCH_PAIRS:-3}"); do
    if [ $((pair % 2)) = 1 ]; then run "old $pair" "$old" "${OLD_GUI_ARGS:-}"; run "new $pair" "$build" "${GUI_ARGS:-}"
    else run "new $pair" "$build" "${GUI_ARGS:-}"; run "old $pair" "$old" "${OLD_GUI_ARGS:-}"; fi
  done
  awk '{ f[$1] += $3; c[$1] += $4; n[$1]++ } END {
    fo = f["old"] / n["old"]; fn = f["new"] / n["new"]
    printf "gui_bench: 4 heads, 1600x900, Xvfb/llvmpipe: old %.1f frames/s (%.1f ms CPU a frame), new %.1f (%.1f ms); new/old %.2fx (target >= 60 frames/s)\n",
      fo, c["old"] / n["old"], fn, c["new"] / n["new"], fn / fo }' "$work/sums"
  exit 0
fi

echo "gui_bench: load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
run "run" "$build" "${GUI_ARGS:-}" 2>/dev/null
grep '^benchmark' "$work/out"
awk -v seconds="$seconds" '
  /^benchmark [0-9]+ s:/ { at = $2; fps = $4; mb = $(NF-1);
    if (first == "") { first = mb; firstFps = fps; firstAt = at } last = mb; lastFps = fps; lastAt = at }
  /^benchmark total:/ { total = $3; cpu = $(NF-1) }
  END {
    if (first == "") { print "gui_bench: no measurement"; exit 1 }
    growth = 100 * (last - first) / first;
    printf "gui_bench: 4 heads, 1600x900, Xvfb/llvmpipe: %.1f frames/s overall (target >= 60); ", total;
    printf "resident %.1f MB after %d s, %.1f MB after %d s (%+.1f %%, limit 5 %%)\n", first, firstAt, last, lastAt, growth;
    printf "gui_bench: %.1f ms of CPU per frame (all threads), i.e. at most %.0f frames/s on 2 idle cores; load average now: ", cpu, 2000 / cpu;
    system("cut -d\" \" -f1-3 /proc/loadavg")
    if (growth > 5 || growth < -5) exit 2
  }' "$work/out"
