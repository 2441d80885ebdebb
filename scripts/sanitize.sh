#!/usr/bin/env bash
# Builds bondlab, its whole test suite and the libFuzzer targets with AddressSanitizer +
# UndefinedBehaviorSanitizer (clang-14, BONDLAB_FUZZ=ON) in build-sanitize/ and runs the CTest suite
# there. Any sanitizer report aborts the test that hit it, so the test fails. scripts/fuzz.sh then
# runs the fuzz targets of the same build.
#   scripts/sanitize.sh [--all] [CTEST ARGS...]      e.g. scripts/sanitize.sh -R Robust
# By default (and in CI) the long statistical and physical studies are left out: every one of them
# runs code that faster tests run too (the same effect search on another effect, the same engine on
# a smaller sample, another seed of the same check), and under the sanitizers they take ten times
# as long (2-4 minutes each). --all runs every test.
# Needs clang-14 and libclang-rt-14-dev (scripts/setup.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/.."
long_studies='NoiseOnly\.GivesNoEffect/[1-9]|EachEffect\.IsDiagnosedFirst/"(slip|residual|tension|normal|seating|crush|prepeak)'
long_studies+='|CampaignCli\.(CollectsEvery|Replicate)|DemPreparation\.Reaches|DemQuasiStatic\.|DemBiaxial\.ServoHolds'
long_studies+='|Diagnose\.(AnEffectInNoLibrary|TensileShear|TwoEffects)|LabLikeDiagnosis\.Defective'
# The paper-like page runs the whole diagnosis once more (the base-law page checks the same writer);
# the specimen fits (recovery, a failed candidate, the specimen page's small fit) run generations of
# DEM campaigns, past their 300 s limit here; the campaign tests run the same code under the
# sanitizers.
long_studies+='|html_report_diagnose$|html_report_specimen$|SpecimenCalibration\.(RecoversHidden|AFailedRun)'
long_studies+='|CalibrationRecovery\.IntervalsCover'
# The specimen diagnosis end to end: two DEM fits of 20 runs each (the unit tests and the specimen
# calibration's tests run the same code).
long_studies+='|SpecimenDiagnosis\.Names'
# The consumer test builds a project against the installed package with the system's flags, which
# lack the sanitizers' runtime: it belongs to the optimized build.
consumer='consumer\.find_package_bondlab'
exclude="$consumer|$long_studies"
if [ "${1:-}" = "--all" ]; then
  shift
  exclude="$consumer"
  long_studies=''
fi
build=${BONDLAB_SANITIZE_BUILD:-build-sanitize}
jobs=${BONDLAB_JOBS:-2}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# -O1 -g1: file:line in the reports at about half the compile time of -O2 -g.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS="-O1 -g1" -DCMAKE_C_FLAGS="-O1 -g1" -DBONDLAB_FUZZ=ON -DBONDLAB_BUILD_TESTS=ON \
  -DBONDLAB_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
start=$(date +%s)
cmake --build "$build" --parallel "$jobs"
echo "sanitize: built in $(( $(date +%s) - start )) s"
# Leaks: OpenMP's and libhdf5's one-time allocations at exit are not bondlab's.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
# One line per test left out here and why (each runs in the optimized suite), then CTest's own skips.
left_out() {
  [ -n "$1" ] || return 0
  ctest --test-dir "$build" -N -R "$1" | sed -n 's/^ *Test *#[0-9]*: //p' | while read -r name; do
    echo "not run under the sanitizers: $name: $2"
  done
}
left_out "$consumer" "builds against the installed package with the system's flags (no sanitizer runtime)"
left_out "$long_studies" "a long study (ten times slower here); the optimized suite runs it"
junit="$(cd "$build" && pwd)/ctest-results.xml"
rm -f "$junit"
start=$(date +%s)
status=0
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 1200 -E "$exclude" --output-junit "$junit" "$@" ||
  status=$?
scripts/report_skipped.sh "$junit" "sanitizers"
if [ "$status" -ne 0 ]; then exit "$status"; fi
echo "sanitize: tests passed in $(( $(date +%s) - start )) s"
