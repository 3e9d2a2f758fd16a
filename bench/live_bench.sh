#!/usr/bin/env bash
# The viewer's live path at speed: 60 s of `headmotion-gui --live-from` (the real take's first
# 60 s, else 60 s of a synthetic take) under xvfb-run, 2 heads (M_MFCC, M_CCCAE) at 1600x900,
# the frames paced by the clock as a device delivers them, the window drawing as fast as it can.
# Prints the window's frames/s and CPU per frame, the latency percentiles (capture of the newest sample a frame
# depends on -> on screen; docs/viewer.md) and the overrun and underrun counts; exits 2 when
# under 30 frames/s or with any overrun or underrun.
#   bench/live_bench.sh [BUILD_DIR]
#     BENCH_SECONDS=60   BENCH_EXPERIMENT=DIR (else a --quick experiment is run first)
#     LIVE_ARGS          more viewer options (e.g. "--live-postfilter", "--lookahead 10")
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
cli=$build/headmotion
seconds=${BENCH_SECONDS:-60}
shared=${HEADMOTION_SHARED:-$here/../shared}
real=$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v xvfb-run >/dev/null || { echo "live_bench: xvfb-run is not installed"; exit 1; }

if [ -f "$real.wav" ]; then
  wav=$real.wav bvh=$real.bvh source="the real take"
else
  "$cli" synth --minutes "$(awk -v s="$seconds" 'BEGIN { print (s + 5) / 60 }')" --voice builtin --out "$work/corpus" >/dev/null
  wav=$work/corpus/take_000.wav bvh=$work/corpus/take_000.bvh source="a synthetic take"
fi
exp=${BENCH_EXPERIMENT:-}
if [ -z "$exp" ]; then
  exp=$work/experiment
  echo "live_bench: a --quick experiment on $source first"
  "$cli" experiment --take "$wav:$bvh" --quick --out "$exp" >/dev/null 2>"$work/experiment.log" || { cat "$work/experiment.log"; exit 1; }
fi
sox "$wav" "$work/live.wav" trim 0 "$seconds"
have=$(soxi -D "$work/live.wav")

load=$(cut -d' ' -f1-3 /proc/loadavg)
# shellcheck disable=SC2086
/usr/bin/time -f '%U %S' -o "$work/cpu" xvfb-run -a -s '-screen 0 1600x900x24' "$build/headmotion-gui" --experiment "$exp" --live-from "$work/live.wav" --record "$work/rec" \
  --seconds "$(awk -v s="$have" 'BEGIN { print s + 1.5 }')" --size 1600x900 ${LIVE_ARGS:-} > "$work/out" 2> "$work/err" ||
  { cat "$work/err"; exit 1; }
line=$(grep '^live: ' "$work/out") || { echo "live_bench: no live numbers"; cat "$work/err"; exit 1; }
echo "$line"
num() { sed -E "s|.*$1.*|\1|" <<<"$line"; }
fps=$(num '\(([0-9.]+) frames/s\)') p50=$(num 'p50 ([0-9.]+) ms') p95=$(num 'p95 ([0-9.]+) ms') p99=$(num 'p99 ([0-9.]+) ms')
ahead=$(num 'look-ahead ([0-9.]+) ms') over=$(num ' ([0-9]+) overruns') under=$(num ' ([0-9]+) underruns')
frames=$(num ' ([0-9]+) frames on screen')
cpu=$(awk -v n="$frames" '{ printf "%.1f", 1000 * ($1 + $2) / n }' "$work/cpu")
printf 'live_bench: %.1f ms of CPU per window frame (all threads, Xvfb included), i.e. at most %.0f frames/s on 2 idle cores\n' "$cpu" "$(awk -v c="$cpu" 'BEGIN { print 2000 / c }')"
printf 'live_bench: %.0f s of %s, 2 heads, 1600x900, Xvfb/llvmpipe: %s frames/s (target >= 30); latency p50 %s ms, p95 %s ms, p99 %s ms (+ look-ahead %s ms: the head behind the voice); %s overruns, %s underruns (target 0); load %s before\n' \
  "$have" "$source" "$fps" "$p50" "$p95" "$p99" "$ahead" "$over" "$under" "$load"
awk -v f="$fps" -v o="$over" -v u="$under" 'BEGIN { exit (f < 30 || o > 0 || u > 0) ? 2 : 0 }'
