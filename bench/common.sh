# Sourced by the render and MUSHRA bench scripts (after `set -euo pipefail`), with the script's
# own arguments: the tree, the build (the first argument, default build/), the CLI, ../shared
# (HEADMOTION_SHARED), a work folder removed at exit, and the inputs of the 4-up renders.
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
cli=$build/headmotion
shared=${HEADMOTION_SHARED:-$here/../shared}
real_take=$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The real take's audio, else a SECONDS-long synthetic tone in the work folder; prints its path.
speech_wav() {
  if [ -f "$real_take.wav" ]; then echo "$real_take.wav"; return; fi
  sox -n -r 16000 -c 1 -b 16 "$work/tone.wav" synth "$1" sine 180 tremolo 4 90 vol 0.5
  echo "$work/tone.wav"
}

# Four different smooth head motions of SECONDS (+1) at 100 Hz, rotation vectors in radians:
# $work/m1.csv .. m4.csv.
four_motions() {
  for k in 1 2 3 4; do
    awk -v k="$k" -v n="$(( $1 * 100 + 101 ))" 'BEGIN { print "time,rx,ry,rz";
      for (i = 0; i < n; i++) { t = i / 100; printf "%.2f,%.5f,%.5f,%.5f\n", t, 0.12*sin(t*1.3*k), 0.3*sin(t*0.7+k), 0.08*sin(t*2.1/k) } }' > "$work/m$k.csv"
  done
}
