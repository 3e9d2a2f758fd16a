#!/usr/bin/env bash
# Blender's import of `headmotion export` output: installs Debian's blender if it is
# missing (apt-get --no-install-recommends: 72 packages, 475 MB), generates 6 s of head motion at
# 100 Hz (all three axes up to ±40°, a fast yaw sweep across ±40°), exports it to BVH, .gltf and
# .glb, and runs bench/blender_import.py in `blender -b`: each file imported (import_anim.bvh with
# axis_forward=-Z axis_up=Y; import_scene.gltf), the Head's world rotation relative to its rest
# read at every frame, taken back from Blender's Z-up to the export's Y-up frame and compared
# with the CSV's rotation vectors. Prints one line per format; exit 1 if a file misses frames or
# any frame is off by more than 1e-3 degrees. Results: bench/RESULTS.md.
#   bench/blender_import.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[ -x "$build/headmotion" ] || { echo "blender_import: no $build/headmotion (build first)" >&2; exit 2; }

if ! command -v blender >/dev/null; then
    sudo=; [ "$(id -u)" = 0 ] || sudo=sudo
    export DEBIAN_FRONTEND=noninteractive
    echo "blender_import: installing blender (apt-get, --no-install-recommends)" >&2
    $sudo apt-get install -y -q --no-install-recommends blender >/dev/null ||
        { $sudo apt-get update -q >/dev/null && $sudo apt-get install -y -q --no-install-recommends blender >/dev/null; }
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# 0-2 s: smooth turns on all three axes; 2-3.5 s: yaw from -40° to +40° with pitch and roll held;
# 3.5-4 s: yaw back to -40° in half a second (250°/s at its fastest); 4-6 s: all three axes at
# up to ±40° at once (|rotation vector| up to 65°), at different frequencies.
python3 - >"$work/motion.csv" <<'PY'
import math
d = math.radians
print('time,rx,ry,rz')
for i in range(600):
    t = i / 100
    if t < 2:
        rx, ry, rz = 30 * math.sin(math.pi * t), -40 * math.sin(0.25 * math.pi * t), 20 * math.sin(1.5 * math.pi * t)
    elif t < 3.5:
        s = (t - 2) / 1.5
        rx, ry, rz = 15, -40 + 80 * (0.5 - 0.5 * math.cos(math.pi * s)), -10
    elif t < 4:
        s = (t - 3.5) / 0.5
        rx, ry, rz = 15 - 15 * s, 40 - 80 * (0.5 - 0.5 * math.cos(math.pi * s)), -10 + 10 * s
    else:
        u = t - 4
        rx, ry, rz = 40 * math.sin(2.1 * math.pi * u), -40 * math.cos(0.75 * math.pi * u), 40 * math.sin(1.3 * math.pi * u + 0.4)
    print('%.2f,%.6f,%.6f,%.6f' % (t, d(rx), d(ry), d(rz)))
PY
"$build/headmotion" export --motion "$work/motion.csv" --format bvh --out "$work/export.bvh" 2>/dev/null
"$build/headmotion" export --motion "$work/motion.csv" --format gltf --out "$work/export.gltf" 2>/dev/null
"$build/headmotion" export --motion "$work/motion.csv" --format gltf --out "$work/export.glb" 2>/dev/null

rc=0
blender -b --factory-startup --python-exit-code 1 --python "$here/bench/blender_import.py" -- \
    "$work/motion.csv" "$work/export.bvh" "$work/export.gltf" "$work/export.glb" >"$work/blender.log" 2>&1 || rc=$?
grep '^blender_import: ' "$work/blender.log" >&2 || true
if ! grep '^blender [0-9]' "$work/blender.log"; then
    echo "blender_import: blender exited with $rc and no results; its log:" >&2
    tail -n 30 "$work/blender.log" >&2
    [ "$rc" != 0 ] || rc=1
fi
exit "$rc"
