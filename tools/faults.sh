#!/usr/bin/env bash
# Network fault runs (issue 12 "Faults and soak"): for each case, a headless host and 2 bot
# peers in their own network namespaces (tools/netns-lab.sh), a fault on the links, then
# per peer: slices and complete frames shown, fps, quality, input-to-photon p50/p95, drops
# by reason (tools/netlab-report.jq). Writes OUT/faults.json and prints a table.
#
#   tools/faults.sh [--cases clean,loss1,loss5,loss10,delay,cap] [--seconds S] [--size WxH]
#                   [--out DIR] [--build DIR]
#
# Cases: clean (no fault, the baseline), lossN (N % loss on each peer's link, both ways,
# nftables), delay (50 ± 20 ms each way through build/udp-relay in each peer's namespace),
# cap (tc tbf 10 Mbit/s on the host's link, both peers behind it; capK: K kbit/s). The
# table's kbit/s is what the host sent to that peer: a cap above it does not bind. Needs
# root, iproute2, nftables, jq (tools/lantern.sh setup) and a build (tools/lantern.sh
# build). Traffic stays inside the namespaces this script makes; they are removed at exit,
# even on Ctrl-C.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/netns-lab.sh
. "$root/tools/netns-lab.sh"

cases=clean,loss1,loss5,loss10,delay,cap
seconds=20
size=320x180
build=${LANTERN_BUILD_DIR:-$root/build}
out=$root/lantern-runs/faults-$(date +%Y%m%d-%H%M%S)
while [ $# -gt 0 ]; do
  case "$1" in
    --cases) cases=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    -h | --help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "faults.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ $seconds =~ ^[0-9]+$ ]] && [ "$seconds" -ge 5 ] && [ "$seconds" -le 3600 ] ||
  { echo "faults.sh: --seconds: 5-3600" >&2; exit 2; }
netlab_check
command -v jq >/dev/null || { echo "faults.sh: jq not found (tools/lantern.sh setup)" >&2; exit 1; }
for b in lantern udp-relay; do
  [ -x "$build/$b" ] || { echo "faults.sh: $build/$b missing (tools/lantern.sh build)" >&2; exit 1; }
done
mkdir -p "$out"
netlab_clean_stale
lab=${netlab_prefix}$$-faults
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  netlab_down "$lab" 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Waits up to $2 seconds for text $3 in file $1.
wait_for() {
  local i
  for ((i = 0; i < $2 * 10; i++)); do grep -q "$3" "$1" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}

