#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora into OUT/<target>/ (default build/fuzz/seeds): the real
# problem files of ../shared/data (or $BELIEFGUARD_SHARED_DATA), the tests' fixtures, the shipped
# models and scenarios, and fuzz/seeds/<target>/ (the project's own seeds and every input a
# fuzzer ever crashed on). Copies are cut to SEED_BYTES (default 8192: the fuzzers' -max_len), so
# the 6 MB fireFighting file seeds its preamble and first entries; nothing here is committed.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-build/fuzz/seeds}"
shared="${BELIEFGUARD_SHARED_DATA:-../shared/data}"
bytes="${SEED_BYTES:-8192}"
rm -rf "$out"
mkdir -p "$out"

# seed TARGET PREFIX FILE...: each file, cut to $bytes, as one seed; PREFIX (printf format, e.g.
# '\001') goes before it for the targets whose first byte picks a model, and into its name.
seed() {
  local target="$1" prefix="$2"
  shift 2
  mkdir -p "$out/$target"
  local f name
  for f in "$@"; do
    [ -f "$f" ] || continue
    name="$(printf '%s' "$prefix$f" | tr '/ \\' '___')"
    { printf "$prefix"; head -c "$bytes" "$f"; } >"$out/$target/$name"
  done
}

shopt -s nullglob globstar nocaseglob
if [ -d "$shared" ]; then
  seed fuzz_pomdp '' "$shared"/pomdp/**/*.pomdp
  seed fuzz_dpomdp '' "$shared"/dpomdp/**/*.dpomdp
else
  echo "fuzz-seeds: no $shared; seeding from the project's own files only"
fi
shopt -u nocaseglob
seed fuzz_pomdp '' tests/data/pomdp/*.pomdp tests/data/cli/*.pomdp
seed fuzz_dpomdp '' tests/data/dpomdp/*.dpomdp tests/data/cli/*.dpomdp deploy/models/*.dpomdp
# The spec and trace targets read their input against tiger.pomdp (first byte even) or
# relay.dpomdp (odd): every spec seeds both.
specs=(tests/data/spec/*.yaml tests/data/cli/*-safety.yaml deploy/models/*-safety.yaml)
seed fuzz_safety_spec '\000' "${specs[@]}"
seed fuzz_safety_spec '\001' "${specs[@]}"
seed fuzz_scenario '' deploy/scenarios/*.yaml
seed fuzz_trace '\000' tests/data/cli/*.trace
mkdir -p "$out/fuzz_receipt"
# The regression inputs of past findings (tests/data/fuzz, named after the reader they broke).
seed fuzz_pomdp '' tests/data/fuzz/pomdp-*
seed fuzz_dpomdp '' tests/data/fuzz/dpomdp-*
seed fuzz_safety_spec '\000' tests/data/fuzz/spec-*
seed fuzz_scenario '' tests/data/fuzz/scenario-*
seed fuzz_trace '\000' tests/data/fuzz/trace-*
seed fuzz_decision_log '' tests/data/fuzz/log-*
seed fuzz_status_line '' tests/data/fuzz/status-*
for dir in fuzz/seeds/*/; do
  target="$(basename "$dir")"
  seed "$target" '' "$dir"*
done
for dir in "$out"/*/; do
  printf 'fuzz-seeds: %-18s %4d seeds\n' "$(basename "$dir")" "$(find "$dir" -type f | wc -l)"
done
