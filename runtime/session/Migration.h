// Migration: what a peer keeps of its host so that it can take over or follow whoever
// does (net/PROTOCOL.md, "Migration"), and the telemetry records every peer writes about a
// host loss (runtime/telemetry/README.md: `roster`, `migration`).
// Contract: plain data and free functions, owned by the play session's main thread; a
// PeerSession writes into the MigrationMemory its owner lends it, which outlives that
// connection (the next host needs what the last one said).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "net/Messages.h"
#include "net/SnapshotChunks.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::session {

struct MigrationMemory {
    uint64_t host_machine = 0;  // whose state this is (the host that sent it)
    net::Roster roster;         // the latest Roster
    bool has_roster = false;
    net::SnapshotAssembler snapshots;         // the latest complete snapshot
    uint32_t snapshot_roster_tick = 0;        // the tick of the Roster that came with it
    bool standby = false;                     // this peer is next in line
    std::vector<net::SeatToken> seat_tokens;  // only while standby
    uint64_t last_receive_us = 0;             // the last packet from the host
    uint64_t last_frame_us = 0;               // the last frame shown from it

    // Forget everything (a new host's state replaces it as it arrives).
    void reset(uint64_t host);
    // The Roster entries of a machine, in view order.
    std::vector<net::RosterEntry> playersOf(uint64_t machine_id) const;
};

// `roster` records: tick, players, then p<i>_id / p<i>_score / p<i>_machine (hex, last 8
// digits) for up to 7 players (24 fields a record).
void recordRoster(telemetry::TelemetrySink* sink, const char* kind, const net::Roster& roster);

}  // namespace lantern::session
