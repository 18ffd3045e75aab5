#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (-fsanitize=fuzzer,address,undefined) in
# build/fuzz and runs each for a bounded time from the committed corpus. Fails on the first crash,
# sanitizer report or leak; the input that broke it is left in build/fuzz/artifacts/.
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 30)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
build=build/fuzz
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DTNAV_FUZZ=ON -DBUILD_TESTING=OFF -DTNAV_BUILD_BENCHMARKS=OFF -DTNAV_WARNINGS_AS_ERRORS=ON >/dev/null
targets=(nmea gpsd observations_csv references_csv shell_words)
cmake --build "$build" -j 2 --target "${targets[@]/#/tnav_fuzz_}"
mkdir -p "$build/artifacts"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  mkdir -p "$work"
  dict=()
  if [ -f "tests/fuzz/$t.dict" ]; then dict=(-dict="tests/fuzz/$t.dict"); fi
  echo "== fuzz $t for ${seconds} s =="
  rc=0
  "$build/tests/fuzz/tnav_fuzz_$t" -seed=1 -max_total_time="$seconds" -print_final_stats=1 -max_len=4096 \
    -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$build/artifacts/$t-" "${dict[@]}" \
    "$work" "tests/fuzz/corpus/$t" >"$build/$t.log" 2>&1 || rc=$?
  grep -E "^(#[0-9]+ +DONE|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added)" \
    "$build/$t.log" || true
  if [ "$rc" -ne 0 ]; then
    tail -n 60 "$build/$t.log" >&2
    echo "fuzz: $t failed (exit $rc); the input is in $build/artifacts/, the log in $build/$t.log" >&2
    exit 1
  fi
done
echo "fuzz: all targets ran ${seconds} s each without a finding"
