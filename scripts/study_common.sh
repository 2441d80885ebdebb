# Shared by the DEM study scripts (sourced, not run): the sample width for a disc count and a
# campaign run whose failed runs are part of the result.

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
