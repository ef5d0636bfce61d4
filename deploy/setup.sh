#!/usr/bin/env bash
# Installs every Debian 12 package that divnav's build, tests and demo need. Idempotent.
# Usage: sudo deploy/setup.sh   (as root it needs no sudo)
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git clang clang-format libclang-rt-14-dev
  # libraries
  cyclonedds-dev cyclonedds-tools libeigen3-dev libopencv-dev libsuitesparse-dev
  libspdlog-dev libfmt-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libcurl4-openssl-dev libcpp-httplib-dev
  # MCAP record/replay: chunk compression and CRC-32
  libzstd-dev liblz4-dev zlib1g-dev
  # real perception (docs/perception.md): libtorch for the TorchScript backends (an optional
  # component, built when present), OpenBLAS (libtorch on Debian's reference BLAS is ~20x
  # slower), python3-onnx / numpy for the tests' tiny ONNX graphs, python3-torch / torchvision
  # for the benchmark's random-weight exports of the real architectures
  libtorch-dev libopenblas0-pthread python3-onnx python3-numpy python3-torch python3-torchvision
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # test tools (network isolation for DDS tests; Node.js for the interop tests against
  # Foxglove's ROS 2 CDR and MCAP implementations, test/node)
  iproute2 util-linux nftables nodejs
  # `divnav bench latency --shm`: iox-roudi for Cyclone's shared-memory transport; the sweep's
  # plots (bench/dataflow/sweep.py)
  iceoryx python3-matplotlib
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm: Debian's package, unless the installed Node.js brings its own (NodeSource builds do).
if ! command -v npm > /dev/null; then
  dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed" || missing+=(npm)
fi
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; fi
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
else
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
  echo "setup: installed ${missing[*]}"
fi

# The interop tests' npm packages, exactly as pinned by test/node/package-lock.json.
node_dir="$(cd "$(dirname "$0")/.." && pwd)/test/node"
if [[ -f "$node_dir/package-lock.json" ]]; then
  stamp="$node_dir/node_modules/.divnav-installed-lock"
  if ! cmp -s "$node_dir/package-lock.json" "$stamp" 2> /dev/null; then
    if (cd "$node_dir" && npm ci --no-audit --no-fund --loglevel=error); then
      cp "$node_dir/package-lock.json" "$stamp"
    else
      echo "setup: WARNING: npm ci in test/node failed: the interop tests will be skipped"
    fi
  fi
fi
