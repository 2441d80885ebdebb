#!/usr/bin/env bash
# The numerical convergence of the protocol on today's sample (docs/dem.md, "Local damping and the
# bonds' fracture energy"): the paper test's bonded peak and plateau with the protocol, with half
# the loading rate (inertial number) and with half the time step, on replicate samples; the change
# of each halving paired by sample, mean +- sd and standard error, against the 3 % tolerance.
#
#   scripts/dem_protocol_halvings.sh [OUT] [N_DISCS] [MAX_AXIAL_STRAIN] [SEEDS]
#   defaults: out/protocol_halvings 2000 0.03 "1, 2, 3, 4, 5"
#
# Environment: BONDLAB (default build/bondlab), JOBS (default: nproc), SIGMA3 (default 100kPa),
# RTB (default 1kN). Rerunning resumes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/protocol_halvings}
n_discs=${2:-2000}
strain=${3:-0.03}
seeds=${4:-1, 2, 3, 4, 5}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
sigma3=${SIGMA3:-100kPa}
rtb=${RTB:-1kN}
mkdir -p "$out"
width=$(study_width "$n_discs")
cat >"$out/halvings.toml" <<EOF2
format = "bondlab-campaign/1"
name = "protocol-halvings"
[sample]
config = "$(realpath data/dem/paper.toml)"
set = ["sample.n_discs=$n_discs", "sample.width=$width"]
seeds = [$seeds]
[run]
set = ["biaxial.max_axial_strain=$strain", "biaxial.sigma3=$sigma3"]
rtb = "$rtb"
[analysis]
residual_strain_window = 0.005
[[axis]]
name = "variant"
keys = ["biaxial.inertial_number", "dem.time_step_safety"]
values = [[5e-5, 0.2], [2.5e-5, 0.2], [5e-5, 0.1]]
EOF2
study_campaign "$out/halvings.toml" "$out/campaign" "$out/campaign.log"
python3 - "$out" <<'PY'
import csv, json, math, statistics, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(f"{out}/campaign/campaign.csv")))
for r in rows:
    if r["status"] != "done":
        print(f"failed: {r['name']}: {r['reason']}")
rows = [r for r in rows if r["status"] == "done"]
value = {}
for r in rows:
    series = list(csv.DictReader(open(f"{out}/campaign/runs/{r['name']}/series.csv")))
    plateau = statistics.fmean(float(x["q_Pa"]) for x in series if float(x["axial_strain"]) >= 0.01)
    value[(int(r["variant"]), int(r["seed"]))] = {"peak": float(r["peak_q_Pa"]), "plateau": plateau}
names = {1: "half the loading rate (I 2.5e-5)", 2: "half the time step (0.1 of critical)"}
result = []
for variant, label in names.items():
    for quantity in ("peak", "plateau"):
        seeds = sorted(s for (v, s) in value if v == variant and (0, s) in value)
        changes = [100 * (value[(variant, s)][quantity] / value[(0, s)][quantity] - 1) for s in seeds]
        m = statistics.fmean(changes)
        sd = statistics.stdev(changes) if len(changes) > 1 else float("nan")
        se = sd / math.sqrt(len(changes))
        within = abs(m) < 3.0
        beyond = abs(m) - 3.0 > 2 * se
        result.append({"variant": label, "quantity": quantity, "n": len(seeds), "mean_percent": m, "sd_percent": sd,
                       "standard_error_percent": se, "within_3_percent": within,
                       "beyond_3_percent_by_two_standard_errors": beyond})
        verdict = "within 3 %" if within else ("beyond 3 % by more than 2 se" if beyond else "beyond 3 %, within 2 se")
        print(f"{label}, {quantity} q: {m:+.2f} ± {sd:.2f} % (se {se:.2f}, n = {len(seeds)}): {verdict}")
json.dump(result, open(f"{out}/study.json", "w"), indent=1)
print(f"wrote {out}/study.json")
PY
