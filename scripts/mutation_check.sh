#!/usr/bin/env bash
# Mutation check: does the test suite notice a wrong line? Each mutation below changes one line of
# the bond law, the strength envelope, the stress servo, the envelope fit, the configuration writer
# or the output writers (a flipped sign, a dropped term, a wrong field, fewer digits), rebuilds the
# test programs that cover that code in a build directory of its own, runs them, and restores the
# source. It prints, per mutation, the tests that failed; a mutation no test notices is a gap in the
# suite (docs/testing.md lists the results and the tests added for them).
#
#   scripts/mutation_check.sh [ID...]        all mutations, or only those named (e.g. L1 C3)
#   BONDLAB_MUTATION_BUILD=dir               build directory (default: build-mutation)
#   BONDLAB_MUTATION_TIMEOUT=s               limit per test program (default 300 s); a program that
#                                            runs past it counts as noticing (CTest would fail it)
#   BONDLAB_MUTATION_WRAPPER="cmd"           a command prefix for every build and test step
#                                            (e.g. "nice -n 10")
#   BONDLAB_JOBS=n                           parallel build jobs (default 2)
#
# The source changes are temporary: every mutated file is restored with `git checkout` after its
# mutation and, through a trap, on any exit. The script refuses to start when one of the files it
# mutates has uncommitted changes (restoring would lose them). It needs a git checkout.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${BONDLAB_MUTATION_BUILD:-build-mutation}
limit=${BONDLAB_MUTATION_TIMEOUT:-300}
jobs=${BONDLAB_JOBS:-2}
read -r -a wrapper <<<"${BONDLAB_MUTATION_WRAPPER:-}"

law=contactlaw/include/bondlab/contactlaw/law.hpp
envelope_h=contactlaw/include/bondlab/contactlaw/envelope.hpp
envelope=contactlaw/src/envelope.cpp
servo=dem/include/bondlab/dem/walls.hpp
biaxial=dem/src/biaxial.cpp
fit=calibration/src/envelope_fit.cpp
config=dem/src/config.cpp
results=dem/src/results.cpp
state=dem/src/state_h5.cpp
checkpoint=dem/src/checkpoint.cpp

# The test programs that cover each part.
law_tests="contactlaw_tests dem_law_tests dem_engine_tests"
envelope_tests="contactlaw_tests calibration_fit_tests"
servo_tests="dem_protocol_tests dem_quasi_static_tests"
fit_tests="calibration_fit_tests calibration_lab_like_tests calibration_round_trip_tests"
config_tests="dem_files_tests dem_protocol_tests robustness_tests"
output_tests="dem_files_tests dem_cli_tests dem_law_cli_tests"

