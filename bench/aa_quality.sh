#!/usr/bin/env bash
# Picture quality of each anti-aliasing setting against a real reference: the full mesh rendered
# at 4x the size with no anti-aliasing and box-filtered 4x4 (16 samples a pixel). One 4-up
# 1280x720 frame of an experiment's test split; the labels and cell separators (drawn at a fixed
# pixel size, so not comparable across sizes) are masked out. Prints PSNR and a windowed SSIM
# (8x8 windows of luma that are not flat in the reference), numpy only.
#   bash bench/aa_quality.sh EXPERIMENT_DIR [TIME_S]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
hm=${HEADMOTION:-$here/build/headmotion}
exp=$1
t=${2:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
start=(); [ -n "$t" ] && start=(--start "$t")
shot() {  # name, size, extra render options...
  local name=$1 size=$2; shift 2
  "$hm" render --experiment "$exp" --split test --systems groundtruth,mfcc,ae,cccae "${start[@]}" --duration 0.04 \
    --size "$size" --out "$work/$name" "$@" >/dev/null 2>"$work/$name.log"
  ffmpeg -loglevel error -y -i "$work/$name/frame_00000.png" -f rawvideo -pix_fmt rgb24 "$work/$name.rgb"
}
shot reference 5120x2880 --aa none --lod 1
for lod in 1 auto; do
  lodopt=(); [ "$lod" = 1 ] && lodopt=(--lod 1)
  for aa in none fxaa msaa4; do shot "${aa}_lod${lod}" 1280x720 --aa "$aa" "${lodopt[@]}"; done
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg); $(grep -o 'OpenGL.*' "$work/reference.log" | head -1)"
/usr/bin/python3 - "$work" <<'PY'
import sys
import numpy as np
work = sys.argv[1]
ref = np.fromfile(f"{work}/reference.rgb", np.uint8).reshape(2880, 5120, 3).astype(np.float64).reshape(720, 4, 1280, 4, 3).mean(axis=(1, 3))
mask = np.ones((720, 1280), bool)
for y0 in (0, 360):
    for x0 in (0, 640):
        mask[y0:y0 + 50, x0:x0 + 320] = False  # the labels
for v in (0, 359, 360, 361, 719):
    mask[max(0, v - 2):v + 3, :] = False       # the separators
for v in (0, 639, 640, 641, 1279):
    mask[:, max(0, v - 2):v + 3] = False
luma = np.array([0.299, 0.587, 0.114])
def ssim(a, b, w=8):
    a, b = a @ luma, b @ luma
    A = a.reshape(720 // w, w, 1280 // w, w); B = b.reshape(720 // w, w, 1280 // w, w)
    ma, mb = A.mean((1, 3)), B.mean((1, 3)); va, vb = A.var((1, 3)), B.var((1, 3))
    cov = ((A - ma[:, None, :, None]) * (B - mb[:, None, :, None])).mean((1, 3))
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    s = ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma ** 2 + mb ** 2 + c1) * (va + vb + c2))
    keep = mask.reshape(720 // w, w, 1280 // w, w).all((1, 3)) & (vb > 1.0)
    return s[keep].mean()
for lod in ("1", "auto"):
    for aa in ("none", "fxaa", "msaa4"):
        a = np.fromfile(f"{work}/{aa}_lod{lod}.rgb", np.uint8).reshape(720, 1280, 3).astype(np.float64)
        d = (a - ref)[mask]
        print(f"--aa {aa:5s} --lod {lod:4s}  PSNR {10 * np.log10(255 ** 2 / np.mean(d ** 2)):6.2f} dB  SSIM {ssim(a, ref):.4f}")
PY
