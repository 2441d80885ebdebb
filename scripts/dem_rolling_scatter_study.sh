#!/usr/bin/env bash
# The paper campaign with the two effects the paper names as missing (docs/dem.md, "Rolling
# resistance and strength scatter in the paper campaign"): rolling friction at contacts without bond
# (mu_r in {0, 0.05, 0.1}, Jiang, Yu & Harris 2005) and bond-strength scatter (lognormal CV in
# {0, 0.3}, paper Section 3.2), on replicate samples; c, phi and the maximum dilation as mean +- sd
# over the samples, and figures.
#
#   scripts/dem_rolling_scatter_study.sh [OUT] [N_DISCS] [MAX_AXIAL_STRAIN] [SEEDS]
#   defaults: out/rolling_scatter_study 800 0.10 "1, 2, 3"
#
# Environment: BONDLAB (the program, default build/bondlab), JOBS (default: nproc),
# K_R (rolling stiffness of rolling_friction, default 540 N*m/rad ~ 0.25 k_n r^2 at d50).
# Rerunning into the same OUT resumes the campaigns (finished runs are kept).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/rolling_scatter_study}
n_discs=${2:-800}
strain=${3:-0.10}
seeds=${4:-1, 2, 3}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}
k_r=${K_R:-540.0}
mkdir -p "$out"
config=$(realpath data/dem/paper.toml)

# One campaign per effect, each with the paper's sigma3 axis and its own R_tb axis; mu_r = 0 and
# CV = 0 are the base law's physics (an effect at its zero value is the base law bit for bit), so
# the scatter campaign runs CV = 0.3 only and is compared with the rolling campaign's mu_r = 0.
write_campaign() {  # name, effects table, R_tb values, axis key, axis values
  cat >"$out/$1.toml" <<EOF
format = "bondlab-campaign/1"
name = "$1"
[sample]
config = "$config"
set = ["sample.n_discs=$n_discs", "preparation.fixed_rotation=0", "preparation.void_ratio_tolerance=0"]  # the free-disc samples of docs/dem.md
seeds = [$seeds]
[run]
set = ["biaxial.max_axial_strain=$strain"]
effects = { $2 }
[analysis]
residual_strain_window = 0.02
[[axis]]
key = "sigma3"
values = ["50kPa", "100kPa", "200kPa"]
[[axis]]
key = "rtb"
values = [$3]
[[axis]]
key = "$4"
values = [$5]
EOF
}
write_campaign rolling "rolling_friction = { k_r = $k_r, mu_r = 0.0 }" '"0kN", "1kN"' \
  effects.rolling_friction.mu_r "0.0, 0.05, 0.1"
write_campaign scatter 'strength_scatter = { distribution = "lognormal", cv = 0.0, seed = 1 }' '"1kN"' \
  effects.strength_scatter.cv "0.3"  # CV = 0 is the rolling campaign's mu_r = 0 (the same runs)

for name in rolling scatter; do
  start=$(date +%s)
  "$bondlab" campaign --config "$out/$name.toml" --out "$out/$name" --jobs "$jobs" --no-progress \
    >"$out/$name.log" 2>&1 || { tail -20 "$out/$name.log" >&2; exit 1; }
  echo "campaign $name: $(($(date +%s) - start)) s wall ($(grep -c . "$out/$name/campaign.csv") lines in campaign.csv)"
done

python3 - "$out" <<'PY'
import csv, json, math, os, statistics, sys
out = sys.argv[1]

def mean_sd(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    if not values:
        return float("nan"), float("nan"), 0
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else float("nan")), len(values)

def fmt(m, s, scale=1.0, digits=2):
    return f"{m * scale:.{digits}f} ± {s * scale:.{digits}f}"

