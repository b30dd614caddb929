#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset, clang++) and runs each for a bounded time over
# its corpus, seeded by scripts/fuzz-seeds.sh; prints each target's executions and corpus size.
# Fails on any crash, hang (-timeout), allocation past 2 GB or RSS past 2 GB; the input is kept as
# build/fuzz/findings/TARGET-*, to become a regression test under tests/data (fuzz/README.md).
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET [TARGET...]]   (default 20 s, every target)
#   FUZZ_RUNS=N also stops a target after N executions (docs/evaluation/fuzzing.md: 1000000).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
all=(fuzz_pomdp fuzz_dpomdp fuzz_safety_spec fuzz_scenario fuzz_trace fuzz_decision_log
  fuzz_status_line fuzz_receipt)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
build=build/fuzz

./scripts/install-deps.sh
nice -n 10 cmake --preset fuzz >/dev/null
nice -n 10 cmake --build "$build" -j "${FUZZ_BUILD_JOBS:-1}" --target "${targets[@]}"
./scripts/fuzz-seeds.sh "$build/seeds" >/dev/null
mkdir -p "$build/findings" "$build/logs"

# Model files are long: the bound keeps a run at thousands of inputs a second.
max_len() {
  case "$1" in
    fuzz_pomdp | fuzz_dpomdp) echo 8192 ;;
    *) echo 4096 ;;
  esac
}

failed=()
# corpus: libFuzzer's own count after the run (inputs that each add coverage), then the files in
# build/fuzz/corpus/TARGET (which keeps every input it ever added, reduced ones too).
printf '%-18s %12s %8s %14s  %s\n' target executions exec/s corpus result
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/logs/$t.log"
  status=0
  nice -n 10 "$build/fuzz/$t" -max_total_time="$seconds" -runs="${FUZZ_RUNS:--1}" \
    -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 -max_len="$(max_len "$t")" -print_final_stats=1 \
    -artifact_prefix="$build/findings/$t-" "$corpus" "$build/seeds/$t" >"$log" 2>&1 || status=$?
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
  units="$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' "$log" | tail -1 | sed 's/corp: //' || true)"
  size="${units:-?} ($(find "$corpus" -type f | wc -l) files)"
  result=ok
  if [ "$status" -ne 0 ]; then
    result="FAILED (exit $status): $(grep -m1 -E '^==[0-9]+==|^fuzz: |ERROR: libFuzzer' "$log" || true)"
    failed+=("$t")
  fi
  printf '%-18s %12s %8s %14s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "$size" "$result"
done
if [ ${#failed[@]} -ne 0 ]; then
  for t in "${failed[@]}"; do
    echo "== $t: $build/logs/$t.log"
    grep -m1 -E 'Test unit written to|artifact_prefix' "$build/logs/$t.log" || true
    grep -E -A12 '^==[0-9]+==ERROR|^fuzz: broken|deadly signal|ERROR: libFuzzer' "$build/logs/$t.log" | head -40
  done
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]}"
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, ${seconds} s each, no findings"
