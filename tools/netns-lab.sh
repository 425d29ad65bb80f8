#!/usr/bin/env bash
# A private LAN of network namespaces for people (the tests use tests/NetNamespaces.h, the
# same layout): N node namespaces, each with a veth `lab0` (10.213.X.(i+1)/24, broadcast
# 10.213.X.255) into a bridge in a namespace of its own. Nothing touches the machine's
# interfaces and no namespace has a route out. Faults: loss by nftables (`numgen random mod
# 100 < N drop`, table inet lantern_fault of the node), a rate cap by tc tbf on lab0, delay
# by build/udp-relay run inside a node.
#
#   tools/netns-lab.sh up N [LAB]           make LAB (default: lnl<your shell's pid>-lab)
#   tools/netns-lab.sh down [LAB]           delete it (its veths and bridge go with it)
#   tools/netns-lab.sh exec LAB I CMD...    run CMD in node I (0-based)
#   tools/netns-lab.sh addr LAB I           node I's address
#   tools/netns-lab.sh loss LAB I PERCENT [in|out|both]   0 removes the rule
#   tools/netns-lab.sh rate LAB I KBIT [BURST_BYTES [LATENCY_MS]]   0 removes the cap
#   tools/netns-lab.sh list                 labs present
#   tools/netns-lab.sh clean                delete labs whose owner process is gone (and
#                                           kill what still runs in them)
#
# Lab names are lnl<owner pid>-<tag>: `clean` (and every script that sources this file)
# deletes labs whose owner no longer runs, so a crashed run leaves nothing for long.
# Needs root, iproute2 and nftables (tools/lantern.sh setup installs them).
# Sourced (tools/faults.sh, tools/soak.sh) it defines the netlab_* functions only.

netlab_prefix=lnl
netlab_iface=lab0

netlab_die() {
  echo "netns-lab: $*" >&2
  return 1
}

netlab_check() {
  [ "$(id -u)" = 0 ] || netlab_die "network namespaces need root (euid $(id -u))" || return 1
  local tool
  for tool in ip tc nft; do
    command -v "$tool" >/dev/null ||
      netlab_die "$tool not found (iproute2 / nftables; tools/lantern.sh setup installs them)" ||
      return 1
  done
}

# Does a.b.c.d/len overlap 10.213.X.0/24?
netlab_overlaps() {
  local cidr=$1 x=$2 ip len a b c d
  ip=${cidr%/*}
  len=32
  [[ $cidr == */* ]] && len=${cidr#*/}
  IFS=. read -r a b c d <<<"$ip"
  local addr=$(((a << 24) | (b << 16) | (c << 8) | d))
  local net=$(((10 << 24) | (213 << 16) | (x << 8)))
  local l=$((len < 24 ? len : 24))
  local mask=$(((0xffffffff << (32 - l)) & 0xffffffff))
  [ "$l" = 0 ] && mask=0
  [ $((addr & mask)) = $((net & mask)) ]
}

# The first X whose 10.213.X.0/24 no address or route of the machine overlaps.
netlab_pick_octet() {
  local prefixes x p clash
  prefixes=$({ ip -4 -o addr show; ip -4 route show table all; } |
    grep -oE '([0-9]{1,3}\.){3}[0-9]{1,3}(/[0-9]{1,2})?' | sort -u)
  for x in $(seq 0 255); do
    clash=0
    for p in $prefixes; do
      if netlab_overlaps "$p" "$x"; then clash=1; break; fi
    done
    [ "$clash" = 0 ] && { echo "$x"; return 0; }
  done
  netlab_die "every /24 of 10.213/16 overlaps the machine's routes"
}

netlab_nodes() { # LAB -> node namespace names, in order
  ip netns list | awk '{print $1}' | grep -E "^$1-n[0-9]+$" | sort -V
}

netlab_octet_of() { # LAB -> X, read back from node 0
  ip -n "$1-n0" -4 -o addr show dev "$netlab_iface" | grep -oE '10\.213\.[0-9]+' | head -n 1 |
    cut -d. -f3
}

netlab_addr() { # LAB I
  local x
  x=$(netlab_octet_of "$1") || return 1
  echo "10.213.$x.$(($2 + 1))"
}

