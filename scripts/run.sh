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
  takes=(--take "$audio:$mocap"); split="time:0.7,0.15,0.15"
else
  echo "== no ../shared data: making a 5-minute synthetic corpus in $out/synth"
  "$hm" synth --minutes 5 --seed 1 --out "$out/synth"
  takes=(); n=0
  for wav in "$out"/synth/take_*.wav; do
    base=${wav%.wav}
    takes+=(--take "$base.wav:$base.bvh:${base}_segments.csv"); n=$((n + 1))
  done
  audio="$out/synth/take_000.wav"; mocap="$out/synth/take_000.bvh"
  # All but the last two takes train, one validates, one tests.
  train=$(seq -s, 0 $((n - 3))); split="takes:$train/$((n - 2))/$((n - 1))"
fi

"$hm" info --audio "$audio" --mocap "$mocap"
for set in waveform mfcc fbank f0e; do
  "$hm" features --audio "$audio" --set "$set" --out "$out/features_$set.csv"
done
"$hm" motion --mocap "$mocap" --out "$out/motion.csv"
"$hm" experiment "${takes[@]}" --split "$split" --seed 1 --out "$out/experiment"
echo "== done: features and head motion of $audio in $out; the experiment's report is $out/experiment/report.md"

# Look at it: the GUI when there is a display (HEADMOTION_NO_GUI=1 skips it), else the GUI's
# picture rendered headless and a short 4-up video of the test split.
exp="$out/experiment"
if [ -n "${DISPLAY:-}" ] && [ -z "${HEADMOTION_NO_GUI:-}" ]; then
  echo "== opening the GUI on $exp"
  build/headmotion-gui --experiment "$exp"
else
  # The experiment folder is read by headmotion itself (experiment_dir.h): the test split's
  # first take, its own audio and its stretch of it.
  "$hm" screenshot --experiment "$exp" --split test --out "$out/gui.png" >/dev/null
  "$hm" render --experiment "$exp" --split test --systems groundtruth,mfcc,ae,cccae --duration 10 --out "$out/heads_4up.mp4" >/dev/null
  echo "== no display: the GUI's picture is $out/gui.png and a 10 s 4-up video of the test split is $out/heads_4up.mp4"
fi
