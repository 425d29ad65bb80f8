// `lantern play` clusters for the integration tests: N real processes on loopback
// (`--discovery lo` and a discovery port of the test's own: never a real interface), each
// with its telemetry in its own folder (session::PlayCluster, shared with `bench
// --election`), and what those files say about roles, rosters and migration.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <doctest/doctest.h>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "SessionTestUtil.h"
#include "session/PlayCluster.h"

namespace lantern::test {

// A cluster of one session with small views, bots and generous deadlines (lavapipe
// renders a few frames a second per view on these 2-core machines).
inline session::PlayCluster playCluster(const std::string& name, double seconds = 90) {
    session::PlayClusterDesc d;
    d.dir = sessionDir("play-" + name);
    d.program = lanternProgram();
    const uint16_t discovery = session::pickFreeUdpPort();
    d.common = {"--session",
                "t-" + name + "-" + std::to_string(getpid()),
                "--discovery",
                "lo",
                "--discovery-port",
                std::to_string(discovery),
                "--headless",
                "--bot",
                "--size",
                "320x180",
                "--fps",
                "30",
                "--seconds",
                std::to_string(int(seconds))};
    return session::PlayCluster(d);
}

// Flags of one member: its score (so the test knows who should win) and its own host port.
inline std::vector<std::string> member(uint32_t score, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"--score-override", std::to_string(score), "--port",
                                  std::to_string(session::pickFreeUdpPort())};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

inline std::vector<nlohmann::json> kindOf(const std::vector<nlohmann::json>& records,
                                          const std::string& kind, const std::string& role = {}) {
    std::vector<nlohmann::json> out;
    for (const auto& r : records)
        if (r.value("kind", "") == kind && (role.empty() || r.value("role", "") == role))
            out.push_back(r);
    return out;
}

// The latest `role` record of a process (null if none).
inline nlohmann::json lastRole(const std::vector<nlohmann::json>& records) {
    const auto roles = kindOf(records, "role");
    return roles.empty() ? nlohmann::json() : roles.back();
}

// Frames a process showed after `after_us` (peer_frame shown as a peer, host_frame with
// local views as a host).
inline size_t framesAfter(const std::vector<nlohmann::json>& records, uint64_t after_us) {
    size_t n = 0;
    for (const auto& r : records) {
        if (r.value("t_us", uint64_t(0)) < after_us) continue;
        const std::string kind = r.value("kind", "");
        if (kind == "peer_frame" && r.value("shown", 0) == 1) ++n;
        if (kind == "host_frame" && r.value("views", 0) > r.value("remote_views", 0)) ++n;
    }
    return n;
}

// player id → score of a `roster` record.
inline std::map<uint64_t, int64_t> scoresOf(const nlohmann::json& roster) {
    std::map<uint64_t, int64_t> out;
    for (int i = 0; i < 8; ++i) {
        const std::string p = "p" + std::to_string(i);
        if (!roster.contains(p + "_id")) break;
        out[roster[p + "_id"].get<uint64_t>()] = roster[p + "_score"].get<int64_t>();
    }
    return out;
}

// player id → machine (hex) of a `roster` record.
inline std::map<uint64_t, std::string> machinesOf(const nlohmann::json& roster) {
    std::map<uint64_t, std::string> out;
    for (int i = 0; i < 8; ++i) {
        const std::string p = "p" + std::to_string(i);
        if (!roster.contains(p + "_id")) break;
        out[roster[p + "_id"].get<uint64_t>()] = roster[p + "_machine"].get<std::string>();
    }
    return out;
}

}  // namespace lantern::test
