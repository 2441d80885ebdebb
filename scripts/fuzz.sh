#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan) in the sanitized build of
# scripts/sanitize.sh (configured here if missing) and runs each for SECONDS seconds (default 60)
# from its seed corpus. Exit status 0 when no target found anything; a finding leaves its
# reproducer (crash-*, leak-*, timeout-*) in build-sanitize/findings/<target>/.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Needs clang-14 and libclang-rt-14-dev (scripts/setup.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(rod_csv_fuzz law_toml_fuzz dem_config_fuzz sample_file_fuzz sample_content_fuzz
                                   measured_csv_fuzz rod_path_fuzz free_spec_fuzz)
build=${BONDLAB_SANITIZE_BUILD:-build-sanitize}  # shared with scripts/sanitize.sh
jobs=${BONDLAB_JOBS:-2}

if [ ! -f "$build/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_CXX_FLAGS="-O1 -g1" -DCMAKE_C_FLAGS="-O1 -g1" -DBONDLAB_FUZZ=ON -DBONDLAB_BUILD_TESTS=OFF \
    -DBONDLAB_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
fi
cmake --build "$build" --parallel "$jobs" --target "${targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=1
status=0
for target in "${targets[@]}"; do
  name=${target%_fuzz}
  corpus="$build/corpus/$name"         # grows as the fuzzer finds new paths; the seeds stay untouched
  findings="$build/findings/$target"
  mkdir -p "$corpus" "$findings"
  echo "== $target: $seconds s"
  start=$(date +%s)
  # sample_content_fuzz reads its input as a list of edits: long inputs from the start, not grown slowly.
  extra=(); [ "$target" = sample_content_fuzz ] && extra=(-len_control=0 -max_len=4096)
  if "$build/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 "${extra[@]}" \
       -artifact_prefix="$findings/" "$corpus" "fuzz/corpus/$name" 2>"$build/$target.log"; then
    echo "   no finding ($(( $(date +%s) - start )) s; $(grep -o 'stat::number_of_executed_units: [0-9]*' "$build/$target.log" || tail -1 "$build/$target.log"))"
  else
    status=1
    echo "   FINDING: see $build/$target.log and $findings/"
    grep -E 'ERROR|SUMMARY|terminate|what\(\)' "$build/$target.log" | head -5 || true
  fi
done
exit $status
