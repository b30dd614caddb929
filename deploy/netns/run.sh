#!/usr/bin/env bash
# The mission across hosts: builds the namespaces of deploy/netns/topology.conf, runs `beliefguard run`
# with every process on its host (--placement), prints the outcome, and removes the namespaces whatever happens.
#
#   run.sh --dds fastdds|cyclonedds|mixed [--no-multicast] [--seed N] [--domain D] [--out DIR] [--json]
#          [--prefix P] [--timeout S] [--topology FILE] [--bin PATH/TO/beliefguard] [--hosts] [-- MORE RUN OPTIONS]
#
# --no-multicast: no multicast on the network (see netns.sh); discovery by unicast peers (the topology's
# addresses, `beliefguard run --peers`). The replicas are the topology's belief-<k> processes.
# --hosts: instead of `beliefguard run`, start deploy/docker/host.sh on every host as docker compose would
# (the compose file's command lines, run in the namespaces; BG_STEP_TIMEOUT_MS passes through); prints the
# arbiter's end line.
# Exit code: that of `beliefguard run` (0 ok, 1 a process failed or the mission timed out, 2 bad input).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
# shellcheck source=topology.sh
. "$here/topology.sh"

usage() {
  sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

dds="" multicast=on seed=1 domain=0 out="" json=() prefix="bg$$" timeout_s=300 topology="$here/topology.conf" bin=""
extra=() hosts_mode=0
while [ $# -gt 0 ]; do
  case "$1" in
    --dds) dds=${2:?}; shift ;;
    --no-multicast) multicast=off ;;
    --seed) seed=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    --out) out=${2:?}; shift ;;
    --json) json=(--json) ;;
    --prefix) prefix=${2:?}; shift ;;
    --timeout) timeout_s=${2:?}; shift ;;
    --topology) topology=${2:?}; shift ;;
    --bin) bin=${2:?}; shift ;;
    --hosts) hosts_mode=1 ;;
    --) shift; extra=("$@"); break ;;
    -h | --help) usage ;;
    *) echo "run.sh: unknown argument $1" >&2; usage ;;
  esac
  shift
done
case "$dds" in fastdds | cyclonedds | mixed) ;; *) echo "run.sh: --dds '$dds': expected fastdds, cyclonedds or mixed" >&2; exit 2 ;; esac
if [ -z "$bin" ]; then
  for b in "$root/build/release/services/beliefguard" "$root/build/ci/services/beliefguard"; do
    [ -x "$b" ] && { bin=$b; break; }
  done
fi
[ -n "$bin" ] && [ -x "$bin" ] || { echo "run.sh: no beliefguard binary (build first, or --bin PATH)" >&2; exit 2; }
if [ "$(id -u)" -ne 0 ]; then
  echo "run.sh: network namespaces need root (ip netns add); run as root or with sudo" >&2
  exit 2
fi

topology_read "$topology"
replicas=0
for p in "${!TOPO_HOST_OF[@]}"; do [[ $p == belief-* ]] && replicas=$((replicas + 1)); done
[ "$replicas" -gt 0 ] || { echo "run.sh: $topology places no belief-<k> process" >&2; exit 2; }
[ -n "$out" ] || out="beliefguard-netns-$dds-multicast-$multicast"
mkdir -p "$out"

# Whatever happens from here on (failure, Ctrl-C, timeout), the namespaces go.
cleanup() { "$here/netns.sh" down "$prefix" --topology "$topology" || true; }
trap cleanup EXIT
trap 'exit 130' INT TERM

up_args=("$prefix" --topology "$topology")
[ "$multicast" = on ] || up_args+=(--no-multicast)
"$here/netns.sh" up "${up_args[@]}" >&2
"$here/netns.sh" placement "$prefix" --topology "$topology" >"$out/placement.conf"
run_args=(run --dds "$dds" --seed "$seed" --domain "$domain" --replicas "$replicas" --out "$out"
  --placement "$out/placement.conf" --timeout "$timeout_s" "${json[@]}")
[ "$multicast" = on ] || run_args+=(--peers "$(topology_peers)")
start=$(date +%s.%N)
status=0
if [ "$hosts_mode" -eq 0 ]; then
  # The launcher stops its children at --timeout; the outer bound only guards against the launcher itself hanging.
  timeout --kill-after=10 $((timeout_s + 30)) "$bin" "${run_args[@]}" "${extra[@]}" || status=$?
else
  # What compose.yml does, one host.sh per host, each in its namespace (the containers' stand-in).
  rm -f "$out/decisions.jsonl"
  host_env=(BG_DDS="$dds" BG_SEED="$seed" BG_DOMAIN="$domain" BG_REPLICAS="$replicas" BG_STEP_TIMEOUT_MS="${BG_STEP_TIMEOUT_MS:-5000}" BG_OUT="$(cd "$out" && pwd)"
    BG_BIN="$(cd "$(dirname "$bin")" && pwd)" BG_PEERS="$([ "$multicast" = on ] || topology_peers)")
  host_pids=()
  for h in "${TOPO_HOSTS[@]}"; do
    # shellcheck disable=SC2086
    timeout --kill-after=10 "$timeout_s" ip netns exec "$prefix-$h" env "${host_env[@]}" "$root/deploy/docker/host.sh" \
      ${TOPO_PROCS[$h]} 2>"$out/host-$h.log" &
    host_pids+=($!)
  done
  for pid in "${host_pids[@]}"; do wait "$pid" || status=1; done
  end_line=$(grep '"event":"end"' "$out/decisions.jsonl" 2>/dev/null | tail -1 || true)
  echo "${end_line:-no end line in $out/decisions.jsonl}"
  [ -n "$end_line" ] || status=1
fi
end=$(date +%s.%N)
echo "run.sh: $dds, multicast $multicast, ${#TOPO_HOSTS[@]} hosts: exit $status in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s" >&2
exit "$status"
