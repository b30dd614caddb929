#!/usr/bin/env bash
# Hosts as Linux network namespaces, from deploy/netns/topology.conf: one namespace per host, a bridge
# in a namespace of its own, a veth pair per host. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN).
#
#   netns.sh up PREFIX [--no-multicast] [--topology FILE]   build PREFIX-br and PREFIX-<host> for every host
#   netns.sh down PREFIX                                     stop what runs in them, delete every PREFIX-* namespace
#   netns.sh placement PREFIX [--topology FILE]              print "process namespace" lines for `beliefguard run --placement`
#   netns.sh peers [--topology FILE]                         print the hosts' addresses, comma-separated
#
# --no-multicast: the hosts' interfaces and the bridge have multicast off and there is no multicast route,
# so discovery must use unicast peers (`beliefguard run --peers`). A failing `up` removes what it built.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=topology.sh
. "$here/topology.sh"

usage() {
  sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

# Every ip call is bounded in time: a wedged netlink call must not hang a test.
ipc() { timeout 20 ip "$@"; }

check_prefix() {
  [[ $1 =~ ^[a-z][a-z0-9]{0,11}$ ]] || { echo "netns.sh: prefix '$1': expected [a-z][a-z0-9], at most 12" >&2; exit 2; }
}

namespaces_of() { ipc netns list | awk -v p="$1-" 'index($1, p) == 1 { print $1 }'; }

cmd_down() {
  local prefix=$1 ns
  local -a pids
  check_prefix "$prefix"
  for ns in $(namespaces_of "$prefix"); do
    # Only processes inside this run's own namespaces: what run.sh or a test started there.
    read -r -d '' -a pids < <(ipc netns pids "$ns" 2>/dev/null) || true
    if [ ${#pids[@]} -gt 0 ]; then
      kill -TERM "${pids[@]}" 2>/dev/null || true
      sleep 1
      read -r -d '' -a pids < <(ipc netns pids "$ns" 2>/dev/null) || true
      [ ${#pids[@]} -eq 0 ] || kill -KILL "${pids[@]}" 2>/dev/null || true
    fi
    ipc netns delete "$ns" || echo "netns.sh: could not delete namespace $ns" >&2
  done
}

cmd_up() {
  local prefix=$1 multicast=$2
  check_prefix "$prefix"
  if [ -n "$(namespaces_of "$prefix")" ]; then
    echo "netns.sh: namespaces with prefix $prefix- exist already (netns.sh down $prefix)" >&2
    exit 1
  fi
  # shellcheck disable=SC2154  # rc is set inside the trap
  trap 'rc=$?; if [ $rc -ne 0 ]; then echo "netns.sh: up failed, removing $prefix-*" >&2; cmd_down "$prefix"; fi' EXIT
  local br="$prefix-br" len=${TOPO_SUBNET#*/} i=0 h ns dev
  ipc netns add "$br"
  ipc -n "$br" link set lo up
  ipc -n "$br" link add br0 type bridge
  # No IGMP querier on this network: snooping would drop multicast once its group entries age out.
  ipc -n "$br" link set br0 type bridge mcast_snooping 0
  [ "$multicast" = on ] || ipc -n "$br" link set br0 multicast off
  ipc -n "$br" link set br0 up
  for h in "${TOPO_HOSTS[@]}"; do
    ns="$prefix-$h" dev="h$i"
    ipc netns add "$ns"
    ipc -n "$ns" link set lo up
    # Both ends are named inside their own namespaces (h<i> in the bridge's, eth0 in the host's): no clash
    # with any other run or the machine's interfaces.
    ipc -n "$br" link add "$dev" type veth peer name eth0 netns "$ns"
    ipc -n "$br" link set "$dev" master br0
    ipc -n "$ns" addr add "${TOPO_ADDR[$h]}/$len" dev eth0
    if [ "$multicast" = on ]; then
      ipc -n "$ns" link set eth0 up
      # There is no default route: multicast needs one to leave the host.
      ipc -n "$ns" route add 224.0.0.0/4 dev eth0
    else
      ipc -n "$br" link set "$dev" multicast off
      ipc -n "$ns" link set eth0 multicast off
      ipc -n "$ns" link set eth0 up
    fi
    ipc -n "$br" link set "$dev" up
    # The interface flag alone does not stop a socket that names its outgoing interface (Fast DDS does):
    # the bridge forwards no multicast frame to any host, as a network without multicast would.
    [ "$multicast" = on ] || ipc -n "$br" link set dev "$dev" type bridge_slave mcast_flood off
    i=$((i + 1))
  done
  trap - EXIT
  echo "netns.sh: ${#TOPO_HOSTS[@]} hosts on $TOPO_SUBNET (multicast $multicast): $(namespaces_of "$prefix" | tr '\n' ' ')"
}

cmd_placement() {
  local prefix=$1 p
  check_prefix "$prefix"
  echo "# process namespace (deploy/netns/netns.sh placement $prefix)"
  for p in "${!TOPO_HOST_OF[@]}"; do echo "$p $prefix-${TOPO_HOST_OF[$p]}"; done | sort
}

[ $# -ge 1 ] || usage
command=$1
shift
prefix="" multicast=on topology="$here/topology.conf"
while [ $# -gt 0 ]; do
  case "$1" in
    --no-multicast) multicast=off ;;
    --topology) [ $# -ge 2 ] || usage; topology=$2; shift ;;
    -h | --help) usage ;;
    -*) echo "netns.sh: unknown option $1" >&2; usage ;;
    *) [ -z "$prefix" ] || usage; prefix=$1 ;;
  esac
  shift
done
topology_read "$topology"
case "$command" in
  up) [ -n "$prefix" ] || usage; cmd_up "$prefix" "$multicast" ;;
  down) [ -n "$prefix" ] || usage; cmd_down "$prefix" ;;
  placement) [ -n "$prefix" ] || usage; cmd_placement "$prefix" ;;
  peers) topology_peers ;;
  *) usage ;;
esac
