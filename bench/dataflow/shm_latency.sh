#!/usr/bin/env bash
# `divnav bench latency` over Cyclone's shared-memory transport (iceoryx) next to UDP loopback,
# at the W1 sizes: starts an iceoryx RouDi with deploy/iceoryx/roudi.toml, runs the per-stage
# and all-in-one layouts with --shm and per-stage with only the sensor topics on it
# (--shm-sensors-only), stops RouDi after the bench has exited (RouDi terminates the
# processes still registered with it when it stops), then runs the same layouts over UDP with
# the history depth the shared-memory QoS has (16).
# Usage: bench/dataflow/shm_latency.sh BUILD_DIR [extra bench options, e.g. --frames 30]
# Writes out/bench/latency_shm.json, latency_shm_sensors.json and latency_udp.json.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:?usage: $0 BUILD_DIR [bench options]}
shift
divnav="$build/stages/cli/divnav"
mkdir -p out/bench
command -v iox-roudi > /dev/null || { echo "iox-roudi not found: apt-get install iceoryx" >&2; exit 1; }
if pgrep -x iox-roudi > /dev/null; then
  echo "an iox-roudi is already running: stop it first (this script starts its own)" >&2
  exit 1
fi
w1=(--rate 1.6 --map-size 600 --feature-dim 768 --image 640x480 --patch-grid 24x32 --queries 3
  --release input --malloc-keep --no-progress)
iox-roudi -c deploy/iceoryx/roudi.toml > out/bench/roudi.log 2>&1 &
roudi=$!
trap 'kill -INT $roudi 2> /dev/null || true; wait $roudi 2> /dev/null || true' EXIT
for _ in $(seq 100); do
  grep -q "RouDi is ready for clients" out/bench/roudi.log && break
  sleep 0.1
done
"$divnav" bench latency --layout per-stage,all-in-one --shm "${w1[@]}" "$@" \
  --json out/bench/latency_shm.json
"$divnav" bench latency --layout per-stage --shm --shm-sensors-only "${w1[@]}" "$@" \
  --json out/bench/latency_shm_sensors.json
kill -INT $roudi
wait $roudi || true
trap - EXIT
"$divnav" bench latency --layout per-stage,all-in-one --durable-depth 16 "${w1[@]}" "$@" \
  --json out/bench/latency_udp.json
