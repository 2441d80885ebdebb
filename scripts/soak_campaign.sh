#!/usr/bin/env bash
# Soak test of resumable campaigns: a small campaign is started, killed at a random moment
# (SIGKILL and SIGTERM in turn) and started again into the same directory, over and over. Each
# time it completes, its campaign.csv (without wall_time_s), envelopes.csv, trends.json and every
# run's series.csv must equal those of an uninterrupted campaign, and a new round begins in a new
# directory. After KILLS kills the last round is let finish. Every exit must be one of the
# contract's: SIGTERM -> 3 (stopped, checkpoints written) or 0 (it came after the work was done),
# never 1 or 2, never death by the signal (except while the process is still being loaded, before
# any bondlab code runs: an empty log within 0.1 s, counted as phase "startup"); SIGKILL -> 137 (or 0). A SIGTERM'd attempt must leave no
# temporary, staging directory or lock of its own behind (those of the SIGKILL'd attempt before it are
# removed by the first attempt that writes into their directory again), and a completed round no
# temporary or staging directory of any attempt.
#   scripts/soak_campaign.sh [KILLS (100)] [WORK_DIR (out/soak)] [SEED (1)]
# Needs build/bondlab (scripts/setup.sh). docs/campaign.md, "Reliability", gives its figures.
set -euo pipefail
cd "$(dirname "$0")/.."
kills=${1:-100}
work=${2:-out/soak}
RANDOM=${3:-1}
bondlab=$(pwd)/build/bondlab
export OMP_NUM_THREADS=1

rm -rf "$work"
mkdir -p "$work"
cat >"$work/campaign.toml" <<EOF
format = "bondlab-campaign/1"
[sample]
config = "$(pwd)/data/dem/paper.toml"
set = ["sample.n_discs=200", "sample.width=0.08", "preparation.layers=2"]
seeds = [3]
[run]
set = ["biaxial.max_axial_strain=0.05", "biaxial.checkpoint_every=1000", "biaxial.snapshot_every=0.01"]
[analysis]
residual_strain_window = 0.01
[[axis]]
key = "sigma3"
values = ["50kPa", "100kPa"]
[[axis]]
key = "rtb"
values = ["0kN", "1kN"]
EOF
options=(--jobs 2 --no-progress)
campaign() { "$bondlab" campaign --config "$work/campaign.toml" --out "$1" "${options[@]}"; }

now() { date +%s.%N; }
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", b - a }'; }

soak_start=$(now)
echo "reference: the campaign uninterrupted"
start=$(now)
campaign "$work/reference" >"$work/reference.log" 2>&1
reference_s=$(seconds "$start" "$(now)")
echo "  $reference_s s"

# Same results as the reference: the tables without the wall time, the trends, every series.
same_as_reference() {
  python3 - "$work/reference" "$1" <<'PY'
import csv, pathlib, sys
ref, got = map(pathlib.Path, sys.argv[1:])
def table(p):
    rows = list(csv.reader(open(p)))
    wall = rows[0].index("wall_time_s")
    return [[c for k, c in enumerate(r) if k != wall] for r in rows]
problems = []
if table(ref / "campaign.csv") != table(got / "campaign.csv"):
    problems.append("campaign.csv")
for name in ("envelopes.csv", "trends.json"):
    if (ref / name).read_bytes() != (got / name).read_bytes():
        problems.append(name)
for series in sorted((ref / "runs").glob("*/series.csv")):
    other = got / "runs" / series.parent.name / "series.csv"
    if not other.exists() or series.read_bytes() != other.read_bytes():
        problems.append(str(other))
if not (got / ".bondlab-complete").exists():
    problems.append("no completion marker")
print(" ".join(problems))
sys.exit(1 if problems else 0)
PY
}

# Where an attempt was when it was killed, from its log.
phase_of() {
  if grep -q "^wrote " "$1"; then echo done
  elif grep -q "^runs (" "$1"; then echo collection
  elif grep -q "^bondlab campaign: .* runs" "$1"; then echo runs
  else echo preparation; fi
}

