#!/usr/bin/env bash
# Headless 4-up rendering benchmark: `headmotion render` with four heads, 1280x720, 25 fps,
# H.264 + AAC encode included, on the real take's audio when ../shared is there (else a
# synthetic tone). Prints the ratio to real time (>= 1 means faster than playback), frames/s,
# the CPU time, and where the time goes (drawing incl. llvmpipe's rasteriser, resolve+read-back, FXAA,
# waiting for the encoder; and on the encoder thread: RGBA->yuv420p, x264+AAC+mux).
#   bench/render_bench.sh [BUILD_DIR [OLD_BUILD_DIR]]
#     BENCH_SECONDS=20   how much of the take to render
#     BENCH_PAIRS=2      runs of each side
#     RENDER_ARGS, OLD_RENDER_ARGS   options added to the new and the old side
# With OLD_BUILD_DIR (a build of the code to compare with, e.g. the previous commit's:
#   git worktree add ../hm-old HEAD~1 && cmake -S ../hm-old -B ../hm-old/build -G Ninja &&
#   cmake --build ../hm-old/build --target headmotion)
# the two sides run alternately (old, new, then new, old, ...) on the same input, each with
# the load average beside it (the machine is shared), and the means and their quotient close.
set -euo pipefail
# shellcheck source=bench/common.sh
source "$(dirname "$0")/common.sh"
seconds=${BENCH_SECONDS:-20}
wav=$(speech_wav "$seconds")
four_motions "$seconds"
# The load average is printed beside each run: the machine may be shared.
old=${2:-}
pairs=${BENCH_PAIRS:-2}
run_one() {  # side cli args
  local side=$1 cli=$2 args=$3 load start end
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  start=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$work/cpu" "$cli" render --audio "$wav" --duration "$seconds" --size 1280x720 --fps 25 --layout grid \
    --motion gt="$work/m1.csv" --motion mfcc="$work/m2.csv" --motion ae="$work/m3.csv" --motion cccae="$work/m4.csv" \
    $args --out "$work/bench.mp4" 2> "$work/log" >/dev/null || { cat "$work/log"; exit 1; }
  end=$(date +%s.%N)
  awk -v side="$side" -v s="$seconds" -v a="$start" -v b="$end" -v load="$load" -v cpu="$(cat "$work/cpu")" 'BEGIN {
    split(cpu, c, " "); w = b - a
    printf "%s: render 4-up 1280x720 25 fps to MP4 (encode included): %.1f s of video in %.1f s wall = %.2fx real time (%.1f fps); CPU %.1f s (%.0f ms a frame, %.2fx real time if both cores were ours); load %s\n",
      side, s, w, s / w, s * 25 / w, c[1] + c[2], 1000 * (c[1] + c[2]) / (s * 25), s / ((c[1] + c[2]) / 2), load
    printf "%s %.4f %.4f\n", side, s / w, 1000 * (c[1] + c[2]) / (s * 25) > "/dev/stderr" }' 2>> "$work/sums"
  tr '\r' '\n' < "$work/log" | grep -m1 "triangles each" | sed 's/^render: /  /'
  tr '\r' '\n' < "$work/log" | grep -m1 "per frame" | sed 's/^render: /  where the time goes: /'
}
: > "$work/sums"
for pair in $(seq 1 "$pairs"); do
  if [ -z "$old" ]; then
    run_one "run $pair" "$cli" "${RENDER_ARGS:-}"
  elif [ $((pair % 2)) = 1 ]; then
    run_one "old $pair" "$old/headmotion" "${OLD_RENDER_ARGS:-}"
    run_one "new $pair" "$cli" "${RENDER_ARGS:-}"
  else
    run_one "new $pair" "$cli" "${RENDER_ARGS:-}"
    run_one "old $pair" "$old/headmotion" "${OLD_RENDER_ARGS:-}"
  fi
done
if [ -n "$old" ]; then
  awk '{ r[$1] += $3; c[$1] += $4; n[$1]++ } END {
    ro = r["old"] / n["old"]; rn = r["new"] / n["new"]; co = c["old"] / n["old"]; cn = c["new"] / n["new"]
    printf "mean: old %.2fx real time (%.0f ms CPU a frame), new %.2fx (%.0f ms); new/old %.2fx in real time, %.2fx less CPU a frame\n", ro, co, rn, cn, rn / ro, co / cn }' "$work/sums"
fi
