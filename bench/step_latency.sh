#!/usr/bin/env bash
# Runs the per-step latency benchmark (bench/step_latency_bench.cpp) and prints its Markdown table:
# vendor | p50 | p99 | ddsperf RTT p50 | ratio. As root it runs in a private network namespace of its
# own (named after this shell's PID, deleted on exit), so its DDS traffic meets no one else's.
#   bench/step_latency.sh [--build-dir DIR] [--out FILE] [benchmark flags: --steps=N --vendors=a,b --gap-us=N ...]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="$here/build/ci"
out=""
args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
exe="$build/bench/step_latency_bench"
if [[ ! -x "$exe" ]]; then
  echo "step_latency.sh: $exe not found: cmake --build $build --target step_latency_bench" >&2
  exit 2
fi
[[ -n "$out" ]] && args+=("--out=$(realpath -m "$out")")
run=("$exe" "${args[@]}")
if [[ $EUID -eq 0 ]] && command -v ip >/dev/null; then
  ns="bgbench-$$"
  ip netns add "$ns"
  trap 'ip netns delete "$ns"' EXIT
  ip netns exec "$ns" ip link set lo up
  run=(ip netns exec "$ns" "${run[@]}")
fi
"${run[@]}"
