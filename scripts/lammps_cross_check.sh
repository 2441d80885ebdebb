#!/usr/bin/env bash
# Cross-code check (docs/dem.md, "Cross-code check against LAMMPS"): the same unbonded discs sheared
# by bondlab (servo-held walls, `bondlab biaxial`) and by LAMMPS (GRANULAR gran/hooke/history, a
# periodic cell under stress control, scripts/lammps/biaxial_periodic.in) at the same sigma3,
# friction, stiffnesses and strain rate; prints the mobilised friction angle
# phi = asin((sigma1 - sigma3)/(sigma1 + sigma3)) averaged over 10-15 % axial strain for both, and
# their difference. Installs the Debian packages lammps and python3-h5py when missing.
#
#   scripts/lammps_cross_check.sh [OUT] [N_DISCS] [SIGMA3_PA] [INERTIAL_NUMBER]
#   defaults: out/lammps_cross_check 5000 100000 1e-4
#
# Environment: BONDLAB (default build/bondlab), SEED (default 1), DT (LAMMPS time step, default
# bondlab's), GN (LAMMPS normal damping [1/s], default 2e4), MAX_STRAIN (default 0.15), MODULUS
# (the LAMMPS barostat's bulk modulus, default 1e6 Pa).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/study_common.sh
bondlab=${BONDLAB:-build/bondlab}
out=${1:-out/lammps_cross_check}
n_discs=${2:-5000}
sigma3=${3:-100000}
inertial=${4:-1e-4}
seed=${SEED:-1}
gn=${GN:-2e4}
strain=${MAX_STRAIN:-0.15}
mkdir -p "$out"
# Debian's Python (its python3-h5py), whatever python3 is first on PATH.
py=/usr/bin/python3
[[ -x $py ]] || py=python3

need=()
command -v lmp >/dev/null 2>&1 || need+=(lammps)
"$py" -c "import h5py" 2>/dev/null || need+=(python3-h5py)
if ((${#need[@]})); then
  echo "lammps_cross_check: installing ${need[*]}" >&2
  sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${need[@]}" >/dev/null
fi
echo "cpu_model $(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"

width=$(study_width "$n_discs")
sample="$out/sample.h5"
if [[ ! -f $sample ]]; then
  "$bondlab" prepare --config data/dem/paper.toml --set "sample.n_discs=$n_discs" --set "sample.width=$width" \
    --set "sample.seed=$seed" --out "$sample" >"$out/prepare.log" 2>&1
fi
start=$(date +%s)
if [[ ! -f "$out/bondlab/series.csv" ]]; then
  "$bondlab" biaxial --sample "$sample" --sigma3 "${sigma3}Pa" --rtb 0kN --out "$out/bondlab" --no-plots \
    --no-progress --set "biaxial.inertial_number=$inertial" --set "biaxial.max_axial_strain=$strain" \
    >"$out/bondlab.log" 2>&1
fi
echo "bondlab: $(($(date +%s) - start)) s wall"

# The LAMMPS data file: the sample's discs in its box, and the test's constants from bondlab's run.
read -r kn ks mu rho rate dt < <("$py" - "$sample" "$out" "$sigma3" "$inertial" <<'PY'
import json, sys, h5py, tomllib
sample, out, sigma3, inertial = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
f = h5py.File(sample, "r")
config = tomllib.loads(f.attrs["config"].decode())
x, y, r = (f["state/" + k][:] for k in ("x", "y", "r"))
walls = f["state/wall_position"][:]  # left, right, bottom, top
with open(f"{out}/discs.data", "w") as d:
    d.write(f"discs of {sample}\n\n{len(x)} atoms\n1 atom types\n\n")
    d.write(f"{walls[0]:.10g} {walls[1]:.10g} xlo xhi\n{walls[2]:.10g} {walls[3]:.10g} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
    d.write("Atoms # sphere\n\n")
    for k in range(len(x)):
        d.write(f"{k + 1} 1 {2 * r[k]:.10g} 1.0 {x[k]:.10g} {y[k]:.10g} 0.0\n")
c = config["contact"]
rho = config["sample"]["density"]
summary = json.load(open(f"{out}/bondlab/summary.json"))  # bondlab's strain rate and time step
print(c["k_n"], c["k_s"], c["mu"], rho, summary["strain_rate_per_s"], summary["time_step_s"])
PY
)
dt=${DT:-$dt}
start=$(date +%s)
if [[ ! -f "$out/lammps.txt" ]]; then
  (cd "$out" && lmp -in "$OLDPWD/scripts/lammps/biaxial_periodic.in" -log lammps.log -screen none \
    -var data discs.data -var rho "$rho" -var kn "$kn" -var ks "$ks" -var mu "$mu" -var gn "$gn" \
    -var sigma3 "$sigma3" -var rate "$rate" -var dt "$dt" -var strain "$strain" \
    -var modulus "${MODULUS:-1e6}" -var steps_consolidate 100000 -var every 2000 -var out lammps.txt.partial \
    </dev/null)
  mv "$out/lammps.txt.partial" "$out/lammps.txt"
fi
echo "LAMMPS: $(($(date +%s) - start)) s wall (dt $dt s, rate $rate 1/s, $(grep -m1 '^LAMMPS' "$out/lammps.log" || true))"

"$py" - "$out" "$sigma3" <<'PY'
import csv, json, math, statistics, sys
out, sigma3 = sys.argv[1], float(sys.argv[2])
def phi(s1, s3):
    return math.degrees(math.asin((s1 - s3) / (s1 + s3)))
window = (0.10, 0.15)
bl = [(float(r["axial_strain"]), float(r["sigma1_Pa"]), float(r["sigma3_Pa"]))
      for r in csv.DictReader(open(f"{out}/bondlab/series.csv"))]
lm = []
for line in open(f"{out}/lammps.txt"):
    if not line.strip() or not line.split()[0].isdigit():
        continue  # the title line
    step, eps, sxx, syy, lx, ly = map(float, line.split())
    lm.append((eps, syy, sxx))
def mobilised(rows):
    inside = [phi(s1, s3) for e, s1, s3 in rows if window[0] <= e <= window[1]]
    return statistics.fmean(inside), statistics.stdev(inside), len(inside)
b, l = mobilised(bl), mobilised(lm)
lateral = statistics.fmean(s3 for e, s1, s3 in lm if window[0] <= e <= window[1])
result = {"sigma3_Pa": sigma3, "window": window,
          "bondlab_phi_deg": {"mean": b[0], "sd": b[1], "n": b[2]},
          "lammps_phi_deg": {"mean": l[0], "sd": l[1], "n": l[2]},
          "lammps_mean_lateral_stress_Pa": lateral,
          "difference_deg": b[0] - l[0]}
json.dump(result, open(f"{out}/cross_check.json", "w"), indent=1)
print(f"mobilised friction angle over {window[0]:.0%}-{window[1]:.0%} axial strain at sigma3 {sigma3 / 1e3:g} kPa:")
print(f"  bondlab (walls)        {b[0]:.2f} ± {b[1]:.2f} deg ({b[2]} rows)")
print(f"  LAMMPS (periodic cell) {l[0]:.2f} ± {l[1]:.2f} deg ({l[2]} rows; sigma_xx held at {lateral / 1e3:.2f} kPa)")
print(f"  difference {b[0] - l[0]:+.2f} deg (within 1.5 deg: {abs(b[0] - l[0]) <= 1.5})")
PY
