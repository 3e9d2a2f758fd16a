#!/usr/bin/env bash
# The Khronos glTF validator (npm gltf-validator, installed once into ~/.cache/headmotion-gv)
# on every .glb in assets/ and on a glTF and a GLB that `headmotion export` writes from a
# generated motion: prints errors and warnings per file; exit 1 if any file has an error.
#   bench/gltf_validate.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
command -v npm >/dev/null || { echo "gltf_validate: needs npm (apt-get install npm)" >&2; exit 2; }
gv=${HOME:-/tmp}/.cache/headmotion-gv
[ -d "$gv/node_modules/gltf-validator" ] || (mkdir -p "$gv" && cd "$gv" && npm install --silent gltf-validator >/dev/null)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 -c "
import math
print('time,rx,ry,rz')
for i in range(500): t=i/100; print('%.2f,%.5f,%.5f,%.5f' % (t, 0.2*math.sin(t), 0.3*math.sin(1.3*t), 0.1*math.cos(0.7*t)))" >"$work/motion.csv"
"$build/headmotion" export --motion "$work/motion.csv" --format gltf --out "$work/export.gltf" >/dev/null 2>&1
"$build/headmotion" export --motion "$work/motion.csv" --format gltf --out "$work/export.glb" >/dev/null 2>&1
cat >"$work/validate.js" <<'JS'
const validator = require(process.argv[2] + '/node_modules/gltf-validator');
const fs = require('fs'), path = require('path');
let failed = false;
(async () => {
  for (const file of process.argv.slice(3)) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const r = await validator.validateBytes(bytes, {uri: file, externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri)))))});
    console.log(`${file}: ${r.issues.numErrors} errors, ${r.issues.numWarnings} warnings`);
    for (const m of r.issues.messages.filter(m => m.severity <= 1).slice(0, 5)) console.log(`  ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (r.issues.numErrors > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})();
JS
node "$work/validate.js" "$gv" "$here"/assets/*.glb "$work/export.gltf" "$work/export.glb"
