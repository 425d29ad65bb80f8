#!/usr/bin/env bash
# Soak (issue 12 "Faults and soak"; not in CI): a headless host and P bot peers (default 4)
# in their own network namespaces for N minutes (default 10), the RSS of every process
# sampled every 10 s; then per process the RSS growth after the warm-up minute, per peer
# input-to-photon per minute (and its drift, last minute minus first) and fps, and drops by
# reason per minute on every side (tools/soak-report.jq). Writes OUT/soak.json, OUT/rss.jsonl
# and prints a table.
#
#   tools/soak.sh [--minutes N] [--peers P] [--size WxH] [--loss PERCENT] [--out DIR]
#                 [--build DIR]
#
# --loss puts that loss on every peer's link (nftables, both ways); default none. Needs
# root, iproute2, nftables, jq and a build; the namespaces are removed at exit.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/netns-lab.sh
. "$root/tools/netns-lab.sh"

minutes=10
peers=4
size=320x180
loss=0
build=${LANTERN_BUILD_DIR:-$root/build}
out=$root/lantern-runs/soak-$(date +%Y%m%d-%H%M%S)
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes=$2; shift 2 ;;
    --peers) peers=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --loss) loss=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    -h | --help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ $minutes =~ ^[0-9]+$ ]] && [ "$minutes" -ge 1 ] && [ "$minutes" -le 1440 ] ||
  { echo "soak.sh: --minutes: 1-1440" >&2; exit 2; }
[[ $peers =~ ^[0-9]+$ ]] && [ "$peers" -ge 1 ] && [ "$peers" -le 8 ] ||
  { echo "soak.sh: --peers: 1-8" >&2; exit 2; }
netlab_check
command -v jq >/dev/null || { echo "soak.sh: jq not found (tools/lantern.sh setup)" >&2; exit 1; }
[ -x "$build/lantern" ] || { echo "soak.sh: $build/lantern missing (tools/lantern.sh build)" >&2; exit 1; }
mkdir -p "$out"
netlab_clean_stale
lab=${netlab_prefix}$$-soak
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  netlab_down "$lab" 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

netlab_up "$lab" $((peers + 1))
host_addr=$(netlab_addr "$lab" 0)
if [ "$loss" != 0 ]; then
  for ((i = 1; i <= peers; i++)); do netlab_loss "$lab" "$i" "$loss" both; done
fi
# --seconds: bounded even if this script is killed before it can stop the host.
ip netns exec "$lab-n0" "$build/lantern" host --headless --bind "$host_addr" --fps 30 \
  --seconds $((minutes * 60 + 300)) --telemetry-dir "$out" >"$out/host.log" 2>&1 &
host_pid=$!
pids+=("$host_pid")
for ((i = 0; i < 900; i++)); do grep -q "listening on" "$out/host.log" && break; sleep 0.1; done
grep -q "listening on" "$out/host.log" || { echo "soak.sh: host did not start" >&2; cat "$out/host.log" >&2; exit 1; }
names=(host)
procs=("$host_pid")
for ((i = 1; i <= peers; i++)); do
  ip netns exec "$lab-n$i" "$build/lantern" join "$host_addr:47300" --headless --bot --seed "$i" \
    --name "peer$i" --size "$size" --seconds $((minutes * 60)) --telemetry-dir "$out" \
    >"$out/peer$i.log" 2>&1 &
  pids+=($!)
  procs+=($!)
  names+=("peer$i")
done
echo "soak.sh: host + $peers peers at $size for $minutes min$([ "$loss" != 0 ] && echo " (loss $loss %)"); $out" >&2

# RSS of every process every 10 s while the peers run.
start=$(date +%s)
: >"$out/rss.jsonl"
while :; do
  alive=0
  now=$(($(date +%s) - start))
  for k in "${!procs[@]}"; do
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/${procs[$k]}/status" 2>/dev/null || true)
    [ -n "$rss" ] || continue
    [ "$k" -gt 0 ] && alive=1
    echo "{\"t_s\":$now,\"name\":\"${names[$k]}\",\"rss_kb\":$rss}" >>"$out/rss.jsonl"
  done
  [ "$alive" = 1 ] || break
  [ $(((minutes * 60) + 120)) -gt "$now" ] || { echo "soak.sh: peers overran; stopping" >&2; break; }
  sleep 10
done
rc=0
for k in "${!procs[@]}"; do
  [ "$k" = 0 ] && continue
  wait "${procs[$k]}" || { rc=$?; echo "soak.sh: ${names[$k]} exited $rc" >&2; }
done
kill -INT "$host_pid" 2>/dev/null || true
wait "$host_pid" || echo "soak.sh: host exited $?" >&2
netlab_down "$lab"

jq -s --slurpfile rss "$out/rss.jsonl" -f "$root/tools/soak-report.jq" "$out"/telemetry-*.jsonl \
  >"$out/soak.json"
{
  printf '%-6s %9s %9s %11s %8s %8s %9s %9s %8s  %s\n' process rss_kb rss_max growth_kb kb/min fps \
    ito_first ito_last drift drops_first_to_last_minute
  jq -r '.processes[] |
    [.name, .rss_last_kb, .rss_max_kb, .rss_growth_kb, .rss_growth_kb_per_min,
     ((.minutes | map(.fps // empty) | if length == 0 then null else add / length | (. * 10 | round) / 10 end)),
     (.minutes | map(select(.input_to_photon_p50_ms != null)) | first | .input_to_photon_p50_ms),
     (.minutes | map(select(.input_to_photon_p50_ms != null)) | last | .input_to_photon_p50_ms),
     .input_to_photon_drift_ms,
     (.minutes | map(.drops | to_entries | map("\(.key)=\(.value)") | join(",")) | map(if . == "" then "-" else . end) | join(" | "))]
    | map(if . == null then "-" else tostring end) | @tsv' "$out/soak.json" |
    while IFS=$'\t' read -r n r m g gm f a b d dr; do
      printf '%-6s %9s %9s %11s %8s %8s %9s %9s %8s  %s\n' "$n" "$r" "$m" "$g" "$gm" "$f" "$a" "$b" "$d" "$dr"
    done
} | tee "$out/soak.txt"
echo "soak.sh: $out/soak.json, $out/soak.txt" >&2
exit "$rc"
