#!/usr/bin/env bash
# Sets up (installs packages, builds Release) and runs the main job on the embedded default:
# the real take in ../shared/data when it is there, else a synthetic corpus made by `synth`.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash scripts/setup.sh
hm=build/headmotion
out=${HEADMOTION_OUT:-$here/out}
mkdir -p "$out"

shared=${HEADMOTION_SHARED:-$here/../shared}
take="$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0"
if [ -f "$take.wav" ] && [ -f "$take.bvh" ]; then
  audio="$take.wav"; mocap="$take.bvh"
  echo "== the real take: $audio"
else
  echo "== no ../shared data: making a 2-minute synthetic corpus in $out/synth"
  "$hm" synth --minutes 2 --seed 1 --out "$out/synth"
  audio="$out/synth/take_000.wav"; mocap="$out/synth/take_000.bvh"
fi

"$hm" info --audio "$audio" --mocap "$mocap"
for set in waveform mfcc fbank f0e; do
  "$hm" features --audio "$audio" --set "$set" --out "$out/features_$set.csv"
done
"$hm" motion --mocap "$mocap" --out "$out/motion.csv"
echo "== done: features and head motion at 100 frames/s are in $out"
