#!/usr/bin/env bash
# Side-by-side training throughput: our engine (build/train_bench) against PyTorch CPU with
# Debian's OpenBLAS, same architectures, batch 512, same thread count; plus the OpenBLAS float
# GEMM rate on 4096×4096 in the same run. OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE are unset for
# both programs in this run only (they hold OpenBLAS to AVX2 in the environment).
# Usage: bench/train_bench.sh [path/to/train_bench] [threads=2] [seconds=5]
# Needs: python3-torch, libopenblas0-pthread (apt-get), /usr/bin/python3.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exe=${1:-$here/../build/train_bench}
threads=${2:-2}
seconds=${3:-5}
py=/usr/bin/python3
clean=(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS="$threads" OPENBLAS_NUM_THREADS="$threads")

[ -x "$exe" ] || { echo "train_bench: $exe not found (build the train_bench target)" >&2; exit 1; }
"$py" -c 'import torch' 2>/dev/null || { echo "train_bench: PyTorch missing (apt-get install python3-torch libopenblas0-pthread)" >&2; exit 1; }

echo "threads $threads, batch 512, ${seconds}s per measurement; load: $(cut -d' ' -f1-3 /proc/loadavg)"
ours=$("${clean[@]}" "$exe" "$threads" "$seconds")
peer=$("${clean[@]}" "$py" "$here/torch_peer.py" "$threads" "$seconds")
peak=$("${clean[@]}" "$py" "$here/openblas_peak.py")

value() { awk -v m="$2" -v k="$3" '$1 == m { for (i = 2; i < NF; i++) if ($i == k) print $(i + 1) }' <<<"$1"; }
peakGflops=$(awk '{print $2}' <<<"$peak")
printf "%-12s %14s %14s %7s %10s %12s\n" model ours_frames/s torch_frames/s ratio our_GFLOP/s of_peak
for m in autoencoder regression; do
  o=$(value "$ours" "$m" frames_per_s); t=$(value "$peer" "$m" frames_per_s); g=$(value "$ours" "$m" gflops)
  awk -v m="$m" -v o="$o" -v t="$t" -v g="$g" -v p="$peakGflops" \
    'BEGIN { printf "%-12s %14.0f %14.0f %6.2fx %10.1f %11.0f%%\n", m, o, t, o / t, g, 100 * g / p }'
done
echo "OpenBLAS float GEMM 4096x4096: $peakGflops GFLOP/s (the peak reference)"
echo "targets: autoencoder >= 2x, regression >= 1.5x and >= 50% of peak"
