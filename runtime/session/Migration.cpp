#include "session/Migration.h"

#include <algorithm>
#include <array>
#include <cstdio>

namespace lantern::session {

void MigrationMemory::reset(uint64_t host) {
    host_machine = host;
    roster = {};
    has_roster = false;
    snapshots = {};
    snapshot_roster_tick = 0;
    standby = false;
    seat_tokens.clear();
}

std::vector<net::RosterEntry> MigrationMemory::playersOf(uint64_t machine_id) const {
    std::vector<net::RosterEntry> out;
    for (const auto& e : roster.players)
        if (e.machine_id == machine_id) out.push_back(e);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.view < b.view; });
    return out;
}

void recordRoster(telemetry::TelemetrySink* sink, const char* kind, const net::Roster& r) {
    if (sink == nullptr) return;
    constexpr size_t kMaxListed = 7;
    std::array<std::string, 3 * kMaxListed> keys;
    std::array<std::string, kMaxListed> machines;
    std::vector<telemetry::Field> fields;
    fields.reserve(2 + keys.size());
    fields.emplace_back("tick", uint64_t(r.tick));
    fields.emplace_back("players", uint64_t(r.players.size()));
    for (size_t i = 0; i < r.players.size() && i < kMaxListed; ++i) {
        const auto& e = r.players[i];
        keys[3 * i] = "p" + std::to_string(i) + "_id";
        keys[3 * i + 1] = "p" + std::to_string(i) + "_score";
        keys[3 * i + 2] = "p" + std::to_string(i) + "_machine";
        char hex[20];
        std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)e.machine_id);
        machines[i] = hex;
        fields.emplace_back(keys[3 * i], uint64_t(e.player_id));
        fields.emplace_back(keys[3 * i + 1], int64_t(e.score));
        fields.emplace_back(keys[3 * i + 2], std::string_view(machines[i]));
    }
    sink->recordFields(kind, fields);
}

}  // namespace lantern::session
