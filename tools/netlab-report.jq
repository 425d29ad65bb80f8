# One peer's figures from its telemetry file and its host's (tools/faults.sh, tools/soak.sh).
# Input: the peer's records (jq -s); $host: the host's records (--slurpfile host FILE).
# Definitions (the same as tests/FaultStats.h):
# - shown frames: peer_frame with shown == 1; slices shown: the sum of their `slices` less
#   the peer's `decode` drops (received, not decodable: e.g. no_tables);
# - slices sent: the host's host_stream_frame.slices for this peer's conn (peer_joined maps
#   name -> conn), frames from the peer's first to its last peer_frame only;
# - fps: shown frames / peer_exit.seconds; stall: the longest gap between presents;
# - drops: sum of `count` per stage/reason, the peer's and the host's for this conn.
def pct(p): sort | if length == 0 then null else
  (((length - 1) * p / 100) as $r | ($r | floor) as $lo |
   ([$lo + 1, length - 1] | min) as $hi | .[$lo] + (.[$hi] - .[$lo]) * ($r - $lo)) end;
def mean: if length == 0 then null else add / length end;
def r1: if . == null then null else (. * 10 | round) / 10 end;
def drops: map(select(.kind == "drop")) | group_by(.stage + "/" + .reason)
  | map({key: (.[0].stage + "/" + .[0].reason), value: (map(.count // 1) | add)}) | from_entries;

. as $peer
| ($peer | map(select(.kind == "role")) | first | .name) as $name
| ($peer | map(select(.kind == "peer_frame"))) as $frames
| ($frames | map(select(.shown == 1))) as $shown
| ($frames | map(.frame) | min) as $first
| ($frames | map(.frame) | max) as $last
| ($peer | map(select(.kind == "peer_exit")) | first // {}) as $exit
| $host as $h
| ($h | map(select(.kind == "peer_joined" and .name == $name)) | last | .conn) as $conn
| ($h | map(select(.kind == "host_stream_frame" and .conn == $conn))) as $sent
| ($sent | map(select(.frame >= $first and .frame <= $last)) | map(.slices) | add // 0) as $slices_sent
| ($peer | map(select(.kind == "drop" and .stage == "decode") | .count // 1) | add // 0) as $undecoded
| (($shown | map(.slices) | add // 0) - $undecoded | if . < 0 then 0 else . end) as $slices_shown
| ($shown | map(.presented_us) | sort) as $presents
| {
    peer: $name,
    conn: $conn,
    seconds: ($exit.seconds // null | r1),
    frames_shown: ($shown | length),
    frames_complete: ($shown | map(select(.complete == 1)) | length),
    fps: (if ($exit.seconds // 0) > 0 then ($shown | length) / $exit.seconds | r1 else null end),
    slices_sent: $slices_sent,
    slices_shown: $slices_shown,
    slices_shown_pct: (if $slices_sent > 0 then 100 * $slices_shown / $slices_sent | r1 else null end),
    stall_s: (if ($presents | length) < 2 then null else
      [range(1; $presents | length) | $presents[.] - $presents[. - 1]] | max / 1e6 | (. * 100 | round) / 100 end),
    out_of_order: ($shown | sort_by(.presented_us) | [range(1; length) as $i | select(.[$i].frame <= .[$i - 1].frame)] | length),
    quality: ($shown | map(.quality) | mean | r1),
    scale: ($sent | map(.scale) | mean | if . == null then null else (. * 100 | round) / 100 end),
    kbps_sent: ($h | map(select(.kind == "net" and .conn == $conn) | .kbps_sent) | mean | r1),
    rtt_ms: ($peer | map(select(.kind == "net" and (.rtt_ms // 0) > 0) | .rtt_ms) | pct(50) | r1),
    input_to_photon_p50_ms: ($shown | map(.input_to_photon_ms | select(. != null and . >= 0)) | pct(50) | r1),
    input_to_photon_p95_ms: ($shown | map(.input_to_photon_ms | select(. != null and . >= 0)) | pct(95) | r1),
    drops: (($peer | drops) + ($h | map(select(.kind == "drop" and .conn == $conn)) | drops
      | with_entries(.key = "host:" + .key)))
  }
