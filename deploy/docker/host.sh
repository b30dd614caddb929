#!/usr/bin/env bash
# One host of the topology (a compose service): starts the named processes with the command lines
# `beliefguard run` gives them (services/cli/run_command.cpp), waits for all, exits non-zero if any failed.
#
#   host.sh PROCESS...      world | planner | arbiter | belief-<k> | agent-<robot>
#
# Settings from the environment (compose.yml sets them): BG_DDS (fastdds | cyclonedds | mixed: agents on
# Fast DDS, the rest on Cyclone DDS), BG_SEED, BG_DOMAIN, BG_REPLICAS, BG_STEP_TIMEOUT_MS, BG_PEERS
# (A,B,…: unicast discovery, no multicast), BG_SCENARIO, BG_OUT (logs and decisions.jsonl), BG_BIN, BG_QOS,
# BG_WORLD_DELAY_S (seconds the world waits before it starts, default 5).
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
dds=${BG_DDS:-fastdds}
seed=${BG_SEED:-1}
domain=${BG_DOMAIN:-0}
replicas=${BG_REPLICAS:-1}
step_ms=${BG_STEP_TIMEOUT_MS:-5000}
peers=${BG_PEERS:-}
scenario=${BG_SCENARIO:-$root/deploy/scenarios/subt-12x12.yaml}
out=${BG_OUT:-/out}
bin=${BG_BIN:-$root/build/release/services}
qos=${BG_QOS:-$root/deploy/qos}
case "$dds" in fastdds | cyclonedds | mixed) ;; *) echo "host.sh: BG_DDS '$dds': expected fastdds, cyclonedds or mixed" >&2; exit 2 ;; esac
[ $# -gt 0 ] || { sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
mkdir -p "$out"

pids=() names=()
stop() { [ ${#pids[@]} -eq 0 ] || kill -TERM "${pids[@]}" 2>/dev/null; }
trap stop INT TERM

# The world starts the mission once it has seen every process's status, not every pair of them matched:
# like `beliefguard run --placement`, it starts last, after the others had time to discover each other.
procs=()
for p in "$@"; do [ "$p" = world ] || procs+=("$p"); done
for p in "$@"; do [ "$p" != world ] || procs+=("$p"); done
for p in "${procs[@]}"; do
  [ "$p" != world ] || sleep "${BG_WORLD_DELAY_S:-5}"
  vendor=$dds
  [ "$dds" != mixed ] || { [[ $p == agent-* ]] && vendor=fastdds || vendor=cyclonedds; }
  case "$p" in
    world) exe=world extra=(--replicas "$replicas") ;;
    planner) exe=planner extra=() ;;
    arbiter) exe=arbiter extra=(--algorithm "${BG_ALGORITHM:-filter}" --decision-log "$out/decisions.jsonl") ;;
    belief-[0-9]*) exe=belief extra=(--replica "${p#belief-}") ;;
    agent-?*) exe=agent extra=(--agent "${p#agent-}") ;;
    *) echo "host.sh: process '$p': expected world, planner, arbiter, belief-<k> or agent-<robot>" >&2; stop; exit 2 ;;
  esac
  argv=("$bin/beliefguard-$exe" --scenario "$scenario" --seed "$seed" --dds "$vendor" --domain "$domain"
    --step-timeout-ms "$step_ms")
  [ -z "$peers" ] || argv+=(--peers "$peers")
  [ ! -f "$qos/$vendor.xml" ] || argv+=(--qos "$qos/$vendor.xml")
  argv+=("${extra[@]}")
  echo "host.sh: $p: ${argv[*]}" >&2
  "${argv[@]}" >"$out/$p.log" 2>&1 &
  pids+=($!) names+=("$p")
done

status=0
for i in "${!pids[@]}"; do
  wait "${pids[$i]}"
  rc=$?
  echo "host.sh: ${names[$i]} exited with $rc (log: $out/${names[$i]}.log)" >&2
  [ "$rc" -eq 0 ] || status=1
done
exit "$status"
