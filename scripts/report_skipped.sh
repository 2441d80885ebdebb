#!/usr/bin/env bash
# Prints one line for every test that CTest did not run, with the reason the test gave, from the
# JUnit file of `ctest --output-junit FILE`:
#
#   skipped (LABEL): NAME: REASON
#
# A GoogleTest case skipped with GTEST_SKIP() gives the message after its "Skipped" line; a script
# test that exits with its SKIP_RETURN_CODE gives its last line of output; a disabled test says so.
# Then a count ("LABEL: N tests skipped" or "LABEL: no test skipped"). CI (.ci/run) calls it after
# each CTest run, so that no test is skipped without a line saying which and why.
#   scripts/report_skipped.sh JUNIT.xml [LABEL]
set -euo pipefail
junit=${1:?usage: scripts/report_skipped.sh JUNIT.xml [LABEL]}
label=${2:-ctest}
if [[ ! -f "$junit" ]]; then
  echo "$label: no test results in $junit (CTest did not run)"
  exit 0
fi
awk -v label="$label" '
  function unescape(s) {
    gsub(/&lt;/, "<", s); gsub(/&gt;/, ">", s); gsub(/&quot;/, "\"", s); gsub(/&apos;/, "\047", s)
    gsub(/&amp;/, "\\&", s)
    return s
  }
  function report(   reason) {
    reason = gtest_reason != "" ? gtest_reason : last_line
    if (status == "disabled") reason = "disabled (DISABLED property or DISABLED_ prefix)"
    if (reason == "") reason = "(the test printed no reason)"
    printf "skipped (%s): %s: %s\n", label, unescape(name), unescape(reason)
    ++count
  }
  /<testcase / {
    name = $0; sub(/.*<testcase name="/, "", name); sub(/".*/, "", name)
    status = $0; sub(/.*status="/, "", status); sub(/".*/, "", status)
    open = (status == "notrun" || status == "disabled")
    gtest_reason = ""; last_line = ""; after_skipped = 0
  }
  open {
    line = $0
    sub(/^[ \t]*<system-out>/, "", line); sub(/<\/system-out>.*/, "", line)
    if (after_skipped) {
      if (line ~ /^\[  SKIPPED \]/) after_skipped = 0
      else if (line != "") gtest_reason = gtest_reason (gtest_reason == "" ? "" : " ") line
    } else if (line ~ /: Skipped$/) {
      after_skipped = 1
    } else if (line !~ /<\/?testcase|<skipped / && line ~ /[^ \t]/) {
      last_line = line
    }
  }
  open && /<\/testcase>/ { report(); open = 0 }
  END {
    if (count == 0) printf "%s: no test skipped\n", label
    else printf "%s: %d test%s skipped (above, with the reason each gave)\n", label, count, count == 1 ? "" : "s"
  }
' "$junit"
