#!/usr/bin/env bash
# Times a whole MUSHRA set as `headmotion mushra` makes it by default: 5 groups x 3 segments x
# 5 conditions (the hidden reference, the three post-filtered systems, the anchor) = 75 MP4s of
# 8-12 s, 960x720, 25 fps, the default anti-aliasing, H.264 + AAC; with the default --jobs (the
# cores) and with --jobs 1, side by side, and checks that both make the same files. On an experiment of the real take when
# ../shared is there (`experiment --quick`: the set's speed does not depend on how well the
# models are trained; a 0.5/0.1/0.4 time split so the test split holds 12 s segments), else on
# a 5-minute synthetic corpus. Prints the wall and CPU time against the total video duration,
# with the load average before and after each (the machine may be shared).
#   bench/mushra_bench.sh [BUILD_DIR]        MUSHRA_ARGS adds options to `mushra`
set -euo pipefail
# shellcheck source=bench/common.sh
source "$(dirname "$0")/common.sh"
take=$real_take
if [ -f "$take.wav" ]; then
  corpus="the real take (ZEGGS 067_Speech_2)"
  "$cli" experiment --take "$take.wav:$take.bvh" --split time:0.5,0.1,0.4 --quick --seed 1 --out "$work/exp" > "$work/exp.log" 2>&1 ||
    { cat "$work/exp.log"; exit 1; }
else
  corpus="a 5-minute synthetic corpus"
  "$cli" synth --minutes 5 --seed 1 --out "$work/synth" > /dev/null
  takes=(); n=0
  for wav in "$work"/synth/take_*.wav; do b=${wav%.wav}; takes+=(--take "$b.wav:$b.bvh:${b}_segments.csv"); n=$((n + 1)); done
  "$cli" experiment "${takes[@]}" --split "takes:$(seq -s, 0 $((n - 3)))/$((n - 2))/$((n - 1))" --quick --seed 1 --out "$work/exp" > "$work/exp.log" 2>&1 ||
    { cat "$work/exp.log"; exit 1; }
fi

# One set into $work/$1, called $2, with mushra's extra options $3: its line.
run_set() {
  local dir=$work/$1 label=$2 load0 load1 start end videos total d
  load0=$(cut -d' ' -f1-3 /proc/loadavg)
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  /usr/bin/time -f "%U %S" -o "$work/cpu" "$cli" mushra --experiment "$work/exp" $3 ${MUSHRA_ARGS:-} --out "$dir" > "$work/log" 2>&1 ||
    { tr '\r' '\n' < "$work/log" | tail -5; exit 1; }
  end=$(date +%s.%N)
  load1=$(cut -d' ' -f1-3 /proc/loadavg)
  videos=$(find "$dir" -name '*.mp4' | wc -l)
  total=0
  for f in "$dir"/videos/*.mp4; do
    d=$(ffprobe -v error -show_entries format=duration -of csv=p=0 "$f")
    total=$(awk -v a="$total" -v b="$d" 'BEGIN { print a + b }')
  done
  awk -v n="$videos" -v v="$total" -v a="$start" -v b="$end" -v cpu="$(cat "$work/cpu")" -v l0="$load0" -v l1="$load1" -v c="$corpus" -v label="$label" 'BEGIN {
    split(cpu, u, " "); w = b - a; cpus = u[1] + u[2]
    printf "mushra set (%s) on %s: %d videos, %.0f s of video (%.1f min) in %.0f s wall (%.2f min) = %.2fx real time; CPU %.0f s; load %s before, %s after\n",
      label, c, n, v, v / 60, w, w / 60, v / w, cpus, l0, l1 }'
  tr '\r' '\n' < "$work/log" | grep -m1 "stimuli (" | sed 's/^/  /' || true
}

echo "$(nproc) cores; LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
run_set jobs-default "default --jobs, $(nproc)" ""
run_set jobs-1 "--jobs 1" "--jobs 1"
if diff -r "$work/jobs-default" "$work/jobs-1" > /dev/null; then
  echo "  both folders are byte-identical"
else
  echo "  the two folders differ:"; diff -rq "$work/jobs-default" "$work/jobs-1" | head -5; exit 1
fi
