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
# Two targets at a time (one per core); each keeps its own log, and the first failure is reported
# with the tail of its log once the running pair has finished.
run_target() {
  local t="$1" work="$build/corpus/$1" dict=()
  mkdir -p "$work"
  if [ -f "tests/fuzz/$t.dict" ]; then dict=(-dict="tests/fuzz/$t.dict"); fi
  "$build/tests/fuzz/tnav_fuzz_$t" -seed=1 -max_total_time="$seconds" -print_final_stats=1 -max_len=4096 \
    -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$build/artifacts/$t-" "${dict[@]}" \
    "$work" "tests/fuzz/corpus/$t" >"$build/$t.log" 2>&1
}
report() {
  local t="$1" rc="$2"
  echo "== fuzz $t for ${seconds} s =="
  grep -E "^(#[0-9]+ +DONE|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added)" \
    "$build/$t.log" || true
  if [ "$rc" -ne 0 ]; then
    tail -n 60 "$build/$t.log" >&2
    echo "fuzz: $t failed (exit $rc); the input is in $build/artifacts/, the log in $build/$t.log" >&2
    return 1
  fi
}
failed=0
for ((i = 0; i < ${#targets[@]}; i += 2)); do
  pair=("${targets[@]:i:2}")
  pids=()
  for t in "${pair[@]}"; do run_target "$t" & pids+=($!); done
  for k in "${!pair[@]}"; do
    rc=0
    wait "${pids[$k]}" || rc=$?
    report "${pair[$k]}" "$rc" || failed=1
  done
  if [ "$failed" -ne 0 ]; then exit 1; fi
done
echo "fuzz: all targets ran ${seconds} s each without a finding"
