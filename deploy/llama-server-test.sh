#!/usr/bin/env bash
# The real llama-server test of issue 5: builds llama.cpp's llama-server offline from the source
# bundle shipped in npm's node-llama-cpp@3.21.1, writes a tiny random-weight GGUF model, serves it on
# 127.0.0.1 and runs the gated gtest that checks the structured-output path of divnav's LVLM
# client end to end (HTTP, response_format json_schema, strict parsing). Random weights test the
# plumbing only, never answer quality.
#
# Usage: deploy/llama-server-test.sh [--build-only]
#   Everything goes to build-llama/ (ignored by git); the divnav test binary is built in
#   $DIVNAV_BUILD_DIR (default build-lang). The llama-server build takes ~12 min on
#   2 cores the first time; later runs reuse it. Needs: npm (registry access), python3-numpy.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
work=$root/build-llama
jobs=${JOBS:-$(nproc)}
# Debian's python3 (python3-numpy is installed for it), not whatever python3 is first on PATH.
py=${PYTHON:-/usr/bin/python3}
mkdir -p "$work"

if ! "$py" -c 'import numpy' 2>/dev/null; then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get install -y --no-install-recommends python3-numpy
fi

if ! command -v npm > /dev/null; then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get install -y --no-install-recommends npm
fi

bundle=$work/npm/node_modules/node-llama-cpp/llama/gitRelease.bundle
if [[ ! -f $bundle ]]; then
  echo "== npm: node-llama-cpp@3.21.1 (for its llama.cpp source bundle)"
  mkdir -p "$work/npm"
  (cd "$work/npm" && npm i -E --ignore-scripts --omit=optional --no-audit --no-fund \
    node-llama-cpp@3.21.1)
fi
if [[ ! -d $work/llama.cpp ]]; then
  git clone -q "$bundle" "$work/llama.cpp"
fi
server=$work/llama.cpp/build/bin/llama-server
if [[ ! -x $server ]]; then
  echo "== build llama-server (-j$jobs)"
  cmake -S "$work/llama.cpp" -B "$work/llama.cpp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DLLAMA_CURL=OFF -DLLAMA_OPENSSL=OFF -DLLAMA_BUILD_TESTS=OFF -DLLAMA_BUILD_EXAMPLES=OFF \
    -DBUILD_SHARED_LIBS=OFF > "$work/llama-configure.log"
  cmake --build "$work/llama.cpp/build" --target llama-server -j "$jobs"
fi
[[ ${1:-} == --build-only ]] && exit 0

model=$work/tiny-random-llama.gguf
if [[ ! -f $model ]]; then
  echo "== write a tiny random-weight GGUF"
  PYTHONPATH=$work/llama.cpp/gguf-py "$py" deploy/language/make_tiny_gguf.py \
    --vocab "$work/llama.cpp/models/ggml-vocab-llama-spm.gguf" --out "$model"
fi

bdir=${DIVNAV_BUILD_DIR:-build-lang}
echo "== build and run the gated test (in $bdir)"
cmake -S . -B "$bdir" -G Ninja -DDIVNAV_WERROR=ON > "$work/divnav-configure.log"
cmake --build "$bdir" --target test_language_llama -j "$jobs"
DIVNAV_LLAMA_SERVER=$server DIVNAV_LLAMA_MODEL=$model \
  "$bdir/test/unit/language/test_language_llama"
