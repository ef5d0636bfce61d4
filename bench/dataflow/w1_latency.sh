#!/usr/bin/env bash
# The W1 latency run of docs/benchmarks.md ("Dataflow"): 600 x 600 map, 768-d features,
# 640 x 480 RGB-D, 24 x 32 patches, 3 queries, 100 frames at 1.6 Hz, in process and over DDS.
# Usage: [W1_FRAMES=140] bench/dataflow/w1_latency.sh [BUILD_DIR] [extra divnav bench latency
# options, e.g. --warmup 40 --malloc-keep --ddsperf]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build-release}
shift || true
mkdir -p out/bench
exec "$build/stages/cli/divnav" bench latency --frames "${W1_FRAMES:-100}" --rate 1.6 --map-size 600 \
  --feature-dim 768 --image 640x480 --patch-grid 24x32 --queries 3 --release input \
  --json "out/bench/latency_w1.json" "$@"
