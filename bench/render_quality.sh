#!/usr/bin/env bash
# What each anti-aliasing and level-of-detail setting of the 4-up render costs in picture, next
# to what it costs in time. The reference is the full mesh rendered at 4x the size (5120x2880)
# with no anti-aliasing and box-filtered 4x4 (16 samples a pixel). Each setting renders the same
# 5 frames (1280x720, on the real take's audio when ../shared is there, so the jaw moves) as
# lossless PNGs, compared with the reference with the labels and cell separators masked out
# (drawn at a fixed pixel size, so not comparable across sizes): PSNR, and a windowed SSIM (8x8
# windows of luma that are not flat in the reference), numpy only. Then each setting's CPU time
# a frame on a 10 s MP4 render. With CROPS_DIR, one 4x-enlarged crop of a silhouette per
# setting is written there as PNG (docs/images/aa/ holds the ones docs/heads.md shows).
#   bench/render_quality.sh [BUILD_DIR]
#     QUALITY_SETTINGS   ';'-separated option sets (default: every --aa at the auto LOD, then the LOD trades)
#     CROPS_DIR          where the crops go (default: none written)
set -euo pipefail
# shellcheck source=bench/common.sh
source "$(dirname "$0")/common.sh"
wav=$(speech_wav 20)
four_motions 19
render() {  # out size options...
  local out=$1 size=$2; shift 2
  "$cli" render --audio "$wav" --start 5 --duration 0.2 --size "$size" --fps 25 --layout grid \
    --motion gt="$work/m1.csv" --motion mfcc="$work/m2.csv" --motion ae="$work/m3.csv" --motion cccae="$work/m4.csv" \
    "$@" --out "$out" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }
  for f in "$out"/frame_*.png; do ffmpeg -loglevel error -y -i "$f" -f rawvideo -pix_fmt rgb24 "${f%.png}.rgb"; done
}
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
render "$work/ref" 5120x2880 --aa none --lod 1
IFS=';' read -r -a settings <<< "${QUALITY_SETTINGS:---aa msaa4;--aa fxaa;--aa none;--aa fxaa --lod 1;--aa msaa4 --lod 1;--aa none --lod 1;--aa fxaa --lod 0.18 --lod-mouth 0.06;--aa fxaa --lod 0.12 --lod-mouth 0.04}"
n=0
: > "$work/settings"
for s in "${settings[@]}"; do
  n=$((n + 1))
  # shellcheck disable=SC2086
  render "$work/s$n" 1280x720 $s
  tris=$(tr '\r' '\n' < "$work/log" | grep -m1 -o '[0-9]* triangles each')
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  /usr/bin/time -f "%U %S" -o "$work/cpu" "$cli" render --audio "$wav" --start 0 --end 10 --size 1280x720 --fps 25 --layout grid \
    --motion gt="$work/m1.csv" --motion mfcc="$work/m2.csv" --motion ae="$work/m3.csv" --motion cccae="$work/m4.csv" \
    $s --out "$work/t.mp4" > /dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" -v cpu="$(cat "$work/cpu")" 'BEGIN { split(cpu, c, " "); printf "%.2f %.0f\n", 10 / (b - a), 1000 * (c[1] + c[2]) / 250 }' > "$work/s$n.time"
  printf '%s\t%s\t%s\n' "s$n" "$s" "$tris" >> "$work/settings"
done
/usr/bin/python3 - "$work" "${CROPS_DIR:-}" <<'PY'
import glob, os, subprocess, sys
import numpy as np
work, crops = sys.argv[1], sys.argv[2]
H, W = 720, 1280
def frames(d, h, w):
    return [np.fromfile(f, np.uint8).reshape(h, w, 3).astype(np.float64) for f in sorted(glob.glob(f"{d}/frame_*.rgb"))]
refs = [f.reshape(H, 4, W, 4, 3).mean(axis=(1, 3)) for f in frames(f"{work}/ref", 4 * H, 4 * W)]
mask = np.ones((H, W), bool)
for y0 in (0, H // 2):
    for x0 in (0, W // 2):
        mask[y0:y0 + 50, x0:x0 + 320] = False  # the labels
for v in (0, H // 2 - 1, H // 2, H // 2 + 1, H - 1):
    mask[max(0, v - 2):v + 3, :] = False       # the separators
for v in (0, W // 2 - 1, W // 2, W // 2 + 1, W - 1):
    mask[:, max(0, v - 2):v + 3] = False
luma = np.array([0.299, 0.587, 0.114])
def ssim(a, b, w=8):
    a, b = a @ luma, b @ luma
    A = a.reshape(H // w, w, W // w, w); B = b.reshape(H // w, w, W // w, w)
    ma, mb = A.mean((1, 3)), B.mean((1, 3)); va, vb = A.var((1, 3)), B.var((1, 3))
    cov = ((A - ma[:, None, :, None]) * (B - mb[:, None, :, None])).mean((1, 3))
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    s = ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma ** 2 + mb ** 2 + c1) * (va + vb + c2))
    keep = mask.reshape(H // w, w, W // w, w).all((1, 3)) & (vb > 1.0)
    return s[keep].mean()
# The crop: 80x80 pixels on the first head's right silhouette, at the height of its widest row.
bg = refs[0][60, W // 2 - 10]
head = (np.abs(refs[0][:H // 2, :W // 2] - bg).sum(axis=2) > 12) & mask[:H // 2, :W // 2]
rows = np.where(head.any(axis=1))[0]
mid = (rows[0] + rows[-1]) // 2
right = np.where(head[mid])[0][-1]
y0, x0 = max(0, mid - 40), max(0, right - 50)
def save_crop(img, name):
    c = np.clip(img[y0:y0 + 80, x0:x0 + 80] + 0.5, 0, 255).astype(np.uint8).repeat(4, 0).repeat(4, 1)
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", "320x320", "-i", "-",
                    f"{crops}/{name}.png"], input=c.tobytes(), check=True)
if crops:
    os.makedirs(crops, exist_ok=True)
    save_crop(refs[0], "reference")
print(f"{'setting':46s} {'triangles a head':22s} {'PSNR':>9s} {'SSIM':>7s}  {'speed (10 s MP4)':s}")
for line in open(f"{work}/settings"):
    key, s, tris = line.rstrip("\n").split("\t")
    imgs = frames(f"{work}/{key}", H, W)
    psnr = np.mean([10 * np.log10(255 ** 2 / np.mean((a - r)[mask] ** 2)) for a, r in zip(imgs, refs)])
    ss = np.mean([ssim(a, r) for a, r in zip(imgs, refs)])
    rt, cpu = open(f"{work}/{key}.time").read().split()
    print(f"{s:46s} {tris:22s} {psnr:6.2f} dB {ss:.4f}  {rt}x real time, {cpu} ms CPU a frame")
    if crops:
        save_crop(imgs[0], s.replace("--", "").replace(" ", "_"))
PY
