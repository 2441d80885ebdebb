# Shared by the DEM study scripts (sourced, not run): the sample width for a disc count, a
# campaign run whose failed runs are part of the result, and the specimen scripts' campaign file
# and hidden specimen.

# The paper's 400 mm width scaled with sqrt(N / 5000): a sample of N discs with the paper's shape.
study_width() {
  python3 -c "print(f'{400 * ($1 / 5000) ** 0.5:.1f}mm')"
}

# study_campaign CONFIG OUT_DIR LOG: runs the campaign with $bondlab and $jobs and prints its wall
# time and the CPU model. Failed runs (exit 1 with a collected campaign.csv) are reported by the
# study, not the end of it; any other failure prints the log's tail and exits 1.
study_campaign() {
  local config=$1 dir=$2 log=$3 start rc=0
  start=$(date +%s)
  "$bondlab" campaign --config "$config" --out "$dir" --jobs "$jobs" --no-progress >"$log" 2>&1 || rc=$?
  if [[ $rc -ne 0 && ($rc -ne 1 || ! -f "$dir/campaign.csv") ]]; then
    tail -20 "$log" >&2
    exit 1
  fi
  echo "campaign $(basename "$dir"): $(($(date +%s) - start)) s wall; CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
}

# specimen_campaign FILE DISCS STRAIN: the campaign file of the specimen walkthrough and benchmarks
# (docs/specimen.md): DISCS discs of the paper's shape on the free-disc preparation the
# walkthrough's numbers were made with, replicate samples 1 and 2, R_tb 1 kN, to STRAIN.
specimen_campaign() {
  local file=$1 discs=$2 strain=$3
  cat >"$file" <<TOML
format = "bondlab-campaign/1"
[sample]
config = "$PWD/data/dem/paper.toml"
# The free-disc preparation the walkthrough's numbers in docs/specimen.md were made with.
set = ["sample.n_discs=$discs", "sample.width=$(python3 -c "print(round(0.4*($discs/5000)**0.5, 4))")", "preparation.layers=4",
       "preparation.fixed_rotation=0", "preparation.void_ratio_tolerance=0"]
seeds = [1, 2]
[run]
rtb = "1kN"
set = ["biaxial.max_axial_strain=$strain"]
TOML
}

# specimen_hidden_curves BONDLAB CAMPAIGN OUT JOBS [SYNTH ARGS...]: the measured-like curves of the
# specimen walkthrough and benchmarks' hidden specimen (its own sample seed 101, R_tb 0.8 kN,
# mu 0.32, 0.5 kPa noise on q, 60 points at sigma3 = 50, 100, 200 kPa), with what SYNTH ARGS add
# (a hidden effect), so that the scripts' curves compare.
specimen_hidden_curves() {
  local bondlab=$1 campaign=$2 out=$3 jobs=$4
  shift 4
  "$bondlab" synth --kind triaxial --campaign "$campaign" --sigma3 50kPa 100kPa 200kPa \
    --set rtb=0.8kN --set contact.mu=0.32 "$@" --seed 101 --points 60 --noise-q 0.5kPa --jobs "$jobs" \
    --out "$out"
}
