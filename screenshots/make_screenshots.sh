#!/usr/bin/env bash
# Regenerates the PNGs in screenshots/ from the real take (../shared): the GUI after an
# experiment (under Xvfb), one frame of the headless 4-up render and the experiment's figures. Needs a built tree.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
shared=${HEADMOTION_SHARED:-$here/../shared}
take="$shared/data/zeggs-067-speech2/067_Speech_2_x_1_0"
[ -f "$take.wav" ] || { echo "make_screenshots: needs the real take in $shared/data" >&2; exit 1; }
tmp=$(mktemp -d /tmp/headmotion-shots-XXXXXX)
trap 'rm -rf "$tmp"' EXIT

"$build/headmotion" experiment --take "$take.wav:$take.bvh" --split time:0.7,0.15,0.15 --seed 1 \
  --out "$tmp/exp" > "$tmp/exp.log" 2>&1

xvfb-run -a -s "-screen 0 1600x900x24" "$build/headmotion-gui" --experiment "$tmp/exp" --audio "$take.wav" \
  --size 1600x900 --frames 90 --screenshot "$here/screenshots/gui.png" > /dev/null

# The 4-up render of the test split's first 2 s, from the experiment folder (its own audio).
mkdir -p "$tmp/frames"
"$build/headmotion" render --experiment "$tmp/exp" --split test --systems groundtruth,mfcc_pf,ae_pf,cccae_pf \
  --duration 2 --out "$tmp/frames" > /dev/null 2>&1
cp "$tmp/frames/$(ls "$tmp/frames" | tail -n 1)" "$here/screenshots/render_4up.png"
# The experiment's figures as a paper gets them (the PNGs; the PDFs and SVGs are the same drawing).
mkdir -p "$here/screenshots/figures"
cp "$tmp/exp/figures/"*.png "$here/screenshots/figures/"
echo "screenshots: $here/screenshots/gui.png, $here/screenshots/render_4up.png, $here/screenshots/figures/"
