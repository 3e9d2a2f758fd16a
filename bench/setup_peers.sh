#!/usr/bin/env bash
# Installs the peers the benchmarks compare against (not needed by the tests): PyTorch CPU from
# Debian with OpenBLAS (without libopenblas0-pthread numpy and torch use the reference BLAS).
set -euo pipefail
need=()
for p in python3-torch libopenblas0-pthread python3-numpy sptk sox time; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  s=""; [ "$(id -u)" -eq 0 ] || s=sudo
  DEBIAN_FRONTEND=noninteractive $s apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
