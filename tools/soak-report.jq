# The soak's figures (tools/soak.sh) from every process's telemetry and the RSS samples.
# Input (jq -s): every telemetry record of the run. $rss: the sampler's records
# ({t_s, name, rss_kb}, --slurpfile). Per minute since the host's first record: each peer's
# fps, input-to-photon p50/p95 and drops by reason; the host's drops by reason. RSS: the
# first sample after the warm-up (a minute, or a third of a shorter run) against the last. Drift: the last full minute's
# input-to-photon p50 minus the first full minute's.
def pct(p): sort | if length == 0 then null else
  (((length - 1) * p / 100) as $r | ($r | floor) as $lo |
   ([$lo + 1, length - 1] | min) as $hi | .[$lo] + (.[$hi] - .[$lo]) * ($r - $lo)) end;
def r1: if . == null then null else (. * 10 | round) / 10 end;
def drops: map(select(.kind == "drop")) | group_by(.stage + "/" + .reason)
  | map({key: (.[0].stage + "/" + .[0].reason), value: (map(.count // 1) | add)}) | from_entries;

(map(select(.role == "host")) | map(.t_us) | min) as $t0
| (map(.t_us) | max) as $t_end
| ((($t_end - $t0) / 60e6) | floor) as $full_minutes
| def minute: ((.t_us - $t0) / 60e6 | floor);
  group_by(.peer)
| map(
    (map(select(.kind == "role")) | first) as $role
    | ($role.role) as $r
    | (if $r == "host" then "host" else $role.name end) as $name
    | {
        name: $name,
        role: $r,
        minutes: (
          [range(0; [$full_minutes, 1] | max) as $m |
            (map(select((.t_us - $t0) >= $m * 60e6 and (.t_us - $t0) < ($m + 1) * 60e6))) as $in
            | ($in | map(select(.kind == "peer_frame" and .shown == 1))) as $shown
            | {minute: $m}
              + (if $r == "peer" then {
                  fps: ($shown | length / 60 | r1),
                  input_to_photon_p50_ms: ($shown | map(.input_to_photon_ms | select(. != null and . >= 0)) | pct(50) | r1),
                  input_to_photon_p95_ms: ($shown | map(.input_to_photon_ms | select(. != null and . >= 0)) | pct(95) | r1),
                  quality: ($shown | map(.quality) | if length == 0 then null else add / length | r1 end)
                } else {} end)
              + {drops: ($in | drops)}
          ])
      }
    | . + (if .role == "peer" then {
        input_to_photon_drift_ms: (
          (.minutes | map(select(.input_to_photon_p50_ms != null))) as $ms
          | if ($ms | length) < 2 then null
            else ($ms[-1].input_to_photon_p50_ms - $ms[0].input_to_photon_p50_ms) | r1 end)
      } else {} end)
  )
| map(. as $p | . + (
    ($rss | map(select(.name == $p.name))) as $s
    | ([60, ($rss | map(.t_s) | max // 0) / 3] | min) as $warm_s
    | ($s | map(select(.t_s >= $warm_s)) | if length == 0 then $s else . end) as $warm
    | if ($s | length) == 0 then {} else {
        rss_first_kb: ($warm | first | .rss_kb),
        rss_last_kb: ($s | last | .rss_kb),
        rss_max_kb: ($s | map(.rss_kb) | max),
        rss_growth_kb: (($s | last | .rss_kb) - ($warm | first | .rss_kb)),
        rss_growth_kb_per_min: (
          if (($s | last | .t_s) - ($warm | first | .t_s)) > 0
          then (($s | last | .rss_kb) - ($warm | first | .rss_kb)) * 60
               / (($s | last | .t_s) - ($warm | first | .t_s)) | r1
          else null end)
      } end))
| {minutes: $full_minutes, processes: sort_by(.role != "host", .name)}
