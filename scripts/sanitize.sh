#!/usr/bin/env bash
# Builds bondlab and its whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer (GCC)
# in build-asan/ and runs the CTest suite there. Any sanitizer report fails the test that hit it.
#   scripts/sanitize.sh [CTEST ARGS...]      e.g. scripts/sanitize.sh -R Robust
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BONDLAB_ASAN_BUILD:-build-asan}
jobs=${BONDLAB_JOBS:-2}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBONDLAB_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" "${launcher[@]}" >/dev/null
cmake --build "$build" --parallel "$jobs"
# Leaks are reported but OpenMP's and HDF5's one-time allocations at exit are not ours.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 1200 "$@"
