#!/usr/bin/env bash
# Sets up (installs packages, builds Release) and runs every test: the Release suite, the same
# suite built with AddressSanitizer + UndefinedBehaviorSanitizer, and short libFuzzer runs.
# FUZZ_SECONDS (default 60) sets each fuzzer's run time.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
jobs=$(nproc)

echo "== set-up and Release build"
bash scripts/setup.sh

echo "== tests (Release)"
ctest --test-dir build --output-on-failure -j "$jobs"

echo "== tests (AddressSanitizer + UndefinedBehaviorSanitizer)"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEADMOTION_SANITIZE=ON -DHEADMOTION_BENCH=OFF >/dev/null
cmake --build build-asan -j "$jobs"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 LSAN_OPTIONS=suppressions=$here/tests/lsan.supp \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -E '^Gui\.'
# The GUI links libGL, which dlopens Mesa's driver and unloads it at exit, so LeakSanitizer sees
# the driver's allocations as an "<unknown module>" that no suppression can name: the GUI tests
# run with every ASan/UBSan check but the leak check.
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 ctest --test-dir build-asan --output-on-failure -j "$jobs" -R '^Gui\.'

echo "== fuzzing (libFuzzer, ${FUZZ_SECONDS:-60} s each)"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHEADMOTION_FUZZ=ON -DHEADMOTION_TESTS=OFF -DHEADMOTION_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$jobs"
for fuzzer in build-fuzz/fuzz_*; do
  [ -x "$fuzzer" ] || continue
  name=$(basename "$fuzzer")
  corpus="build-fuzz/corpus-$name"
  mkdir -p "$corpus"
  [ -d "tests/fuzz/seeds/${name#fuzz_}" ] && cp -n tests/fuzz/seeds/"${name#fuzz_}"/* "$corpus"/ 2>/dev/null || true
  echo "-- $name"
  "$fuzzer" -max_total_time="${FUZZ_SECONDS:-60}" -max_len=65536 -rss_limit_mb=2048 \
    -artifact_prefix="build-fuzz/$name-" "$corpus" 2>&1 | tail -n 3
done
echo "== all tests passed"
