// `lantern play` clusters for the integration tests: N real processes on loopback
// (`--discovery lo` and a discovery port of the test's own: never a real interface) or in
// NetLab namespaces (their own `lab0` only), each with its telemetry in its own folder
// (session::PlayCluster, shared with `bench --election`), and what those files say about
// roles, rosters and migration.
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
// renders a few frames a second per view on these 2-core machines). `discovery`: the
// discovery flags; empty: `--discovery lo` on a discovery port of the test's own.
inline session::PlayCluster playCluster(const std::string& name, double seconds = 90,
                                        std::vector<std::string> discovery = {}) {
    session::PlayClusterDesc d;
    d.dir = sessionDir("play-" + name);
    d.program = lanternProgram();
    if (discovery.empty())
        discovery = {"--discovery", "lo", "--discovery-port",
                     std::to_string(session::pickFreeUdpPort())};
    d.common = {"--session", "t-" + name + "-" + std::to_string(getpid())};
    d.common.insert(d.common.end(), discovery.begin(), discovery.end());
    d.common.insert(d.common.end(), {"--headless", "--bot", "--size", "320x180", "--fps", "30",
                                     "--seconds", std::to_string(int(seconds))});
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

inline bool following(session::PlayCluster& c, const std::string& peer, const std::string& host) {
    const auto role = lastRole(c.records(peer));
    return !role.is_null() && role.value("to", "") == "peer" &&
           role.value("host", "") == c.machine(host);
}

inline bool showing(session::PlayCluster& c, const std::string& name, uint64_t after_us,
                    size_t frames) {
    return framesAfter(c.records(name), after_us) >= frames;
}

// Every member has started, elected and shown frames: `host` hosts, the others follow it.
inline void settle(session::PlayCluster& c, const std::string& host,
                   const std::vector<std::string>& peers) {
    const bool elected = session::PlayCluster::waitUntil(
        [&] {
            if (c.role(host) != "host") return false;
            for (const auto& p : peers)
                if (!following(c, p, host)) return false;
            return true;
        },
        40);
    REQUIRE_MESSAGE(elected, c.logs());
    const bool frames = session::PlayCluster::waitUntil(
        [&] {
            if (!showing(c, host, 0, 5)) return false;
            for (const auto& p : peers)
                if (!showing(c, p, 0, 5)) return false;
            return true;
        },
        60);
    REQUIRE_MESSAGE(frames, c.logs());
}

inline void allExitCleanly(session::PlayCluster& c) {
    const auto codes = c.stopAll(40);
    for (size_t i = 0; i < codes.size(); ++i) {
        CAPTURE(c.processes()[i].name);
        if (c.processes()[i].child->exited() && codes[i] == 128 + SIGKILL)
            continue;  // killed by the test
        CHECK_MESSAGE(codes[i] == 0, c.logs());
    }
}

// After a migration that began at `since_us`: the new host's first roster as host equals
// the old host's roster of the snapshot it restored (same players, same scores), with
// `players` players. `records`: the new host's telemetry.
inline void checkScoresKept(const std::vector<nlohmann::json>& records, uint64_t since_us,
                            size_t players) {
    uint64_t tick = 0;
    for (const auto& m : kindOf(records, "migration"))
        if (m.value("phase", "") == "restore" && m.value("t_us", uint64_t(0)) >= since_us)
            tick = m.value("tick", uint64_t(0));
    REQUIRE_MESSAGE(tick != 0, "no restore record after the host went");
    nlohmann::json before, after;
    for (const auto& r : kindOf(records, "roster", "peer"))
        if (r.value("tick", uint64_t(0)) == tick) before = r;
    for (const auto& r : kindOf(records, "roster", "host"))
        if (after.is_null() && r.value("t_us", uint64_t(0)) >= since_us) after = r;
    REQUIRE_MESSAGE(!before.is_null(), "no roster of tick " << tick << " from the old host");
    REQUIRE(!after.is_null());
    CHECK(after.value("tick", uint64_t(0)) == tick);
    CHECK(scoresOf(after) == scoresOf(before));
    CHECK(scoresOf(before).size() == players);
}

}  // namespace lantern::test
