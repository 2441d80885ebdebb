#!/usr/bin/env bash
# What an effect does to a sample (docs/dem.md, "What an effect does to a sample"): calibrate the law on
# data/rod/paper_like_synthetic.csv with and without the effects that `bondlab diagnose` selects
# there, run the paper test (sigma3 = 100 kPa, R_tb = 1 kN) with each law as written, and print peak
# q, residual q, softening and dilation side by side; draw both q and eps_v curves in one figure.
#   scripts/dem_effects_in_sample.sh [SAMPLE] [OUT]     (defaults: out/paper_sample.h5, out/effects_demo)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bondlab=${BONDLAB:-build/bondlab}
sample=${1:-out/paper_sample.h5}
out=${2:-out/effects_demo}
data=data/rod/paper_like_synthetic.csv
mkdir -p "$out"
if [[ ! -f "$sample" ]]; then
  # The free-disc sample (e ~ 0.257) the numbers in docs/dem.md were made on.
  "$bondlab" prepare --config data/dem/paper.toml --set preparation.fixed_rotation=0 \
    --set preparation.void_ratio_tolerance=0 --out "$sample"
fi

"$bondlab" diagnose "$data" --json "$out/diagnose.json" --no-plots >"$out/diagnose.log"
effects=$(python3 -c "import json,sys; print(','.join(json.load(open(sys.argv[1]))['verdict']['missing_effects']))" \
  "$out/diagnose.json")
if [[ -z "$effects" ]]; then
  echo "diagnose selected no effect on $data: nothing to compare" >&2
  exit 1
fi
echo "effects selected by diagnose: $effects"
"$bondlab" calibrate "$data" --out "$out/law_base" --no-plots >"$out/calibrate_base.log"
"$bondlab" calibrate "$data" --effects "$effects" --out "$out/law_effects" --no-plots >"$out/calibrate_effects.log"
for law in base effects; do
  "$bondlab" biaxial --sample "$sample" --sigma3 100kPa --rtb 1kN --law "$out/law_$law/law.toml" \
    --out "$out/biaxial_$law" --no-progress >"$out/biaxial_$law.log"
done

python3 - "$out" "$effects" <<'PY'
import json, sys
out, effects = sys.argv[1], sys.argv[2]
rows = {}
for law in ("base", "effects"):
    rows[law] = json.load(open(f"{out}/biaxial_{law}/summary.json"))
print(f"\n| law (calibrated on paper_like_synthetic.csv) | peak q [kPa] | eps_a at peak | residual q [kPa] | "
      f"softening (peak - residual)/peak | max dilation | final eps_v | bonds broken |")
print("|---|---|---|---|---|---|---|---|")
for law, label in (("base", "base law"), ("effects", f"base law + {effects}")):
    r = rows[law]
    soft = (r["peak_q_Pa"] - r["residual_q_Pa"]) / r["peak_q_Pa"]
    print(f"| {label} | {r['peak_q_Pa'] / 1e3:.2f} | {100 * r['axial_strain_at_peak']:.2f} % | "
          f"{r['residual_q_Pa'] / 1e3:.2f} | {100 * soft:.1f} % | {100 * r['max_dilation']:.2f} % | "
          f"{100 * r['final_volumetric_strain']:.2f} % | {100 * r['bonds_broken_fraction']:.1f} % |")
PY

if command -v gnuplot >/dev/null; then
  gnuplot <<EOF
set terminal pngcairo size 1400,600 noenhanced
set output "$out/effects_in_sample.png"
set datafile separator ","
set multiplot layout 1,2 title "paper test, sigma3 = 100 kPa, R_tb = 1 kN: law calibrated on paper_like_synthetic.csv"
set grid
set autoscale xfix
set xlabel "axial strain [%]"
set ylabel "q = (sigma1 - sigma3)/2 [kPa]"
plot "$out/biaxial_base/series.csv" every ::1 using (\$3*100):(\$8/1000) with lines lw 2 title "base law", \
     "$out/biaxial_effects/series.csv" every ::1 using (\$3*100):(\$8/1000) with lines lw 2 title "base law + $effects"
set ylabel "volumetric strain [%] (dilation > 0)"
plot "$out/biaxial_base/series.csv" every ::1 using (\$3*100):(\$4*100) with lines lw 2 title "base law", \
     "$out/biaxial_effects/series.csv" every ::1 using (\$3*100):(\$4*100) with lines lw 2 title "base law + $effects"
unset multiplot
EOF
  echo "wrote $out/effects_in_sample.png"
fi
