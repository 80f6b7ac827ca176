#!/usr/bin/env bash
# The README's test command: installs dependencies, builds (Release, warnings as errors), and runs
# the whole test suite with ctest. Set SEEDLAB_SANITIZE_TESTS=1 to also build the Debug
# configuration and run the suite under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSEEDLAB_WERROR=ON
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure
if [[ "${SEEDLAB_SANITIZE_TESTS:-0}" == "1" ]]; then
  cmake -S . -B build-debug -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSEEDLAB_WERROR=ON
  cmake --build build-debug -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-debug -j"$jobs" --output-on-failure
fi
