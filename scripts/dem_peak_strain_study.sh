#!/usr/bin/env bash
# Why the bonded peak comes at a fraction of a percent of axial strain and the paper's (Fig. 14) at
# a few percent (docs/dem.md, "The peak strain"): the candidate causes each tested once on the
# paper's sample and test (R_tb = 1 kN, sigma3 = 100 kPa): the sample's density (the dense e ~ 0.257
# sample of free discs against the paper's e = 0.28), the contact stiffness against sigma3 (k_n and
# k_s / 10), the local damping (alpha 0.35 against 0.7) and the servo (a gain of 0.1 against 0.5).
#
#   scripts/dem_peak_strain_study.sh [OUT] [N_DISCS] [MAX_AXIAL_STRAIN] [SEED]
#   defaults: out/peak_strain_study 5000 0.15 1
#
# Besides the peak (the campaign's peak q and its strain), the strain where q first reaches 95 % of
# its peak: on a curve that rises to a plateau the highest point can lie anywhere on the plateau.
#
# Environment: BONDLAB (default build/bondlab), JOBS (default: nproc). Rerunning resumes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/peak_strain_study}
n_discs=${2:-5000}
strain=${3:-0.15}
seed=${4:-1}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
mkdir -p "$out"
config=$(realpath data/dem/paper.toml)
width=$(study_width "$n_discs")

write_campaign() {  # name, extra sample settings, variant values
  cat >"$out/$1.toml" <<EOF2
format = "bondlab-campaign/1"
name = "$1"
[sample]
config = "$config"
set = ["sample.n_discs=$n_discs", "sample.width=$width"$2]
seeds = [$seed]
[run]
set = ["biaxial.max_axial_strain=$strain", "biaxial.sigma3=100kPa"]
rtb = "1kN"
[analysis]
residual_strain_window = 0.005
[[axis]]
name = "variant"
keys = ["dem.local_damping", "contact.k_n", "contact.k_s", "biaxial.servo_alpha"]
values = [$3]
EOF2
}
# Variant 0 of "paper" is the protocol itself; 1: damping halved, 2: contacts 10x softer, 3: servo.
write_campaign paper "" '[0.7, "1.5e8N/m", "1.0e8N/m", 0.5], [0.35, "1.5e8N/m", "1.0e8N/m", 0.5],
  [0.7, "1.5e7N/m", "1.0e7N/m", 0.5], [0.7, "1.5e8N/m", "1.0e8N/m", 0.1]'
write_campaign dense ', "preparation.fixed_rotation=0", "preparation.void_ratio_tolerance=0"' \
  '[0.7, "1.5e8N/m", "1.0e8N/m", 0.5]'

for name in paper dense; do study_campaign "$out/$name.toml" "$out/$name" "$out/$name.log"; done

python3 - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
labels = {("paper", 0): "the protocol (e = 0.28, alpha 0.7, k_n 1.5e8 N/m, servo 0.5)",
          ("paper", 1): "local damping alpha 0.35",
          ("paper", 2): "contacts 10x softer (k_n 1.5e7, k_s 1.0e7 N/m)",
          ("paper", 3): "servo gain 0.1",
          ("dense", 0): "dense sample (free discs in the 1D compression)"}
result = []
for name in ("paper", "dense"):
    for r in csv.DictReader(open(f"{out}/{name}/campaign.csv")):
        if r["status"] != "done":
            sys.exit(f"{r['name']} did not finish: {r['reason']}")
        series = list(csv.DictReader(open(f"{out}/{name}/runs/{r['name']}/series.csv")))
        peak = float(r["peak_q_Pa"])
        near = next(float(x["axial_strain"]) for x in series if float(x["q_Pa"]) >= 0.95 * peak)
        result.append({"case": labels[(name, int(r["variant"]))],
                       "axial_strain_at_95_percent_of_peak_percent": 100 * near,
                       "void_ratio_at_start_of_shearing": float(series[0]["void_ratio"]),
                       "peak_q_kPa": float(r["peak_q_Pa"]) / 1e3,
                       "axial_strain_at_peak_percent": 100 * float(r["axial_strain_at_peak"]),
                       "bonds_broken_fraction": float(r["bonds_broken_fraction"])})
print(f"{'case':<62}{'e0':>8}{'peak q kPa':>12}{'eps_a at peak %':>17}{'at 95 % %':>11}{'broken':>9}")
for x in result:
    print(f"{x['case']:<62}{x['void_ratio_at_start_of_shearing']:>8.4f}{x['peak_q_kPa']:>12.2f}"
          f"{x['axial_strain_at_peak_percent']:>17.3f}{x['axial_strain_at_95_percent_of_peak_percent']:>11.3f}"
          f"{x['bonds_broken_fraction']:>9.3f}")
json.dump(result, open(f"{out}/study.json", "w"), indent=1)
print(f"wrote {out}/study.json")
PY