run_case() {
  local name=$1 dir=$out/$1 i host_pid endpoint
  local evidence='{}'
  rm -rf "$dir"
  mkdir -p "$dir"
  netlab_up "$lab" 3
  local host_addr
  host_addr=$(netlab_addr "$lab" 0)
  endpoint=$host_addr:47300
  local relay_pids=()
  case "$name" in
    clean) ;;
    loss[0-9]*) for i in 1 2; do netlab_loss "$lab" "$i" "${name#loss}" both; done ;;
    cap | cap[0-9]*)
      local kbit=${name#cap}
      kbit=${kbit:-10000}
      # A bucket of ~20 ms at the rate (at least 4 KiB), at most 50 ms of queue.
      local burst=$((kbit * 1000 / 8 / 50))
      [ "$burst" -ge 4096 ] || burst=4096
      netlab_rate "$lab" 0 "$kbit" "$burst" 50
      ;;
    delay)
      for i in 1 2; do
        ip netns exec "$lab-n$i" "$build/udp-relay" --listen 127.0.0.1:47400 --to "$endpoint" \
          --delay-ms 50 --jitter-ms 20 --seed "$i" --seconds $((seconds + 120)) \
          >"$dir/relay$i.log" 2>&1 &
        relay_pids+=($!)
        pids+=($!)
      done
      ;;
    *) echo "faults.sh: unknown case '$name'" >&2; return 1 ;;
  esac
  # --seconds: bounded even if this script is killed before it can stop the host.
  ip netns exec "$lab-n0" "$build/lantern" host --headless --bind "$host_addr" --fps 30 \
    --seconds $((seconds + 180)) --telemetry-dir "$dir" >"$dir/host.log" 2>&1 &
  host_pid=$!
  pids+=("$host_pid")
  wait_for "$dir/host.log" 90 "listening on" || { echo "faults.sh: $name: host did not start" >&2; cat "$dir/host.log" >&2; return 1; }
  local peer_pids=()
  for i in 1 2; do
    local dial=$endpoint
    [ "$name" = delay ] && dial=127.0.0.1:47400
    ip netns exec "$lab-n$i" "$build/lantern" join "$dial" --headless --bot --seed "$i" \
      --name "peer$i" --size "$size" --seconds "$seconds" --telemetry-dir "$dir" \
      >"$dir/peer$i.log" 2>&1 &
    peer_pids+=($!)
    pids+=($!)
  done
  local rc=0
  for i in "${peer_pids[@]}"; do wait "$i" || rc=$?; done
  [ "$rc" = 0 ] || echo "faults.sh: $name: a peer exited $rc (see $dir/peer*.log)" >&2
  # Fault evidence: what the rules and the relays did.
  case "$name" in
    loss*) evidence=$(jq -n --arg a "$(netlab_loss_dropped "$lab" 1)" --arg b "$(netlab_loss_dropped "$lab" 2)" \
      '{nft_dropped_packets: [($a|tonumber), ($b|tonumber)]}') ;;
    cap*) evidence=$(jq -n --arg t "$(ip netns exec "$lab-n0" tc -s qdisc show dev lab0 | tr -s ' \n' ' ')" '{tbf: $t}') ;;
  esac
  kill -INT "$host_pid" 2>/dev/null || true
  wait "$host_pid" || echo "faults.sh: $name: host exited $? (see $dir/host.log)" >&2
  for i in "${relay_pids[@]}"; do kill -INT "$i" 2>/dev/null || true; wait "$i" || true; done
  if [ "$name" = delay ]; then
    evidence=$(for i in 1 2; do tail -n 1 "$dir/relay$i.log"; done | jq -s '{relays: map({up: .up, down: .down})}')
  fi
  netlab_down "$lab"
  local host_file
  host_file=$(grep -l '"role":"host"' "$dir"/telemetry-*.jsonl | head -n 1)
  local peers='[]' f
  for f in $(grep -l '"role":"peer"' "$dir"/telemetry-*.jsonl); do
    peers=$(jq -s --slurpfile host "$host_file" -f "$root/tools/netlab-report.jq" "$f" |
      jq --argjson acc "$peers" '$acc + [.]')
  done
  jq -n --arg case "$name" --argjson peers "$peers" --argjson evidence "$evidence" \
    --arg dir "$dir" '{case: $case, dir: $dir, peers: ($peers | sort_by(.peer)), evidence: $evidence}' \
    >"$dir/case.json"
}

IFS=, read -ra list <<<"$cases"
for c in "${list[@]}"; do
  echo "faults.sh: case $c (${seconds} s, host + 2 peers at $size)" >&2
  run_case "$c"
done
jq -s '{seconds: '"$seconds"', size: "'"$size"'", cases: .}' \
  $(for c in "${list[@]}"; do echo "$out/$c/case.json"; done) >"$out/faults.json"

{
  printf '%-7s %-6s %7s %9s %7s %6s %5s %5s %7s %7s %7s %6s  %s\n' case peer shown complete slices% fps q scale kbit/s ito_p50 ito_p95 stall drops
  jq -r '.cases[] | .case as $c | .peers[] |
    [$c, .peer, .frames_shown, .frames_complete, .slices_shown_pct, .fps, .quality, .scale,
     .kbps_sent, .input_to_photon_p50_ms, .input_to_photon_p95_ms, .stall_s,
     (.drops | to_entries | map("\(.key)=\(.value)") | join(" "))] | @tsv' "$out/faults.json" |
    while IFS=$'\t' read -r c p s cf sl fps q sc kb i50 i95 st dr; do
      printf '%-7s %-6s %7s %9s %7s %6s %5s %5s %7s %7s %7s %6s  %s\n' "$c" "$p" "$s" "$cf" "$sl" "$fps" "$q" "$sc" "$kb" "$i50" "$i95" "$st" "$dr"
    done
} | tee "$out/faults.txt"
echo "faults.sh: $out/faults.json, $out/faults.txt" >&2
