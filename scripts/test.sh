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
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
(cd build-asan && ctest --output-on-failure --timeout 600 -j "$jobs")
