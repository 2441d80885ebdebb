#!/usr/bin/env bash
# results.xdmf as ParaView reads it (pvpython from Debian's python3-paraview). Exit 77 (CTest: skipped)
# only where pvpython is not installed; tests/dem/files_test.cpp checks the same contents everywhere.
set -euo pipefail
bondlab="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
pvpython="$(command -v pvpython || true)"
if [[ -z "$pvpython" ]]; then
  echo "pvpython not installed (Debian package python3-paraview): ParaView's own reader not run;" \
    "DemResults.* (tests/dem/files_test.cpp) check the same contents with HDF5"
  exit 77
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$bondlab" prepare --config "$here/../../data/dem/paper.toml" --set sample.n_discs=120 --set sample.width=60mm \
  --set preparation.layers=2 --set dem.threads=1 --out "$work/s.h5" >/dev/null
"$bondlab" biaxial --sample "$work/s.h5" --sigma3 100kPa --rtb 1kN --out "$work/run" --no-plots --no-progress \
  --set biaxial.max_axial_strain=0.01 --set biaxial.snapshot_every=0.005 --set dem.threads=1 >/dev/null
QT_QPA_PLATFORM=offscreen "$pvpython" "$here/read_xdmf.py" "$work/run/results.xdmf" 120 3
