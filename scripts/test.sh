#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds with warnings as errors and runs
# every test; then builds again with AddressSanitizer + UBSan and runs every test there.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)

echo "== Release build, warnings are errors"
cmake -S . -B build-ci -G Ninja -DCMAKE_BUILD_TYPE=Release -DMYXO_WERROR=ON >/dev/null
cmake --build build-ci -j "$jobs"
(cd build-ci && ctest --output-on-failure --timeout 600 -j "$jobs")  # a hung test fails, not the whole CI

echo "== AddressSanitizer + UBSan build"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMYXO_WERROR=ON -DMYXO_SANITIZE=ON >/dev/null
cmake --build build-asan -j "$jobs"
# OSMesa (llvmpipe) keeps allocations it never frees; only libOSMesa is suppressed (tests/lsan.supp).
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"  # no "Suppressions used" footer after a one-line error
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
(cd build-asan && ctest --output-on-failure --timeout 600 -j "$jobs")

echo "== libFuzzer smoke (clang): the scenario, CSV and trajectory readers over their seed corpora"
# fuzz/CMakeLists.txt: only the readers' libraries are built with clang, ASan and UBSan. Leak
# detection is off for the trajectory targets: libhdf5 keeps freed blocks on its own free lists
# (docs/MODEL.md D50); a small quarantine makes the many large HDF5 blocks cheaper.
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_COMPILER=clang -DMYXO_FUZZ=ON >/dev/null
cmake --build build-fuzz -j "$jobs" --target fuzz_scenario fuzz_csv fuzz_trajectory
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for t in scenario csv trajectory; do
  work=$(mktemp -d)  # new inputs go here, not into the committed corpus
  leaks=1
  [ "$t" = trajectory ] && leaks=0
  ASAN_OPTIONS=quarantine_size_mb=16 build-fuzz/fuzz/fuzz_$t -max_total_time=30 -timeout=60 -detect_leaks=$leaks -print_final_stats=1 \
    -artifact_prefix="$work/" "$work" "fuzz/corpus/$t" 2>&1 | grep -E "^stat::number_of_executed_units|DONE|ERROR|SUMMARY" || true
  if ls "$work"/crash-* "$work"/timeout-* "$work"/oom-* >/dev/null 2>&1; then
    echo "FAIL: fuzz_$t found an input that crashes, hangs or runs out of memory: $(ls "$work"/crash-* "$work"/timeout-* "$work"/oom-* 2>/dev/null)"
    exit 1
  fi
  rm -rf "$work"
done
