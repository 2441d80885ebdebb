#!/usr/bin/env bash
# The dissipation question (docs/dem.md, "Local damping and the bonds' fracture energy"): does a
# bond with a finite fracture energy make the bonded peak independent of the local damping? Bonds
# soften after their peak over 0, 1x and 3x the peak displacement (the tension_softening and
# shear_softening effects: opening R_tb/k_t in tension, slip R_s0/k_s in shear), each at local
# damping alpha = 0.7, 0.35 and 0.175, on replicate samples; the change of the peak q per halving
# of alpha, paired by sample, as mean +- sd.
#
#   scripts/dem_fracture_energy_study.sh [OUT] [N_DISCS] [MAX_AXIAL_STRAIN] [SEEDS]
#   defaults: out/fracture_energy_study 2000 0.03 "1, 2, 3, 4, 5"
#
# Environment: BONDLAB (the program, default build/bondlab), JOBS (default: nproc), SIGMA3
# (default 100kPa), RTB (default 1kN). Rerunning into the same OUT resumes the campaign.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/fracture_energy_study}
n_discs=${2:-2000}
strain=${3:-0.03}
seeds=${4:-1, 2, 3, 4, 5}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
sigma3=${SIGMA3:-100kPa}
rtb=${RTB:-1kN}
mkdir -p "$out"
config=$(realpath data/dem/paper.toml)

# The peak displacements of the Eq. 2 law with Table 1's stiffnesses: opening R_tb/k_t, slip at
# F_n = 0 R_s0/k_s with R_s0 = 1.66 R_tb (k_t = 1.5e8 N/m, k_s = 1.0e8 N/m).
read -r open1 slip1 open3 slip3 < <(python3 - "$rtb" <<'PY'
import sys
text = sys.argv[1]
scale = {"kN": 1e3, "N": 1.0}
unit = "kN" if text.endswith("kN") else "N"
R_tb = float(text[: -len(unit)]) * scale[unit]
opening, slip = R_tb / 1.5e8, 1.66 * R_tb / 1.0e8
print(f"{opening:.6g} {slip:.6g} {3 * opening:.6g} {3 * slip:.6g}")
PY
)
width=$(study_width "$n_discs")

cat >"$out/fracture_energy.toml" <<EOF2
format = "bondlab-campaign/1"
name = "fracture-energy"
[sample]
config = "$config"
set = ["sample.n_discs=$n_discs", "sample.width=$width"]
seeds = [$seeds]
[run]
set = ["biaxial.max_axial_strain=$strain", "biaxial.sigma3=$sigma3"]
rtb = "$rtb"
effects = { tension_softening = { delta_t = 0.0 }, shear_softening = { delta_soft = 0.0 } }
[analysis]
residual_strain_window = 0.005
[[axis]]
name = "softening"
keys = ["effects.tension_softening.delta_t", "effects.shear_softening.delta_soft"]
values = [[0.0, 0.0], [$open1, $slip1], [$open3, $slip3]]
[[axis]]
key = "dem.local_damping"
values = [0.7, 0.35, 0.175]
EOF2

study_campaign "$out/fracture_energy.toml" "$out/campaign" "$out/campaign.log"

python3 - "$out" <<'PY'
import csv, json, math, statistics, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(f"{out}/campaign/campaign.csv")))
# A run that failed (e.g. a consolidation that does not settle) is reported, and its sample is
# left out of the halvings it takes part in (they are paired by sample).
failed = [r for r in rows if r["status"] != "done"]
for r in failed:
    print(f"failed: {r['name']}: {r['reason']}")
rows = [r for r in rows if r["status"] == "done"]
# The peak (largest smoothed q) and, since a loose bonded sample rises to a plateau about which q
# fluctuates, the plateau: the mean q from 1 % axial strain to the end.
peak, strain_at_peak, plateau = {}, {}, {}
for r in rows:
    key = (int(r["softening"]), float(r["dem.local_damping"]), int(r["seed"]))
    peak[key] = float(r["peak_q_Pa"])
    strain_at_peak[key] = float(r["axial_strain_at_peak"])
    series = list(csv.DictReader(open(f"{out}/campaign/runs/{r['name']}/series.csv")))
    plateau[key] = statistics.fmean(float(x["q_Pa"]) for x in series if float(x["axial_strain"]) >= 0.01)
softenings = sorted({k[0] for k in peak})
alphas = sorted({k[1] for k in peak}, reverse=True)
seeds = sorted({k[2] for k in peak})

def mean_sd(values):
    if not values:
        return float("nan"), float("nan")
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else float("nan"))

labels = {0: "brittle (0x)", 1: "1x peak displacement", 2: "3x peak displacement"}
result = {"n_samples": len(seeds), "failed": [{"name": r["name"], "reason": r["reason"]} for r in failed],
          "peak": [], "plateau": []}
for name, value in (("peak", peak), ("plateau", plateau)):
    print(f"{name} q [kPa] and its change per halving of alpha, paired by sample (n = {len(seeds)}):")
    print(f"{'softening':<22}" + "".join(f"{'alpha ' + str(a):>18}" for a in alphas) +
          "".join(f"{'change ' + str(a) + '->' + str(b):>22}" for a, b in zip(alphas, alphas[1:])))
    for s in softenings:
        def have(a, *more):
            return [seed for seed in seeds if all((s, x, seed) in value for x in (a, *more))]
        cells = [mean_sd([value[(s, a, seed)] / 1e3 for seed in have(a)]) for a in alphas]
        pairs = [have(a, b) for a, b in zip(alphas, alphas[1:])]
        changes = [mean_sd([100 * (value[(s, b, seed)] / value[(s, a, seed)] - 1) for seed in both])
                   for (a, b), both in zip(zip(alphas, alphas[1:]), pairs)]
        strains = [mean_sd([100 * strain_at_peak[(s, a, seed)] for seed in have(a)]) for a in alphas]
        print(f"{labels.get(s, s):<22}" + "".join(f"{m:>11.2f} ± {d:<4.2f}" for m, d in cells) +
              "".join(f"{m:>+14.2f} ± {d:<4.2f} % (n {len(both)})" for (m, d), both in zip(changes, pairs)))
        se = [d / math.sqrt(len(both)) for (_, d), both in zip(changes, pairs)]
        result[name].append({"softening": labels.get(s, s), "alpha": alphas,
                             "q_kPa": [{"mean": m, "sd": d} for m, d in cells],
                             "axial_strain_at_peak_percent": [{"mean": m, "sd": d} for m, d in strains],
                             "change_per_halving_percent": [{"mean": m, "sd": d, "standard_error": e, "n": len(both)}
                                                            for (m, d), e, both in zip(changes, se, pairs)],
                             "damping_independent": all(abs(m) < 3.0 for m, _ in changes)})
json.dump(result, open(f"{out}/study.json", "w"), indent=1)
for name in ("peak", "plateau"):
    for r in result[name]:
        verdict = "within 3 % per halving" if r["damping_independent"] else "not within 3 % per halving"
        print(f"{name}, {r['softening']}: {verdict}")
print(f"wrote {out}/study.json")
PY
