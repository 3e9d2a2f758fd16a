#!/usr/bin/env bash
# Headless 4-up rendering benchmark: `headmotion render` with four heads, 1280x720, 25 fps,
# H.264 + AAC encode included, on the real take's audio when ../shared is there (else a
# synthetic tone). Prints the ratio to real time (>= 1 means faster than playback).
#   bench/render_bench.sh [BUILD_DIR]        BENCH_SECONDS=20 (how much of the take to render)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
cli=$build/headmotion
seconds=${BENCH_SECONDS:-20}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

shared=${HEADMOTION_SHARED:-$here/../shared}
wav=$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0.wav
if [ ! -f "$wav" ]; then
  wav=$work/tone.wav
  sox -n -r 16000 -c 1 -b 16 "$wav" synth "$seconds" sine 180 tremolo 4 90 vol 0.5
fi
# Four different smooth motions at 100 Hz (rotation vectors in radians).
for k in 1 2 3 4; do
  awk -v k="$k" -v n="$(( seconds * 100 + 101 ))" 'BEGIN { print "time,rx,ry,rz";
    for (i = 0; i < n; i++) { t = i / 100; printf "%.2f,%.5f,%.5f,%.5f\n", t, 0.12*sin(t*1.3*k), 0.3*sin(t*0.7+k), 0.08*sin(t*2.1/k) } }' > "$work/m$k.csv"
done
[ -f "$wav" ] || { echo "no audio"; exit 1; }
start=$(date +%s.%N)
"$cli" render --audio "$wav" --duration "$seconds" --size 1280x720 --fps 25 --layout grid \
  --motion gt="$work/m1.csv" --motion mfcc="$work/m2.csv" --motion ae="$work/m3.csv" --motion cccae="$work/m4.csv" \
  --out "$work/bench.mp4" 2> "$work/log" >/dev/null || { cat "$work/log"; exit 1; }
end=$(date +%s.%N)
grep -m1 "render:" "$work/log" | sed 's/^/  /'
awk -v s="$seconds" -v a="$start" -v b="$end" 'BEGIN {
  w = b - a; printf "render 4-up 1280x720 25 fps to MP4 (encode included): %.1f s of video in %.1f s wall = %.2fx real time (%.1f fps)\n", s, w, s / w, s * 25 / w }'
