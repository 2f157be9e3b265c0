#!/usr/bin/env bash
# Installs roverloop's dependencies from Debian's packages (when missing) and builds it.
#   ./setup.sh              release build in build/ (build/roverloop, tests, benchmarks)
#   ./setup.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build of the unit tests
#                           in build-asan/
# Run as root on Debian 12 (apt-get is used only when a package is missing).
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake ninja-build ccache pkg-config git clang
  libopencv-dev libeigen3-dev libbullet-dev libosmesa6-dev libassimp-dev
  libpng-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  ffmpeg python3 python3-dev pybind11-dev python3-numpy python3-matplotlib python3-opencv python3-pytest
  munge slurmctld slurmd slurm-client
  chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build=build
args=(-DCMAKE_BUILD_TYPE=Release)
targets=()
if [[ "${1:-}" == "--sanitize" ]]; then  # the unit tests only: that is what CI runs under it
  build=build-asan
  args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DROVERLOOP_SANITIZE=ON -DROVERLOOP_BENCHMARKS=OFF)
  targets=(--target unit_tests)
fi
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
cmake -S . -B "$build" -G Ninja "${args[@]}" >/dev/null
cmake --build "$build" "${targets[@]}"
if [[ "$build" == build ]]; then  # `import roverloop` with Debian's python3, no PYTHONPATH
  site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
  mkdir -p "$site"
  echo "$PWD/build/python" > "$site/roverloop.pth"
fi
