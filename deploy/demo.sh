#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install packages, build, run.
# Until the simulated-house demo lands (issue 6), the main job is the real-data map build:
# `divnav map-rgbd` on both recorded sequences in ../shared/data/rgbd, written to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DDIVNAV_BUILD_TESTS=OFF \
  -DDIVNAV_BUILD_BENCH=OFF > build-release.configure.log
cmake --build build-release --target divnav -j "$(nproc)"
data=../shared/data/rgbd
build-release/stages/cli/divnav map-rgbd --format slambook2 --dir "$data/slambook2_dining" \
  --out out/demo/slambook2_dining "$@"
build-release/stages/cli/divnav map-rgbd --format open3d --dir "$data/iclnuim_livingroom" \
  --out out/demo/iclnuim_livingroom "$@"
echo "demo: wrote out/demo/*/{map.png,summary.json,precision.tiff,obstacle.tiff,...}"
