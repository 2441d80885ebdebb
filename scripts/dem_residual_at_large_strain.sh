#!/usr/bin/env bash
# The paper's finding T4 (the bonded residual strength equals the unbonded peak strength) tested at
# a larger axial strain (docs/dem.md, "The paper's findings on replicate specimens"): R_tb = 0 and
# 2 kN at sigma3 = 50 and 100 kPa, to 25 % axial strain, on the replicate samples of
# data/dem/paper_replicates.toml; the bonded residual (mean q over the last 2 %) against the
# unbonded peak and the unbonded residual, and the fraction of bonds broken, as mean +- sd.
#
#   scripts/dem_residual_at_large_strain.sh [OUT] [MAX_AXIAL_STRAIN] [SEEDS]
#   defaults: out/residual_at_large_strain 0.25 "1, 2, 3"
#
# Environment: BONDLAB (default build/bondlab), JOBS (default: nproc). Rerunning resumes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/residual_at_large_strain}
strain=${2:-0.25}
seeds=${3:-1, 2, 3}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
mkdir -p "$out"
cat >"$out/campaign.toml" <<EOF2
format = "bondlab-campaign/1"
name = "residual-at-large-strain"
[sample]
config = "$(realpath data/dem/paper.toml)"
seeds = [$seeds]
[run]
set = ["biaxial.max_axial_strain=$strain"]
[analysis]
residual_strain_window = 0.02
[[axis]]
key = "sigma3"
values = ["50kPa", "100kPa"]
[[axis]]
key = "rtb"
values = ["0kN", "2kN"]
EOF2
study_campaign "$out/campaign.toml" "$out/campaign" "$out/campaign.log"
python3 - "$out" "$strain" <<'PY'
import csv, json, statistics, sys
out, strain = sys.argv[1], float(sys.argv[2])
rows = [r for r in csv.DictReader(open(f"{out}/campaign/campaign.csv"))]
bad = [r["name"] for r in rows if r["status"] != "done"]
if bad:
    sys.exit(f"runs that did not finish: {bad}")
def ms(v):
    return statistics.fmean(v), (statistics.stdev(v) if len(v) > 1 else float("nan"))
result = []
for s3 in sorted({float(r["sigma3_Pa"]) for r in rows}):
    by = lambda rtb: {int(r["seed"]): r for r in rows if float(r["sigma3_Pa"]) == s3 and float(r["rtb_N"]) == rtb}
    unbonded, bonded = by(0.0), by(2000.0)
    seeds = sorted(set(unbonded) & set(bonded))
    vs_peak = [100 * (float(bonded[s]["residual_q_Pa"]) / float(unbonded[s]["peak_q_Pa"]) - 1) for s in seeds]
    vs_res = [100 * (float(bonded[s]["residual_q_Pa"]) / float(unbonded[s]["residual_q_Pa"]) - 1) for s in seeds]
    broken = [100 * float(bonded[s]["bonds_broken_fraction"]) for s in seeds]
    x = {"sigma3_kPa": s3 / 1e3, "n": len(seeds),
         "bonded_residual_kPa": ms([float(bonded[s]["residual_q_Pa"]) / 1e3 for s in seeds]),
         "unbonded_peak_kPa": ms([float(unbonded[s]["peak_q_Pa"]) / 1e3 for s in seeds]),
         "unbonded_residual_kPa": ms([float(unbonded[s]["residual_q_Pa"]) / 1e3 for s in seeds]),
         "residual_vs_unbonded_peak_percent": ms(vs_peak),
         "residual_vs_unbonded_residual_percent": ms(vs_res),
         "bonds_broken_percent": ms(broken)}
    result.append(x)
    f = lambda m: f"{m[0]:.2f} ± {m[1]:.2f}"
    print(f"sigma3 {s3 / 1e3:g} kPa, to {strain:.0%} (n = {len(seeds)}): bonded (2 kN) residual {f(x['bonded_residual_kPa'])} kPa, "
          f"unbonded peak {f(x['unbonded_peak_kPa'])}, unbonded residual {f(x['unbonded_residual_kPa'])} kPa; "
          f"residual vs unbonded peak {f(x['residual_vs_unbonded_peak_percent'])} %, vs unbonded residual "
          f"{f(x['residual_vs_unbonded_residual_percent'])} %; bonds broken {f(x['bonds_broken_percent'])} %")
json.dump(result, open(f"{out}/study.json", "w"), indent=1)
PY
