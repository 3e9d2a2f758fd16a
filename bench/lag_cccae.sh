#!/usr/bin/env bash
# A lag in the coupling: a synth corpus whose planted motion follows the speech by
# LAG_MS (default 200), and one without a lag (LAG0=1, the default, also runs it). For each:
#   headmotion lag on the first take: the planted lag found within ±30 ms;
#   the experiment with the paper's CCA term (cca_context 0) and with --cca-context auto, side
#   by side: wall time, M_CCCAE / M_AE pooled test local CCA against chance, W_* of Table 1;
#   the checks: with auto on the lagged corpus M_CCCAE > chance p95 and >= M_AE + 0.1, W_CCCAE's
#   chance-corrected CCA > W_AE's and the waveform's; on the lag-0 corpus auto no worse than the
#   default by more than the default's bootstrap interval.
# Usage: bench/lag_cccae.sh [BUILD_DIR] [WORK_DIR]
#   LAG_MINUTES=20  corpus length     LAG_MS=200  the planted lag     LAG0=1  also the lag-0 corpus
#   LAG_RULE=energy the synth rule (synth --rule)     LAG_ARGS  more experiment options
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
work=${2:-$(mktemp -d /tmp/headmotion-lag-XXXXXX)}
hm=$build/headmotion
minutes=${LAG_MINUTES:-20}
lag=${LAG_MS:-200}
rule=${LAG_RULE:-energy}
status=0

corpus_split() {  # corpus folder -> --take arguments and a takes split (70/15/15 of the takes)
  takes=()
  for w in "$1"/take_*.wav; do takes+=(--take "$w:${w%.wav}.bvh:${w%.wav}_segments.csv"); done
  local n=$(( ${#takes[@]} / 2 )) ntest nvalid ntrain
  ntest=$(( (n * 15 + 99) / 100 )); [ "$ntest" -lt 1 ] && ntest=1
  nvalid=$ntest; ntrain=$(( n - nvalid - ntest ))
  join() { local IFS=,; echo "$*"; }
  split="takes:$(join $(seq 0 $((ntrain-1))))/$(join $(seq $ntrain $((ntrain+nvalid-1))))/$(join $(seq $((ntrain+nvalid)) $((n-1))))"
}

one_corpus() {  # lag_ms
  local l=$1 dir=$work/lag$1
  [ -f "$dir/corpus/rule.txt" ] || "$hm" synth --minutes "$minutes" --seed 7 --lag-ms "$l" --rule "$rule" --out "$dir/corpus" >/dev/null
  echo "== corpus: $minutes min, rule $rule, planted lag $l ms ($dir/corpus)"
  "$hm" lag --audio "$dir/corpus/take_000.wav" --mocap "$dir/corpus/take_000.bvh" --out "$dir/lag.csv" | tee "$dir/lag.txt"
  corpus_split "$dir/corpus"
  for ctx in 0 auto; do
    if [ -f "$dir/exp_$ctx/table2.csv" ]; then continue; fi  # a finished run is kept (rerun: delete it)
    local start; start=$(date +%s)
    "$hm" experiment "${takes[@]}" --split "$split" --seed 1 --cca-context "$ctx" --out "$dir/exp_$ctx" ${LAG_ARGS:-} > "$dir/exp_$ctx.txt"
    echo "cca_context $ctx: $(( $(date +%s) - start )) s wall (load $(cut -d' ' -f1-3 /proc/loadavg))" | tee -a "$dir/times.txt"
  done
  /usr/bin/python3 - "$dir" "$l" <<'PY' || status=1
import csv, re, sys
d, lag = sys.argv[1], float(sys.argv[2])
def tables(e):
    # Table 1 at the coupling lag when the experiment has those rows (a CCA context), else the paper's.
    rows1 = list(csv.DictReader(open(f"{d}/{e}/table1.csv")))
    lagged = [r for r in rows1 if r.get("lag_ms", "0") != "0"]
    t1 = {(r["feature"], r["split"]): r for r in (lagged or rows1)}
    t2 = {(r["system"], r["split"]): r for r in csv.DictReader(open(f"{d}/{e}/table2.csv")) if r["take"] == ""}  # pooled rows
    ch = sorted(float(r["local_cca"]) for r in csv.DictReader(open(f"{d}/{e}/chance.csv")) if r["split"] == "test")
    k = 0.95 * (len(ch) - 1); lo = int(k)
    p95 = ch[lo] + (ch[min(lo + 1, len(ch) - 1)] - ch[lo]) * (k - lo)
    return t1, t2, sum(ch) / len(ch), p95, (lagged[0]["lag_ms"] + " ms" if lagged else "0 ms")
checks = []
peaks = [float(m.group(1)) for m in re.finditer(r"energy rx: peak r = \S+ at\s+([-+]\d+) ms", open(f"{d}/lag.txt").read())]
checks.append((f"headmotion lag: energy rx peak {peaks[0]:+.0f} ms within 30 ms of {lag:+.0f}", abs(peaks[0] - lag) <= 30))
rows = {}
for e in ("exp_0", "exp_auto"):
    t1, t2, mean, p95, at = tables(e)
    g = lambda s, c="local_cca": float(t2[(s, "test")][c])
    w = lambda f: float(t1[(f, "test")]["chance_corrected"])
    k = re.search(r'"cca_context": (\d+)', open(f"{d}/{e}/config.json").read()).group(1)
    rows[e] = dict(at=at, cccae=g("cccae"), lo=g("cccae", "ci_low"), hi=g("cccae", "ci_high"), ae=g("ae"), mfcc=g("mfcc"),
                   nmse=g("cccae", "nmse"), mean=mean, p95=p95, wc=w("w_cccae"), wa=w("w_ae"), wv=w("waveform"), k=k)
    r = rows[e]
    print(f"{e:8s} K={r['k']:>2s}: M_CCCAE {r['cccae']:.3f} [{r['lo']:.3f}, {r['hi']:.3f}] (NMSE {r['nmse']:.3f}), M_AE {r['ae']:.3f}, "
          f"M_MFCC {r['mfcc']:.3f}, chance mean {r['mean']:.3f} p95 {r['p95']:.3f}; W corrected at {r['at']}: CCCAE {r['wc']:.3f}, AE {r['wa']:.3f}, waveform {r['wv']:.3f}")
a, z = rows["exp_auto"], rows["exp_0"]
if lag != 0:
    checks += [(f"auto: M_CCCAE {a['cccae']:.3f} > chance p95 {a['p95']:.3f}", a["cccae"] > a["p95"]),
               (f"auto: M_CCCAE {a['cccae']:.3f} >= M_AE {a['ae']:.3f} + 0.1", a["cccae"] >= a["ae"] + 0.1),
               (f"auto: W_CCCAE {a['wc']:.3f} > W_AE {a['wa']:.3f}", a["wc"] > a["wa"]),
               (f"auto: W_CCCAE {a['wc']:.3f} > waveform {a['wv']:.3f}", a["wc"] > a["wv"])]
else:
    checks.append((f"auto {a['cccae']:.3f} >= default {z['cccae']:.3f} - its interval half-width {(z['hi'] - z['lo']) / 2:.3f}",
                   a["cccae"] >= z["cccae"] - (z["hi"] - z["lo"]) / 2))
for name, ok in checks: print(("PASS " if ok else "FAIL ") + name)
sys.exit(0 if all(ok for _, ok in checks) else 1)
PY
  cat "$dir/times.txt"
}

one_corpus "$lag"
if [ "${LAG0:-1}" = 1 ] && [ "$lag" != 0 ]; then one_corpus 0; fi
exit $status
