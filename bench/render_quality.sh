#!/usr/bin/env bash
# What each faster setting of the 4-up render costs in picture, next to what it saves in time:
# renders the same 4 s of four heads (1280x720, 25 fps, 4x MSAA, on the real take's audio when
# ../shared is there, so the jaw moves) once with every triangle (--lod 1) as the reference and
# once per setting, all as lossless PNG frames, and prints for each setting its triangles a head,
# the mean PSNR of its frames against the reference (ffmpeg's psnr filter; the reference's own
# H.264 encode is printed as a yardstick; a --preset changes only the MP4, not the PNGs) and its
# CPU time a frame on a 10 s MP4 render.
#   bench/render_quality.sh [BUILD_DIR]
#     QUALITY_SETTINGS   ';'-separated option sets (default: the auto LOD and the trades below)
set -euo pipefail
# shellcheck source=bench/common.sh
source "$(dirname "$0")/common.sh"
wav=$(speech_wav 20)
four_motions 19
render() {  # out start end options...
  local out=$1 t0=$2 t1=$3; shift 3
  "$cli" render --audio "$wav" --start "$t0" --end "$t1" --size 1280x720 --fps 25 --layout grid \
    --motion gt="$work/m1.csv" --motion mfcc="$work/m2.csv" --motion ae="$work/m3.csv" --motion cccae="$work/m4.csv" \
    "$@" --out "$out" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
}
psnr() {  # reference-frames other-input
  ffmpeg -v error -i "$1/frame_%05d.png" -i "$2" -lavfi "[0:v][1:v]psnr=stats_file=-" -f null - 2>&1 |
    awk '{ for (i = 1; i <= NF; i++) if ($i ~ /^psnr_avg:/) { split($i, a, ":"); s += a[2]; n++ } } END { printf "%.2f", s / n }'
}
render "$work/ref" 5 9 --lod 1
render "$work/ref.mp4" 5 9 --lod 1
echo "reference: every triangle; its own H.264 encode (the default preset) is $(psnr "$work/ref" "$work/ref.mp4") dB from its PNGs"
IFS=';' read -r -a settings <<< "${QUALITY_SETTINGS:---lod auto;--lod auto --lod-mouth 0.04;--lod 0.18 --lod-mouth 0.06;--lod 0.12 --lod-mouth 0.04;--lod 0.12 --lod-mouth 0.04 --preset ultrafast}"
n=0
for s in "${settings[@]}"; do
  n=$((n + 1))
  # shellcheck disable=SC2086
  render "$work/s$n" 5 9 $s
  tris=$(tr '\r' '\n' < "$work/log" | grep -m1 -o '[0-9]* triangles each')
  db=$(psnr "$work/ref" "$work/s$n/frame_%05d.png")
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  /usr/bin/time -f "%U %S" -o "$work/cpu" "$cli" render --audio "$wav" --start 0 --end 10 --size 1280x720 --fps 25 --layout grid \
    --motion gt="$work/m1.csv" --motion mfcc="$work/m2.csv" --motion ae="$work/m3.csv" --motion cccae="$work/m4.csv" \
    $s --out "$work/t.mp4" > /dev/null 2>&1
  end=$(date +%s.%N)
  awk -v s="$s" -v t="$tris" -v db="$db" -v a="$start" -v b="$end" -v cpu="$(cat "$work/cpu")" -v load="$load" 'BEGIN {
    split(cpu, c, " "); printf "%-52s %s, %s dB from the reference; 10 s in %.1f s wall = %.2fx real time, %.0f ms CPU a frame; load %s\n",
      s, t, db, b - a, 10 / (b - a), 1000 * (c[1] + c[2]) / 250, load }'
done
