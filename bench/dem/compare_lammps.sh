#!/usr/bin/env bash
# bondlab vs LAMMPS on the same 2D problem (bench/dem/lammps_biax2d.in: 5,040 discs, k_n 1.5e8 N/m,
# k_s 1.0e8 N/m, mu 0.5, d 6-9 mm, dt 5e-6 s, skin 1.5 mm, walls): both on one thread, both timed
# in phase C (the top wall compressing the dense bed), best of REPEAT runs each, run alternately so
# that both see the same machine load. Prints particle-steps per second and the ratio, by wall time
# and by CPU time (LAMMPS: loop time × its "% CPU use"; bondlab: the process's CPU time), which a
# machine loaded by other work distorts less, and the CPU model and load average.
#
#   bench/dem/compare_lammps.sh [BUILD_DIR]     (default: build)
#   STEPS_A=30000 STEPS_B=40000 STEPS_C=40000 REPEAT=2   the script's own step counts by default
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-$here/../../build}"
bench="$build/bench/dem/dem_bench"
steps_a="${STEPS_A:-30000}" steps_b="${STEPS_B:-40000}" steps_c="${STEPS_C:-40000}" repeat="${REPEAT:-2}"
[[ -x "$bench" ]] || { echo "compare_lammps: $bench not built (cmake --build $build --target dem_bench)" >&2; exit 1; }

lmp=""
for candidate in lmp lmp_serial lmp_stable; do
  if command -v "$candidate" >/dev/null 2>&1; then lmp="$candidate"; break; fi
done
if [[ -z "$lmp" ]]; then
  echo "compare_lammps: installing the Debian package lammps" >&2
  sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq lammps >/dev/null
  for candidate in lmp lmp_serial lmp_stable; do
    if command -v "$candidate" >/dev/null 2>&1; then lmp="$candidate"; break; fi
  done
fi
[[ -n "$lmp" ]] || { echo "compare_lammps: no LAMMPS binary (lmp, lmp_serial, lmp_stable)" >&2; exit 1; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
best_lmp="" best_bl="" best_lmp_cpu="" best_bl_cpu=""
echo "cpu_model $(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
echo "load_average at start $(cut -d' ' -f1-3 /proc/loadavg)"
smaller() { [[ -z "$2" ]] || awk -v a="$1" -v b="$2" 'BEGIN {exit !(a < b)}'; }
for ((r = 1; r <= repeat; ++r)); do
  (cd "$work" && "$lmp" -in "$here/lammps_biax2d.in" -var stepsA "$steps_a" -var stepsB "$steps_b" \
     -var stepsC "$steps_c" -log none -screen "$work/lammps.out" </dev/null)
  # The last "Loop time of T on P procs for S steps with N atoms" is phase C.
  read -r t_lmp s_lmp n_lmp < <(grep "^Loop time of" "$work/lammps.out" | tail -1 | awk '{print $4, $9, $12}')
  pct_lmp=$(grep "% CPU use" "$work/lammps.out" | tail -1 | sed 's/%.*//')
  c_lmp=$(awk -v t="$t_lmp" -v p="$pct_lmp" 'BEGIN {printf "%.4f", t * p / 100}')
  "$bench" --steps-a "$steps_a" --steps-b "$steps_b" --steps-c "$steps_c" --threads 1 >"$work/bondlab.out" 2>/dev/null
  t_bl=$(awk '/^bondlab_1thread_seconds/ {print $2}' "$work/bondlab.out")
  c_bl=$(awk '/^bondlab_1thread_cpu_seconds/ {print $2}' "$work/bondlab.out")
  n_bl=$(awk '/lammps_biax2d problem/ {print $4}' "$work/bondlab.out")
  echo "run $r: LAMMPS $t_lmp s (CPU $c_lmp s) for $s_lmp steps x $n_lmp atoms; bondlab $t_bl s (CPU $c_bl s) for $steps_c steps x $n_bl discs"
  if smaller "$t_lmp" "$best_lmp"; then best_lmp=$t_lmp; fi
  if smaller "$t_bl" "$best_bl"; then best_bl=$t_bl; fi
  if smaller "$c_lmp" "$best_lmp_cpu"; then best_lmp_cpu=$c_lmp; fi
  if smaller "$c_bl" "$best_bl_cpu"; then best_bl_cpu=$c_bl; fi
done
echo "load_average at end $(cut -d' ' -f1-3 /proc/loadavg)"
grep -E "bytes_per_disc" "$work/bondlab.out" || true
awk -v tl="$best_lmp" -v sl="$s_lmp" -v nl="$n_lmp" -v tb="$best_bl" -v sb="$steps_c" -v nb="$n_bl" 'BEGIN {
  rl = nl * sl / tl; rb = nb * sb / tb;
  printf "LAMMPS  (%s, 1 thread): %.4g particle-steps/s\n", "'"$lmp"'", rl;
  printf "bondlab (dem_bench, 1 thread): %.4g particle-steps/s\n", rb;
  printf "ratio bondlab / LAMMPS: %.2f\n", rb / rl }'
awk -v tl="$best_lmp_cpu" -v sl="$s_lmp" -v nl="$n_lmp" -v tb="$best_bl_cpu" -v sb="$steps_c" -v nb="$n_bl" 'BEGIN {
  rl = nl * sl / tl; rb = nb * sb / tb;
  printf "by CPU time: LAMMPS %.4g, bondlab %.4g particle-steps per CPU second; ratio %.2f\n", rl, rb, rb / rl }'
