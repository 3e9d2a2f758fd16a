#!/usr/bin/env bash
# Planted signal, full size: a 20-minute synthetic corpus whose head pitch follows the speech's
# smoothed log energy (no delay; headmotion synth, rule.txt), split by takes (70/15/15 of
# the takes), the whole experiment, then the checks that the method finds the planted signal:
#   M_CCCAE test local CCA > chance 95th percentile and >= chance mean + 0.1, and > M_AE;
#   W_CCCAE chance-corrected local CCA (test) > W_AE's and > the raw waveform's.
# Usage: bench/planted_signal.sh [BUILD_DIR] [WORK_DIR]     (prints the numbers and PASS/FAIL)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
work=${2:-$(mktemp -d /tmp/headmotion-planted-XXXXXX)}
hm=$build/headmotion
minutes=${PLANTED_MINUTES:-20}
[ -f "$work/corpus/rule.txt" ] || "$hm" synth --minutes "$minutes" --seed 7 --out "$work/corpus"
takes=()
for w in "$work"/corpus/take_*.wav; do takes+=(--take "$w:${w%.wav}.bvh:${w%.wav}_segments.csv"); done
n=$(( ${#takes[@]} / 2 ))
ntest=$(( (n * 15 + 99) / 100 )); [ "$ntest" -lt 1 ] && ntest=1
nvalid=$ntest; ntrain=$(( n - nvalid - ntest ))
join() { local IFS=,; echo "$*"; }
split="takes:$(join $(seq 0 $((ntrain-1))))/$(join $(seq $ntrain $((ntrain+nvalid-1))))/$(join $(seq $((ntrain+nvalid)) $((n-1))))"
echo "== $n takes, split $split"
start=$(date +%s)
"$hm" experiment "${takes[@]}" --split "$split" --seed 1 --out "$work/experiment" ${PLANTED_ARGS:-}
echo "== experiment wall time: $(( $(date +%s) - start )) s; report: $work/experiment/report.md"
/usr/bin/python3 - "$work/experiment" <<'PY'
import csv, sys
d = sys.argv[1]
t1 = {(r["feature"], r["split"]): r for r in csv.DictReader(open(d + "/table1.csv"))}
t2 = {(r["system"], r["split"]): r for r in csv.DictReader(open(d + "/table2.csv"))}
ch = [float(r["local_cca"]) for r in csv.DictReader(open(d + "/chance.csv")) if r["split"] == "test"]
ch.sort()
import statistics
mean = statistics.mean(ch)
k = 0.95 * (len(ch) - 1); lo = int(k); p95 = ch[lo] + (ch[min(lo + 1, len(ch) - 1)] - ch[lo]) * (k - lo)
c = float(t2[("cccae", "test")]["local_cca"]); a = float(t2[("ae", "test")]["local_cca"])
wc = float(t1[("w_cccae", "test")]["chance_corrected"]); wa = float(t1[("w_ae", "test")]["chance_corrected"])
wv = float(t1[("waveform", "test")]["chance_corrected"])
checks = [
    ("M_CCCAE %.3f > chance p95 %.3f" % (c, p95), c > p95),
    ("M_CCCAE %.3f >= chance mean %.3f + 0.1" % (c, mean), c >= mean + 0.1),
    ("M_CCCAE %.3f > M_AE %.3f" % (c, a), c > a),
    ("W_CCCAE corrected %.3f > W_AE %.3f" % (wc, wa), wc > wa),
    ("W_CCCAE corrected %.3f > waveform %.3f" % (wc, wv), wc > wv),
]
for name, ok in checks: print(("PASS " if ok else "FAIL ") + name)
print("ratio M_CCCAE / chance mean: %.2f" % (c / mean))
sys.exit(0 if all(ok for _, ok in checks) else 1)
PY
