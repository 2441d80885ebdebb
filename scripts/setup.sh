#!/usr/bin/env bash
# Set up a Debian 12 machine for bondlab: install the Debian packages that are missing
# (non-interactive, idempotent, silent when everything is present), then configure and build.
#
#   scripts/setup.sh            install what is missing, configure and build into ./build
#   BONDLAB_BUILD_DIR=dir ...   build elsewhere
#   BONDLAB_SKIP_BUILD=1 ...    only install packages
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BONDLAB_BUILD_DIR:-$repo_root/build}"

# One line per package; keep in sync with find_package() calls in CMakeLists.txt.
packages=(
  build-essential cmake pkg-config
  libeigen3-dev
  libceres-dev libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfccp-dev libboost-math-dev
  libhdf5-dev
  libcli11-dev libtoml11-dev nlohmann-json3-dev libfmt-dev
  libopenmpi-dev openmpi-bin
  libpagmo-dev  # calibrate --triaxial: CMA-ES
  gnuplot-nox
  python3 python3-dev python3-numpy pybind11-dev  # the bondlab Python module (python/) and its examples
  chromium  # tests/html: the HTML reports opened in headless Chromium
  clang-14 libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer targets
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]} > 0)); then
  echo "bondlab setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  log="$(mktemp)"
  if ! { "${sudo_cmd[@]}" apt-get update -qq && \
         "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
    cat "$log" >&2
    rm -f "$log"
    echo "bondlab setup: installing packages failed" >&2
    exit 1
  fi
  rm -f "$log"
fi

if [[ "${BONDLAB_SKIP_BUILD:-0}" == 1 ]]; then exit 0; fi

jobs="$(nproc 2>/dev/null || echo 2)"
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S "$repo_root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
if ! cmake --build "$build_dir" --parallel "$jobs" >/dev/null 2>&1; then
  cmake --build "$build_dir" --parallel 1  # rerun serially so the first error is readable
fi
