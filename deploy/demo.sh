#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install packages, build, run.
# 1. `divnav demo` (SIMULATION): a generated house, one 3-target episode through the whole graph,
#    every stage its own process over Cyclone DDS (loopback), pictures and summary.json in
#    out/demo/sim/ (`--in-process` runs all stages in one process, lockstep on simulated time).
# 2. The real-data map build: `divnav map-rgbd` on both recorded sequences in ../shared/data/rgbd.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DDIVNAV_BUILD_TESTS=OFF \
  -DDIVNAV_BUILD_BENCH=OFF > build-release.configure.log
cmake --build build-release --target divnav -j "$(nproc)"
build-release/stages/cli/divnav demo --seed 2 --out out/demo/sim
data=../shared/data/rgbd
build-release/stages/cli/divnav map-rgbd --format slambook2 --dir "$data/slambook2_dining" \
  --out out/demo/slambook2_dining "$@"
build-release/stages/cli/divnav map-rgbd --format open3d --dir "$data/iclnuim_livingroom" \
  --out out/demo/iclnuim_livingroom "$@"
echo "demo: wrote out/demo/sim/{summary.json,topdown_trajectory.png,target*_s*.png,target*_found_rgb.png} and out/demo/*/{map.png,summary.json,precision.tiff,...}"