# ID | file | sed script (changes exactly one line) | tests | what the mutation does
mutations=(
  "L1|$law|s/if (f_n < -p_.R_tb) \[\[unlikely\]\] {/if (f_n < -2.0 * p_.R_tb) [[unlikely]] {/|$law_tests|law: a bond breaks in tension at 2 R_tb"
  "L2|$law|s/} else if (f_n > p_.R_cb) \[\[unlikely\]\] {/} else if (f_n > 2.0 * p_.R_cb) [[unlikely]] {/|$law_tests|law: a bond is crushed at 2 R_cb"
  "L3|$law|/if (f_n <= 0.0 && limit <= 0.0) {/,/s.u_s = f_s \* inv_k_s_;/ s/f_s = std::copysign(limit, f_s);/f_s = std::copysign(peak, f_s);/|$law_tests|law: a bond broken in shear keeps its peak force (no drop to the residual)"
  "L4|$law|s/const double f_n = u_n > 0.0 ? p_.k_c \* u_n : 0.0;/const double f_n = u_n > 0.0 ? p_.k_t * u_n : 0.0;/|$law_tests|law: a contact without bond is pressed with k_t instead of k_c"
  "L5|$law|s/f_s = std::copysign(limit, f_s);  \/\/ Coulomb slip/f_s = std::copysign(2.0 * limit, f_s);  \/\/ Coulomb slip/|$law_tests|law: a sliding contact without bond carries twice its Coulomb limit (extended law)"
  "L6|$law|s/+ 0.5 \* p_.k_s \* s.u_s \* s.u_s;/+ p_.k_s * s.u_s * s.u_s;/|$law_tests|law: the shear spring's elastic energy doubled"
  "E1|$envelope_h|s/return std::fmax(p.R_s0 \* std::pow(1.0 + p.m \* f_n \/ p.R_tb, p.n), p.mu \* f_n);/return p.R_s0 * std::pow(1.0 + p.m * f_n \/ p.R_tb, p.n);/|$envelope_tests|envelope: no friction cap on the peak strength (Eq. 1 power law alone)"
  "E2|$envelope_h|/peak_shear_strength(const BondParameters/,/^}/ s/if (f_n <= -p.R_tb) return 0.0;/if (f_n < -p.R_tb) return 0.0;/|$envelope_tests|envelope: at F_n = -R_tb exactly the bond still has R_s0"
  "E3|$envelope|s/const double lower = p.R_tb > 0.0 ? -1.25 \* p.R_tb : -0.05 \* upper;/const double lower = p.R_tb > 0.0 ? -1.0 * p.R_tb : -0.05 * upper;/|$envelope_tests|envelope: the sampled envelope starts at -R_tb instead of -1.25 R_tb"
  "E4|$envelope|s/forces.push_back(std::nextafter(edge, 2.0 \* upper));/forces.push_back(edge);/|$envelope_tests|envelope: no second point just past each jump"
  "S1|$servo|s/const double error = walls.stress(wall, thickness) - target;/const double error = target - walls.stress(wall, thickness);/|$servo_tests|servo: the stress error's sign flipped"
  "S2|$servo|s/const double gain = alpha \* area \/ (k_sum \* dt + walls.damping\[wall\]);/const double gain = alpha * area \/ (k_sum * dt);/|$servo_tests|servo: the gain ignores the wall dashpots"
  "S3|$servo|s/stored = std::clamp(stored + integral \* gain \* error, -v_max, v_max);/stored = stored + integral * gain * error;/|$servo_tests|servo: the integral part is not capped"
  "S4|$servo|s/const double k_sum = k_wall \* std::max(walls.contacts\[wall\], 1);/const double k_sum = k_wall * std::max(walls.contacts[wall], 4);/|$servo_tests|servo: a wall touching few discs moves as if four held it"
  "S5|$biaxial|s/lateral.v_max = std::max(servo.v_max, 2.0 \* info.strain_rate \* (info.W0 + info.H0));/lateral.v_max = servo.v_max;/|$servo_tests|servo: the lateral walls' speed cap is not raised while shearing"
  "F1|$fit|s/return power > friction ? power : friction;/return power;/|$fit_tests|envelope fit: Eq. 1 without the friction cap"
  "F2|$fit|s/best.residual_variance = count > free_count ? ss \/ (count - free_count) : 1.0;/best.residual_variance = count > free_count ? ss \/ count : 1.0;/|$fit_tests|envelope fit: residual variance without the degrees of freedom"
  "F3|$fit|s/const double threshold = best.ssr \* (1.0 + t \* t \/ static_cast<double>(dof));/const double threshold = best.ssr * (1.0 + t \/ static_cast<double>(dof));/|$fit_tests|envelope fit: the profile interval's threshold uses t, not t²"
  "F4|$fit|s/std::sqrt(ss \/ static_cast<double>(count - 1) \/ sxx)/std::sqrt(ss \/ static_cast<double>(count) \/ sxx)/|$fit_tests|envelope fit: the friction's standard error with n, not n - 1"
  "F5|$fit|s/n_starts{options.initial\[2\], 0.6, 0.1};/n_starts{options.initial[2], options.initial[2], options.initial[2]};/|$fit_tests|envelope fit: one start for n instead of three"
  "C1|$config|s/number << std::setprecision(17) << value;/number << std::setprecision(6) << value;/|$config_tests|config writer: reals written with 6 digits"
  "C2|$config|/const auto dot = name.find('.');/a\\    if (name == \"dem.skin\") continue;|$config_tests|config writer: the key dem.skin is not written"
  "C3|$config|s/REAL(\"sample.d_max\", d_max, Dimension::length),/REAL(\"sample.d_max\", d_min, Dimension::length),/|$config_tests|config: the key sample.d_max is bound to the field d_min"
  "C4|$config|s/out << static_cast<std::int64_t>(value);/out << static_cast<std::int32_t>(value);/|$config_tests|config writer: integers written as 32-bit"
  "W1|$results|s/item(\"xyz\", n, 3, \"Float\", 8)/item(\"xyz\", n, 2, \"Float\", 8)/|$output_tests|results.xdmf: the geometry declared with 2 columns"
  "W2|$state|s/h5::write(g, \"wall_damping\", wall_damping);/\/\/ (wall damping not written)/|$output_tests|state writer: the walls' dashpot coefficients not written"
  "W3|$checkpoint|s/ps.interval.start_width = h5::read_double(root, \"interval_start_width\");/ps.interval.start_width = h5::read_double(root, \"interval_start_height\");/|$output_tests|checkpoint reader: the record interval's start width read from its start height"
)

