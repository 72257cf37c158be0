#!/usr/bin/env bash
# One-command set-up on a fresh Debian 12 machine (run as root).
#   bash tools/setup.sh run    install missing packages, build, run the default scenario
#   bash tools/setup.sh test   install missing packages, build, run the whole test suite
set -euo pipefail
mode=${1:-run}
case "$mode" in run|test) ;; *) echo "usage: bash tools/setup.sh run|test" >&2; exit 2 ;; esac
cd "$(dirname "$0")/.."

packages=(cmake ninja-build g++ pkg-config
  libeigen3-dev libceres-dev libopencv-dev libpng-dev libmujoco-dev libosmesa6-dev libegl-dev libegl-mesa0
  libyaml-cpp-dev nlohmann-json3-dev libboost-math-dev libgtest-dev libgmock-dev libbenchmark-dev rtklib libmujoco-samples jq
  parallel slurm-wlm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  as_root=()
  [ "$(id -u)" -eq 0 ] || as_root=(sudo)
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"

if [ "$mode" = run ]; then
  # the main job: the default scenario end to end (report in out/default/report.md)
  ./build/bin/gvo run scenarios/default.yaml --out out/default
else
  ctest --test-dir build --output-on-failure -j"$jobs"
fi
