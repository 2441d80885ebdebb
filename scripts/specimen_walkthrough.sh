#!/usr/bin/env bash
# The walkthrough of docs/specimen.md: measured-like triaxial curves from a hidden specimen (its own
# sample seed, hidden R_tb and mu), then `calibrate --triaxial` with R_tb and mu free, and the
# hidden values beside the fitted ones and their 95 % intervals.
#   scripts/specimen_walkthrough.sh [OUT] [DISCS] [STRAIN] [GENERATIONS] [JOBS]
#   (defaults: out/specimen_walkthrough 300 0.03 4 2, as in docs/specimen.md; the issue's benchmark is 800 discs to 0.10)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/specimen_walkthrough}
discs=${2:-300}
strain=${3:-0.03}
generations=${4:-4}
jobs=${5:-2}
mkdir -p "$out"
specimen_campaign "$out/specimens.toml" "$discs" "$strain"
grep -m1 'model name' /proc/cpuinfo
start=$(date +%s)
specimen_hidden_curves "$bondlab" "$out/specimens.toml" "$out/measured.csv" "$jobs"
"$bondlab" calibrate --triaxial "$out/measured.csv" --campaign "$out/specimens.toml" \
  --free rtb=0.4kN:2.5kN --free contact.mu=0.2:0.8 --generations "$generations" --seed 1 \
  --jobs "$jobs" --no-progress --out "$out/fit"
echo "hidden: rtb 800 N, contact.mu 0.32 (in $out/measured.csv.truth.json)"
echo "wall time $(( $(date +%s) - start )) s"