declare -A tally=()
round=1
attempts=0
killed=0
max_stop=0
dir="$work/round-$round"
failures=0
matched=0
while true; do
  attempts=$((attempts + 1))
  log="$work/attempt-$attempts.log"
  if [ "$killed" -ge "$kills" ]; then  # the last round runs to its end
    set +e; campaign "$dir" >"$log" 2>&1; status=$?; set -e
    if [ "$status" -ne 0 ]; then
      echo "FAIL: the last attempt exited $status (see $log)"; failures=$((failures + 1)); break
    fi
  else
    signal=$([ $((killed % 2)) -eq 0 ] && echo KILL || echo TERM)
    delay=$(awk -v r="$RANDOM" -v t="$reference_s" 'BEGIN { printf "%.3f", 1.2 * t * r / 32767 }')
    # Started directly (not through a function, which would run in a subshell): $! is bondlab's pid.
    "$bondlab" campaign --config "$work/campaign.toml" --out "$dir" "${options[@]}" >"$log" 2>&1 &
    pid=$!
    sleep "$delay"
    phase=$(phase_of "$log")
    # Within the first moments the process is still being loaded (72 shared libraries, ~20 ms):
    # no bondlab code runs yet, so a SIGTERM there ends it by the signal with nothing written.
    if [ ! -s "$log" ] && awk -v d="$delay" 'BEGIN { exit !(d < 0.1) }'; then phase=startup; fi
    sent=$(now)
    if kill -s "$signal" "$pid" 2>/dev/null; then
      set +e; wait "$pid" 2>/dev/null; status=$?; set -e
      stop=$(seconds "$sent" "$(now)")
      killed=$((killed + 1))
      key="$signal/$phase/$status"
      tally[$key]=$(( ${tally[$key]:-0} + 1 ))
      if [ "$signal" = TERM ]; then
        max_stop=$(awk -v a="$max_stop" -v b="$stop" 'BEGIN { print (b > a ? b : a) }')
        if [ "$status" -ne 3 ] && [ "$status" -ne 0 ] && ! { [ "$phase" = startup ] && [ "$status" -eq 143 ]; }; then
          echo "FAIL: attempt $attempts: SIGTERM during $phase gave exit $status"; failures=$((failures + 1))
        fi
        # Its own: temporaries and staging directories carry its pid, a lock names its holder.
        leftovers=$( (find "$dir" \( -name "*.tmp.$pid.*" -o -name ".partial.$pid" \) 2>/dev/null
                      find "$dir" -name .bondlab-lock -exec grep -l "^pid=$pid\$" {} + 2>/dev/null) || true)
        if [ -n "$leftovers" ]; then
          echo "FAIL: attempt $attempts: left after SIGTERM: $leftovers"; failures=$((failures + 1))
        fi
      elif [ "$status" -ne 137 ] && [ "$status" -ne 0 ]; then
        echo "FAIL: attempt $attempts: SIGKILL during $phase gave exit $status"; failures=$((failures + 1))
      fi
    else  # it had ended before the signal
      set +e; wait "$pid"; status=$?; set -e
      [ "$status" -eq 0 ] || { echo "FAIL: attempt $attempts exited $status by itself"; failures=$((failures + 1)); }
    fi
  fi
  if [ "$status" -eq 0 ] && [ -f "$dir/.bondlab-complete" ]; then
    if problems=$(same_as_reference "$dir"); then
      echo "round $round complete after attempt $attempts ($killed kills so far): same as the reference"
      matched=$((matched + 1))
    else
      echo "FAIL: round $round differs from the reference: $problems"; failures=$((failures + 1))
    fi
    leftovers=$(find "$dir" \( -name '*.tmp.*' -o -name '.partial.*' \) 2>/dev/null || true)
    if [ -n "$leftovers" ]; then
      echo "FAIL: round $round complete with temporaries left: $leftovers"; failures=$((failures + 1))
    fi
    [ "$killed" -ge "$kills" ] && break
    round=$((round + 1))
    dir="$work/round-$round"
  fi
done

echo "kills: $killed in $attempts attempts over $round rounds ($matched the same as the reference);" \
  "uninterrupted campaign $reference_s s; soak $(seconds "$soak_start" "$(now)") s"
echo "longest time from SIGTERM to exit: $max_stop s"
echo "signal/phase/exit code: count"
for key in $(printf '%s\n' "${!tally[@]}" | sort); do echo "  $key: ${tally[$key]}"; done
if [ "$failures" -ne 0 ]; then
  echo "$failures FAILURES"
  exit 1
fi
echo "no failure"
