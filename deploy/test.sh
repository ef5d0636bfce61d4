#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine and runs the whole test suite:
#   1. deploy/setup.sh (apt packages)
#   2. format check (clang-format)
#   3. Release build, warnings as errors, full ctest
#   4. ASan+UBSan build (gcc), full ctest, WITHOUT the optional TorchScript component: the suite
#      must pass without libtorch too (and the model cards say the component is not built);
#      the release build (3) has it and runs the TorchScript tests
#   5. TSan build (clang) of the concurrency tests only (ctest label "tsan", target tsan_tests),
#      without the TorchScript component
# Usage: deploy/test.sh [--quick]   (--quick: step 3 only)
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
[[ ${1:-} == --quick ]] && quick=1

deploy/setup.sh
jobs=$(nproc)

echo "== format check"
mapfile -t sources < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | grep -v '^idl/')
if ((${#sources[@]})); then
  clang-format --dry-run --Werror "${sources[@]}"
fi

run_suite() {  # name, build target, ctest args..., then -- cmake args
  local name=$1 target=$2; shift 2
  local ctest_args=()
  while [[ $# -gt 0 && $1 != -- ]]; do ctest_args+=("$1"); shift; done
  shift
  echo "== build $name"
  cmake -S . -B "build-$name" -G Ninja -DDIVNAV_WERROR=ON "$@" > "build-$name.configure.log" \
    || { cat "build-$name.configure.log"; return 1; }
  cmake --build "build-$name" -j "$jobs" --target "$target"
  echo "== test $name"
  (cd "build-$name" && ctest --output-on-failure -j "$jobs" "${ctest_args[@]}")
}

# Release (-O3) without debug info and the sanitizer builds with line tables only (-g1): debug
# info is about a third of the compile time, and a sanitizer report needs only file:line.
run_suite release all -- -DCMAKE_BUILD_TYPE=Release
if ((quick)); then exit 0; fi
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  run_suite asan all -LE nosan -- -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
  -DCMAKE_C_FLAGS_DEBUG="-O1 -g1" -DDIVNAV_SANITIZE=address,undefined \
  -DDIVNAV_BUILD_BENCH=OFF -DDIVNAV_WITH_TORCH=OFF
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
  run_suite tsan tsan_tests -L tsan -- -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DCMAKE_C_FLAGS_DEBUG="-O1 -gline-tables-only" \
  -DDIVNAV_SANITIZE=thread \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDIVNAV_BUILD_BENCH=OFF \
  -DDIVNAV_WITH_TORCH=OFF
echo "== all suites passed"
