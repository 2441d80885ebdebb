#!/usr/bin/env bash
# The specimen diagnosis's speed benchmark (docs/specimen.md, "Speed"): curves of a hidden specimen
# (its own sample seed 101, R_tb 800 N, mu 0.32 and bond rolling k_r 4000 N*m/rad, 0.5 kPa noise on
# q), three sigma3, 800 discs to 10 % axial strain, two replicate samples; then `diagnose --triaxial`
# with R_tb and mu free and three candidate effects (bond_rolling, strength_scatter,
# rolling_friction) at their default ranges; the base fit's default four generations, six
# candidates per generation in every fit and two CMA-ES generations after each candidate's
# generation 0 (the defaults, 7-8 candidates and three generations, take about 1.5 times as long).
#   scripts/specimen_diagnosis_benchmark.sh [OUT] [DISCS] [STRAIN] [JOBS] [POPULATION] [CANDIDATE_GENERATIONS]
#   (defaults: out/specimen_diagnosis_benchmark 800 0.10 2 6 2)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/specimen_diagnosis_benchmark}
discs=${2:-800}
strain=${3:-0.10}
jobs=${4:-2}
population=${5:-6}
candidate_generations=${6:-2}
mkdir -p "$out"
# The calibration benchmark's specimens (scripts/specimen_walkthrough.sh), so the two compare.
specimen_campaign "$out/specimens.toml" "$discs" "$strain"
grep -m1 'model name' /proc/cpuinfo
echo "cores: $(nproc)"
start=$(date +%s)
specimen_hidden_curves "$bondlab" "$out/specimens.toml" "$out/measured.csv" "$jobs" \
  --effect bond_rolling.k_r=4000
synth_end=$(date +%s)
"$bondlab" diagnose --triaxial "$out/measured.csv" --campaign "$out/specimens.toml" \
  --free rtb=0.4kN:2.5kN --free contact.mu=0.2:0.8 \
  --effects bond_rolling,strength_scatter,rolling_friction --seed 1 \
  --population "$population" --candidate-generations "$candidate_generations" \
  --jobs "$jobs" --no-progress --out "$out/diagnosis"
end=$(date +%s)
echo "hidden: rtb 800 N, contact.mu 0.32, bond_rolling k_r 4000 N*m/rad (in $out/measured.csv.truth.json)"
echo "wall time: synth $(( synth_end - start )) s, diagnosis $(( end - synth_end )) s, in all $(( end - start )) s"