netlab_up() { # LAB N
  local lab=$1 n=$2 x i ns
  netlab_check || return 1
  [[ $n =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 200 ] || netlab_die "N: 1-200 nodes" ||
    return 1
  ip netns list | grep -q "^$lab-" && { netlab_die "$lab exists (netns-lab.sh down $lab)"; return 1; }
  x=$(netlab_pick_octet) || return 1
  ip netns add "$lab-br" &&
    ip -n "$lab-br" link set lo up &&
    ip -n "$lab-br" link add br0 type bridge &&
    ip -n "$lab-br" link set br0 up || { netlab_down "$lab"; return 1; }
  for ((i = 0; i < n; i++)); do
    ns=$lab-n$i
    ip netns add "$ns" &&
      ip -n "$ns" link set lo up &&
      ip -n "$lab-br" link add "p$i" type veth peer name "$netlab_iface" netns "$ns" &&
      ip -n "$lab-br" link set "p$i" master br0 up &&
      ip -n "$ns" addr add "10.213.$x.$((i + 1))/24" broadcast "10.213.$x.255" dev "$netlab_iface" &&
      ip -n "$ns" link set "$netlab_iface" up || { netlab_down "$lab"; return 1; }
  done
}

netlab_down() { # LAB
  local ns
  for ns in $(ip netns list | awk '{print $1}' | grep -E "^$1-(br|n[0-9]+)$"); do
    ip netns delete "$ns"
  done
}

netlab_exec() { # LAB I CMD...
  local lab=$1 i=$2
  shift 2
  ip netns exec "$lab-n$i" "$@"
}

netlab_loss() { # LAB I PERCENT [in|out|both]
  local ns=$1-n$2 p=$3 dir=${4:-both}
  [[ $p =~ ^[0-9]+$ ]] && [ "$p" -le 100 ] || netlab_die "PERCENT: 0-100" || return 1
  ip netns exec "$ns" nft delete table inet lantern_fault 2>/dev/null || true
  [ "$p" = 0 ] && return 0
  {
    echo "table inet lantern_fault {"
    [ "$dir" != out ] && echo "  chain in { type filter hook input priority 0; policy accept;
    iifname \"$netlab_iface\" numgen random mod 100 < $p counter drop
  }"
    [ "$dir" != in ] && echo "  chain out { type filter hook output priority 0; policy accept;
    oifname \"$netlab_iface\" numgen random mod 100 < $p counter drop
  }"
    echo "}"
  } | ip netns exec "$ns" nft -f -
}

netlab_loss_dropped() { # LAB I -> packets dropped by the loss rule so far
  ip netns exec "$1-n$2" nft list table inet lantern_fault 2>/dev/null |
    grep -oE 'counter packets [0-9]+' | awk '{s += $3} END {print s + 0}'
}

netlab_rate() { # LAB I KBIT [BURST_BYTES [LATENCY_MS]]
  local ns=$1-n$2 kbit=$3 burst=${4:-32768} latency=${5:-50}
  if [ "$kbit" = 0 ]; then
    ip netns exec "$ns" tc qdisc del dev "$netlab_iface" root 2>/dev/null || true
    return 0
  fi
  ip netns exec "$ns" tc qdisc replace dev "$netlab_iface" root tbf rate "${kbit}kbit" \
    burst "$burst" latency "${latency}ms"
}

netlab_list() {
  ip netns list | awk '{print $1}' | grep -E "^(${netlab_prefix}|lnt)[0-9]+" |
    sed -E 's/-(br|n[0-9]+)$//' | sort -u
}

# Labs of owners (the pid in the name) that are gone: ours (lnl) and the tests' (lnt).
netlab_clean_stale() {
  local ns pid
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^(${netlab_prefix}|lnt)[0-9]+"); do
    pid=$(echo "$ns" | grep -oE '^[a-z]+[0-9]+' | grep -oE '[0-9]+$')
    kill -0 "$pid" 2>/dev/null && continue
    # What the dead run left running inside (hosts, peers, relays) goes first.
    local p
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null || true; done
    ip netns delete "$ns" && echo "netns-lab: removed stale $ns" >&2
  done
  return 0
}

netlab_main() {
  local cmd=${1:-}
  shift || true
  case "$cmd" in
    up)
      netlab_clean_stale
      local lab=${2:-${netlab_prefix}${PPID}-lab}
      netlab_up "$lab" "${1:-}" || exit 1
      echo "lab $lab (bridge namespace $lab-br):"
      local i
      for ((i = 0; i < $1; i++)); do echo "  node $i: namespace $lab-n$i, $(netlab_addr "$lab" "$i")"; done
      echo "run: tools/netns-lab.sh exec $lab 0 CMD...   remove: tools/netns-lab.sh down $lab"
      ;;
    down) netlab_down "${1:-${netlab_prefix}${PPID}-lab}" ;;
    exec) # exec: the pid the caller holds is the program's own, so signals reach it
      [ $# -ge 3 ] || netlab_die "exec LAB I CMD..." || exit 2
      exec ip netns exec "$1-n$2" "${@:3}" ;;
    addr) netlab_addr "$@" ;;
    loss) netlab_loss "$@" ;;
    rate) netlab_rate "$@" ;;
    list) netlab_list ;;
    clean) netlab_clean_stale ;;
    *)
      sed -n '2,23p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      [ "$cmd" = help ] || [ "$cmd" = --help ] || exit 2
      ;;
  esac
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  set -uo pipefail
  netlab_main "$@"
fi
