#!/usr/bin/env bash
# Feature extraction speed on one hour of 4 kHz audio:
#   1. all four feature sets (waveform, mfcc, fbank, f0e) in-process; target < 10 s wall on 2 cores;
#   2. MFCC alone, whole process (load + compute + write frames x 13 float32) against the SPTK 3.9
#      pipeline `sptk frame -l 100 -p 40 | sptk mfcc -l 100 -s 4 -E` on the same samples, side by
#      side, printed as a ratio (target: ours >= 10x faster), and the two outputs compared.
# The hour is the real take (../shared) at 4 kHz repeated, or synthetic speech-like noise when the
# take is missing. Nothing is written into the source tree.
#
#   bench/features_bench.sh [build-dir]     (default: build; needs libheadmotion_core.a there)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
WORK="$(mktemp -d /tmp/headmotion-features-bench-XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"

for tool in sptk sox; do
  command -v "$tool" >/dev/null || { echo "features_bench: needs $tool (apt-get install $tool)" >&2; exit 1; }
done

# The helper: the CMake target if the build has it, else compiled here against the core library.
BENCH="$BUILD/features_bench"
if [[ ! -x "$BENCH" ]]; then
  [[ -f "$BUILD/libheadmotion_core.a" ]] || { echo "features_bench: build headmotion_core in $BUILD first" >&2; exit 1; }
  BENCH="$WORK/features_bench"
  g++ -std=c++20 -O3 -march=native -fopenmp -I"$ROOT/core/include" -isystem /usr/include/eigen3 \
    "$ROOT/bench/features_bench.cpp" "$BUILD/libheadmotion_core.a" \
    $(pkg-config --libs sndfile samplerate) -o "$BENCH"
fi

TAKE="${HEADMOTION_SHARED:-$ROOT/../shared}/data/zeggs-067-speech2/067_Speech_2_x_1_0.wav"
if [[ -f "$TAKE" ]]; then
  sox "$TAKE" -r 4000 -c 1 -b 32 -e floating-point "$WORK/take4k.wav" 2>/dev/null
  sox "$WORK/take4k.wav" "$WORK/hour.wav" repeat 60 trim 0 3600
  echo "audio: the real take at 4 kHz, repeated to one hour"
else
  sox -n -r 4000 -c 1 -b 32 -e floating-point "$WORK/hour.wav" synth 3600 pinknoise tremolo 4 90 vol 0.3
  echo "audio: one hour of synthetic modulated pink noise (../shared take not found)"
fi
# SPTK's input: the same samples as raw float32, scaled to 16-bit units (prepared untimed).
sox "$WORK/hour.wav" -t f32 - | sptk sopr -m 32768 > "$WORK/hour16.f32"

now() { date +%s.%N; }

echo
echo "== all four feature sets, in-process ($OMP_NUM_THREADS threads)"
"$BENCH" all "$WORK/hour.wav"

echo
echo "== MFCC, whole process: ours vs SPTK 3.9 (best of 3 each)"
best_ours=1e9 best_sptk=1e9
for i in 1 2 3; do
  t0=$(now); "$BENCH" mfcc "$WORK/hour.wav" "$WORK/ours.f32"; t1=$(now)
  sptk frame -l 100 -p 40 "$WORK/hour16.f32" | sptk mfcc -l 100 -s 4 -E > "$WORK/sptk.f32"; t2=$(now)
  best_ours=$(echo "$t1 - $t0" | bc -l | awk -v b="$best_ours" '{print ($1 < b) ? $1 : b}')
  best_sptk=$(echo "$t2 - $t1" | bc -l | awk -v b="$best_sptk" '{print ($1 < b) ? $1 : b}')
done
printf '  ours  %7.3f s\n  sptk  %7.3f s   (sptk frame | sptk mfcc, single-threaded pipeline)\n' "$best_ours" "$best_sptk"
awk -v o="$best_ours" -v s="$best_sptk" 'BEGIN { printf "  ratio: ours is %.1fx faster (target >= 10x)\n", s / o }'

# Same numbers? (1e-3 relative is the test's bar.)
"$BENCH" compare "$WORK/ours.f32" "$WORK/sptk.f32"
