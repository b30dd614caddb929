# Reads deploy/netns/topology.conf (sourced by netns.sh, run.sh and deploy/docker/gen-compose.sh).
# After topology_read FILE: TOPO_SUBNET, TOPO_HOSTS (names in file order), TOPO_ADDR[name],
# TOPO_PROCS[name] (space-separated) and TOPO_HOST_OF[process]. A bad line stops with FILE:LINE and the value.
# shellcheck shell=bash disable=SC2034  # TOPO_* are read by the scripts that source this file

declare -g TOPO_SUBNET=""
declare -ga TOPO_HOSTS=()
declare -gA TOPO_ADDR=() TOPO_PROCS=() TOPO_HOST_OF=()

topology_fail() {
  echo "$1: $2" >&2
  exit 2
}

topology_read() {
  local file=$1 n=0 line kind name addr
  [ -r "$file" ] || topology_fail "$file" "cannot be read"
  TOPO_SUBNET="" TOPO_HOSTS=() TOPO_ADDR=() TOPO_PROCS=() TOPO_HOST_OF=()
  while IFS= read -r line || [ -n "$line" ]; do
    n=$((n + 1))
    line=${line%%#*}
    read -r -a f <<<"$line"
    [ ${#f[@]} -eq 0 ] && continue
    kind=${f[0]}
    case "$kind" in
      subnet)
        [ ${#f[@]} -eq 2 ] && [[ ${f[1]} =~ ^([0-9]+\.[0-9]+\.[0-9]+)\.0/24$ ]] ||
          topology_fail "$file:$n" "subnet '${f[*]:1}': expected one A.B.C.0/24"
        TOPO_SUBNET=${f[1]}
        ;;
      host)
        [ -n "$TOPO_SUBNET" ] || topology_fail "$file:$n" "host before subnet"
        [ ${#f[@]} -ge 4 ] || topology_fail "$file:$n" "host '${f[*]:1}': expected NAME ADDRESS PROCESS..."
        name=${f[1]} addr=${f[2]}
        # Host names end up in namespace, container and interface names: keep them short and plain.
        [[ $name =~ ^[a-z][a-z0-9]{0,9}$ ]] || topology_fail "$file:$n" "host name '$name': expected [a-z][a-z0-9], at most 10"
        [ -z "${TOPO_ADDR[$name]+x}" ] || topology_fail "$file:$n" "host '$name' listed twice"
        local net=${TOPO_SUBNET%.0/24}
        [[ $addr =~ ^${net//./\\.}\.([0-9]+)$ ]] && [ "${BASH_REMATCH[1]}" -ge 2 ] && [ "${BASH_REMATCH[1]}" -le 254 ] ||
          topology_fail "$file:$n" "address '$addr' of host '$name': expected $net.2 .. $net.254"
        local other
        for other in "${TOPO_HOSTS[@]}"; do
          [ "${TOPO_ADDR[$other]}" != "$addr" ] || topology_fail "$file:$n" "address '$addr' already used by host '$other'"
        done
        local p
        for p in "${f[@]:3}"; do
          [[ $p =~ ^(world|planner|arbiter|belief-[0-9]+|agent-[a-z0-9_]+)$ ]] ||
            topology_fail "$file:$n" "process '$p': expected world, planner, arbiter, belief-<k> or agent-<robot>"
          [ -z "${TOPO_HOST_OF[$p]+x}" ] || topology_fail "$file:$n" "process '$p' already placed on host '${TOPO_HOST_OF[$p]}'"
          TOPO_HOST_OF[$p]=$name
        done
        TOPO_HOSTS+=("$name")
        TOPO_ADDR[$name]=$addr
        TOPO_PROCS[$name]="${f[*]:3}"
        ;;
      *) topology_fail "$file:$n" "'$kind': expected subnet or host" ;;
    esac
  done <"$file"
  [ ${#TOPO_HOSTS[@]} -gt 0 ] || topology_fail "$file" "no host"
}

# The hosts' addresses, comma-separated (the unicast discovery peers).
topology_peers() {
  local h out=""
  for h in "${TOPO_HOSTS[@]}"; do out+="${out:+,}${TOPO_ADDR[$h]}"; done
  echo "$out"
}