files=()
for m in "${mutations[@]}"; do
  IFS='|' read -r _ file _ _ _ <<<"$m"
  [[ " ${files[*]} " == *" $file "* ]] || files+=("$file")
done
git rev-parse --is-inside-work-tree >/dev/null
if ! git diff --quiet -- "${files[@]}" || ! git diff --cached --quiet -- "${files[@]}"; then
  echo "mutation_check: ${files[*]} must have no uncommitted changes (restoring them would lose them)" >&2
  exit 2
fi
restore() { git checkout -- "${files[@]}"; }
trap restore EXIT
trap 'exit 130' INT TERM HUP

step() { "${wrapper[@]}" "$@"; }

# Runs test program $1; prints the names of the tests that failed (or "$1 (timed out)").
failures() {
  local program path log status
  program=$1
  path=$(find "$build/tests" -name "$program" -type f -perm -u+x | head -1)
  if [[ -z "$path" ]]; then
    echo "$program (not built)"
    return
  fi
  log=$(mktemp)
  status=0
  (cd "$(dirname "$path")" && step timeout "$limit" "./$program" --gtest_color=no >"$log" 2>&1) || status=$?
  if ((status == 124)); then
    echo "$program (timed out after $limit s)"
  elif ((status != 0)); then
    local failed
    failed=$(sed -n 's/^\[  FAILED  \] \([^ ,]*\).*/\1/p' "$log" | grep -v '^[0-9]*$' | sort -u || true)
    if [[ -n "$failed" ]]; then echo "$failed"; else echo "$program (exit $status)"; fi
  fi
  rm -f "$log"
}

selected=("$@")
wanted() { ((${#selected[@]} == 0)) || [[ " ${selected[*]} " == *" $1 "* ]]; }

all_tests=()
for m in "${mutations[@]}"; do
  IFS='|' read -r id _ _ tests _ <<<"$m"
  wanted "$id" || continue
  for t in $tests; do [[ " ${all_tests[*]} " == *" $t "* ]] || all_tests+=("$t"); done
done

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
step cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DBONDLAB_BUILD_TESTS=ON -DBONDLAB_BUILD_BENCHMARKS=OFF \
  "${launcher[@]}" >/dev/null
echo "mutation_check: baseline (no mutation): ${all_tests[*]}"
step cmake --build "$build" --parallel "$jobs" --target "${all_tests[@]}" >/dev/null
baseline=""
for t in "${all_tests[@]}"; do baseline+=$(failures "$t")$'\n'; done
baseline=$(grep -v '^$' <<<"$baseline" || true)
if [[ -n "$baseline" ]]; then
  echo "mutation_check: failing without any mutation (left out of the results below):"
  sed 's/^/  /' <<<"$baseline"
fi

report="$build/mutation_report.txt"
: >"$report"
unnoticed=0
for m in "${mutations[@]}"; do
  IFS='|' read -r id file script tests what <<<"$m"
  wanted "$id" || continue
  sed -i -e "$script" "$file"
  changed=$(git diff --numstat -- "$file" | awk '{print $1 " " $2}')
  if [[ "$changed" != "1 1" && "$changed" != "1 0" ]]; then  # one line changed, or one inserted
    restore
    echo "mutation_check: $id did not change exactly one line of $file (the source moved on?)" >&2
    exit 1
  fi
  line="$id $what ($file)"
  # shellcheck disable=SC2086  # $tests is a list of targets
  if ! step cmake --build "$build" --parallel "$jobs" --target $tests >/dev/null 2>&1; then
    result="noticed by the compiler (the build fails)"
  else
    found=""
    for t in $tests; do found+=$(failures "$t")$'\n'; done
    found=$(grep -v '^$' <<<"$found" | sort -u || true)
    if [[ -n "$baseline" && -n "$found" ]]; then found=$(grep -vxF -f <(printf '%s\n' "$baseline") <<<"$found" || true); fi
    if [[ -z "$found" ]]; then
      result="NOT NOTICED by $tests"
      ((++unnoticed))
    else
      result="noticed by $(wc -l <<<"$found") test(s): $(paste -sd' ' <<<"$found")"
    fi
  fi
  restore
  echo "$line: $result" | tee -a "$report"
done
echo "mutation_check: $unnoticed mutation(s) not noticed; results in $report"
