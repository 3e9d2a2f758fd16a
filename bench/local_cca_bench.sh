#!/usr/bin/env bash
# Power of the three local-CCA definitions (docs/pipeline.md "Local CCA: three definitions"):
# planted systems of strength 0–0.8, with and without a 200 ms lag, on the real take (when
# ../shared is there) and two generated smooth tracks; per definition the mean score, its
# distance from chance in chance SDs and how often it clears the chance 95th percentile.
# Usage: bench/local_cca_bench.sh [BUILD_DIR] [SEEDS] [MINUTES]   (CSV on stdout, a summary on stderr)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
seeds=${2:-20}
minutes=${3:-10}
shared=${HEADMOTION_SHARED:-$here/../shared}
takes=()
for b in "$shared"/data/*/*.bvh; do [ -f "$b" ] && takes+=("$b"); done
out=$(mktemp)
"$build/local_cca_bench" --seeds "$seeds" --minutes "$minutes" "${takes[@]}" | tee "$out"
/usr/bin/python3 - "$out" <<'PY' >&2
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("cleared the chance 95th percentile (of %s seeds): window / sequence / train" % rows[0]["seeds"])
keys = []
for r in rows:
    k = (r["track"], r["lag_frames"], r["strength"])
    if k not in keys: keys.append(k)
for k in keys:
    got = {r["fit"]: r["cleared_p95"] for r in rows if (r["track"], r["lag_frames"], r["strength"]) == k}
    print("%-26s lag %3s w %s: %s / %s / %s" % (k[0], k[1], k[2], got["window"], got["sequence"], got["train"]))
PY
rm -f "$out"
