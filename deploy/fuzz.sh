#!/usr/bin/env bash
# Long libFuzzer runs of the fuzz targets in test/fuzz (docs/faults.md, "Fuzzing").
# Builds build-fuzz with clang (-DDIVNAV_FUZZ=ON: libFuzzer + ASan + UBSan), then runs each target
# for the given time on a copy of its seed corpus. New corpus entries go to the scratch folder
# (default fuzz-out/<target>/corpus, next to the seeds it was started from); a crash, leak, timeout
# or out-of-memory input is written to fuzz-out/<target>/ and the script stops with status 1.
# Usage: deploy/fuzz.sh [--seconds N] [--jobs J] [--out DIR] [--no-build] [TARGET...]
#   default: 600 s per target, every target, one job (this machine has 2 shared cores)
#   deploy/fuzz.sh --seconds 60               # a minute each (the runs in docs/faults.md)
#   deploy/fuzz.sh --seconds 3600 dds_sample  # one target for an hour
# To keep a finding as a regression input: copy it into test/fuzz/corpus/<target>/ (and fix it).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=600
jobs=1
out=fuzz-out
build=1
targets=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if ((${#targets[@]} == 0)); then
  mapfile -t targets < <(cd test/fuzz && ls -- *_fuzz.cpp | sed 's/_fuzz\.cpp$//')
fi
if ((build)); then
  cmake -S . -B build-fuzz -G Ninja -DDIVNAV_WERROR=ON -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DCMAKE_C_FLAGS_DEBUG="-O1 -gline-tables-only" \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDIVNAV_FUZZ=ON \
    -DDIVNAV_BUILD_BENCH=OFF > build-fuzz.configure.log || { cat build-fuzz.configure.log; exit 1; }
  cmake --build build-fuzz -j "$(( $(nproc) < 2 ? $(nproc) : 2 ))" \
    --target "${targets[@]/%/_fuzz}"
fi
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
status=0
for t in "${targets[@]}"; do
  exe=build-fuzz/test/fuzz/${t}_fuzz
  [[ -x $exe ]] || { echo "fuzz.sh: no $exe (unknown target '$t'?)" >&2; exit 2; }
  dir=$out/$t
  mkdir -p "$dir/corpus"
  echo "== $t: ${seconds} s (new inputs in $dir/corpus, findings in $dir/)"
  # The scratch corpus first (written), the seed corpus second (read only).
  parallel=()
  ((jobs > 1)) && parallel=(-jobs="$jobs" -workers="$jobs")  # logs then go to fuzz-<n>.log
  if ! "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      "${parallel[@]}" -print_final_stats=1 -artifact_prefix="$dir/" \
      "$dir/corpus" "test/fuzz/corpus/$t" 2>&1 | tee "$dir/log.txt" | grep -E \
      '^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::|ERROR|SUMMARY|^artifact|Test unit written'; then
    :
  fi
  if compgen -G "$dir/crash-*" > /dev/null || compgen -G "$dir/leak-*" > /dev/null ||
     compgen -G "$dir/timeout-*" > /dev/null || compgen -G "$dir/oom-*" > /dev/null; then
    echo "fuzz.sh: $t found a failing input: $(ls "$dir" | grep -E '^(crash|leak|timeout|oom)-' | head -3)"
    status=1
  fi
done
exit $status