rows = []
for name, key in (("rolling", "effects.rolling_friction.mu_r"), ("scatter", "effects.strength_scatter.cv")):
    with open(f"{out}/{name}/campaign.csv") as f:
        runs = list(csv.DictReader(f))
    with open(f"{out}/{name}/envelopes.csv") as f:
        envelopes = [e for e in csv.DictReader(f) if e["strength"] == "peak"]
    for rtb in sorted({float(r["rtb_N"]) for r in runs}):
        for value in sorted({float(r[key]) for r in runs}):
            mine = [r for r in runs if float(r["rtb_N"]) == rtb and float(r[key]) == value]
            dil = {}
            for r in mine:
                summary = json.load(open(f"{out}/{name}/runs/{r['name']}/summary.json"))
                dil.setdefault(float(r["sigma3_Pa"]), []).append(summary["max_dilation"])
            env = [e for e in envelopes if float(e["rtb_N"]) == rtb and float(e[key]) == value]
            c = mean_sd([float(e["c_Pa"]) for e in env])
            phi = mean_sd([float(e["phi_deg"]) for e in env])
            rows.append({"campaign": name, "rtb_kN": rtb / 1e3, "parameter": key.split(".")[-1], "value": value,
                         "c_kPa": c[0] / 1e3, "c_sd_kPa": c[1] / 1e3, "phi_deg": phi[0], "phi_sd_deg": phi[1],
                         "samples": c[2],
                         "max_dilation": {s: mean_sd(v)[:2] for s, v in sorted(dil.items())}})

# CV = 0: the rolling campaign's mu_r = 0 runs (the same physics, bit for bit).
scattered = {r["rtb_kN"] for r in rows if r["campaign"] == "scatter"}
for r in [r for r in rows if r["campaign"] == "rolling" and r["value"] == 0.0 and r["rtb_kN"] in scattered]:
    rows.append(dict(r, campaign="scatter", parameter="cv"))
rows.sort(key=lambda r: (r["campaign"] != "rolling", r["rtb_kN"], r["value"]))
print("\n| effect | R_tb | c [kPa] | φ [°] | max dilation σ3 = 50 / 100 / 200 kPa [%] | samples |")
print("|---|---|---|---|---|---|")
for r in rows:
    dil = " / ".join(fmt(m, s, 100.0) for m, s in r["max_dilation"].values())
    print(f"| {r['parameter']} = {r['value']:g} | {r['rtb_kN']:g} kN | {fmt(r['c_kPa'], r['c_sd_kPa'])} | "
          f"{fmt(r['phi_deg'], r['phi_sd_deg'])} | {dil} | {r['samples']} |")
with open(f"{out}/study.json", "w") as f:
    json.dump(rows, f, indent=1, default=str)
with open(f"{out}/study.dat", "w") as f:  # for the figure: one block per (campaign, R_tb)
    for name in ("rolling", "scatter"):
        for rtb in sorted({r["rtb_kN"] for r in rows if r["campaign"] == name}):
            f.write(f"# {name} rtb {rtb:g} kN\n")
            for r in rows:
                if r["campaign"] == name and r["rtb_kN"] == rtb:
                    d = r["max_dilation"].get(100000.0, (float("nan"), float("nan")))
                    f.write(f"{r['value']:g} {r['c_kPa']:.6g} {r['c_sd_kPa']:.6g} {r['phi_deg']:.6g} "
                            f"{r['phi_sd_deg']:.6g} {100 * d[0]:.6g} {100 * d[1]:.6g}\n")
            f.write("\n\n")
print(f"\nwrote {out}/study.json, {out}/study.dat")
PY

if command -v gnuplot >/dev/null; then
  gnuplot <<EOF
set terminal pngcairo size 1500,480 noenhanced
set output "$out/rolling_scatter_study.png"
set multiplot layout 1,3 title "paper campaign with rolling friction ($n_discs discs, mean +- sd over the samples)"
set grid
set key top left
set xlabel "mu_r"
set xrange [-0.01:0.11]
set ylabel "peak phi [deg]"
plot for [b=0:1] "$out/study.dat" index b using 1:4:5 with yerrorlines lw 2 title sprintf("R_tb %d kN", b)
set ylabel "peak c [kPa]"
plot for [b=0:1] "$out/study.dat" index b using 1:2:3 with yerrorlines lw 2 title sprintf("R_tb %d kN", b)
set ylabel "max dilation at sigma3 = 100 kPa [%]"
plot for [b=0:1] "$out/study.dat" index b using 1:6:7 with yerrorlines lw 2 title sprintf("R_tb %d kN", b)
unset multiplot
EOF
  echo "wrote $out/rolling_scatter_study.png"
fi
